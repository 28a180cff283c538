//! A diagnosis in a Rerun recording: the observed point, the true point, where the top
//! hypotheses' chains put it, the chain's frame origins as stored and as corrected, and a
//! findings line naming the edge and the mistake.
//!
//! Everything is logged static (a diagnosis is one picture, not a time series) under
//! `diagnosis/`, with a blueprint that shows the 3D scene next to the report.

use rerun::RecordingStream;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, DataframeView, Horizontal,
    SelectionPanel, Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel, Vertical,
};

use super::layout::colours::diagnosis::{BLUE, GREEN, GREY, RANKS, RED};
use super::layout::diagnosis::{
    CORRECTED_CHAIN, EXPECTED, HYPOTHESES, MISS, NAMED_EDGE, OBSERVED, PATH, REPORT, SCENE,
    STORED_CHAIN,
};
use super::layout::{FINDINGS, HOPS, SUMMARY, TIMELINE_LOOKUP};
use crate::diagnose::{Diagnosis, StoredChain};

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

fn rgb(c: [u8; 3]) -> rerun::Color {
    rerun::Color::from_rgb(c[0], c[1], c[2])
}

/// The blueprint of a diagnosis logged on its own ([`log_diagnosis`]): the 3D scene on
/// top; the findings line and the report below it, full width (the viewer's notices open
/// over the top right corner, where no text is).
pub fn diagnosis_blueprint() -> Blueprint {
    layout(false)
}

/// The blueprint of a diagnosis recorded through a [`crate::record::Recorder`] with
/// [`crate::record::RecordingLayout::Diagnosis`]: [`diagnosis_blueprint`] with the
/// diagnosed lookup's hops (the recorder's `lookup/summary` and `lookup/hops`) beside the
/// report, on the lookup timeline.
pub(crate) fn diagnosis_blueprint_with_hops() -> Blueprint {
    layout(true)
}

fn layout(with_hops: bool) -> Blueprint {
    let scene = Spatial3DView::new(
        "the chain (red: the named edge), red: observed, green: true point, grey: frames as \
         stored, blue: as corrected by #1",
    )
    .with_origin(format!("/{SCENE}"));
    let findings = TextLogView::new("findings").with_origin(format!("/{FINDINGS}"));
    let report = TextDocumentView::new("diagnosis").with_origin(format!("/{REPORT}"));
    let mut bottom: Vec<ContainerLike> = vec![findings.into(), report.into()];
    let mut time_panel = TimePanel::new().with_state(PanelState::Collapsed);
    if with_hops {
        let summary = TextDocumentView::new("the diagnosed lookup, hop by hop")
            .with_origin(format!("/{SUMMARY}"));
        let hops = DataframeView::new("hops: parent, child, unit, stamp, order")
            .with_origin(format!("/{HOPS}"))
            .with_contents([format!("+ /{HOPS}")]);
        bottom.push(Tabs::new([summary.into(), hops.into()]).into());
        // On the lookup timeline, at its end: the diagnosed lookup's hops.
        time_panel = time_panel
            .with_timeline(TIMELINE_LOOKUP)
            .with_play_state(PlayState::Following);
    }
    let shares = vec![1.0_f32; bottom.len()];
    Blueprint::new(
        Vertical::new([
            scene.into(),
            Horizontal::new(bottom).with_column_shares(shares).into(),
        ])
        .with_row_shares(vec![1.6_f32, 1.0]),
    )
    .with_time_panel(time_panel)
    .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// The diagnosis as markdown that wraps in a narrow panel.
fn report_markdown(diagnosis: &Diagnosis) -> String {
    let mut text = format!(
        "**{}_from_{}** at {}, {} known point(s)\n\n**{}**\n\n",
        diagnosis.target,
        diagnosis.source,
        diagnosis.query,
        diagnosis.points.len(),
        diagnosis.findings_line()
    );
    for (parent, child, newest) in &diagnosis.past_data {
        text.push_str(&format!(
            "Note: {parent} -> {child} has no data after {newest}; the query time is past it.\n\n"
        ));
    }
    for (rank, h) in diagnosis.hypotheses.iter().enumerate() {
        text.push_str(&format!(
            "{}. **{}**: residual {:.4} m -> {:.4} m, {}; {}\n",
            rank + 1,
            h.headline(),
            h.residual_before_m,
            h.residual_after_m,
            h.confidence_text(),
            h.parameters
        ));
    }
    text
}

/// Logs `diagnosis` (its `top` best hypotheses) and the blueprint to `rec`.
///
/// # Errors
///
/// Rerun's error when a row cannot be logged or the blueprint cannot be sent.
///
/// # Examples
///
/// ```
/// use frame_audit::diagnose::{self, KnownPoint, Options, Provenance, Query};
/// use frame_audit::record::log_diagnosis;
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
/// log_diagnosis(&rec, &found, 3)?;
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
        diagnosis_blueprint().send(
            rec,
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )?;
    }
    log_diagnosis_rows(rec, diagnosis, top)
}

/// [`log_diagnosis`] without the blueprint: for a recorder's stream, whose own blueprint
/// ([`crate::record::RecordingLayout::Diagnosis`]) lays the diagnosis out with the
/// diagnosed lookup's hops. Two blueprints would race for the first screen.
///
/// # Errors
///
/// Rerun's error when a row cannot be logged.
///
/// # Examples
///
/// ```
/// use frame_audit::diagnose::{self, KnownPoint, Options, Provenance, Query};
/// use frame_audit::record::{Recorder, RecorderOptions, RecordingLayout, log_diagnosis_rows};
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
/// let options = RecorderOptions { layout: RecordingLayout::Diagnosis, ..RecorderOptions::default() };
/// let (recorder, storage) = Recorder::in_memory(options)?;
/// if let Some(rec) = recorder.recording_stream() {
///     log_diagnosis_rows(rec, &found, 3)?;
/// }
/// recorder.flush()?;
/// assert!(!storage.take().is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn log_diagnosis_rows(
    rec: &RecordingStream,
    diagnosis: &Diagnosis,
    top: usize,
) -> Result<(), rerun::RecordingStreamError> {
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
            .with_radii([rerun::Radius::new_ui_points(11.0)])
            // One label per pair: the observed point is close by, and its own label
            // would sit on this one.
            .with_labels((0..points.len()).map(|i| {
                format!(
                    "true point {}; red: observed, {:.3} m off",
                    i + 1,
                    miss_m(i)
                )
            }))
            .with_show_labels(true),
    )?;
    rec.log_static(
        OBSERVED,
        &rerun::Points3D::new(observed.clone())
            .with_colors([rgb(RED)])
            .with_radii([rerun::Radius::new_ui_points(11.0)])
            .with_labels(
                (0..points.len()).map(|i| format!("observed {}: {:.3} m off", i + 1, miss_m(i))),
            )
            .with_show_labels(false),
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
    // Only the frames the best hypothesis moves: frames it leaves in place (often far
    // away, like map and odom) would shrink the picture around the points.
    let best = diagnosis.hypotheses.first().filter(|_| diagnosis.explained);
    let moved: Vec<usize> = match best {
        Some(h) => (0..diagnosis.path.len())
            .filter(
                |&i| match (diagnosis.stored_origins_m.get(i), h.chain_origins_m.get(i)) {
                    (Some(a), Some(b)) => distance(*a, *b) > 1e-6,
                    _ => false,
                },
            )
            .collect(),
        None => (0..diagnosis.path.len()).collect(),
    };
    // The whole path names every frame; the frames the correction moves are drawn again
    // as stored (grey) and as corrected (blue), unlabelled.
    let all: Vec<usize> = (0..diagnosis.path.len()).collect();
    log_chain(
        rec,
        PATH,
        diagnosis,
        &diagnosis.stored_origins_m,
        &all,
        GREY,
        true,
    )?;
    log_named_edge(rec, diagnosis)?;
    log_chain(
        rec,
        STORED_CHAIN,
        diagnosis,
        &diagnosis.stored_origins_m,
        &moved,
        GREY,
        false,
    )?;
    if let Some(best) = best {
        log_chain(
            rec,
            CORRECTED_CHAIN,
            diagnosis,
            &best.chain_origins_m,
            &moved,
            BLUE,
            false,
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
                .with_show_labels(rank < 3 && away_from_known_points(diagnosis, h.predicted_m())),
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
        &rerun::TextDocument::new(report_markdown(diagnosis))
            .with_media_type(rerun::MediaType::markdown()),
    )?;
    Ok(())
}

/// The hop of the path that the best hypothesis names, as a red segment from frame origin
/// to frame origin (as stored) with its label: where the chain goes wrong.
fn log_named_edge(
    rec: &RecordingStream,
    diagnosis: &Diagnosis,
) -> Result<(), rerun::RecordingStreamError> {
    let Some(best) = diagnosis.hypotheses.first() else {
        return Ok(());
    };
    let hop = diagnosis.path.windows(2).position(|pair| {
        (pair[0] == best.parent && pair[1] == best.child)
            || (pair[0] == best.child && pair[1] == best.parent)
    });
    let Some(hop) = hop else {
        return Ok(());
    };
    let (Some(from), Some(into)) = (
        diagnosis.stored_origins_m.get(hop),
        diagnosis.stored_origins_m.get(hop + 1),
    ) else {
        return Ok(());
    };
    let verdict = if diagnosis.explained {
        "explains the miss"
    } else {
        "best candidate, does not explain it all"
    };
    rec.log_static(
        NAMED_EDGE,
        &rerun::LineStrips3D::new([[f32s(*from), f32s(*into)]])
            .with_colors([rgb(RED)])
            .with_radii([rerun::Radius::new_ui_points(4.0)])
            .with_labels([format!(
                "hop {}: {} -> {}: {} ({verdict})",
                hop + 1,
                best.parent,
                best.child,
                best.mistake
            )])
            .with_show_labels(true),
    )?;
    Ok(())
}

/// Whether every point of `predicted` is more than 5 cm from the true and observed
/// points, so its label does not sit on theirs.
fn away_from_known_points(diagnosis: &Diagnosis, predicted: &[[f64; 3]]) -> bool {
    predicted.iter().zip(&diagnosis.points).all(|(p, known)| {
        distance(*p, known.expected_m) > 0.05 && distance(*p, known.observed_m) > 0.05
    })
}

/// Logs the origins of the frames `which` (indices into the path) as a line and labelled
/// points; frames at the same place share one label.
fn log_chain(
    rec: &RecordingStream,
    entity: &str,
    diagnosis: &Diagnosis,
    origins_m: &[[f64; 3]],
    which: &[usize],
    colour: [u8; 3],
    labelled: bool,
) -> Result<(), rerun::RecordingStreamError> {
    let mut places: Vec<([f64; 3], String)> = Vec::new();
    for &i in which {
        let (Some(origin), Some(frame)) = (origins_m.get(i), diagnosis.path.get(i)) else {
            continue;
        };
        match places.last_mut() {
            Some((at, names)) if distance(*at, *origin) < 0.01 => {
                names.push_str(" = ");
                names.push_str(frame.as_str());
            }
            _ => places.push((*origin, frame.as_str().to_owned())),
        }
    }
    let origins: Vec<[f32; 3]> = places.iter().map(|(o, _)| f32s(*o)).collect();
    rec.log_static(
        format!("{entity}/path"),
        &rerun::LineStrips3D::new([origins.clone()])
            .with_colors([rgb(colour)])
            .with_radii([rerun::Radius::new_ui_points(2.0)]),
    )?;
    rec.log_static(
        format!("{entity}/frames"),
        &rerun::Points3D::new(origins)
            .with_colors([rgb(colour)])
            .with_radii([rerun::Radius::new_ui_points(4.0)])
            .with_labels(places.into_iter().map(|(_, names)| names))
            .with_show_labels(labelled),
    )?;
    Ok(())
}
