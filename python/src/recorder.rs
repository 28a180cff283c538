//! `frame_audit.Recorder`: the library's Rerun recorder. A tree attached to it records its
//! lookups hop by hop into the same `.rrd` layout (and evidence rows) the Rust recorder
//! writes; the recorder runs in Rust, on its own writer thread.

use std::path::PathBuf;

use frame_audit::FrameId;
use frame_audit::record::{RecordError, Recorder, RecorderOptions};
use pyo3::prelude::*;

use crate::convert::array_of;
use crate::errors::{self, field, frame_error, raise};
use crate::tolerances::Judged;

fn record_error(py: Python<'_>, error: &RecordError) -> PyErr {
    let (kind, fields) = match error {
        RecordError::Open { target, .. } => ("open", vec![("path", field(py, target.clone()))]),
        RecordError::SinkFailed { .. } => ("sink_failed", Vec::new()),
        RecordError::WriterGone => ("writer_gone", Vec::new()),
        RecordError::Timeout { waited_ms } => {
            ("timeout", vec![("waited_ms", field(py, *waited_ms))])
        }
        _ => ("other", Vec::new()),
    };
    raise::<errors::RecordError>(py, kind, error.to_string(), fields)
}

/// A Rerun recorder. Make one with :meth:`Recorder.to_file`, attach trees to it with
/// ``tree.attach(recorder)``; :meth:`close` (or leaving a ``with`` block) writes what is
/// buffered and finishes the file.
#[pyclass(name = "Recorder", module = "frame_audit", frozen)]
pub(crate) struct PyRecorder {
    pub(crate) inner: Recorder,
}

#[pymethods]
impl PyRecorder {
    /// A recorder writing the `.rrd` file at ``path``. ``probe_m``: the point pushed through
    /// every chain (source frame, metres); ``world_frame``: the frame the 3D view renders
    /// in; ``evidence_json``: also write the evidence record as one JSON file there;
    /// tolerances as for the checks.
    #[staticmethod]
    #[pyo3(signature = (path, *, probe_m=None, world_frame=None, evidence_json=None,
        application_id=None, robot_extent_m=None, world_frames=Vec::new(),
        tolerances_file=None, tolerances_json=None))]
    #[allow(clippy::too_many_arguments)]
    fn to_file(
        py: Python<'_>,
        path: PathBuf,
        probe_m: Option<&Bound<'_, PyAny>>,
        world_frame: Option<String>,
        evidence_json: Option<PathBuf>,
        application_id: Option<String>,
        robot_extent_m: Option<f64>,
        world_frames: Vec<String>,
        tolerances_file: Option<PathBuf>,
        tolerances_json: Option<String>,
    ) -> PyResult<PyRecorder> {
        let defaults = RecorderOptions::default();
        let probe_m = match probe_m {
            Some(p) => {
                let v = array_of(py, "probe_m", p, &[3])?;
                [v[0], v[1], v[2]]
            }
            None => defaults.probe_m,
        };
        let world_frame = match world_frame {
            Some(name) => Some(FrameId::new(&name).map_err(|e| frame_error(py, &e))?),
            None => None,
        };
        let options = RecorderOptions {
            tolerances: Judged {
                robot_extent_m,
                world_frames,
                tolerances_file,
                tolerances_json,
            }
            .tolerances(py)?,
            probe_m,
            world_frame,
            evidence_json,
            application_id: application_id.unwrap_or_else(|| defaults.application_id.clone()),
            ..defaults
        };
        Recorder::to_file(&path, options)
            .map(|inner| PyRecorder { inner })
            .map_err(|e| record_error(py, &e))
    }

    /// Sends everything buffered to the file now (the GIL is released while it waits).
    fn flush(&self, py: Python<'_>) -> PyResult<()> {
        py.detach(|| self.inner.flush())
            .map_err(|e| record_error(py, &e))
    }

    /// Flushes and finishes the file; the recorder records nothing after it.
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        py.detach(|| self.inner.close())
            .map_err(|e| record_error(py, &e))
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&self, py: Python<'_>, _args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.close(py)?;
        Ok(false)
    }
}
