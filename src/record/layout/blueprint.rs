//! The recorder's blueprint: the views that lay a recording out so the faulty hop is
//! visible without clicking.

use rerun::EntityPath;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, DataframeView, Horizontal, SelectionPanel,
    Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

use super::paths::{
    CHAIN, EDGE_AGE, EDGE_DETERMINANT, EDGE_ORTHONORMALITY, EDGE_TRANSLATION, FINDINGS, FRAMES,
    HOPS, MISS, PROBE, PROGRAM_MISS, PROGRAM_OBSERVED, PROGRAM_TARGET, REFERENCE_PROBE, RESIDUAL,
    SCENE, SUMMARY, TREE, perturb,
};
use super::timelines::TIMELINE_LOOKUP;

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
pub(super) fn blueprint_and_3d_view(has_reference: bool) -> (Blueprint, Option<EntityPath>) {
    layout_of(has_reference, false)
}

/// [`blueprint_and_3d_view`] for a perturbation test: its cloud, ellipsoid and dominant
/// edge in the 3D view, its report first among the texts.
pub(super) fn perturbation_blueprint_and_3d_view(
    has_reference: bool,
) -> (Blueprint, Option<EntityPath>) {
    layout_of(has_reference, true)
}

fn layout_of(has_reference: bool, perturbation: bool) -> (Blueprint, Option<EntityPath>) {
    let title = match (perturbation, has_reference) {
        (true, _) => {
            "the chain, orange: the dominant edge; blue: where the noise puts the point, white: its 95 % ellipsoid"
        }
        (false, true) => {
            "the chain, green where it matches the reference, red from the faulty hop on"
        }
        (false, false) => "the chain (no reference: red where a finding names the hop)",
    };
    let mut contents = vec![
        format!("+ /{TREE}/**"),
        format!("+ /{FRAMES}/**"),
        format!("+ /{CHAIN}/**"),
    ];
    if perturbation {
        // The point's label belongs to the close-up; here it would cover the frames' names.
        contents.push(format!("+ /{}/**", perturb::ROOT));
        contents.push(format!("- /{}", perturb::REPORT));
        contents.push(format!("- /{}", perturb::POINT));
    } else {
        contents.push(format!("+ /{PROBE}/**"));
    }
    contents.extend([
        format!("+ /{REFERENCE_PROBE}/**"),
        format!("+ /{MISS}/**"),
        format!("+ /{PROGRAM_TARGET}"),
        format!("+ /{PROGRAM_OBSERVED}"),
        format!("+ /{PROGRAM_MISS}"),
    ]);
    let spatial: ContainerLike = Spatial3DView::new(title)
        .with_origin(format!("/{SCENE}"))
        .with_contents(contents)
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
    // The hop table is one click behind the latest lookup's summary (and both behind a
    // perturbation's report).
    let lookup_tabs: ContainerLike = if perturbation {
        let report = TextDocumentView::new("the perturbation test")
            .with_origin(format!("/{}", perturb::REPORT));
        Tabs::new([report.into(), summary, hops.into()]).into()
    } else {
        Tabs::new([summary, hops.into()]).into()
    };
    let (bottom_left, right_plots) = if perturbation {
        // The cloud is millimetres wide in a scene of metres: a second view holds only the
        // point, the cloud and the ellipsoid, so its default eye frames them.
        let closeup: ContainerLike = Spatial3DView::new(
            "up close: the point, its noisy samples (blue), their 95 % ellipsoid",
        )
        .with_origin(format!("/{SCENE}"))
        .with_contents([
            format!("+ /{}", perturb::CLOUD),
            format!("+ /{}", perturb::ELLIPSOID),
            format!("+ /{}", perturb::POINT),
        ])
        .into();
        // (The perturbed tree is the file's own values: no reference, no residual plot.)
        let plots = Vertical::new([Horizontal::new([translation, age]).into(), rotation]);
        (vec![closeup, lookup_tabs], plots)
    } else if has_reference {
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
