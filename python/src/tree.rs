//! `frame_audit.FrameTree`: the library's time-buffered tree with tf2's semantics. Every
//! lookup releases the GIL while it walks the tree, so Python threads look up in parallel.

use std::sync::Arc;

use frame_audit::Stamp;
use frame_audit::tree::{FrameTree, LookupTime};
use numpy::{PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::convert::{lookup_time_of, shape_error};
use crate::errors::{field, tree_error};
use crate::transform::PyTransform;

/// A tree of frames: each edge `parent_from_child` holds a static value or a buffer of
/// stamped samples, looked up with tf2's semantics (interpolation between samples, no
/// extrapolation, the latest common time for ``at=None``).
#[pyclass(name = "FrameTree", module = "frame_audit", frozen)]
pub(crate) struct PyFrameTree {
    pub(crate) inner: Arc<FrameTree>,
}

impl PyFrameTree {
    pub(crate) fn wrap(tree: FrameTree) -> PyFrameTree {
        PyFrameTree {
            inner: Arc::new(tree),
        }
    }
}

#[pymethods]
impl PyFrameTree {
    #[new]
    fn new() -> PyFrameTree {
        PyFrameTree::wrap(FrameTree::new())
    }

    /// Adds a stamped sample of the edge `transform.parent -> transform.child`.
    fn set_transform(&self, py: Python<'_>, transform: PyRef<'_, PyTransform>) -> PyResult<()> {
        let t = transform.inner.clone();
        py.detach(|| self.inner.set_transform(&t))
            .map_err(|e| tree_error(py, &e))
    }

    /// Sets the static edge `transform.parent -> transform.child` (holds at every time).
    fn set_static_transform(
        &self,
        py: Python<'_>,
        transform: PyRef<'_, PyTransform>,
    ) -> PyResult<()> {
        let t = transform.inner.clone();
        py.detach(|| self.inner.set_static_transform(&t))
            .map_err(|e| tree_error(py, &e))
    }

    /// `target_from_source` at ``at``: ``None`` for the latest common time, an ``int`` for
    /// nanoseconds, a ``float`` for seconds. Raises ``TreeError`` (``e.kind``:
    /// ``unknown_frame`` with ``e.frame``, ``extrapolation`` with ``e.parent``/``e.child``...).
    #[pyo3(signature = (target, source, at=None))]
    fn lookup(
        &self,
        py: Python<'_>,
        target: String,
        source: String,
        at: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyTransform> {
        let at = lookup_time_of(py, "at", at)?;
        py.detach(|| self.inner.lookup(target.as_str(), source.as_str(), at))
            .map(PyTransform::wrap)
            .map_err(|e| tree_error(py, &e))
    }

    /// `target_from_source` at each of ``times`` (a 1-D array: an integer dtype is
    /// nanoseconds, a float dtype seconds), as an (N, 4, 4) float64 array, metres. The
    /// first time that fails raises its ``TreeError``, with ``e.index`` set to its position.
    fn lookup_at_times<'py>(
        &self,
        py: Python<'py>,
        target: String,
        source: String,
        times: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let numpy = py.import("numpy")?;
        let array = numpy.call_method1("asarray", (times,))?;
        let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
        let shape: Vec<usize> = array.getattr("shape")?.extract()?;
        if shape.len() != 1 {
            return Err(shape_error(py, "times", &shape, "(N,)"));
        }
        let stamps: Vec<Stamp> = if kind == "i" || kind == "u" {
            let ns = numpy.call_method1("asarray", (&array, "int64"))?;
            let ns = ns.cast_into::<numpy::PyArray1<i64>>()?;
            ns.readonly()
                .as_array()
                .iter()
                .map(|&n| Stamp::from_nanos(n))
                .collect()
        } else {
            let secs = numpy.call_method1("asarray", (&array, "float64"))?;
            let secs = secs.cast_into::<numpy::PyArray1<f64>>()?;
            let secs = secs.readonly();
            let mut stamps = Vec::with_capacity(secs.len());
            for (i, s) in secs.as_array().iter().enumerate() {
                let stamp = crate::convert::stamp_of(
                    py,
                    &format!("times[{i}]"),
                    &s.into_pyobject(py)?.into_any(),
                )?;
                stamps.push(stamp);
            }
            stamps
        };
        let tree = &self.inner;
        let result = py.detach(|| {
            let mut out = Vec::with_capacity(stamps.len() * 16);
            for (i, stamp) in stamps.iter().enumerate() {
                let t = tree
                    .lookup(target.as_str(), source.as_str(), LookupTime::At(*stamp))
                    .map_err(|e| (i, e))?;
                out.extend(t.to_rows4().iter().flatten());
            }
            Ok::<_, (usize, frame_audit::tree::TreeError)>(out)
        });
        match result {
            Ok(flat) => Ok(numpy::PyArray1::from_vec(py, flat).reshape([stamps.len(), 4, 4])?),
            Err((i, e)) => {
                let err = tree_error(py, &e);
                let _ = err.value(py).setattr("index", field(py, i));
                Err(err)
            }
        }
    }

    /// Whether :meth:`lookup` would succeed now (``at`` as there).
    #[pyo3(signature = (target, source, at=None))]
    fn can_transform(
        &self,
        py: Python<'_>,
        target: String,
        source: String,
        at: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let at = lookup_time_of(py, "at", at)?;
        Ok(py.detach(|| {
            self.inner
                .can_transform(target.as_str(), source.as_str(), at)
        }))
    }

    /// Every frame the tree knows, sorted.
    fn frames(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .inner
            .frames()
            .iter()
            .map(|f| f.as_str().to_owned())
            .collect();
        names.sort();
        names
    }

    /// The tree as indented text, one frame per line.
    fn text_tree(&self) -> String {
        self.inner.text_tree()
    }

    /// Records every call on this tree (lookups with each hop, inserts, checks) with
    /// ``recorder``, into the same recording the Rust recorder writes.
    #[cfg(feature = "rerun")]
    fn attach(&self, recorder: PyRef<'_, crate::recorder::PyRecorder>) {
        self.inner.attach(&recorder.inner);
    }

    /// Stops recording this tree's calls.
    fn detach(&self) {
        let _ = self.inner.detach();
    }

    fn __repr__(&self) -> String {
        format!("FrameTree({} frames)", self.inner.frames().len())
    }
}

/// Seconds the Rust `FrameTree::lookup` takes for `iterations` lookups of
/// `target_from_source` cycling through `times_ns`, timed in Rust on the GIL-free side:
/// the baseline `python/benches/lookup.py` prints next to the lookup from Python.
#[pyfunction]
pub(crate) fn time_rust_lookups(
    py: Python<'_>,
    tree: PyRef<'_, PyFrameTree>,
    target: String,
    source: String,
    times_ns: Vec<i64>,
    iterations: usize,
) -> PyResult<f64> {
    if times_ns.is_empty() {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "times_ns: give at least one time",
        ));
    }
    let tree = tree.inner.clone();
    let result = py.detach(|| {
        let start = std::time::Instant::now();
        for i in 0..iterations {
            let at = LookupTime::At(Stamp::from_nanos(times_ns[i % times_ns.len()]));
            std::hint::black_box(tree.lookup(target.as_str(), source.as_str(), at)?);
        }
        Ok::<_, frame_audit::tree::TreeError>(start.elapsed().as_secs_f64())
    });
    result.map_err(|e| tree_error(py, &e))
}
