//! A tolerances file for a replay: YAML or JSON naming some [`Tolerances`] fields; the
//! fields it does not name keep the recorded values. The parser is
//! [`check::tolerances_from_str`], shared with `check` and `bag`; here its errors become
//! [`ReplayError`]s.

use std::path::Path;

use crate::check::{self, ToleranceFileError, Tolerances};

use super::ReplayError;

impl From<ToleranceFileError> for ReplayError {
    fn from(error: ToleranceFileError) -> Self {
        match error {
            ToleranceFileError::Io { file, reason } => ReplayError::ToleranceFile { file, reason },
            ToleranceFileError::Unknown { file, field, known } => {
                ReplayError::UnknownTolerance { file, field, known }
            }
            ToleranceFileError::Value {
                file,
                field,
                reason,
            } => ReplayError::ToleranceValue {
                file,
                field,
                reason,
            },
            ToleranceFileError::Syntax { file, reason } => {
                ReplayError::ToleranceSyntax { file, reason }
            }
        }
    }
}

/// `base` with the fields given in `text` (YAML or JSON, an object of [`Tolerances`]
/// fields) replaced; `file` names the text in errors.
///
/// # Errors
/// [`ReplayError::ToleranceSyntax`] for text that is not a YAML/JSON object,
/// [`ReplayError::UnknownTolerance`] for a field [`Tolerances`] does not have, and
/// [`ReplayError::ToleranceValue`] for a value of the wrong type.
///
/// # Examples
///
/// ```
/// use frame_audit::replay::{ReplayError, tolerances_from_str};
/// use frame_audit::check::Tolerances;
///
/// let base = Tolerances::default();
/// let raised = tolerances_from_str("raise.yaml", "robot_extent_m: 500.0\n", &base)?;
/// assert_eq!(raised.robot_extent_m, 500.0);
/// assert_eq!(raised.max_age_ns, base.max_age_ns);
/// let typo = tolerances_from_str("typo.yaml", "robot_extend_m: 5\n", &base);
/// assert!(matches!(typo, Err(ReplayError::UnknownTolerance { ref field, .. }) if field == "robot_extend_m"));
/// # Ok::<(), ReplayError>(())
/// ```
pub fn tolerances_from_str(
    file: &str,
    text: &str,
    base: &Tolerances,
) -> Result<Tolerances, ReplayError> {
    Ok(check::tolerances_from_str(file, text, base)?)
}

/// [`tolerances_from_str`] on a file.
///
/// # Errors
///
/// [`ReplayError::ToleranceFile`] when the file cannot be read, and the errors of
/// [`tolerances_from_str`].
///
/// # Examples
///
/// ```
/// use frame_audit::check::Tolerances;
/// use frame_audit::replay::{ReplayError, read_tolerances};
///
/// let path = std::env::temp_dir().join("frame-audit-tolerances.yaml");
/// std::fs::write(&path, "max_age_ns: 50000000\n")?;
/// let looser = read_tolerances(&path, &Tolerances::default())?;
/// assert_eq!(looser.max_age_ns, 50_000_000);
/// assert!(matches!(
///     read_tolerances("/no/such/file.yaml", &Tolerances::default()),
///     Err(ReplayError::ToleranceFile { .. })
/// ));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_tolerances(
    path: impl AsRef<Path>,
    base: &Tolerances,
) -> Result<Tolerances, ReplayError> {
    Ok(check::read_tolerances(path, base)?)
}
