//! `frame_audit.bag`'s native half: the audit of one bag as the CLI's `bag --json`, the
//! bags a path stands for, and the combined report of many bags. JSON text crosses into
//! Python (the package's `bag.py` parses it) so the objects a caller gets are exactly the
//! CLI's JSON: the same serialiser writes both.

use std::path::{Path, PathBuf};

use frame_audit::bag::{self, BagOptions, BagReport, FleetReport};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::to_json;
use crate::errors::{BagError, field, raise};
use crate::tolerances::Judged;

/// A `frame_audit.BagError` carrying the library's message and the error's fields.
pub(crate) fn bag_error(py: Python<'_>, error: &bag::BagError) -> PyErr {
    let path = field(py, error.path().display().to_string());
    let mut fields = vec![("path", path)];
    let kind = match error {
        bag::BagError::Io { source, .. } => {
            fields.push(("reason", field(py, source.to_string())));
            "io"
        }
        bag::BagError::Empty { .. } => "empty",
        bag::BagError::UnknownFormat { first_bytes, .. } => {
            let bytes = pyo3::types::PyBytes::new(py, first_bytes);
            fields.push(("first_bytes", bytes.into_any().unbind()));
            "unknown_format"
        }
        bag::BagError::Mcap { offset, reason, .. } => {
            fields.push(("offset", field(py, *offset)));
            fields.push(("reason", field(py, reason.clone())));
            "mcap"
        }
        bag::BagError::Sqlite { reason, .. } => {
            fields.push(("reason", field(py, reason.clone())));
            "sqlite"
        }
        bag::BagError::Metadata { reason, .. } => {
            fields.push(("reason", field(py, reason.clone())));
            "metadata"
        }
        bag::BagError::NoBag { .. } => "no_bag",
        bag::BagError::NoChain {
            source_frame,
            target_frame,
            reason,
            ..
        } => {
            fields.push(("source_frame", field(py, source_frame.clone())));
            fields.push(("target_frame", field(py, target_frame.clone())));
            fields.push(("reason", field(py, reason.clone())));
            "no_chain"
        }
        _ => "other",
    };
    raise::<BagError>(py, kind, error.to_string(), fields)
}

/// A non-negative duration in `unit`, as nanoseconds; refused as the CLI refuses its flag.
fn duration_ns(name: &str, value: f64, ns_per_unit: f64, unit: &str) -> PyResult<i64> {
    let ns = value * ns_per_unit;
    if !(value.is_finite() && value >= 0.0 && ns < i64::MAX as f64) {
        return Err(PyValueError::new_err(format!(
            "{name}={value}: expected a duration in {unit}, zero or more"
        )));
    }
    Ok(ns.round() as i64)
}

/// The bag options from the keyword arguments of `frame_audit.bag.audit`, checked as the
/// CLI checks its flags.
#[allow(clippy::too_many_arguments)]
fn options_of(
    py: Python<'_>,
    topics: Vec<String>,
    target_frames: Vec<String>,
    cache_s: Option<f64>,
    wait_ms: Option<f64>,
    sensor_topics: Vec<String>,
    chain: Option<(String, String)>,
    judged: Judged,
) -> PyResult<BagOptions> {
    let mut options = BagOptions::default();
    options.extra_topics = topics;
    options.tolerances = judged.tolerances(py)?;
    options.chain = chain;
    if let Some(cache_s) = cache_s {
        options.cache_ns = duration_ns("cache_s", cache_s, 1e9, "seconds")?;
    }
    if let Some(wait_ms) = wait_ms {
        options.wait_ns = duration_ns("wait_ms", wait_ms, 1e6, "milliseconds")?;
    }
    if target_frames.iter().any(String::is_empty) {
        return Err(PyValueError::new_err(
            "target_frames: \"\" is not a frame name",
        ));
    }
    options.target_frames = target_frames;
    options.sensor_topics = sensor_topics;
    Ok(options)
}

/// The audit of one bag as the JSON text of `frame-audit bag PATH --json`. The GIL is
/// released while the bag is read.
#[pyfunction]
#[pyo3(signature = (path, *, topics, target_frames, cache_s, wait_ms, sensor_topics, chain,
    judged))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bag_audit_json(
    py: Python<'_>,
    path: PathBuf,
    topics: Vec<String>,
    target_frames: Vec<String>,
    cache_s: Option<f64>,
    wait_ms: Option<f64>,
    sensor_topics: Vec<String>,
    chain: Option<(String, String)>,
    judged: Judged,
) -> PyResult<String> {
    let options = options_of(
        py,
        topics,
        target_frames,
        cache_s,
        wait_ms,
        sensor_topics,
        chain,
        judged,
    )?;
    let report = py.detach(|| bag::audit_bag(&path, &options));
    match report {
        Ok(report) => to_json(&report),
        Err(error) => Err(bag_error(py, &error)),
    }
}

/// The bags a path stands for, as `frame-audit bag PATH` expands it.
#[pyfunction]
pub(crate) fn expand_bag_paths(py: Python<'_>, path: PathBuf) -> PyResult<Vec<String>> {
    match py.detach(|| bag::expand_bag_paths(Path::new(&path))) {
        Ok(paths) => Ok(paths.iter().map(|p| p.display().to_string()).collect()),
        Err(error) => Err(bag_error(py, &error)),
    }
}

/// The combined report of many bags (the JSON text of `frame-audit bag DIR --json`) from
/// `(bag, report JSON text or None, error message or None)` triples, in the order given.
#[pyfunction]
pub(crate) fn fleet_report_json(
    py: Python<'_>,
    results: Vec<(String, Option<String>, Option<String>)>,
) -> PyResult<String> {
    let mut combined: Vec<(String, Result<BagReport, String>)> = Vec::with_capacity(results.len());
    for (bag, report, error) in results {
        let result = match (report, error) {
            (Some(text), None) => Ok(serde_json::from_str::<BagReport>(&text)
                .map_err(|e| PyValueError::new_err(format!("{bag}: not a bag report: {e}")))?),
            (None, Some(message)) => Err(message),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "{bag}: expected a report or an error message"
                )));
            }
        };
        combined.push((bag, result));
    }
    let fleet = py.detach(|| FleetReport::from_results(combined));
    to_json(&fleet)
}
