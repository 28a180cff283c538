//! Conversions from Python values: times (int nanoseconds or float seconds), units, frame
//! names, and numpy arrays of a fixed shape. Each refusal is a typed exception that names
//! the argument.

use frame_audit::tree::LookupTime;
use frame_audit::{LengthUnit, Stamp};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat};

use crate::errors::{TransformError, field, raise};

/// A time: an `int` is nanoseconds, a `float` is seconds (numpy scalars alike).
pub(crate) fn stamp_of(py: Python<'_>, name: &str, value: &Bound<'_, PyAny>) -> PyResult<Stamp> {
    if value.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a time (int nanoseconds or float seconds), got a bool"
        )));
    }
    if !value.is_instance_of::<PyFloat>()
        && let Ok(nanos) = value.extract::<i64>()
    {
        return Ok(Stamp::from_nanos(nanos));
    }
    let secs: f64 = value.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name}: expected a time (int nanoseconds or float seconds), got {}",
            value
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    Stamp::from_secs_f64(secs).map_err(|e| {
        raise::<TransformError>(
            py,
            "bad_time",
            format!("{name}: {e}"),
            vec![("value", field(py, secs))],
        )
    })
}

/// `None` is tf2's latest common time; anything else a time as [`stamp_of`] reads it.
pub(crate) fn lookup_time_of(
    py: Python<'_>,
    name: &str,
    value: Option<&Bound<'_, PyAny>>,
) -> PyResult<LookupTime> {
    match value {
        None => Ok(LookupTime::Latest),
        Some(v) if v.is_none() => Ok(LookupTime::Latest),
        Some(v) => Ok(LookupTime::At(stamp_of(py, name, v)?)),
    }
}

/// A length unit from its symbol or name (`"m"`, `"mm"`, `"millimetres"`, `"ft"`).
pub(crate) fn unit_of(py: Python<'_>, unit: &str) -> PyResult<LengthUnit> {
    unit.parse::<LengthUnit>().map_err(|e| {
        raise::<TransformError>(
            py,
            "unknown_unit",
            e.to_string(),
            vec![("unit", field(py, unit.to_owned()))],
        )
    })
}

/// `value` as a float64 numpy array of exactly `shape` (numpy converts lists and other
/// dtypes); a wrong shape is a `TransformError` naming the argument and both shapes.
pub(crate) fn array_of<'py>(
    py: Python<'py>,
    name: &str,
    value: &Bound<'py, PyAny>,
    shape: &[usize],
) -> PyResult<Vec<f64>> {
    let numpy = py.import("numpy")?;
    let converted = numpy
        .call_method1("asarray", (value, "float64"))
        .map_err(|e| {
            raise::<TransformError>(
                py,
                "not_numbers",
                format!("{name}: not an array of numbers: {e}"),
                vec![("argument", field(py, name.to_owned()))],
            )
        })?;
    let array = converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| PyTypeError::new_err(format!("{name}: numpy did not give a float64 array")))?;
    let readonly = array.readonly();
    if readonly.shape() != shape {
        return Err(shape_error(
            py,
            name,
            readonly.shape(),
            &format!("{shape:?}"),
        ));
    }
    Ok(readonly.as_array().iter().copied().collect())
}

/// A `TransformError` (`kind == "shape"`) for an array argument of the wrong shape.
pub(crate) fn shape_error(py: Python<'_>, name: &str, got: &[usize], expected: &str) -> PyErr {
    raise::<TransformError>(
        py,
        "shape",
        format!("{name}: expected an array of shape {expected}, got shape {got:?}"),
        vec![
            ("argument", field(py, name.to_owned())),
            ("shape", field(py, got.to_vec())),
            ("expected_shape", field(py, expected.to_owned())),
        ],
    )
}

/// The library's JSON of `value`: what the package's Python half parses into dicts.
pub(crate) fn to_json(value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
}
