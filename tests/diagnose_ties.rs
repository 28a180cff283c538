//! Ties in the diagnosis: two hypotheses that explain the points exactly as well both say
//! "tie with #n" and have confidence 0 (not 0 for the first and 1 for the runner-up), the
//! one on an edge whose own checks fail ranks first, and unit factors print as people
//! write them.

use frame_audit::Stamp;
use frame_audit::Transform;
use frame_audit::diagnose::{self, KnownPoint, Mistake, Options, Provenance, Query};
use frame_audit::tree::FrameTree;

/// `odom -> base_link` 224.775 m along x (odom is a world frame: no unit check applies),
/// and a camera mount written in millimetres but declared in metres (450 m for 0.45 m).
/// With the point at the camera's origin, undoing the mount's unit and inverting the
/// odometry edge both move it onto 225.225 m: `-224.775 + 450 = 224.775 + 0.45`.
fn tied_robot() -> FrameTree {
    let tree = FrameTree::new();
    tree.set_static_transform(
        &Transform::builder("odom", "base_link")
            .translation_m([224.775, 0.0, 0.0])
            .build()
            .unwrap(),
    )
    .unwrap();
    tree.set_static_transform(
        &Transform::builder("base_link", "camera_link")
            .translation_m([450.0, 0.0, 0.0])
            .build()
            .unwrap(),
    )
    .unwrap();
    tree
}

fn diagnose_tied() -> diagnose::Diagnosis {
    let point = KnownPoint::new([0.0; 3], [224.775 + 0.45, 0.0, 0.0]);
    let query = Query::new("odom", "camera_link", Stamp::ZERO).unwrap();
    diagnose::diagnose(
        &tied_robot(),
        &query,
        &[point],
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap()
}

#[test]
fn a_tie_says_so_and_gives_every_tied_hypothesis_confidence_zero() {
    let d = diagnose_tied();
    assert!(d.explained, "{d}");
    let mount = d
        .hypotheses
        .iter()
        .position(|h| h.child.as_str() == "camera_link" && h.mistake == Mistake::TranslationMmAsM)
        .unwrap_or_else(|| panic!("the mount's unit is a hypothesis: {d}"));
    let odometry = d
        .hypotheses
        .iter()
        .position(|h| h.child.as_str() == "base_link" && h.mistake == Mistake::InvertedEdge)
        .unwrap_or_else(|| panic!("the inverted odometry is a hypothesis: {d}"));
    for (this, other) in [(mount, odometry), (odometry, mount)] {
        let h = &d.hypotheses[this];
        assert!(h.residual_after_m < 1e-9, "{d}");
        assert_eq!(h.confidence, 0.0, "#{} in a tie: {d}", this + 1);
        assert!(
            h.tied_with.contains(&(other + 1)),
            "#{} ties with #{}: {:?}",
            this + 1,
            other + 1,
            h.tied_with
        );
    }
    // Every hypothesis that ties says so, and only those have confidence 0 among the
    // ones that fit.
    for (i, h) in d.hypotheses.iter().enumerate() {
        for &j in &h.tied_with {
            let Some(partner) = d.hypotheses.get(j - 1) else {
                continue; // cut off by `top`: its side of the tie is not reported
            };
            assert!(partner.tied_with.contains(&(i + 1)), "ties are mutual: {d}");
        }
    }
    let text = d.to_string();
    assert!(
        text.contains(&format!("tie with #{}", odometry + 1)),
        "{text}"
    );
    assert!(!text.contains("confidence 1.00"), "{text}");
    let json = serde_json::to_value(&d).unwrap();
    let tied: Vec<u64> = json["hypotheses"][mount]["tied_with"]
        .as_array()
        .unwrap_or_else(|| panic!("tied_with in the JSON: {json}"))
        .iter()
        .filter_map(|r| r.as_u64())
        .collect();
    assert!(tied.contains(&(odometry as u64 + 1)), "{json}");
}

#[test]
fn a_tie_is_broken_by_the_checks_that_fail_on_the_edge() {
    let d = diagnose_tied();
    // The catalogue's order puts inverted_edge before the unit mistakes; the 450 m mount
    // fails unit_plausibility while the odometry edge (from a world frame) passes, so the
    // mount ranks first.
    let best = &d.hypotheses[0];
    assert_eq!(
        (best.child.as_str(), best.mistake),
        ("camera_link", Mistake::TranslationMmAsM),
        "{d}"
    );
    assert_eq!(best.edge_findings, ["unit_plausibility"], "{d}");
    let odometry = d
        .hypotheses
        .iter()
        .find(|h| h.child.as_str() == "base_link" && h.mistake == Mistake::InvertedEdge)
        .unwrap();
    assert!(odometry.edge_findings.is_empty(), "{d}");
    let text = d.to_string();
    assert!(
        text.contains("ranked first as its edge's own checks fail: unit_plausibility"),
        "{text}"
    );
    assert!(
        text.contains("the edge's own checks fail: unit_plausibility"),
        "{text}"
    );
}

#[test]
fn without_a_tie_the_confidence_is_the_margin_and_no_tie_is_named() {
    // A second point off the x axis splits the two: a unit mistake scales the mount's
    // offset, an inverted edge does not touch it.
    let tree = FrameTree::new();
    tree.set_static_transform(
        &Transform::builder("base_link", "camera_link")
            .translation_m([450.0, 0.0, 300.0])
            .build()
            .unwrap(),
    )
    .unwrap();
    let query = Query::new("base_link", "camera_link", Stamp::ZERO).unwrap();
    let point = KnownPoint::new([1.0, 0.5, 0.0], [1.45, 0.5, 0.3]);
    let d = diagnose::diagnose(
        &tree,
        &query,
        &[point],
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap();
    let best = &d.hypotheses[0];
    assert_eq!(best.mistake, Mistake::TranslationMmAsM, "{d}");
    assert!(best.tied_with.is_empty(), "{d}");
    assert!(best.confidence > 0.5, "{d}");
    let json = serde_json::to_value(best).unwrap();
    assert!(json.get("tied_with").is_none(), "{json}");
    assert!(!d.to_string().contains("tie with"), "{d}");
    // Its factor, as people write it.
    assert!(
        d.to_string()
            .contains("translation 1000 times too long (mm to m)"),
        "{d}"
    );
}

#[test]
fn unit_factors_print_as_people_write_them() {
    // A lidar 0.3 m ahead, its numbers written in inches (11.811) but declared in metres.
    let inches = 0.3 / 0.0254;
    let tree = FrameTree::new();
    tree.set_static_transform(
        &Transform::builder("base_link", "lidar")
            .translation_m([inches, 0.0, 0.0])
            .build()
            .unwrap(),
    )
    .unwrap();
    let query = Query::new("base_link", "lidar", Stamp::ZERO).unwrap();
    let point = KnownPoint::new([0.0, 1.0, 0.0], [0.3, 1.0, 0.0]);
    let d = diagnose::diagnose(
        &tree,
        &query,
        &[point],
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap();
    let best = d.best().expect("explained");
    assert_eq!(best.mistake, Mistake::TranslationInchesAsM, "{d}");
    let text = d.to_string();
    assert!(
        text.contains("translation 39.37 times too long (in to m)"),
        "{text}"
    );
    assert!(!text.contains("39.370078"), "{text}");
    // The other way round: metre numbers declared as inches are too short, not "0.0254
    // times too long".
    let tree = FrameTree::new();
    tree.set_static_transform(
        &Transform::builder("base_link", "lidar")
            .translation_m([0.3 * 0.0254, 0.0, 0.0])
            .build()
            .unwrap(),
    )
    .unwrap();
    let d = diagnose::diagnose(
        &tree,
        &query,
        &[point],
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap();
    assert_eq!(
        d.best().expect("explained").mistake,
        Mistake::TranslationMAsInches,
        "{d}"
    );
    let text = d.to_string();
    assert!(
        text.contains("translation 39.37 times too short (m to in)"),
        "{text}"
    );
    // The JSON keeps the exact factor, for scripts.
    let json = serde_json::to_value(&d).unwrap();
    let scale = json["hypotheses"][0]["parameters"]["translation_scale"]
        .as_f64()
        .unwrap();
    assert_eq!(scale, 0.0254);
}

#[test]
fn a_tie_with_a_hypothesis_cut_off_by_the_limit_is_still_named() {
    let point = KnownPoint::new([0.0; 3], [224.775 + 0.45, 0.0, 0.0]);
    let query = Query::new("odom", "camera_link", Stamp::ZERO).unwrap();
    let options = Options {
        max_hypotheses: 1,
        ..Options::default()
    };
    let d = diagnose::diagnose(
        &tied_robot(),
        &query,
        &[point],
        &Provenance::new(),
        &options,
    )
    .unwrap();
    assert_eq!(d.hypotheses.len(), 1, "{d}");
    let only = &d.hypotheses[0];
    // Its partners rank past the one reported, and the tie still makes it unconfident.
    assert!(!only.tied_with.is_empty(), "{d}");
    assert!(only.tied_with.iter().all(|&rank| rank > 1), "{d}");
    assert_eq!(only.confidence, 0.0, "{d}");
    assert!(d.to_string().contains("tie with #"), "{d}");
    // With the partners unseen, the text does not claim the checks broke the tie.
    assert!(!d.findings_line().contains("ranked first"), "{d}");
}
