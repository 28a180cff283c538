//! The check tolerances a Python caller gives: a tolerances file, a dict of fields (sent
//! as JSON text), and the CLI's two tolerance flags (`robot_extent_m`, `world_frames`).

use std::path::PathBuf;

use frame_audit::check::{self, Tolerances};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::errors::{ToleranceError, field, raise};

fn tolerance_error(py: Python<'_>, error: &check::ToleranceFileError) -> PyErr {
    let (kind, fields) = match error {
        check::ToleranceFileError::Unknown {
            file, field: name, ..
        } => (
            "unknown",
            vec![
                ("file", field(py, file.clone())),
                ("field", field(py, name.clone())),
            ],
        ),
        check::ToleranceFileError::Io { file, .. } => {
            ("io", vec![("file", field(py, file.clone()))])
        }
        check::ToleranceFileError::Syntax { file, .. } => {
            ("syntax", vec![("file", field(py, file.clone()))])
        }
        check::ToleranceFileError::Value {
            file, field: name, ..
        } => (
            "value",
            vec![
                ("file", field(py, file.clone())),
                ("field", field(py, name.clone())),
            ],
        ),
        _ => ("other", Vec::new()),
    };
    raise::<ToleranceError>(py, kind, error.to_string(), fields)
}

/// The tolerance arguments of the native functions that judge: the dict
/// `frame_audit._options.tolerance_kwargs` builds, one argument `judged`.
#[derive(Debug, Default, FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct Judged {
    pub robot_extent_m: Option<f64>,
    pub world_frames: Vec<String>,
    pub tolerances_file: Option<PathBuf>,
    pub tolerances_json: Option<String>,
}

impl Judged {
    /// The defaults, then the file's fields, then the dict's, then the two flags (the
    /// CLI's order: a flag wins over the file).
    pub(crate) fn tolerances(self, py: Python<'_>) -> PyResult<Tolerances> {
        tolerances_of(py, self)
    }
}

fn tolerances_of(
    py: Python<'_>,
    Judged {
        robot_extent_m,
        world_frames,
        tolerances_file,
        tolerances_json,
    }: Judged,
) -> PyResult<Tolerances> {
    let mut tolerances = match &tolerances_file {
        Some(path) => check::read_tolerances(path, &Tolerances::default())
            .map_err(|e| tolerance_error(py, &e))?,
        None => Tolerances::default(),
    };
    if let Some(text) = &tolerances_json {
        tolerances = check::tolerances_from_str("tolerances", text, &tolerances)
            .map_err(|e| tolerance_error(py, &e))?;
    }
    if let Some(extent) = robot_extent_m {
        if !(extent.is_finite() && extent > 0.0) {
            return Err(PyValueError::new_err(format!(
                "robot_extent_m={extent}: expected a positive number of metres"
            )));
        }
        tolerances.robot_extent_m = extent;
    }
    for frame in world_frames {
        if frame.trim().is_empty() {
            return Err(PyValueError::new_err("world_frames: expected frame names"));
        }
        if !tolerances.is_world_frame(&frame) {
            tolerances.world_frames.push(frame);
        }
    }
    Ok(tolerances)
}
