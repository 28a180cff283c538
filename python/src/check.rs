//! `frame_audit.check` and `frame_audit.diagnose`'s native half: the library's checks and
//! diagnosis, their findings as the library's JSON (the package parses it into dicts).

use frame_audit::diagnose::{self, KnownPoint, Options, Provenance, Query};
use frame_audit::{Transform, check};
use pyo3::prelude::*;

use crate::convert::{array_of, lookup_time_of, stamp_of, to_json};
use crate::errors::{diagnose_error, frame_error, transform_error};
use crate::tolerances::Judged;
use crate::transform::PyTransform;
use crate::tree::PyFrameTree;

/// Every check of one transform, as JSON findings.
#[pyfunction]
#[pyo3(signature = (transform, *, judged))]
pub(crate) fn audit_transform_json(
    py: Python<'_>,
    transform: PyRef<'_, PyTransform>,
    judged: Judged,
) -> PyResult<String> {
    let tolerances = judged.tolerances(py)?;
    let t = transform.inner.clone();
    let findings = py.detach(|| check::audit_transform(&t, &tolerances));
    to_json(&findings)
}

/// Every check of a chain (composition order, `chain[0]` leftmost), as JSON findings.
#[pyfunction]
#[pyo3(signature = (chain, query, *, judged))]
pub(crate) fn audit_chain_json(
    py: Python<'_>,
    chain: Vec<PyRef<'_, PyTransform>>,
    query: Option<&Bound<'_, PyAny>>,
    judged: Judged,
) -> PyResult<String> {
    let tolerances = judged.tolerances(py)?;
    let query = match query {
        Some(q) if !q.is_none() => Some(stamp_of(py, "query", q)?),
        _ => None,
    };
    let chain: Vec<Transform> = chain.iter().map(|t| t.inner.clone()).collect();
    let findings = py
        .detach(|| check::audit_chain(&chain, query, &tolerances))
        .map_err(|e| transform_error(py, &e))?;
    to_json(&findings)
}

/// One known point as Python gives it: `(source_m, expected_m, observed_m or None)`.
type PointArgs<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Option<Bound<'py, PyAny>>,
);

/// The diagnosis of `target_from_source` from known points, as the library's JSON.
#[pyfunction]
#[pyo3(signature = (tree, target, source, points, at, *, tolerance_m, max_hypotheses))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn diagnose_json(
    py: Python<'_>,
    tree: PyRef<'_, PyFrameTree>,
    target: String,
    source: String,
    points: Vec<PointArgs<'_>>,
    at: Option<&Bound<'_, PyAny>>,
    tolerance_m: f64,
    max_hypotheses: usize,
) -> PyResult<String> {
    let at = lookup_time_of(py, "at", at)?;
    let mut known = Vec::with_capacity(points.len());
    for (i, (source_m, expected_m, observed_m)) in points.iter().enumerate() {
        let s = array_of(py, &format!("points[{i}].source_m"), source_m, &[3])?;
        let e = array_of(py, &format!("points[{i}].expected_m"), expected_m, &[3])?;
        let mut point = KnownPoint::new([s[0], s[1], s[2]], [e[0], e[1], e[2]]);
        if let Some(o) = observed_m {
            let o = array_of(py, &format!("points[{i}].observed_m"), o, &[3])?;
            point.observed_m = Some([o[0], o[1], o[2]]);
        }
        known.push(point);
    }
    let query =
        Query::new(target.as_str(), source.as_str(), at).map_err(|e| frame_error(py, &e))?;
    let options = Options {
        tolerance_m,
        max_hypotheses,
        ..Options::default()
    };
    let tree = tree.inner.clone();
    let found = py
        .detach(|| diagnose::diagnose(&tree, &query, &known, &Provenance::new(), &options))
        .map_err(|e| diagnose_error(py, &e))?;
    to_json(&found)
}
