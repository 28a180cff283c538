//! Where things live in a recording: entity paths, timelines, and the blueprint that lays
//! them out so the faulty hop is visible without clicking.

use rerun::EntityPath;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, DataframeView,
    Horizontal, SelectionPanel, Spatial3DView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D;

use crate::frame::FrameId;

/// The data time: the transforms' own stamps.
pub const TIMELINE_STAMP: &str = "stamp";
/// One tick per audited lookup (or chain, composition, check).
pub const TIMELINE_LOOKUP: &str = "lookup";
/// One tick per hop: the hops of lookup n follow those of lookup n - 1.
pub const TIMELINE_STEP: &str = "step";

/// The 3D view's origin: holds the world frame the view renders in, and z-up.
pub const SCENE: &str = "scene";
/// Each tree edge, as a `Transform3D` with named parent and child frames.
pub const TREE: &str = "tree";
/// One labelled axes per frame.
pub const FRAMES: &str = "frames";
/// The probe point after each hop.
pub const PROBE: &str = "lookup/probe";
/// The probe point pushed through the reference chain.
pub const REFERENCE_PROBE: &str = "lookup/reference_probe";
/// A line from where the reference puts the probe to where the chain puts it, per hop.
pub const MISS: &str = "lookup/miss";
/// The source frame's axes as the partial chain places them after each hop.
pub const PARTIAL: &str = "lookup/partial";
/// One row per hop: the edge's metadata and check values.
pub const HOPS: &str = "lookup/hops";
/// One bar chart per lookup: residual per hop.
pub const RESIDUAL_BARS: &str = "lookup/residual_per_hop";
/// One row per lookup.
pub const LOOKUPS: &str = "lookups";
/// Residual per hop against the reference, metres.
pub const RESIDUAL: &str = "checks/residual_m";
/// Per-edge check values, four series per row: determinant, `|R^T R - I|`, translation
/// length in metres (unit plausibility) and age at the query time in seconds.
pub const EDGE_CHECKS: &str = "checks/edge";
/// One text line per finding.
pub const FINDINGS: &str = "findings";
/// One row per finding, with parent, child, unit, stamp, order, measured and threshold.
pub const FINDING_TABLE: &str = "findings/table";
/// The recorder's own health: rows dropped rather than blocking.
pub const RECORDER: &str = "recorder/dropped_rows";
/// One row per observed call (every insert, lookup form, clear, composition and check):
/// `seq` (the call order, from 1), `call`, `parent`, `child`, `unit`, `stamp_ns`, `outcome` (`ok` or the error) and
/// `waited_ns` (for `lookup_wait`; -1 otherwise). For a lookup, `parent` is the target
/// frame and `child` the source.
pub const CALLS: &str = "calls";
/// Where the program sent something ([`crate::record::Recorder::log_target`]).
pub const PROGRAM_TARGET: &str = "program/target";
/// Where it ended up ([`crate::record::Recorder::log_observed`]).
pub const PROGRAM_OBSERVED: &str = "program/observed";
/// The program's own text lines ([`crate::record::Recorder::log_event`]), beside the
/// findings in the same log view.
pub const PROGRAM_EVENTS: &str = "findings/program";

/// The evidence record's header, once, static, first ([`crate::evidence::rows`]).
pub const EVIDENCE_RUN: &str = crate::evidence::rows::ENTITY_RUN;
/// Each exact edge sample a lookup used, once, as evidence JSON.
pub const EVIDENCE_SAMPLES: &str = crate::evidence::rows::ENTITY_SAMPLES;
/// Each distinct failure label, once, as evidence JSON.
pub const EVIDENCE_LABELS: &str = crate::evidence::rows::ENTITY_LABELS;
/// One evidence JSON row per audited lookup, naming its samples and labels by id.
pub const EVIDENCE_LOOKUPS: &str = crate::evidence::rows::ENTITY_LOOKUPS;

/// `tree/<child>`: a child frame is always logged on the same entity.
pub fn tree_entity(child: FrameId) -> EntityPath {
    EntityPath::from(vec![TREE.into(), child.as_str().into()])
}

/// `frames/<frame>`.
pub fn frame_entity(frame: FrameId) -> EntityPath {
    EntityPath::from(vec![FRAMES.into(), frame.as_str().into()])
}

/// Where the 3D view looks from and at, in the world frame (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewEye {
    /// The eye's position.
    pub position_m: [f64; 3],
    /// The point it looks at.
    pub look_at_m: [f64; 3],
}

/// The blueprint: the frames in 3D and the residual per hop (series and bar chart) on the
/// left; the findings log, the per-edge check values and the edge table on the right.
pub fn blueprint() -> Blueprint {
    blueprint_and_3d_view().0
}

fn blueprint_and_3d_view() -> (Blueprint, Option<EntityPath>) {
    let spatial: ContainerLike = Spatial3DView::new("frames and the probe point")
        .with_origin(format!("/{SCENE}"))
        .with_contents([
            format!("+ /{TREE}/**"),
            format!("+ /{FRAMES}/**"),
            format!("+ /{PROBE}"),
            format!("+ /{REFERENCE_PROBE}"),
            format!("+ /{PARTIAL}"),
            format!("+ /{MISS}"),
            format!("+ /{PROGRAM_TARGET}"),
            format!("+ /{PROGRAM_OBSERVED}"),
        ])
        .into();
    let spatial_path = match &spatial {
        ContainerLike::View(view) => Some(view.blueprint_path()),
        _ => None,
    };
    let residual = TimeSeriesView::new("residual per hop [m] vs reference")
        .with_origin(format!("/{RESIDUAL}"));
    let bars = BarChartView::new("this lookup: residual at each hop [m]")
        .with_origin(format!("/{RESIDUAL_BARS}"));
    let checks =
        TimeSeriesView::new("per edge: determinant, |R^T R - I|, translation [m], age [s]")
            .with_origin(format!("/{EDGE_CHECKS}"));
    let findings = TextLogView::new("findings").with_origin(format!("/{FINDINGS}"));
    let hops = DataframeView::new("edges: parent, child, unit, stamp, order")
        .with_origin(format!("/{HOPS}"))
        .with_contents([format!("+ /{HOPS}")]);
    // The viewer's notices open over the top right corner: keep the text log there, whose
    // left half carries the meaning, and the plots on the left.
    let left = Vertical::new([
        spatial,
        Horizontal::new([residual.into(), bars.into()]).into(),
    ])
    .with_row_shares(vec![1.5_f32, 1.0]);
    let right = Vertical::new([findings.into(), checks.into(), hops.into()])
        .with_row_shares(vec![1.1_f32, 0.8, 1.1]);
    let blueprint = Blueprint::new(
        Horizontal::new([left.into(), right.into()]).with_column_shares(vec![1.3_f32, 1.0]),
    )
    // Open at the newest lookup, and keep up with a live stream.
    .with_time_panel(
        TimePanel::new()
            .with_timeline(TIMELINE_STEP)
            .with_play_state(PlayState::Following),
    )
    // The views need the room more than the panels do; both open with one click.
    .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed));
    (blueprint, spatial_path)
}

/// Sends the blueprint, with the 3D view's eye when one is given. Rerun's Rust builder has
/// no setter for the eye, and the viewer's own choice can miss a scene that a mistake has
/// stretched over hundreds of metres, so the eye is logged into the blueprint store as
/// the viewer reads it (`view/<id>/EyeControls3D`).
pub(crate) fn send_blueprint(
    rec: &rerun::RecordingStream,
    application_id: &str,
    eye: Option<ViewEye>,
) -> Result<(), String> {
    // Rerun's blueprint sender panics when RERUN=off disables its inner stream.
    if !rec.is_enabled() || !rerun::decide_logging_enabled(true) {
        return Ok(());
    }
    let app = rerun::ApplicationId::new_or_unknown(application_id.to_owned());
    let (blueprint, spatial_path) = blueprint_and_3d_view();
    let (scratch, storage) = rerun::RecordingStreamBuilder::new(app.clone())
        .memory()
        .map_err(|e| e.to_string())?;
    blueprint
        .send(
            &scratch,
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )
        .map_err(|e| e.to_string())?;
    let mut messages = Vec::new();
    let mut activation = None;
    for message in storage.take() {
        match message {
            LogMsg::BlueprintActivationCommand(cmd) => activation = Some(cmd),
            other if other.store_id().is_blueprint() => messages.push(other),
            _ => {}
        }
    }
    let Some(activation) = activation else {
        return Err("the blueprint produced no activation command".to_owned());
    };
    if let (Some(eye), Some(path)) = (eye, spatial_path) {
        messages.extend(eye_messages(app, &activation, eye, &path)?);
    }
    rec.send_blueprint(messages, activation);
    Ok(())
}

fn eye_messages(
    app: rerun::ApplicationId,
    activation: &BlueprintActivationCommand,
    eye: ViewEye,
    view_path: &EntityPath,
) -> Result<Vec<LogMsg>, String> {
    let (stream, storage) = rerun::RecordingStreamBuilder::new(app)
        .recording_id(activation.blueprint_id.recording_id().clone())
        .blueprint()
        .memory()
        .map_err(|e| e.to_string())?;
    // The viewer reads blueprint data on this timeline.
    stream.set_time_sequence("blueprint", 0);
    let f32s = |v: [f64; 3]| v.map(|x| x as f32);
    stream
        .log(
            format!("{view_path}/EyeControls3D"),
            &EyeControls3D::new()
                .with_position(f32s(eye.position_m))
                .with_look_target(f32s(eye.look_at_m))
                .with_eye_up([0.0_f32, 0.0, 1.0]),
        )
        .map_err(|e| e.to_string())?;
    Ok(storage
        .take()
        .into_iter()
        .filter(|m| matches!(m, LogMsg::ArrowMsg(..)))
        .collect())
}
