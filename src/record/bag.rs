//! A Rerun recording of a bag audit: the tree over time (named frames, one `Transform3D`
//! row per accepted sample, on the bag's `log_time` and `stamp` timelines), per-edge rate
//! and delay series, and the findings as text log lines at their log times, with a
//! blueprint that opens on the findings.
//!
//! Written straight to a [`rerun::RecordingStream`] while the audit streams the bag:
//! samples are buffered per edge and sent as columns, so memory stays at a few thousand
//! rows per edge whatever the bag's length (and one segment row per edge and second of
//! log time, kept to the end). At the end each frame's axes and each segment are put in
//! their frame from the first instant the 3D view can place it, and the view's eye on the
//! robot ([`super::layout::placement`]).

use std::collections::HashSet;
use std::path::Path;

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial3DView,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::{EntityPath, RecordingStream, TimeColumn};
use thiserror::Error;

use super::layout::bag::{DELAY, RATE, SEGMENTS, SENSOR_FAILURES, SENSOR_WAIT, STATIC_EDGE};
use super::layout::placement::{ALWAYS_NS, PlacedEdge, frame_origins_m, placeable_since_ns};
use super::layout::{
    FINDINGS, FRAMES, SCENE, TIMELINE_BAG_LOG_TIME, TIMELINE_STAMP, TREE, ViewEye,
    send_blueprint_with_eye,
};
use crate::bag::{
    BagCheck, BagError, BagFinding, BagOptions, BagReport, MessageOutcome, Outcome, SampleObserver,
    TransformSample, audit_bag_observed,
};
use crate::check::Severity;

/// Rows buffered per edge before they are sent as one column chunk.
const FLUSH_ROWS: usize = 32_768;
/// Width of the rate and delay buckets, nanoseconds of log time.
const BUCKET_NS: i64 = 1_000_000_000;
/// The timelines a frame's placement is logged on, in [`PlacedEdge::since_ns`]'s order.
const PLACEMENT_TIMELINES: [&str; 2] = [TIMELINE_BAG_LOG_TIME, TIMELINE_STAMP];
/// The recording's application id; its blueprint must carry the same.
const APPLICATION_ID: &str = "frame_audit_bag";

/// Why a bag recording could not be written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum BagRecordingError {
    /// The bag could not be read.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// Rerun refused the recording or a row.
    #[error("cannot write the recording {path}: {reason}")]
    Rerun {
        /// The `.rrd` file.
        path: String,
        /// What Rerun said.
        reason: String,
    },
}

#[derive(Default)]
struct EdgeRows {
    entity: Option<EntityPath>,
    parent: String,
    child: String,
    label: String,
    is_static: bool,
    log_ns: Vec<i64>,
    stamp_ns: Vec<i64>,
    translation: Vec<[f32; 3]>,
    quaternion: Vec<rerun::Quaternion>,
    bucket_start_ns: Option<i64>,
    bucket_count: u64,
    bucket_delay_sum_s: f64,
    series_time_ns: Vec<i64>,
    series_rate_hz: Vec<f64>,
    series_delay_s: Vec<f64>,
    /// The segment from the parent's origin to the child's, once per bucket: the tree
    /// drawn as lines, not only as axes that a person must connect in their head. Kept
    /// to the end (a row per second of log time): the rows from before the view can
    /// place the parent are left out then.
    segment_time_ns: Vec<i64>,
    segment_end_m: Vec<[f32; 3]>,
    /// The first sample's log time and the smallest stamp (a dynamic edge): from when
    /// the edge holds on each timeline.
    first_log_ns: Option<i64>,
    min_stamp_ns: Option<i64>,
    /// `parent_from_child` of the first sample (a static edge: the latest), translation
    /// in metres and rotation `xyzw`: where the eye looks.
    pose: Option<([f64; 3], [f64; 4])>,
}

/// The wait series of one sensor topic against one target.
#[derive(Default)]
struct SensorRows {
    log_ns: Vec<i64>,
    wait_ms: Vec<f64>,
}

struct BagRecorder {
    rec: RecordingStream,
    edges: Vec<EdgeRows>,
    error: Option<String>,
    /// The earliest log time of a sample or a sensor message.
    earliest_log_ns: Option<i64>,
    /// The sensor audit's wait, nanoseconds: a message later than it is a warning line
    /// when the user gave one, advice at the default 0.
    wait_ns: i64,
    /// Per `topic -> target` label, in the order first seen.
    sensors: Vec<(String, SensorRows)>,
    sensor_failures: u64,
    sensor_messages: u64,
}

/// A sensor topic against its target as the recording names it (`(no tree)` for a frame
/// no transform names).
fn sensor_label(topic: &str, target: Option<&str>) -> String {
    format!("{topic} -> {}", target.unwrap_or("(no tree)"))
}

fn part(name: &str) -> rerun::EntityPathPart {
    // An empty part cannot be named; the sample checks refuse empty frames anyway.
    rerun::EntityPathPart::new(if name.is_empty() { "_" } else { name })
}

impl BagRecorder {
    fn keep<T, E: std::fmt::Display>(&mut self, result: Result<T, E>) {
        if let Err(e) = result
            && self.error.is_none()
        {
            self.error = Some(e.to_string());
        }
    }

    fn flush_edge(&mut self, index: usize) {
        let Some(edge) = self.edges.get_mut(index) else {
            return;
        };
        let Some(entity) = edge.entity.clone() else {
            return;
        };
        let mut results: Vec<Result<(), String>> = Vec::new();
        if !edge.log_ns.is_empty() {
            let n = edge.log_ns.len();
            let times = [
                TimeColumn::new_timestamp_nanos_since_epoch(
                    TIMELINE_BAG_LOG_TIME,
                    std::mem::take(&mut edge.log_ns),
                ),
                TimeColumn::new_timestamp_nanos_since_epoch(
                    TIMELINE_STAMP,
                    std::mem::take(&mut edge.stamp_ns),
                ),
            ];
            let columns = rerun::Transform3D::update_fields()
                .with_many_translation(std::mem::take(&mut edge.translation))
                .with_many_quaternion(std::mem::take(&mut edge.quaternion))
                .with_many_parent_frame(std::iter::repeat_n(edge.parent.as_str(), n))
                .with_many_child_frame(std::iter::repeat_n(edge.child.as_str(), n))
                .columns_of_unit_batches();
            results.push(columns.map_err(|e| e.to_string()).and_then(|c| {
                self.rec
                    .send_columns(entity, times, c)
                    .map_err(|e| e.to_string())
            }));
        }
        if !edge.series_time_ns.is_empty() {
            let time = std::mem::take(&mut edge.series_time_ns);
            for (root, values) in [
                (RATE, std::mem::take(&mut edge.series_rate_hz)),
                (DELAY, std::mem::take(&mut edge.series_delay_s)),
            ] {
                let entity = EntityPath::from(vec![part(root), part(&edge.label)]);
                let times = [TimeColumn::new_timestamp_nanos_since_epoch(
                    TIMELINE_BAG_LOG_TIME,
                    time.clone(),
                )];
                let result = rerun::Scalars::new(values)
                    .columns_of_unit_batches()
                    .map_err(|e| e.to_string())
                    .and_then(|c| {
                        self.rec
                            .send_columns(entity, times, c)
                            .map_err(|e| e.to_string())
                    });
                results.push(result);
            }
        }
        for result in results {
            self.keep(result);
        }
    }

    fn close_bucket(edge: &mut EdgeRows) {
        if let Some(start) = edge.bucket_start_ns
            && edge.bucket_count > 0
        {
            edge.series_time_ns.push(start);
            edge.series_rate_hz
                .push(edge.bucket_count as f64 * 1e9 / BUCKET_NS as f64);
            edge.series_delay_s
                .push(edge.bucket_delay_sum_s / edge.bucket_count as f64);
        }
        edge.bucket_count = 0;
        edge.bucket_delay_sum_s = 0.0;
    }
}

impl BagRecorder {
    fn flush_sensors(&mut self) {
        for (label, rows) in std::mem::take(&mut self.sensors) {
            if rows.log_ns.is_empty() {
                continue;
            }
            let entity = EntityPath::from(vec![part(SENSOR_WAIT), part(&label)]);
            let times = [TimeColumn::new_timestamp_nanos_since_epoch(
                TIMELINE_BAG_LOG_TIME,
                rows.log_ns,
            )];
            let result = rerun::Scalars::new(rows.wait_ms)
                .columns_of_unit_batches()
                .map_err(|e| e.to_string())
                .and_then(|c| {
                    self.rec
                        .send_columns(entity, times, c)
                        .map_err(|e| e.to_string())
                });
            self.keep(result);
        }
    }
}

/// Where a frame's entities are in the 3D view: in the frame from `since_ns` on each
/// timeline (the first instant the view can place it), before it in `root`'s frame,
/// drawing nothing.
struct Placement<'a> {
    root: &'a str,
    /// The first instant of each timeline ([`PLACEMENT_TIMELINES`]), where the viewer opens.
    open_ns: [i64; 2],
}

impl Placement<'_> {
    /// Whether a path holding from `since_ns` holds at every instant of both timelines.
    fn holds_from_the_start(&self, since_ns: [i64; 2]) -> bool {
        since_ns.iter().zip(self.open_ns).all(|(s, o)| *s <= o)
    }
}

impl BagRecorder {
    fn note_log_time(&mut self, log_ns: i64) {
        self.earliest_log_ns = Some(self.earliest_log_ns.map_or(log_ns, |e| e.min(log_ns)));
    }

    /// The edges seen, as the 3D view places them.
    fn placed_edges(&self) -> Vec<PlacedEdge> {
        self.edges
            .iter()
            .filter(|e| e.entity.is_some())
            .map(|e| {
                let (translation_m, rotation_xyzw) =
                    e.pose.unwrap_or(([0.0; 3], [0.0, 0.0, 0.0, 1.0]));
                PlacedEdge {
                    parent: e.parent.clone(),
                    child: e.child.clone(),
                    since_ns: match (e.is_static, e.first_log_ns, e.min_stamp_ns) {
                        (false, Some(log_ns), Some(stamp_ns)) => [log_ns, stamp_ns],
                        _ => [ALWAYS_NS; 2],
                    },
                    translation_m,
                    rotation_xyzw,
                }
            })
            .collect()
    }

    /// Logs `named` on `entity` from `since_ns` on (static when that is the start of both
    /// timelines), and `parked` before it.
    fn log_placed<N: rerun::AsComponents + ?Sized, P: rerun::AsComponents + ?Sized>(
        &mut self,
        entity: &EntityPath,
        named: &N,
        parked: &P,
        since_ns: [i64; 2],
        placement: &Placement<'_>,
    ) {
        if placement.holds_from_the_start(since_ns) {
            let result = self.rec.log_static(entity.clone(), named);
            self.keep(result);
            return;
        }
        // One row per timeline: a row on both would sit at a time of the other on each.
        for ((timeline, since_ns), open_ns) in PLACEMENT_TIMELINES
            .iter()
            .zip(since_ns)
            .zip(placement.open_ns)
        {
            if since_ns > open_ns {
                self.rec.set_timestamp_nanos_since_epoch(*timeline, open_ns);
                let result = self.rec.log(entity.clone(), parked);
                self.rec.reset_time();
                self.keep(result);
            }
            self.rec
                .set_timestamp_nanos_since_epoch(*timeline, since_ns.max(open_ns));
            let result = self.rec.log(entity.clone(), named);
            self.rec.reset_time();
            self.keep(result);
        }
    }

    /// Names every frame's axes and puts every segment in its parent's frame, from the
    /// first instant the 3D view can place that frame (before it, they wait in the root's
    /// frame and draw nothing: an entity the viewer cannot place at the time cursor puts
    /// an error badge on the view). Frames of another tree are named at once: the view
    /// leaves them out. Returns each placeable frame's origin in the root's frame.
    fn place(&mut self, placement: &Placement<'_>) -> Vec<(String, [f64; 3])> {
        let edges = self.placed_edges();
        let since = placeable_since_ns(&edges, placement.root);
        let mut frames: Vec<&str> = edges
            .iter()
            .flat_map(|e| [e.parent.as_str(), e.child.as_str()])
            .collect();
        frames.sort_unstable();
        frames.dedup();
        let root_frame = rerun::CoordinateFrame::new(placement.root);
        let hidden_axes = rerun::TransformAxes3D::new(0.0_f32);
        for frame in frames {
            let entity = EntityPath::from(vec![part(FRAMES), part(frame)]);
            let own_frame = rerun::CoordinateFrame::new(frame);
            let axes = rerun::TransformAxes3D::new(0.1_f32).with_show_frame(true);
            let named: [&dyn rerun::AsComponents; 2] = [&own_frame, &axes];
            let parked: [&dyn rerun::AsComponents; 2] = [&root_frame, &hidden_axes];
            let since_ns = since.get(frame).copied().unwrap_or([ALWAYS_NS; 2]);
            self.log_placed(&entity, &named, &parked, since_ns, placement);
        }
        for index in 0..self.edges.len() {
            self.place_segment(index, &since, placement);
        }
        frame_origins_m(&edges, placement.root)
    }

    /// One edge's segment: in its parent's frame from when the view can place it, its
    /// strips from then on (a static edge's one strip, a dynamic edge's one per second).
    fn place_segment(
        &mut self,
        index: usize,
        since: &std::collections::HashMap<String, [i64; 2]>,
        placement: &Placement<'_>,
    ) {
        let Some(edge) = self.edges.get_mut(index) else {
            return;
        };
        if edge.entity.is_none() {
            return;
        }
        let segment = segment_path(&edge.label, edge.is_static);
        let since_ns = since.get(&edge.parent).copied().unwrap_or([ALWAYS_NS; 2]);
        let parent = rerun::CoordinateFrame::new(edge.parent.as_str());
        let mut times = std::mem::take(&mut edge.segment_time_ns);
        let mut ends = std::mem::take(&mut edge.segment_end_m);
        let is_static = edge.is_static;
        let static_end = edge.pose.map(|(t, _)| t.map(|v| v as f32));
        let root_frame = rerun::CoordinateFrame::new(placement.root);
        self.log_placed(&segment, &parent, &root_frame, since_ns, placement);
        if is_static {
            let Some(end) = static_end else {
                return;
            };
            let strip = rerun::LineStrips3D::update_fields().with_strips([[[0.0_f32; 3], end]]);
            if placement.holds_from_the_start(since_ns) {
                let result = self.rec.log_static(segment, &strip);
                self.keep(result);
            } else {
                for ((timeline, since_ns), open_ns) in PLACEMENT_TIMELINES
                    .iter()
                    .zip(since_ns)
                    .zip(placement.open_ns)
                {
                    self.rec
                        .set_timestamp_nanos_since_epoch(*timeline, since_ns.max(open_ns));
                }
                let result = self.rec.log(segment, &strip);
                self.rec.reset_time();
                self.keep(result);
            }
            return;
        }
        // A strip from before the parent can be placed would be drawn in the root's frame:
        // the latest of them moves to that instant instead.
        let placeable_ns = since_ns[0];
        let mut latest_before: Option<(i64, [f32; 3])> = None;
        let mut kept_ns = Vec::with_capacity(times.len());
        let mut kept_ends = Vec::with_capacity(ends.len());
        for (time_ns, end) in times.drain(..).zip(ends.drain(..)) {
            if time_ns >= placeable_ns {
                kept_ns.push(time_ns);
                kept_ends.push(end);
            } else if latest_before.is_none_or(|(latest_ns, _)| time_ns >= latest_ns) {
                latest_before = Some((time_ns, end));
            }
        }
        if let Some((_, end)) = latest_before
            && !kept_ns.contains(&placeable_ns)
        {
            kept_ns.insert(0, placeable_ns);
            kept_ends.insert(0, end);
        }
        let (times, ends) = (kept_ns, kept_ends);
        if times.is_empty() {
            return;
        }
        let n = ends.len();
        let column = [TimeColumn::new_timestamp_nanos_since_epoch(
            TIMELINE_BAG_LOG_TIME,
            times,
        )];
        let strips = ends
            .into_iter()
            .map(|end| rerun::LineStrip3D::from_iter([[0.0_f32; 3], end]));
        // One strip per row.
        let result = rerun::LineStrips3D::update_fields()
            .with_strips(strips)
            .columns(std::iter::repeat_n(1, n))
            .map_err(|e| e.to_string())
            .and_then(|c| {
                self.rec
                    .send_columns(segment, column, c)
                    .map_err(|e| e.to_string())
            });
        self.keep(result);
    }
}

impl SampleObserver for BagRecorder {
    fn sensor(&mut self, o: &MessageOutcome<'_>) {
        self.sensor_messages += 1;
        self.note_log_time(o.log_ns);
        let label = sensor_label(o.topic, o.target);
        let index = match self.sensors.iter().position(|(l, _)| *l == label) {
            Some(index) => index,
            None => {
                self.sensors.push((label.clone(), SensorRows::default()));
                self.sensors.len() - 1
            }
        };
        let line = match o.outcome {
            Outcome::Ready { wait_ns, late } => {
                if let Some((_, rows)) = self.sensors.get_mut(index) {
                    rows.log_ns.push(o.log_ns);
                    rows.wait_ms.push(wait_ns as f64 / 1e6);
                }
                late.then(|| {
                    let level = if self.wait_ns > 0 {
                        rerun::TextLogLevel::WARN
                    } else {
                        rerun::TextLogLevel::INFO
                    };
                    let text = format!(
                        "late by {:.1} ms: {} message in {} (stamp {:.6} s), transformable \
                         into {} only {:.1} ms after it arrived",
                        (wait_ns - self.wait_ns) as f64 / 1e6,
                        o.topic,
                        o.frame,
                        o.stamp_ns as f64 * 1e-9,
                        o.target.unwrap_or("(no tree)"),
                        wait_ns as f64 / 1e6
                    );
                    (text, level)
                })
            }
            Outcome::Never(reason) => Some((
                format!(
                    "never ({}): {} message in \"{}\" (stamp {:.6} s) cannot be transformed \
                     into {} up to the end of the bag",
                    reason.name(),
                    o.topic,
                    o.frame,
                    o.stamp_ns as f64 * 1e-9,
                    o.target
                        .unwrap_or("(no tree: no transform names the frame)")
                ),
                rerun::TextLogLevel::WARN,
            )),
        };
        if let Some((text, level)) = line {
            self.sensor_failures += 1;
            let entity = EntityPath::from(vec![part(SENSOR_FAILURES), part(&label)]);
            self.rec
                .set_timestamp_nanos_since_epoch(TIMELINE_BAG_LOG_TIME, o.log_ns);
            let result = self
                .rec
                .log(entity, &rerun::TextLog::new(text).with_level(level));
            self.rec.reset_time();
            self.keep(result);
        }
    }

    fn sample(&mut self, index: usize, is_static: bool, sample: &TransformSample<'_>, log_ns: i64) {
        if self.edges.len() <= index {
            self.edges.resize_with(index + 1, EdgeRows::default);
        }
        let fresh = self.edges.get(index).is_some_and(|e| e.entity.is_none());
        self.note_log_time(log_ns);
        let Some(edge) = self.edges.get_mut(index) else {
            return;
        };
        if fresh {
            // Rerun lets one temporal and one static entity define a child frame, no more:
            // every dynamic edge of a child shares `tree/<child>` (so a re-parented frame
            // flips parent as tf2 does) and every static one `tree/<child>/static`.
            let mut parts = vec![part(TREE), part(sample.child)];
            if is_static {
                parts.push(part(STATIC_EDGE));
            }
            edge.entity = Some(EntityPath::from(parts));
            edge.parent = sample.parent.to_owned();
            edge.child = sample.child.to_owned();
            edge.label = edge_label(sample.parent, sample.child);
            edge.is_static = is_static;
            // The segment is drawn in the parent's frame, from its origin to the child's
            // ([`BagRecorder::place`] says which frame when).
            let segment = segment_path(&edge.label, is_static);
            let style = rerun::LineStrips3D::update_fields()
                .with_colors([rerun::Color::from_rgb(150, 150, 150)])
                .with_radii([rerun::Radius::new_ui_points(1.5)])
                .with_labels([edge.label.clone()])
                .with_show_labels(false);
            let result = self.rec.log_static(segment, &style);
            self.keep(result);
        }
        let Some(edge) = self.edges.get_mut(index) else {
            return;
        };
        let [x, y, z, w] = sample.rotation_xyzw;
        let norm = (x * x + y * y + z * z + w * w).sqrt();
        let quaternion = rerun::Quaternion::from_xyzw(
            [x / norm, y / norm, z / norm, w / norm].map(|v| v as f32),
        );
        if is_static || edge.pose.is_none() {
            edge.pose = Some((sample.translation_m, sample.rotation_xyzw));
        }
        if is_static {
            // Static edges hold at every time; like tf2, the latest value wins.
            let Some(entity) = edge.entity.clone() else {
                return;
            };
            let row = rerun::Transform3D::from_translation(sample.translation_m.map(|v| v as f32))
                .with_quaternion(quaternion)
                .with_parent_frame(sample.parent)
                .with_child_frame(sample.child);
            let result = self.rec.log_static(entity, &row);
            self.keep(result);
            return;
        }
        edge.first_log_ns.get_or_insert(log_ns);
        edge.min_stamp_ns = Some(
            edge.min_stamp_ns
                .map_or(sample.stamp_ns, |s| s.min(sample.stamp_ns)),
        );
        edge.log_ns.push(log_ns);
        edge.stamp_ns.push(sample.stamp_ns);
        edge.translation
            .push(sample.translation_m.map(|v| v as f32));
        edge.quaternion.push(quaternion);
        let bucket = log_ns.div_euclid(BUCKET_NS) * BUCKET_NS;
        if edge.bucket_start_ns != Some(bucket) {
            BagRecorder::close_bucket(edge);
            edge.bucket_start_ns = Some(bucket);
            edge.segment_time_ns.push(log_ns);
            edge.segment_end_m
                .push(sample.translation_m.map(|v| v as f32));
        }
        edge.bucket_count += 1;
        edge.bucket_delay_sum_s += log_ns.saturating_sub(sample.stamp_ns) as f64 * 1e-9;
        if edge.log_ns.len() >= FLUSH_ROWS {
            self.flush_edge(index);
        }
    }
}

/// The blueprint: the findings log large at the top left, the tree in 3D below it, rate
/// and delay per edge on the right; the time panel on the bag's log time with the most
/// severe finding's time range selected. The delay of an edge whose stamps are on another
/// clock (`other_clock`, its `delay_s/<edge>` entities) is days or decades: it gets a plot
/// of its own, so the other edges' delays are not squashed to a flat zero beside it.
///
/// The 3D view renders in one root's frame: the frames of another tree (a `disconnected`
/// bag) have no path to it, and the viewer would show an empty view with an error badge
/// instead of the tree it can place; `apart` are their entities, left out.
fn blueprint(
    worst: Option<&BagFinding>,
    other_clock: &[EntityPath],
    apart: &Apart,
    sensors: &SensorViews,
) -> (Blueprint, Option<EntityPath>) {
    let findings = TextLogView::new("findings (most severe first in the report)")
        .with_origin(format!("/{FINDINGS}"));
    if apart.no_edges {
        // A bag without a transform: the tree and the plots would stay empty.
        let blueprint = Blueprint::new(findings)
            .with_time_panel(time_panel(worst))
            .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
            .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed));
        return (blueprint, None);
    }
    let title = match apart.frames {
        0 => "the tree over time".to_owned(),
        n => format!(
            "the tree of {} over time ({n} frames of another tree left out: see the findings)",
            apart.root
        ),
    };
    let tree = Spatial3DView::new(title)
        .with_origin(format!("/{SCENE}"))
        .with_contents(
            [
                format!("+ /{TREE}/**"),
                format!("+ /{FRAMES}/**"),
                format!("+ /{SEGMENTS}/**"),
            ]
            .into_iter()
            .chain(apart.entities.iter().map(|e| format!("- {e}"))),
        );
    let tree: ContainerLike = tree.into();
    let tree_path = match &tree {
        ContainerLike::View(view) => Some(view.blueprint_path()),
        _ => None,
    };
    let rate = TimeSeriesView::new("rate per edge [Hz]").with_origin(format!("/{RATE}"));
    let delay = TimeSeriesView::new("stamp-to-log delay per edge [s]")
        .with_origin(format!("/{DELAY}"))
        .with_contents(
            std::iter::once(format!("+ /{DELAY}/**"))
                .chain(other_clock.iter().map(|e| format!("- {e}"))),
        );
    let mut left: Vec<ContainerLike> = vec![findings.into()];
    let mut shares = vec![1.0_f32];
    if sensors.failures {
        left.push(
            TextLogView::new("sensor messages late or never transformable")
                .with_origin(format!("/{SENSOR_FAILURES}"))
                .into(),
        );
        shares.push(0.6);
    }
    left.push(tree);
    shares.push(1.2);
    let left = Vertical::new(left).with_row_shares(shares);
    let mut plots: Vec<ContainerLike> = vec![rate.into(), delay.into()];
    if sensors.waits {
        plots.push(
            TimeSeriesView::new("sensor message wait for its tf, per topic -> target [ms]")
                .with_origin(format!("/{SENSOR_WAIT}"))
                .into(),
        );
    }
    if !other_clock.is_empty() {
        plots.push(
            TimeSeriesView::new("stamp-to-log delay, edges stamped on another clock [s]")
                .with_origin(format!("/{DELAY}"))
                .with_contents(other_clock.iter().map(|e| format!("+ {e}")))
                .into(),
        );
    }
    let right = Vertical::new(plots);
    let blueprint = Blueprint::new(
        Horizontal::new([left.into(), right.into()]).with_column_shares(vec![1.4_f32, 1.0]),
    )
    .with_time_panel(time_panel(worst))
    .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed));
    (blueprint, tree_path)
}

/// An edge as the bag recording names it, in entity paths (`segments/`, `delay_s/`), the
/// blueprint's exclusions and the findings log: one spelling, or they stop matching.
fn edge_label(parent: &str, child: &str) -> String {
    format!("{parent} -> {child}")
}

/// `segments/<edge>`, or `segments/<edge>/static` for a static edge: a bag may publish the
/// same edge both ways (`fault_static_and_dynamic`), and one entity would let the static
/// strip hide the moving one.
fn segment_path(label: &str, is_static: bool) -> EntityPath {
    let mut parts = vec![part(SEGMENTS), part(label)];
    if is_static {
        parts.push(part(STATIC_EDGE));
    }
    EntityPath::from(parts)
}

/// Which sensor views the recording fills.
#[derive(Default)]
struct SensorViews {
    /// Some sensor message became transformable: a wait series.
    waits: bool,
    /// The sensor failures log (a line says so when there is none).
    failures: bool,
}

/// What the 3D view leaves out: the entities of frames with no path to its root.
#[derive(Default)]
struct Apart {
    /// The bag has no transform at all: nothing to draw but the findings.
    no_edges: bool,
    root: String,
    frames: usize,
    /// `frames/<f>`, `tree/<f>/**` and `segments/<edge>` of each such frame `f`.
    entities: Vec<String>,
}

/// The frames of `report` not connected to `root` (edges taken either way) and their
/// entities.
fn apart_from(report: &BagReport, root: &str) -> Apart {
    let mut connected: HashSet<&str> = HashSet::from([root]);
    // Grows by at least one frame per pass until it stops: at most one pass per edge.
    for _ in 0..=report.edges.len() {
        let before = connected.len();
        for e in &report.edges {
            if connected.contains(e.parent.as_str()) || connected.contains(e.child.as_str()) {
                connected.insert(e.parent.as_str());
                connected.insert(e.child.as_str());
            }
        }
        if connected.len() == before {
            break;
        }
    }
    let mut frames: Vec<&str> = report
        .edges
        .iter()
        .flat_map(|e| [e.parent.as_str(), e.child.as_str()])
        .filter(|f| !connected.contains(f))
        .collect();
    frames.sort_unstable();
    frames.dedup();
    let mut entities = Vec::new();
    for frame in &frames {
        entities.push(EntityPath::from(vec![part(FRAMES), part(frame)]).to_string());
        entities.push(format!(
            "{}/**",
            EntityPath::from(vec![part(TREE), part(frame)])
        ));
    }
    for e in report
        .edges
        .iter()
        .filter(|e| !connected.contains(e.child.as_str()))
    {
        let label = edge_label(&e.parent, &e.child);
        // Both the dynamic and the static segment of the edge (`/**` holds the path itself).
        entities.push(format!("{}/**", segment_path(&label, false)));
    }
    Apart {
        no_edges: false,
        root: root.to_owned(),
        frames: frames.len(),
        entities,
    }
}

/// The root of the static edges' largest tree (most frames), if the bag has static edges.
fn static_root(report: &BagReport) -> Option<&str> {
    let statics: Vec<_> = report.edges.iter().filter(|e| e.is_static).collect();
    let has_parent: HashSet<&str> = statics.iter().map(|e| e.child.as_str()).collect();
    let mut roots: Vec<&str> = statics
        .iter()
        .map(|e| e.parent.as_str())
        .filter(|p| !has_parent.contains(p))
        .collect();
    roots.sort_unstable();
    roots.dedup();
    let size = |root: &str| {
        let mut seen: HashSet<&str> = HashSet::from([root]);
        let mut stack = vec![root];
        while let Some(frame) = stack.pop() {
            for e in statics.iter().filter(|e| e.parent == frame) {
                if seen.insert(e.child.as_str()) {
                    stack.push(e.child.as_str());
                }
            }
        }
        seen.len()
    };
    roots.into_iter().max_by_key(|r| size(r))
}

/// The first instant of each placement timeline ([`PLACEMENT_TIMELINES`]), where the
/// viewer opens: on the log time, the earliest row (a sample, a sensor message, a finding,
/// or the start of the first rate bucket); on the stamps, the smallest stamp.
fn opening_ns(recorder: &BagRecorder, report: &BagReport) -> [i64; 2] {
    let earliest_log_ns = report
        .findings
        .iter()
        .map(|f| f.first_log_time_ns)
        .chain(recorder.earliest_log_ns)
        .fold(report.bag.first_log_time_ns, i64::min);
    let earliest_stamp_ns = recorder
        .edges
        .iter()
        .filter_map(|e| e.min_stamp_ns)
        .min()
        .unwrap_or(ALWAYS_NS);
    [
        earliest_log_ns.div_euclid(BUCKET_NS) * BUCKET_NS,
        earliest_stamp_ns,
    ]
}

/// The `delay_s/<edge>` entities of the edges the audit found stamped on another clock.
fn other_clock_delays(report: &BagReport) -> Vec<EntityPath> {
    let mut entities: Vec<EntityPath> = report
        .findings
        .iter()
        .filter(|f| f.check == BagCheck::ClockDomain)
        .map(|f| EntityPath::from(vec![part(DELAY), part(&edge_label(&f.parent, &f.child))]))
        .collect();
    entities.sort();
    entities.dedup();
    entities
}

fn time_panel(worst: Option<&BagFinding>) -> TimePanel {
    let panel = TimePanel::new()
        .with_timeline(TIMELINE_BAG_LOG_TIME)
        .with_play_state(rerun::blueprint::components::PlayState::Paused);
    let Some(worst) = worst else {
        return panel;
    };
    // Half a second either side, so a single-sample finding is a visible range.
    let margin_ns = 500_000_000;
    let start =
        rerun::time::TimeInt::new_temporal(worst.first_log_time_ns.saturating_sub(margin_ns));
    let end = rerun::time::TimeInt::new_temporal(worst.last_log_time_ns.saturating_add(margin_ns));
    panel.with_time_selection(start..=end)
}

fn level(severity: Severity) -> &'static str {
    match severity {
        Severity::Info => rerun::TextLogLevel::INFO,
        Severity::Warn => rerun::TextLogLevel::WARN,
        Severity::Error => rerun::TextLogLevel::ERROR,
    }
}

fn log_findings(rec: &RecordingStream, report: &BagReport) -> Result<(), String> {
    if report.findings.is_empty() {
        // A clean bag says so where the findings would be, at the start of the bag: an
        // empty panel reads as "nothing was audited" as much as "nothing was wrong".
        rec.set_timestamp_nanos_since_epoch(TIMELINE_BAG_LOG_TIME, report.bag.first_log_time_ns);
        let dynamic = report.edges.iter().filter(|e| !e.is_static).count();
        rec.log(
            FINDINGS,
            &rerun::TextLog::new(format!(
                "no findings: {} transforms on {} edges ({dynamic} dynamic, {} static) over \
                 {:.1} s passed every check",
                report.bag.transforms,
                report.edges.len(),
                report.edges.len() - dynamic,
                report.bag.duration_s
            ))
            .with_level(rerun::TextLogLevel::INFO),
        )
        .map_err(|e| e.to_string())?;
    }
    for finding in &report.findings {
        rec.set_timestamp_nanos_since_epoch(TIMELINE_BAG_LOG_TIME, finding.first_log_time_ns);
        let edge = if finding.parent.is_empty() {
            finding.child.clone()
        } else {
            edge_label(&finding.parent, &finding.child)
        };
        rec.log(
            FINDINGS,
            &rerun::TextLog::new(format!(
                "[{}] {} {edge} x{}: {}",
                finding.severity, finding.check, finding.count, finding.message
            ))
            .with_level(level(finding.severity)),
        )
        .map_err(|e| e.to_string())?;
        if finding.count > 1 && finding.last_log_time_ns > finding.first_log_time_ns {
            rec.set_timestamp_nanos_since_epoch(TIMELINE_BAG_LOG_TIME, finding.last_log_time_ns);
            rec.log(
                FINDINGS,
                &rerun::TextLog::new(format!(
                    "[{}] {} {edge}: last of {} occurrences",
                    finding.severity, finding.check, finding.count
                ))
                .with_level(level(finding.severity)),
            )
            .map_err(|e| e.to_string())?;
        }
    }
    rec.reset_time();
    Ok(())
}

/// Audits the bag at `path` and writes its recording to `out` (an `.rrd` file). Returns
/// the same report as [`crate::bag::audit_bag`].
///
/// # Errors
///
/// [`BagRecordingError::Bag`] when the bag cannot be read; [`BagRecordingError::Rerun`]
/// when the recording cannot be written.
///
/// # Examples
///
/// ```
/// use frame_audit::bag::BagOptions;
/// use frame_audit::record::{BagRecordingError, record_bag};
///
/// let out = std::env::temp_dir().join("frame-audit-bag-doc.rrd");
/// let bag = "tests/data/bags/fault_stall.mcap".as_ref();
/// let report = record_bag(bag, &out, &BagOptions::default())?;
/// assert_eq!(report.findings[0].check.name(), "stall");
/// assert!(std::fs::metadata(&out)?.len() > 0);
/// let garbage = record_bag("tests/data/bags/garbage.mcap".as_ref(), &out, &BagOptions::default());
/// assert!(matches!(garbage, Err(BagRecordingError::Bag(_))));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn record_bag(
    path: &Path,
    out: &Path,
    options: &BagOptions,
) -> Result<BagReport, BagRecordingError> {
    let rerun_error = |reason: String| BagRecordingError::Rerun {
        path: out.display().to_string(),
        reason,
    };
    let rec = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
        .save(out)
        .map_err(|e| rerun_error(e.to_string()))?;
    // Sent first too, so a viewer opening a large file shows the layout while it loads;
    // the one sent last adds the worst finding's time range.
    let (first, _) = blueprint(None, &[], &Apart::default(), &SensorViews::default());
    send_blueprint_with_eye(&rec, APPLICATION_ID, first, None, None).map_err(rerun_error)?;
    let mut recorder = BagRecorder {
        rec: rec.clone(),
        edges: Vec::new(),
        error: None,
        earliest_log_ns: None,
        wait_ns: options.wait_ns,
        sensors: Vec::new(),
        sensor_failures: 0,
        sensor_messages: 0,
    };
    let report = audit_bag_observed(path, options, Some(&mut recorder))?;
    for index in 0..recorder.edges.len() {
        if let Some(edge) = recorder.edges.get_mut(index) {
            BagRecorder::close_bucket(edge);
        }
        recorder.flush_edge(index);
    }
    let sensor_views = SensorViews {
        waits: recorder
            .sensors
            .iter()
            .any(|(_, rows)| !rows.log_ns.is_empty()),
        failures: recorder.sensor_messages > 0,
    };
    recorder.flush_sensors();
    if recorder.sensor_messages > 0 && recorder.sensor_failures == 0 {
        // Where the failures would be: an empty panel reads as "not audited".
        rec.set_timestamp_nanos_since_epoch(TIMELINE_BAG_LOG_TIME, report.bag.first_log_time_ns);
        let result = rec.log(
            SENSOR_FAILURES,
            &rerun::TextLog::new(format!(
                "every sensor message is transformable on arrival ({} message-target pairs on \
                 {} topic(s))",
                recorder.sensor_messages,
                report.sensors.len()
            ))
            .with_level(rerun::TextLogLevel::INFO),
        );
        rec.reset_time();
        recorder.keep(result);
    }
    // The view renders in the root of the largest tree of static edges, else in the first
    // edge's root. Static rows hold at every time, so that tree is placeable from the
    // first instant and the moving frames join it as they arrive; a root reached only
    // through a moving edge first sent after the bag's start (map -> odom 7 ms in) would
    // leave the view empty on the screen the viewer opens on.
    let has_parent: HashSet<&str> = report.edges.iter().map(|e| e.child.as_str()).collect();
    let root = static_root(&report).or_else(|| {
        report
            .edges
            .iter()
            .map(|e| e.parent.as_str())
            .find(|p| !has_parent.contains(p))
    });
    let apart = root.map_or_else(
        || Apart {
            no_edges: report.edges.is_empty(),
            ..Apart::default()
        },
        |root| apart_from(&report, root),
    );
    let mut view_eye = None;
    if let Some(root) = root {
        let placement = Placement {
            root,
            open_ns: opening_ns(&recorder, &report),
        };
        let origins = recorder.place(&placement);
        let positions: Vec<[f64; 3]> = origins.iter().map(|(_, p)| *p).collect();
        // Where the other commands look: the frames within the robot's extent.
        view_eye = ViewEye::around_robot(&positions, options.tolerances.robot_extent_m);
    }
    if let Some(reason) = recorder.error.take() {
        return Err(rerun_error(reason));
    }
    if let Some(root) = root {
        rec.log_static(
            SCENE,
            &[
                &rerun::CoordinateFrame::new(root) as &dyn rerun::AsComponents,
                &rerun::ViewCoordinates::RIGHT_HAND_Z_UP(),
            ],
        )
        .map_err(|e| rerun_error(e.to_string()))?;
    }
    log_findings(&rec, &report).map_err(rerun_error)?;
    // Sent last: the time selection needs the findings, the eye the whole tree.
    let (last, tree_view) = blueprint(
        report.findings.first(),
        &other_clock_delays(&report),
        &apart,
        &sensor_views,
    );
    send_blueprint_with_eye(&rec, APPLICATION_ID, last, tree_view, view_eye)
        .map_err(rerun_error)?;
    rec.flush_blocking()
        .map_err(|e| rerun_error(e.to_string()))?;
    Ok(report)
}
