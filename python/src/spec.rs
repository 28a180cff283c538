//! `frame_audit.spec`'s native half: a tree file (YAML, JSON) or a URDF read into a tree,
//! as the CLI reads its `--tree` input.

use std::collections::BTreeMap;
use std::path::PathBuf;

use frame_audit::spec::{self, FileFormat, JointValues, urdf};
use pyo3::prelude::*;

use crate::errors::spec_error;
use crate::tree::PyFrameTree;

/// The tree of a tree file or URDF (by its extension, or `format`); a URDF's joints at
/// `joints` (radians or metres, by joint name), zero otherwise.
#[pyfunction]
#[pyo3(signature = (path, *, format, joints))]
pub(crate) fn spec_read(
    py: Python<'_>,
    path: PathBuf,
    format: Option<String>,
    joints: BTreeMap<String, f64>,
) -> PyResult<PyFrameTree> {
    let name = path.display().to_string();
    let kind = format.unwrap_or_else(|| {
        path.extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase()
    });
    let read = py.detach(|| {
        let file = if kind == "urdf" {
            let mut values = JointValues::default();
            for (joint, value) in &joints {
                values.set(joint, *value, "joints=");
            }
            urdf::read_urdf_path(&path, &values)?.file
        } else {
            spec::read_path_as(&path, FileFormat::from_name(&name, &kind)?)?
        };
        spec::to_tree(&file, &name)
    });
    read.map(PyFrameTree::wrap).map_err(|e| spec_error(py, &e))
}
