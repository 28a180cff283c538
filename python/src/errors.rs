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

/// A frame name as a Python `str`.
fn frame(py: Python<'_>, id: &frame_audit::FrameId) -> Py<PyAny> {
    field(py, id.as_str().to_owned())
}

/// An edge's `parent` and `child` fields, then `more`.
fn edge_fields<'f>(
    py: Python<'_>,
    parent: &frame_audit::FrameId,
    child: &frame_audit::FrameId,
    more: impl IntoIterator<Item = (&'f str, Py<PyAny>)>,
) -> Vec<(&'f str, Py<PyAny>)> {
    let mut fields = vec![("parent", frame(py, parent)), ("child", frame(py, child))];
    fields.extend(more);
    fields
}

/// `frame_audit.FrameError`: `e.given`, the name refused.
pub(crate) fn frame_error(py: Python<'_>, error: &frame_audit::FrameError) -> PyErr {
    let (kind, given) = match error {
        frame_audit::FrameError::EmptyName { given } => ("empty_name", given.clone()),
        frame_audit::FrameError::Whitespace { given } => ("whitespace", given.clone()),
        _ => ("other", String::new()),
    };
    raise::<FrameError>(
        py,
        kind,
        error.to_string(),
        vec![("given", field(py, given))],
    )
}

/// `frame_audit.TransformError`: the frames of the transform(s) and what was wrong.
pub(crate) fn transform_error(py: Python<'_>, error: &frame_audit::TransformError) -> PyErr {
    use frame_audit::TransformError as E;
    let message = error.to_string();
    let (kind, fields) = match error {
        E::Frame(inner) => return frame_error(py, inner),
        E::SameFrame { frame: f } => ("same_frame", vec![("frame", frame(py, f))]),
        E::NonFinite {
            into,
            from,
            field: which,
            values,
        } => (
            "non_finite",
            edge_fields(
                py,
                into,
                from,
                [
                    ("field", field(py, *which)),
                    ("values", field(py, values.clone())),
                ],
            ),
        ),
        E::ZeroRotation {
            into, from, norm, ..
        } => (
            "zero_rotation",
            edge_fields(py, into, from, [("norm", field(py, *norm))]),
        ),
        E::Singular {
            into,
            from,
            determinant,
        } => (
            "singular",
            edge_fields(py, into, from, [("determinant", field(py, *determinant))]),
        ),
        E::NotAffine {
            into,
            from,
            bottom_row,
        } => (
            "not_affine",
            edge_fields(
                py,
                into,
                from,
                [("bottom_row", field(py, bottom_row.to_vec()))],
            ),
        ),
        E::FrameMismatch {
            left_into,
            left_from,
            right_into,
            right_from,
        } => (
            "frame_mismatch",
            vec![
                ("left_parent", frame(py, left_into)),
                ("left_child", frame(py, left_from)),
                ("right_parent", frame(py, right_into)),
                ("right_child", frame(py, right_from)),
            ],
        ),
        E::NotRigid {
            into,
            from,
            determinant,
            ..
        } => (
            "not_rigid",
            edge_fields(py, into, from, [("determinant", field(py, *determinant))]),
        ),
        E::Overflow {
            into,
            from,
            operation,
            ..
        } => (
            "overflow",
            edge_fields(py, into, from, [("operation", field(py, *operation))]),
        ),
        E::EmptyChain => ("empty_chain", Vec::new()),
        _ => ("other", Vec::new()),
    };
    raise::<TransformError>(py, kind, message, fields)
}

/// `frame_audit.TreeError`: `e.frame` for an unknown frame (with `e.suggestions`),
/// `e.parent`/`e.child` for an edge, the stamps in nanoseconds.
pub(crate) fn tree_error(py: Python<'_>, error: &frame_audit::tree::TreeError) -> PyErr {
    use frame_audit::tree::TreeError as E;
    let message = error.to_string();
    let edge = |parent, child| edge_fields(py, parent, child, []);
    let (kind, fields) = match error {
        E::Frame(inner) => return frame_error(py, inner),
        E::UnknownFrame {
            frame: name,
            suggestions,
        } => (
            "unknown_frame",
            vec![
                ("frame", field(py, name.clone())),
                ("suggestions", field(py, suggestions.clone())),
            ],
        ),
        E::NoPath {
            target,
            source_frame,
            target_root,
            source_root,
        } => (
            "no_path",
            vec![
                ("target", frame(py, target)),
                ("source", frame(py, source_frame)),
                ("target_root", frame(py, target_root)),
                ("source_root", frame(py, source_root)),
            ],
        ),
        E::Extrapolation {
            parent,
            child,
            side,
            requested,
            oldest,
            newest,
        } => {
            let mut fields = edge(parent, child);
            fields.push(("side", field(py, side.to_string())));
            fields.push(("requested_ns", field(py, requested.nanos())));
            fields.push(("oldest_ns", field(py, oldest.nanos())));
            fields.push(("newest_ns", field(py, newest.nanos())));
            ("extrapolation", fields)
        }
        E::NoData { parent, child } => ("no_data", edge(parent, child)),
        E::Timeout { waited_ns, .. } => ("timeout", vec![("waited_ns", field(py, *waited_ns))]),
        E::SelfParent { frame: f } => ("self_parent", vec![("frame", frame(py, f))]),
        E::NonFinite {
            parent,
            child,
            field: which,
            values,
            ..
        } => {
            let mut fields = edge(parent, child);
            fields.push(("field", field(py, *which)));
            fields.push(("values", field(py, values.clone())));
            ("non_finite", fields)
        }
        E::DenormalizedQuaternion {
            parent,
            child,
            norm,
            ..
        } => {
            let mut fields = edge(parent, child);
            fields.push(("norm", field(py, *norm)));
            ("denormalized_quaternion", fields)
        }
        E::NotRigid { parent, child, .. } => ("not_rigid", edge(parent, child)),
        E::Cycle {
            parent,
            child,
            path,
        } => {
            let mut fields = edge(parent, child);
            let names: Vec<String> = path.iter().map(|f| f.as_str().to_owned()).collect();
            fields.push(("path", field(py, names)));
            ("cycle", fields)
        }
        E::RepeatedStamp {
            parent,
            child,
            stamp,
            ..
        } => {
            let mut fields = edge(parent, child);
            fields.push(("stamp_ns", field(py, stamp.nanos())));
            ("repeated_stamp", fields)
        }
        E::OutsideWindow {
            parent,
            child,
            stamp,
            ..
        } => {
            let mut fields = edge(parent, child);
            fields.push(("stamp_ns", field(py, stamp.nanos())));
            ("outside_window", fields)
        }
        E::Reparent {
            child,
            current_parent,
            new_parent,
        } => (
            "reparent",
            vec![
                ("child", frame(py, child)),
                ("parent", frame(py, current_parent)),
                ("new_parent", frame(py, new_parent)),
            ],
        ),
        E::StaticDynamicConflict { parent, child, .. } => {
            ("static_dynamic_conflict", edge(parent, child))
        }
        E::UnitConflict { parent, child, .. } => ("unit_conflict", edge(parent, child)),
        E::TranslationTooLarge { parent, child, .. } => {
            ("translation_too_large", edge(parent, child))
        }
        E::InvalidConfig { field: which, .. } => {
            ("invalid_config", vec![("field", field(py, *which))])
        }
        E::InvalidHandle { parent, child } => ("invalid_handle", edge(parent, child)),
        _ => ("other", Vec::new()),
    };
    raise::<TreeError>(py, kind, message, fields)
}

/// `frame_audit.SpecError`: `e.path` (the file), and `e.line`/`e.column` when known.
pub(crate) fn spec_error(py: Python<'_>, error: &frame_audit::spec::SpecError) -> PyErr {
    use frame_audit::spec::SpecError as E;
    let message = error.to_string();
    let at = |position: &Option<frame_audit::spec::Position>| match position {
        Some(p) => vec![("line", field(py, p.line)), ("column", field(py, p.column))],
        None => vec![("line", py.None()), ("column", py.None())],
    };
    let (kind, file, mut fields) = match error {
        E::Io { file, .. } => ("io", file.clone(), Vec::new()),
        E::UnknownFormat { file, given } => (
            "unknown_format",
            file.clone(),
            vec![("given", field(py, given.clone()))],
        ),
        E::Syntax { file, position, .. } => ("syntax", file.clone(), at(position)),
        E::Edge {
            file,
            position,
            parent,
            child,
            index,
            ..
        } => {
            let mut fields = at(position);
            fields.push(("parent", field(py, parent.clone())));
            fields.push(("child", field(py, child.clone())));
            fields.push(("index", field(py, *index)));
            ("edge", file.clone(), fields)
        }
        E::Sample { file, index, .. } => {
            ("sample", file.clone(), vec![("index", field(py, *index))])
        }
        E::Joint { file, joint, .. } => (
            "joint",
            file.clone(),
            vec![("joint", field(py, joint.clone()))],
        ),
        _ => ("other", String::new(), Vec::new()),
    };
    fields.push(("path", field(py, file)));
    raise::<SpecError>(py, kind, message, fields)
}

/// `frame_audit.DiagnoseError`; a tree's error inside it is raised as the `TreeError`.
pub(crate) fn diagnose_error(
    py: Python<'_>,
    error: &frame_audit::diagnose::DiagnoseError,
) -> PyErr {
    use frame_audit::diagnose::DiagnoseError as E;
    match error {
        E::Tree(inner) => tree_error(py, inner),
        E::Frame(inner) => frame_error(py, inner),
        E::NonFinitePoint {
            index,
            field: which,
            values,
        } => raise::<DiagnoseError>(
            py,
            "non_finite_point",
            error.to_string(),
            vec![
                ("index", field(py, *index)),
                ("field", field(py, *which)),
                ("values", field(py, values.to_vec())),
            ],
        ),
        E::BadTolerance { tolerance_m } => raise::<DiagnoseError>(
            py,
            "bad_tolerance",
            error.to_string(),
            vec![("tolerance_m", field(py, *tolerance_m))],
        ),
        E::NoPoints => raise::<DiagnoseError>(py, "no_points", error.to_string(), Vec::new()),
        _ => raise::<DiagnoseError>(py, "other", error.to_string(), Vec::new()),
    }
}
