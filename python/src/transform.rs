//! `frame_audit.Transform`: the library's typed transform `parent_from_child`, built from a
//! 4x4 matrix or a translation and a quaternion in a named order, with a unit; `@` is the
//! library's composition, which refuses frames that do not meet.

use frame_audit::{LengthUnit, Transform};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::convert::{array_of, shape_error, stamp_of, unit_of};
use crate::errors::transform_error;

/// A transform `parent_from_child`: `p_parent = T @ p_child`.
///
/// Build it from a 4x4 homogeneous matrix (``matrix=``) or from a translation and a
/// rotation (``quat_xyzw=`` or ``quat_wxyz=``, named so the order cannot be mistaken), the
/// translation in ``unit`` (``"m"``, ``"mm"``, ``"cm"``, ``"in"``, ``"ft"``). The linear part
/// is kept exactly as given, so a reflection or a scale stays visible to the checks.
#[pyclass(name = "Transform", module = "frame_audit", frozen)]
#[derive(Clone)]
pub(crate) struct PyTransform {
    pub(crate) inner: Transform,
}

impl PyTransform {
    pub(crate) fn wrap(inner: Transform) -> PyTransform {
        PyTransform { inner }
    }
}

fn quaternion(py: Python<'_>, name: &str, value: &Bound<'_, PyAny>) -> PyResult<[f64; 4]> {
    let v = array_of(py, name, value, &[4])?;
    Ok([v[0], v[1], v[2], v[3]])
}

#[pymethods]
impl PyTransform {
    #[new]
    #[pyo3(signature = (parent, child, matrix=None, *, translation=None, quat_xyzw=None,
        quat_wxyz=None, unit="m", stamp=None, is_static=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        parent: &str,
        child: &str,
        matrix: Option<&Bound<'_, PyAny>>,
        translation: Option<&Bound<'_, PyAny>>,
        quat_xyzw: Option<&Bound<'_, PyAny>>,
        quat_wxyz: Option<&Bound<'_, PyAny>>,
        unit: &str,
        stamp: Option<&Bound<'_, PyAny>>,
        is_static: bool,
    ) -> PyResult<PyTransform> {
        let unit: LengthUnit = unit_of(py, unit)?;
        let mut builder = Transform::builder(parent, child).unit(unit);
        match (matrix, quat_xyzw, quat_wxyz) {
            (Some(m), None, None) => {
                if translation.is_some() {
                    return Err(PyTypeError::new_err(
                        "give the translation inside the matrix, or translation= with a quaternion",
                    ));
                }
                let v = array_of(py, "matrix", m, &[4, 4])?;
                let rows = [
                    [v[0], v[1], v[2], v[3]],
                    [v[4], v[5], v[6], v[7]],
                    [v[8], v[9], v[10], v[11]],
                    [v[12], v[13], v[14], v[15]],
                ];
                builder = builder.matrix4_row_major(rows);
            }
            (None, Some(q), None) => builder = builder.quat_xyzw(quaternion(py, "quat_xyzw", q)?),
            (None, None, Some(q)) => builder = builder.quat_wxyz(quaternion(py, "quat_wxyz", q)?),
            (None, None, None) => {}
            _ => {
                return Err(PyTypeError::new_err(
                    "give one rotation: matrix=, quat_xyzw= or quat_wxyz=",
                ));
            }
        }
        if let Some(t) = translation {
            let v = array_of(py, "translation", t, &[3])?;
            builder = builder.translation([v[0], v[1], v[2]], unit);
        }
        if let Some(stamp) = stamp {
            builder = builder.stamp(stamp_of(py, "stamp", stamp)?);
        }
        if is_static {
            builder = builder.static_edge();
        }
        builder
            .build()
            .map(PyTransform::wrap)
            .map_err(|e| transform_error(py, &e))
    }

    /// The frame it maps into (`parent` of `parent_from_child`).
    #[getter]
    fn parent(&self) -> String {
        self.inner.into_frame().as_str().to_owned()
    }

    /// The frame it maps from (`child` of `parent_from_child`).
    #[getter]
    fn child(&self) -> String {
        self.inner.from_frame().as_str().to_owned()
    }

    /// Its timestamp, int nanoseconds.
    #[getter]
    fn stamp(&self) -> i64 {
        self.inner.stamp().nanos()
    }

    /// Its timestamp, float seconds.
    #[getter]
    fn stamp_s(&self) -> f64 {
        self.inner.stamp().nanos() as f64 * 1e-9
    }

    /// The unit its translation was given in (`"m"`, `"mm"`, ...).
    #[getter]
    fn unit(&self) -> String {
        self.inner.unit().to_string()
    }

    /// Whether it holds at every time (a static edge).
    #[getter]
    fn is_static(&self) -> bool {
        self.inner.is_static()
    }

    /// The 4x4 homogeneous matrix, translation in metres, as a new float64 array.
    fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows = self.inner.to_rows4();
        PyArray2::from_owned_array(
            py,
            numpy::ndarray::Array2::from_shape_fn((4, 4), |(r, c)| rows[r][c]),
        )
    }

    /// The translation in metres, shape (3,).
    fn translation_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let t = self.inner.translation_m();
        PyArray1::from_slice(py, &[t[0], t[1], t[2]])
    }

    /// The rotation as a quaternion `[x, y, z, w]` (raises `TransformError` when the linear
    /// part is not a rotation).
    fn quat_xyzw<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self
            .inner
            .quat_xyzw()
            .map_err(|e| transform_error(py, &e))?;
        Ok(PyArray1::from_slice(py, &q))
    }

    /// The rotation as a quaternion `[w, x, y, z]`.
    fn quat_wxyz<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self
            .inner
            .quat_wxyz()
            .map_err(|e| transform_error(py, &e))?;
        Ok(PyArray1::from_slice(py, &q))
    }

    /// `child_from_parent`: the exact inverse (raises `TransformError` when singular).
    fn inverse(&self, py: Python<'_>) -> PyResult<PyTransform> {
        self.inner
            .inverse()
            .map(PyTransform::wrap)
            .map_err(|e| transform_error(py, &e))
    }

    /// Maps points given in `child` into `parent`, metres: shape (3,) or (N, 3).
    fn apply<'py>(
        &self,
        py: Python<'py>,
        points_m: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let numpy = py.import("numpy")?;
        let array = numpy.call_method1("asarray", (points_m, "float64"))?;
        let shape: Vec<usize> = array.getattr("shape")?.extract()?;
        let (n, single) = match shape.as_slice() {
            [3] => (1, true),
            [n, 3] => (*n, false),
            _ => return Err(shape_error(py, "points_m", &shape, "(3,) or (N, 3)")),
        };
        let expected: Vec<usize> = if single { vec![3] } else { vec![n, 3] };
        let flat = array_of(py, "points_m", &array, &expected)?;
        let mut out = Vec::with_capacity(flat.len());
        for p in flat.chunks_exact(3) {
            out.extend(self.inner.apply_point([p[0], p[1], p[2]]));
        }
        let result = PyArray1::from_vec(py, out);
        if single {
            Ok(result.into_any())
        } else {
            Ok(result.reshape([n, 3])?.into_any())
        }
    }

    /// `self @ other`: `a_from_b @ b_from_c` is `a_from_c`; frames that do not meet raise
    /// `TransformError` (`kind == "frame_mismatch"`) naming all four.
    fn __matmul__(&self, py: Python<'_>, other: &Bound<'_, PyAny>) -> PyResult<PyTransform> {
        let other = other.cast::<PyTransform>().map_err(|_| {
            PyTypeError::new_err("a Transform composes with a Transform (use .apply() for points)")
        })?;
        self.inner
            .compose(&other.get().inner)
            .map(PyTransform::wrap)
            .map_err(|e| transform_error(py, &e))
    }

    fn __repr__(&self) -> String {
        let t = self.inner.translation_m();
        format!(
            "Transform({}_from_{}, translation_m=[{:.6}, {:.6}, {:.6}], unit={}, stamp={})",
            self.inner.into_frame().as_str(),
            self.inner.from_frame().as_str(),
            t[0],
            t[1],
            t[2],
            self.inner.unit(),
            self.inner.stamp().nanos()
        )
    }

    fn __str__(&self) -> String {
        self.inner.to_string()
    }
}
