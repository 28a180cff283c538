//! Joint values for a URDF: a YAML or JSON map `name: value` (radians or metres), and
//! `name=value` assignments from the command line.

use std::collections::BTreeMap;
use std::path::Path;

use super::error::{Position, SpecError};
use super::read::{FileFormat, position_of};

/// Joint values by joint name, each with where it came from (for error messages).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointValues {
    /// Value (radians or metres) and origin (a file name or `--joint`), by joint name.
    pub values: BTreeMap<String, (f64, String)>,
}

impl JointValues {
    /// Sets `name` to `value`, remembering where it came from. A later value wins.
    pub fn set(&mut self, name: &str, value: f64, origin: &str) {
        self.values
            .insert(name.to_owned(), (value, origin.to_owned()));
    }

    /// Parses `name=value` (a `--joint` argument) and sets it.
    ///
    /// # Errors
    ///
    /// [`SpecError::Joint`] when there is no `=` or the value is not a finite number.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::spec::{JointValues, SpecError};
    /// let mut values = JointValues::default();
    /// values.set_assignment("elbow = 0.5")?;
    /// assert_eq!(values.values["elbow"], (0.5, "--joint".to_owned()));
    /// assert!(matches!(values.set_assignment("elbow"), Err(SpecError::Joint { .. })));
    /// assert!(values.set_assignment("elbow=inf").is_err());
    /// # Ok::<(), SpecError>(())
    /// ```
    pub fn set_assignment(&mut self, assignment: &str) -> Result<(), SpecError> {
        let refused = |message: String| SpecError::Joint {
            file: "--joint".to_owned(),
            joint: assignment.to_owned(),
            message,
        };
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| refused(format!("{assignment:?}: expected NAME=VALUE")))?;
        let value: f64 = value.trim().parse().map_err(|_| {
            refused(format!(
                "{assignment:?}: the value {value:?} is not a number (radians or metres)"
            ))
        })?;
        if !value.is_finite() {
            return Err(refused(format!("{assignment:?}: the value must be finite")));
        }
        self.set(name.trim(), value, "--joint");
        Ok(())
    }
}

/// Reads a joint-values file: a map from joint name to value, YAML or JSON by extension.
///
/// # Errors
///
/// [`SpecError`] naming the file, line and column: [`SpecError::Io`] when it cannot be
/// read, [`SpecError::UnknownFormat`] for an extension other than YAML's or JSON's,
/// [`SpecError::Syntax`] when it is malformed or not a map of numbers, [`SpecError::Joint`]
/// for a value that is not finite.
///
/// # Examples
///
/// ```
/// use frame_audit::spec::{self, SpecError};
/// let path = std::env::temp_dir().join(format!("joints-doc-{}.yaml", std::process::id()));
/// std::fs::write(&path, "shoulder: 0.25\nelbow: -1.0\n")?;
/// let values = spec::read_joint_values(&path)?;
/// assert_eq!(values.values["elbow"].0, -1.0);
/// std::fs::write(&path, "shoulder: straight\n")?;
/// assert!(matches!(spec::read_joint_values(&path), Err(SpecError::Syntax { .. })));
/// # std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_joint_values(path: &Path) -> Result<JointValues, SpecError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SpecError::Io {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    let format = FileFormat::of_path(path)?;
    let map: BTreeMap<String, f64> = match format {
        FileFormat::Yaml => serde_saphyr::from_str(&text).map_err(|e| SpecError::Syntax {
            file: file.clone(),
            position: e.location().and_then(position_of),
            message: format!(
                "{}; expected a map of joint names to values",
                e.without_snippet()
            ),
        })?,
        FileFormat::Json => serde_json::from_str(&text).map_err(|e| SpecError::Syntax {
            file: file.clone(),
            position: (e.line() > 0).then(|| Position {
                line: u32::try_from(e.line()).unwrap_or(u32::MAX),
                column: u32::try_from(e.column()).unwrap_or(u32::MAX),
            }),
            message: format!("{e}; expected a map of joint names to values"),
        })?,
    };
    let mut values = JointValues::default();
    for (name, value) in map {
        if !value.is_finite() {
            return Err(SpecError::Joint {
                file: file.clone(),
                joint: name.clone(),
                message: format!("joint {name}: the value {value} is not finite"),
            });
        }
        values.set(&name, value, &file);
    }
    Ok(values)
}
