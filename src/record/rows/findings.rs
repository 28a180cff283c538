//! The finding table: a row per finding, its text and columns; and severities as the
//! table and the text log name them.

use rerun::RecordingStream;
use rerun::components::{Scalar, Text};

use super::super::layout;
use super::times::{StampKind, TimePoint, Times};
use super::{i64s, send_any};
use crate::frame::FrameId;

#[derive(Default)]
pub(crate) struct FindingRows {
    pub(crate) times: Times,
    pub(crate) text: Vec<String>,
    pub(crate) check: Vec<&'static str>,
    pub(crate) severity: Vec<&'static str>,
    pub(crate) order: Vec<String>,
    pub(crate) parent: Vec<&'static str>,
    pub(crate) child: Vec<&'static str>,
    pub(crate) unit: Vec<&'static str>,
    pub(crate) stamp_ns: Vec<i64>,
    pub(crate) hop: Vec<i64>,
    pub(crate) measured: Vec<f64>,
    pub(crate) threshold: Vec<f64>,
}

/// One finding row: the text line and the columns that go with it.
pub(crate) struct FindingRow {
    pub(crate) text: String,
    pub(crate) severity: crate::check::Severity,
    pub(crate) check: &'static str,
    pub(crate) order: String,
    pub(crate) parent: FrameId,
    pub(crate) child: FrameId,
    pub(crate) unit: &'static str,
    pub(crate) stamp_ns: i64,
    pub(crate) hop: Option<usize>,
    pub(crate) measured: f64,
    pub(crate) threshold: f64,
}

fn severity_name(severity: crate::check::Severity) -> &'static str {
    match severity {
        crate::check::Severity::Info => "info",
        crate::check::Severity::Warn => "warn",
        crate::check::Severity::Error => "error",
    }
}

pub(crate) fn level(severity: crate::check::Severity) -> &'static str {
    match severity {
        crate::check::Severity::Info => rerun::TextLogLevel::INFO,
        crate::check::Severity::Warn => rerun::TextLogLevel::WARN,
        crate::check::Severity::Error => rerun::TextLogLevel::ERROR,
    }
}

impl FindingRows {
    pub(crate) fn push(&mut self, time: TimePoint, row: FindingRow) {
        self.times.push(time);
        self.text.push(row.text);
        self.check.push(row.check);
        self.severity.push(severity_name(row.severity));
        self.order.push(row.order);
        self.parent.push(row.parent.as_str());
        self.child.push(row.child.as_str());
        self.unit.push(row.unit);
        self.stamp_ns.push(row.stamp_ns);
        self.hop.push(row.hop.map_or(-1, |h| h as i64));
        self.measured.push(row.measured);
        self.threshold.push(row.threshold);
    }
}

/// The worst severity's name, or "none".
pub(crate) fn worst_name(worst: Option<crate::check::Severity>) -> &'static str {
    worst.map_or("none", severity_name)
}

pub(super) fn send_findings(
    rec: &RecordingStream,
    kind: StampKind,
    f: FindingRows,
) -> Result<(), String> {
    if f.times.is_empty() {
        return Ok(());
    }
    let values = rerun::AnyValues::default()
        .with_component::<Text>("check", f.check)
        .with_component::<Text>("severity", f.severity)
        .with_component::<Text>("order", f.order)
        .with_component::<Text>("parent", f.parent)
        .with_component::<Text>("child", f.child)
        .with_component::<Text>("unit", f.unit)
        .with_component_from_data("stamp_ns", i64s(f.stamp_ns))
        .with_component_from_data("hop", i64s(f.hop))
        .with_component::<Scalar>("measured", f.measured)
        .with_component::<Scalar>("threshold", f.threshold)
        .with_component::<Text>("message", f.text);
    send_any(rec, layout::FINDING_TABLE, f.times.columns(kind), &values)
}
