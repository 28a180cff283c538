//! The package's exceptions: one hierarchy under `FrameAuditError`, each carrying the
//! library's message (`str(e)`, also `e.message`) and the library error's typed fields as
//! attributes (`e.path`, `e.frame`, `e.parent`, `e.child`, ...), plus `e.kind`, the
//! variant's snake_case name, so a caller can branch without parsing text.

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::{IntoPyObjectExt, PyTypeInfo, create_exception};

create_exception!(
    frame_audit,
    FrameAuditError,
    PyException,
    "Every error frame-audit raises: the library's message, its `kind` and its fields."
);
create_exception!(
    frame_audit,
    BagError,
    FrameAuditError,
    "A bag that could not be read as a bag (`e.path`; `e.kind` names why)."
);
create_exception!(
    frame_audit,
    TransformError,
    FrameAuditError,
    "A transform that could not be built or composed (frames that do not meet, NaN, a bad array)."
);
create_exception!(
    frame_audit,
    FrameError,
    FrameAuditError,
    "A frame name the library refuses (empty, a leading slash, whitespace)."
);
create_exception!(
    frame_audit,
    TreeError,
    FrameAuditError,
    "A tree that could not answer a lookup or refused an edge (`e.frame`, `e.parent`, `e.child`...)."
);
create_exception!(
    frame_audit,
    SpecError,
    FrameAuditError,
    "A tree file or URDF that could not be read (`e.path`, and where: `e.line`, `e.column`)."
);
create_exception!(
    frame_audit,
    ToleranceError,
    FrameAuditError,
    "Tolerances that could not be read (an unknown field, a wrong value, an unreadable file)."
);
create_exception!(
    frame_audit,
    DiagnoseError,
    FrameAuditError,
    "A diagnosis that could not be made (no chain, a known point with NaN)."
);
create_exception!(
    frame_audit,
    RecordError,
    FrameAuditError,
    "A recording that could not be written."
);

/// An exception of type `E` with `message`, its `kind` and `fields` as attributes.
pub(crate) fn raise<E: PyTypeInfo>(
    py: Python<'_>,
    kind: &str,
    message: String,
    fields: Vec<(&str, Py<PyAny>)>,
) -> PyErr {
    let err = PyErr::new::<E, _>(message.clone());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail but for memory.
    let _ = value.setattr("message", message);
    let _ = value.setattr("kind", kind);
    for (name, field) in fields {
        let _ = value.setattr(name, field);
    }
    err
}

/// A Python object from anything PyO3 converts (a field of an error).
pub(crate) fn field<'py, T>(py: Python<'py>, value: T) -> Py<PyAny>
where
    T: IntoPyObject<'py>,
{
    value.into_py_any(py).unwrap_or_else(|_| py.None())
}

/// Every exception class, for the module.
pub(crate) fn register(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    module.add("FrameAuditError", py.get_type::<FrameAuditError>())?;
    module.add("BagError", py.get_type::<BagError>())?;
    module.add("TransformError", py.get_type::<TransformError>())?;
    module.add("FrameError", py.get_type::<FrameError>())?;
    module.add("TreeError", py.get_type::<TreeError>())?;
    module.add("SpecError", py.get_type::<SpecError>())?;
    module.add("ToleranceError", py.get_type::<ToleranceError>())?;
    module.add("DiagnoseError", py.get_type::<DiagnoseError>())?;
    module.add("RecordError", py.get_type::<RecordError>())?;
    Ok(())
}
