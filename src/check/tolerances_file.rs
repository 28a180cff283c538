//! A tolerances file: YAML or JSON naming some [`Tolerances`] fields; the fields it does
//! not name keep a base value (the defaults for `check` and `bag`, the recorded ones for a
//! replay). One parser for every command that takes `--tolerances FILE`.

use std::path::Path;

use super::Tolerances;

/// Why a tolerances file was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ToleranceFileError {
    /// The file could not be read.
    #[error("{file}: {reason}")]
    Io {
        /// The file.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The text is not a YAML/JSON map.
    #[error("{file}: not a tolerances file: {reason}")]
    Syntax {
        /// The file.
        file: String,
        /// What the parser expected.
        reason: String,
    },
    /// The file names a field [`Tolerances`] does not have.
    #[error("{file}: unknown tolerance `{field}`; the tolerances are: {known}")]
    Unknown {
        /// The file.
        file: String,
        /// The field it names.
        field: String,
        /// The fields there are.
        known: String,
    },
    /// A tolerance has a value of the wrong type.
    #[error("{file}: tolerance `{field}`: {reason}")]
    Value {
        /// The file.
        file: String,
        /// The field.
        field: String,
        /// What was expected.
        reason: String,
    },
}

fn known_fields(base: &Tolerances) -> Vec<String> {
    match serde_json::to_value(base) {
        Ok(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// Why a tolerance's number cannot be used, if it cannot: every tolerance is a bound or a
/// length, so a negative one would make every edge a finding without saying why, and a
/// robot of no size would make every edge a unit mistake.
fn out_of_range(field: &str, value: &serde_json::Value) -> Option<String> {
    let number = value.as_f64()?;
    if !number.is_finite() || number < 0.0 {
        return Some(format!("{number}: expected a number of at least 0"));
    }
    if field == "robot_extent_m" && number == 0.0 {
        return Some("0: expected a positive number of metres".to_owned());
    }
    None
}

/// `base` with the fields given in `text` (YAML or JSON, an object of [`Tolerances`]
/// fields) replaced; `file` names the text in errors.
///
/// # Errors
///
/// [`ToleranceFileError::Syntax`] for text that is not a YAML/JSON object,
/// [`ToleranceFileError::Unknown`] for a field [`Tolerances`] does not have, and
/// [`ToleranceFileError::Value`] for a value of the wrong type, a negative number, or a
/// `robot_extent_m` of 0.
///
/// # Examples
///
/// ```
/// use frame_audit::check::{ToleranceFileError, Tolerances, tolerances_from_str};
///
/// let base = Tolerances::default();
/// let raised = tolerances_from_str("raise.yaml", "robot_extent_m: 500.0\n", &base)?;
/// assert_eq!(raised.robot_extent_m, 500.0);
/// assert_eq!(raised.max_age_ns, base.max_age_ns);
/// let typo = tolerances_from_str("typo.yaml", "robot_extend_m: 5\n", &base);
/// assert!(matches!(typo, Err(ToleranceFileError::Unknown { ref field, .. }) if field == "robot_extend_m"));
/// let wrong = tolerances_from_str("wrong.json", r#"{"max_age_ns": "soon"}"#, &base);
/// assert!(matches!(wrong, Err(ToleranceFileError::Value { .. })));
/// let negative = tolerances_from_str("neg.yaml", "max_age_ns: -5\n", &base);
/// assert!(matches!(negative, Err(ToleranceFileError::Value { ref field, .. }) if field == "max_age_ns"));
/// # Ok::<(), ToleranceFileError>(())
/// ```
pub fn tolerances_from_str(
    file: &str,
    text: &str,
    base: &Tolerances,
) -> Result<Tolerances, ToleranceFileError> {
    let syntax = |reason: String| ToleranceFileError::Syntax {
        file: file.to_owned(),
        reason,
    };
    // JSON is YAML, but JSON's own parser gives its own line and column.
    let given: serde_json::Value = if text.trim_start().starts_with('{') {
        serde_json::from_str(text).map_err(|e| syntax(e.to_string()))?
    } else {
        serde_saphyr::from_str(text).map_err(|e| syntax(e.to_string()))?
    };
    let given = match given {
        serde_json::Value::Object(map) => map,
        // An empty YAML document changes nothing.
        serde_json::Value::Null => serde_json::Map::new(),
        other => {
            return Err(syntax(format!(
                "expected a map of tolerance fields, found {other}"
            )));
        }
    };
    let known = known_fields(base);
    let mut merged = match serde_json::to_value(base) {
        Ok(serde_json::Value::Object(map)) => map,
        _ => serde_json::Map::new(),
    };
    for (field, value) in given {
        if !known.contains(&field) {
            return Err(ToleranceFileError::Unknown {
                file: file.to_owned(),
                field,
                known: known.join(", "),
            });
        }
        let parsed: Result<Tolerances, _> = {
            let mut probe = merged.clone();
            probe.insert(field.clone(), value.clone());
            serde_json::from_value(serde_json::Value::Object(probe))
        };
        if let Err(e) = parsed {
            return Err(ToleranceFileError::Value {
                file: file.to_owned(),
                field,
                reason: e.to_string(),
            });
        }
        if let Some(reason) = out_of_range(&field, &value) {
            return Err(ToleranceFileError::Value {
                file: file.to_owned(),
                field,
                reason,
            });
        }
        merged.insert(field, value);
    }
    serde_json::from_value(serde_json::Value::Object(merged)).map_err(|e| syntax(e.to_string()))
}

/// [`tolerances_from_str`] on a file.
///
/// # Errors
///
/// [`ToleranceFileError::Io`] when the file cannot be read, and the errors of
/// [`tolerances_from_str`].
///
/// # Examples
///
/// ```
/// use frame_audit::check::{ToleranceFileError, Tolerances, read_tolerances};
///
/// let path = std::env::temp_dir().join("frame-audit-check-tolerances.yaml");
/// std::fs::write(&path, "max_age_ns: 50000000\n")?;
/// let looser = read_tolerances(&path, &Tolerances::default())?;
/// assert_eq!(looser.max_age_ns, 50_000_000);
/// assert!(matches!(
///     read_tolerances("/no/such/file.yaml", &Tolerances::default()),
///     Err(ToleranceFileError::Io { .. })
/// ));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_tolerances(
    path: impl AsRef<Path>,
    base: &Tolerances,
) -> Result<Tolerances, ToleranceFileError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| ToleranceFileError::Io {
        file: path.display().to_string(),
        reason: e.to_string(),
    })?;
    tolerances_from_str(&path.display().to_string(), &text, base)
}
