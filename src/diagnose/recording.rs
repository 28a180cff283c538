//! A diagnosis in a Rerun recording: the observed point, the true point, where the top
//! hypotheses' chains put it, the chain's frame origins as stored and as corrected, and a
//! findings line naming the edge and the mistake.
//!
//! Everything is logged static (a diagnosis is one picture, not a time series) under
//! `diagnosis/`, with a blueprint that shows the 3D scene next to the report.

use rerun::RecordingStream;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, Horizontal, SelectionPanel, Spatial3DView,
    TextDocumentView, TextLogView, TimePanel, Vertical,
};

use super::result::{Diagnosis, StoredChain};

/// The 3D scene's root (z up, in the diagnosis's target frame).
pub const SCENE: &str = "diagnosis";
/// Where the known points really are.
pub const EXPECTED: &str = "diagnosis/points/true";
/// Where the failing program put them.
pub const OBSERVED: &str = "diagnosis/points/observed";
/// A line from each observed point to its true position.
pub const MISS: &str = "diagnosis/points/miss";
/// The path's frame origins as the stored chain places them.
pub const STORED_CHAIN: &str = "diagnosis/chain/stored";
/// The path's frame origins as the best hypothesis's chain places them.
pub const CORRECTED_CHAIN: &str = "diagnosis/chain/corrected";
/// `diagnosis/hypotheses/<rank>`: where each top hypothesis puts the points.
pub const HYPOTHESES: &str = "diagnosis/hypotheses";
/// The findings line.
pub const FINDINGS: &str = "findings";
/// The whole diagnosis as text.
pub const REPORT: &str = "report";

const GREEN: [u8; 3] = [40, 200, 80];
const RED: [u8; 3] = [230, 50, 40];
const GREY: [u8; 3] = [150, 150, 150];
const BLUE: [u8; 3] = [60, 140, 255];
/// Colours of hypotheses 1, 2, 3, ... (the best is the strongest).
const RANKS: [[u8; 3]; 5] = [
    [60, 140, 255],
    [250, 190, 40],
    [200, 110, 230],
    [120, 220, 220],
    [240, 140, 160],
];

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

fn rgb(c: [u8; 3]) -> rerun::Color {
    rerun::Color::from_rgb(c[0], c[1], c[2])
}

/// The blueprint: the 3D scene on the left, the findings line and the report on the right.
pub fn blueprint() -> Blueprint {
    let scene = Spatial3DView::new("observed (red), true (green), hypotheses (numbered)")
        .with_origin(format!("/{SCENE}"));
    let findings = TextLogView::new("findings").with_origin(format!("/{FINDINGS}"));
    let report = TextDocumentView::new("diagnosis").with_origin(format!("/{REPORT}"));
    Blueprint::new(
        Horizontal::new([
            scene.into(),
            Vertical::new([findings.into(), report.into()])
                .with_row_shares(vec![0.35_f32, 1.0])
                .into(),
        ])
        .with_column_shares(vec![1.4_f32, 1.0]),
    )
    .with_time_panel(TimePanel::from_state(PanelState::Collapsed))
    .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
}

/// Logs `diagnosis` (its `top` best hypotheses) and the blueprint to `rec`.
///
/// # Errors
/// Rerun's error when a row cannot be logged or the blueprint cannot be sent.
///
/// # Examples
/// ```
/// use frame_audit::diagnose::{self, recording, KnownPoint, Options, Provenance, Query};
/// use frame_audit::tree::FrameTree;
/// use frame_audit::{Stamp, Transform};
///
/// let tree = FrameTree::new();
/// tree.set_static_transform(
///     &Transform::builder("base_link", "lidar").translation_m([250.0, 0.0, 400.0]).build()?,
/// )?;
/// let query = Query::new("base_link", "lidar", Stamp::ZERO)?;
/// let point = KnownPoint::new([2.0, 1.0, 0.0], [2.25, 1.0, 0.4]);
/// let found = diagnose::diagnose(&tree, &query, &[point], &Provenance::new(), &Options::default())?;
/// let (rec, storage) = rerun::RecordingStreamBuilder::new("diagnosis").memory()?;
/// recording::log_diagnosis(&rec, &found, 3)?;
/// rec.flush_blocking()?;
/// assert!(!storage.take().is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn log_diagnosis(
    rec: &RecordingStream,
    diagnosis: &Diagnosis,
    top: usize,
) -> Result<(), rerun::RecordingStreamError> {
    // Rerun's blueprint sender panics when RERUN=off disables the stream.
    if rec.is_enabled() && rerun::decide_logging_enabled(true) {
        blueprint().send(
            rec,
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )?;
    }
    rec.log_static(SCENE, &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    let points = &diagnosis.points;
    let expected: Vec<[f32; 3]> = points.iter().map(|p| f32s(p.expected_m)).collect();
    let observed: Vec<[f32; 3]> = points.iter().map(|p| f32s(p.observed_m)).collect();
    let miss_m = |i: usize| {
        points.get(i).map_or(0.0, |p| {
            (0..3)
                .map(|k| (p.observed_m[k] - p.expected_m[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
    };
    rec.log_static(
        EXPECTED,
        &rerun::Points3D::new(expected.clone())
            .with_colors([rgb(GREEN)])
            .with_radii([rerun::Radius::new_ui_points(9.0)])
            .with_labels((0..points.len()).map(|i| format!("true point {}", i + 1)))
            .with_show_labels(true),
    )?;
    rec.log_static(
        OBSERVED,
        &rerun::Points3D::new(observed.clone())
            .with_colors([rgb(RED)])
            .with_radii([rerun::Radius::new_ui_points(9.0)])
            .with_labels(
                (0..points.len()).map(|i| format!("observed {}: {:.3} m off", i + 1, miss_m(i))),
            )
            .with_show_labels(true),
    )?;
    rec.log_static(
        MISS,
        &rerun::LineStrips3D::new(
            observed
                .iter()
                .zip(&expected)
                .map(|(o, e)| vec![*o, *e])
                .collect::<Vec<_>>(),
        )
        .with_colors([rgb(RED)])
        .with_radii([rerun::Radius::new_ui_points(1.5)]),
    )?;
    log_chain(
        rec,
        STORED_CHAIN,
        diagnosis,
        &diagnosis.stored_origins_m,
        GREY,
        "stored",
    )?;
    if let Some(best) = diagnosis.hypotheses.first().filter(|_| diagnosis.explained) {
        let which = match best.parameters.stored_chain {
            StoredChain::HasMistake => "corrected",
            StoredChain::Correct => "as the program used it",
        };
        log_chain(
            rec,
            CORRECTED_CHAIN,
            diagnosis,
            &best.chain_origins_m,
            BLUE,
            which,
        )?;
    }
    for (rank, h) in diagnosis.hypotheses.iter().take(top).enumerate() {
        let colour = RANKS.get(rank).copied().unwrap_or(GREY);
        let predicted: Vec<[f32; 3]> = h.predicted_m().iter().copied().map(f32s).collect();
        let against = match h.parameters.stored_chain {
            StoredChain::HasMistake => "true point",
            StoredChain::Correct => "observed point",
        };
        // Smaller than the known points, so the best one shows inside the point it hits.
        rec.log_static(
            format!("{HYPOTHESES}/{}", rank + 1),
            &rerun::Points3D::new(predicted)
                .with_colors([rgb(colour)])
                .with_radii([rerun::Radius::new_ui_points(5.0 - rank as f32 * 0.6)])
                .with_labels([format!(
                    "#{} {} ({:.4} m from the {against})",
                    rank + 1,
                    h.headline(),
                    h.residual_after_m
                )])
                .with_show_labels(rank < 3),
        )?;
    }
    let level = if diagnosis.chain_is_correct() {
        rerun::TextLogLevel::INFO
    } else if diagnosis.explained {
        rerun::TextLogLevel::WARN
    } else {
        rerun::TextLogLevel::ERROR
    };
    rec.log_static(
        FINDINGS,
        &rerun::TextLog::new(diagnosis.findings_line()).with_level(level),
    )?;
    rec.log_static(
        REPORT,
        &rerun::TextDocument::new(format!("```text\n{diagnosis}```\n"))
            .with_media_type(rerun::MediaType::markdown()),
    )?;
    Ok(())
}

fn log_chain(
    rec: &RecordingStream,
    entity: &str,
    diagnosis: &Diagnosis,
    origins_m: &[[f64; 3]],
    colour: [u8; 3],
    which: &str,
) -> Result<(), rerun::RecordingStreamError> {
    let origins: Vec<[f32; 3]> = origins_m.iter().copied().map(f32s).collect();
    rec.log_static(
        format!("{entity}/path"),
        &rerun::LineStrips3D::new([origins.clone()])
            .with_colors([rgb(colour)])
            .with_radii([rerun::Radius::new_ui_points(2.0)])
            .with_labels([format!("chain {which}")]),
    )?;
    rec.log_static(
        format!("{entity}/frames"),
        &rerun::Points3D::new(origins)
            .with_colors([rgb(colour)])
            .with_radii([rerun::Radius::new_ui_points(4.0)])
            .with_labels(diagnosis.path.iter().map(|f| f.as_str().to_owned()))
            .with_show_labels(which == "stored"),
    )?;
    Ok(())
}
