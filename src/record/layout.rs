//! Where things live in a recording: entity paths, timelines, and the blueprint that lays
//! them out so the faulty hop is visible without clicking.

use rerun::EntityPath;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, DataframeView, Horizontal,
    SelectionPanel, Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel, TimeSeriesView,
    Vertical,
};
use rerun::external::re_log_types::EntityPathPart;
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
/// Each hop of each chain as a segment from frame origin to frame origin, coloured by its
/// residual: `lookup/chain/<target>_from_<source>/<into>_from_<from>`.
pub const CHAIN: &str = "lookup/chain";
/// Where each chain puts the probe point at its end: `lookup/probe/<chain>`.
pub const PROBE: &str = "lookup/probe";
/// Where the reference chain puts it: `lookup/reference_probe/<chain>`.
pub const REFERENCE_PROBE: &str = "lookup/reference_probe";
/// A line from the reference's probe to the chain's: `lookup/miss/<chain>`.
pub const MISS: &str = "lookup/miss";
/// The latest lookup's hops as a table with edge names, residual bars and findings
/// (markdown).
pub const SUMMARY: &str = "lookup/summary";
/// One row per hop, written when the hop first appears in its chain and when it changes.
pub const HOPS: &str = "lookup/hops";
/// One row per lookup.
pub const LOOKUPS: &str = "lookups";
/// Residual per hop against the reference, metres, one series per hop:
/// `checks/residual_m/<chain>/<into>_from_<from>`.
pub const RESIDUAL: &str = "checks/residual_m";
/// The per-edge check values are under `checks/edge/`, a plot per unit, one series per hop
/// of each chain (`checks/edge/<quantity>/<chain>`), named by the hop's edge.
///
/// The translation length per edge, metres (unit plausibility).
pub const EDGE_TRANSLATION: &str = "checks/edge/translation_m";
/// The age per dynamic edge at the lookup's time, seconds.
pub const EDGE_AGE: &str = "checks/edge/age_s";
/// The determinant per edge (no unit).
pub const EDGE_DETERMINANT: &str = "checks/edge/determinant";
/// `|R^T R - I|` per edge (no unit).
pub const EDGE_ORTHONORMALITY: &str = "checks/edge/orthonormality";
/// The findings' text log: a line when a finding first appears, changes or clears.
pub const FINDINGS: &str = "findings";
/// One row per finding per lookup, with parent, child, unit, stamp, order, measured and threshold.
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
/// A line from the program's target to its observed point, when both are logged at one
/// stamp in one frame.
pub const PROGRAM_MISS: &str = "program/miss";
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

/// `prefix/name/..`, each name one path part whatever characters it holds.
pub(crate) fn under(prefix: &str, names: &[&str]) -> EntityPath {
    EntityPath::from(prefix).join(&EntityPath::new(
        names.iter().map(|n| EntityPathPart::from(*n)).collect(),
    ))
}

/// Where the 3D view looks from and at, in the world frame (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewEye {
    /// The eye's position.
    pub position_m: [f64; 3],
    /// The point it looks at.
    pub look_at_m: [f64; 3],
}

/// The blueprint of a recording with a reference: the chain in 3D, the residual per hop
/// and the latest lookup's hops on the left; the findings, the edge checks (a plot per
/// unit) and the hop table on the right.
pub fn blueprint() -> Blueprint {
    blueprint_and_3d_view(true).0
}

fn time_series(name: &str, roots: &[&str]) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_origin("/")
        .with_contents(roots.iter().map(|r| format!("+ /{r}/**")))
        .into()
}

/// Without a reference the residual plot would stay empty: the edge checks take its place.
fn blueprint_and_3d_view(has_reference: bool) -> (Blueprint, Option<EntityPath>) {
    let title = if has_reference {
        "the chain, green where it matches the reference, red from the faulty hop on"
    } else {
        "the chain (no reference: red where a finding names the hop)"
    };
    let spatial: ContainerLike = Spatial3DView::new(title)
        .with_origin(format!("/{SCENE}"))
        .with_contents([
            format!("+ /{TREE}/**"),
            format!("+ /{FRAMES}/**"),
            format!("+ /{CHAIN}/**"),
            format!("+ /{PROBE}/**"),
            format!("+ /{REFERENCE_PROBE}/**"),
            format!("+ /{MISS}/**"),
            format!("+ /{PROGRAM_TARGET}"),
            format!("+ /{PROGRAM_OBSERVED}"),
            format!("+ /{PROGRAM_MISS}"),
        ])
        .into();
    let spatial_path = match &spatial {
        ContainerLike::View(view) => Some(view.blueprint_path()),
        _ => None,
    };
    let residual = time_series(
        "residual per hop vs reference [m], one line per hop",
        &[RESIDUAL],
    );
    let translation = time_series("edge translation length [m]", &[EDGE_TRANSLATION]);
    let age = time_series("edge age at the lookup [s]", &[EDGE_AGE]);
    let rotation = time_series(
        "rotation checks (no unit): determinant, |R^T R - I|",
        &[EDGE_DETERMINANT, EDGE_ORTHONORMALITY],
    );
    let summary: ContainerLike = TextDocumentView::new("the latest lookup, hop by hop")
        .with_origin(format!("/{SUMMARY}"))
        .into();
    let findings = TextLogView::new("findings (a line when one appears, changes or clears)")
        .with_origin(format!("/{FINDINGS}"));
    let hops = DataframeView::new("hops: parent, child, unit, stamp, order (on change)")
        .with_origin(format!("/{HOPS}"))
        .with_contents([format!("+ /{HOPS}")]);
    // The hop table is one click behind the latest lookup's summary.
    let lookup_tabs: ContainerLike = Tabs::new([summary, hops.into()]).into();
    let (bottom_left, right_plots) = if has_reference {
        (
            vec![residual, lookup_tabs],
            Vertical::new([Horizontal::new([translation, age]).into(), rotation]),
        )
    } else {
        (
            vec![translation, lookup_tabs],
            Vertical::new([age, rotation]),
        )
    };
    // The viewer's notices open over the top right corner: keep the text log there, whose
    // left half carries the meaning, and the plots on the left.
    let left = Vertical::new([spatial, Horizontal::new(bottom_left).into()])
        .with_row_shares(vec![1.5_f32, 1.0]);
    let right =
        Vertical::new([findings.into(), right_plots.into()]).with_row_shares(vec![1.0_f32, 1.2]);
    let blueprint = Blueprint::new(
        Horizontal::new([left.into(), right.into()]).with_column_shares(vec![1.35_f32, 1.0]),
    )
    // Open at the newest lookup, and keep up with a live stream.
    // The time panel collapsed to its slider: the views need the height.
    .with_time_panel(
        TimePanel::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TIMELINE_LOOKUP)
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
    has_reference: bool,
) -> Result<(), String> {
    // Rerun's blueprint sender panics when RERUN=off disables its inner stream.
    if !rec.is_enabled() || !rerun::decide_logging_enabled(true) {
        return Ok(());
    }
    let app = rerun::ApplicationId::new_or_unknown(application_id.to_owned());
    let (blueprint, spatial_path) = blueprint_and_3d_view(has_reference);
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
