//! The diagnosis's contract: the JSON shape, typed errors for bad input, the reading
//! where the stored chain is right and the program was not, and several points.

use frame_audit::diagnose::{
    self, DiagnoseError, KnownPoint, Mistake, Options, Provenance, Query, StoredChain,
};
use frame_audit::tree::{FrameTree, TreeError};
use frame_audit::{Direction, Stamp, Transform};

fn mount() -> frame_audit::TransformBuilder {
    Transform::builder("base_link", "camera_link")
        .rpy(0.05, 0.3, 0.4)
        .translation_m([0.12, 0.03, 0.31])
}

/// odom -> base_link moving at 0.5 m/s for 2 s; a camera mount stored inverted.
fn robot(inverted_mount: bool) -> FrameTree {
    let tree = FrameTree::new();
    let direction = if inverted_mount {
        Direction::ChildFromParent
    } else {
        Direction::ParentFromChild
    };
    tree.set_static_transform(&mount().direction(direction).build().unwrap())
        .unwrap();
    for k in 0..=200 {
        let time_s = k as f64 * 0.01;
        tree.set_transform(
            &Transform::builder("odom", "base_link")
                .rpy(0.0, 0.0, 0.2 * time_s)
                .translation_m([0.5 * time_s, 0.1, 0.0])
                .stamp(Stamp::from_secs_f64(time_s).unwrap())
                .build()
                .unwrap(),
        )
        .unwrap();
    }
    tree
}

fn query() -> Query {
    Query::new("odom", "camera_link", Stamp::from_secs_f64(1.5).unwrap()).unwrap()
}

fn truth(p: [f64; 3]) -> [f64; 3] {
    robot(false)
        .lookup("odom", "camera_link", Stamp::from_secs_f64(1.5).unwrap())
        .unwrap()
        .apply_point(p)
}

#[test]
fn the_json_has_exactly_the_fields_of_the_issue() {
    let p = [1.2, -0.3, 0.4];
    let d = diagnose::diagnose(
        &robot(true),
        &query(),
        &[KnownPoint::new(p, truth(p))],
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap();
    let json: serde_json::Value = serde_json::to_value(&d).unwrap();
    let top = json.as_object().unwrap();
    assert_eq!(top.keys().collect::<Vec<_>>(), ["explained", "hypotheses"]);
    assert_eq!(top["explained"], true);
    let first = top["hypotheses"][0].as_object().unwrap();
    let mut keys: Vec<_> = first.keys().cloned().collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "child",
            "confidence",
            "mistake",
            "parameters",
            "parent",
            "residual_after_m",
            "residual_before_m",
        ]
    );
    assert_eq!(first["parent"], "base_link");
    assert_eq!(first["child"], "camera_link");
    assert_eq!(first["mistake"], "inverted_edge");
    assert_eq!(first["parameters"]["stored_chain"], "has_mistake");
    assert!(first["residual_after_m"].as_f64().unwrap() < 1e-9);
    assert!(first["residual_before_m"].as_f64().unwrap() > 0.1);
    let text = d.to_string();
    assert!(
        text.contains("base_link -> camera_link: inverted_edge"),
        "{text}"
    );
}

#[test]
fn a_stale_sample_read_by_the_program_is_found_from_the_observed_point() {
    // The stored tree is right; the program read odometry 0.4 s old.
    let tree = robot(false);
    let p = [1.2, -0.3, 0.4];
    let stale = Stamp::from_secs_f64(1.1).unwrap();
    let odom_from_base_stale = tree.lookup("odom", "base_link", stale).unwrap();
    let base_from_camera = tree
        .lookup("base_link", "camera_link", Stamp::ZERO)
        .unwrap();
    let observed = odom_from_base_stale.apply_point(base_from_camera.apply_point(p));
    let d = diagnose::diagnose(
        &tree,
        &query(),
        &[KnownPoint::new(p, truth(p)).observed(observed)],
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap();
    let best = d.best().unwrap_or_else(|| panic!("{d}"));
    assert_eq!(best.mistake, Mistake::StaleTimestamp);
    assert_eq!(best.parameters.stored_chain, StoredChain::Correct);
    assert_eq!(best.parameters.stamp_used_ns, Some(stale.nanos()));
    assert_eq!(best.parameters.stale_by_ns, Some(400_000_000));
    assert!(best.residual_after_m < 1e-9, "{d}");
}

#[test]
fn query_time_past_the_data_names_the_newest_sample() {
    // Odometry stops at 2 s; the program asks at 2.4 s and gets the 2 s pose.
    let tree = robot(false);
    let p = [1.2, -0.3, 0.4];
    let late = Stamp::from_secs_f64(2.4).unwrap();
    // Where the camera point really is at 2.4 s: the motion continued.
    let odom_from_base = Transform::builder("odom", "base_link")
        .rpy(0.0, 0.0, 0.2 * 2.4)
        .translation_m([0.5 * 2.4, 0.1, 0.0])
        .build()
        .unwrap();
    let expected = odom_from_base.apply_point(mount().build().unwrap().apply_point(p));
    let q = Query::new("odom", "camera_link", late).unwrap();
    let d = diagnose::diagnose(
        &tree,
        &q,
        &[KnownPoint::new(p, expected)],
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap();
    let best = d.best().unwrap_or_else(|| panic!("{d}"));
    assert_eq!(
        (best.parent.as_str(), best.mistake),
        ("odom", Mistake::StaleTimestamp)
    );
    assert_eq!(best.parameters.extrapolated, Some(true));
    assert_eq!(
        best.parameters.stamp_used_ns,
        Some(Stamp::from_secs_f64(2.0).unwrap().nanos())
    );
    assert_eq!(d.past_data.len(), 1);
    assert!(d.to_string().contains("no data after 2.000000000s"), "{d}");
}

#[test]
fn more_points_sharpen_a_noisy_answer() {
    let tree = robot(true);
    let sources = [[1.2, -0.3, 0.4], [0.2, 0.8, 1.5], [-0.5, 0.1, 2.5]];
    let noise = [
        [0.003, -0.004, 0.002],
        [-0.002, 0.003, 0.004],
        [0.004, 0.001, -0.003],
    ];
    let points: Vec<KnownPoint> = sources
        .iter()
        .zip(noise)
        .map(|(&p, n)| {
            let e = truth(p);
            KnownPoint::new(p, [e[0] + n[0], e[1] + n[1], e[2] + n[2]])
        })
        .collect();
    let run = |points: &[KnownPoint]| {
        diagnose::diagnose(
            &tree,
            &query(),
            points,
            &Provenance::new(),
            &Options::default(),
        )
        .unwrap()
    };
    let one = run(&points[..1]);
    let three = run(&points);
    for d in [&one, &three] {
        assert_eq!(
            d.best().map(|h| h.mistake),
            Some(Mistake::InvertedEdge),
            "{d}"
        );
    }
    // The runner-up is pushed further away when more points constrain it.
    let runner_up = |d: &diagnose::Diagnosis| d.hypotheses[1].residual_after_m;
    assert!(
        runner_up(&three) >= runner_up(&one) * 0.99,
        "{one}\n{three}"
    );
    assert!(three.hypotheses[0].confidence >= one.hypotheses[0].confidence - 1e-9);
}

#[test]
fn bad_input_is_a_typed_error() {
    let tree = robot(false);
    let opts = Options::default();
    let none = Provenance::new();
    let p = KnownPoint::new([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    assert_eq!(
        diagnose::diagnose(&tree, &query(), &[], &none, &opts),
        Err(DiagnoseError::NoPoints)
    );
    let nan = KnownPoint::new([f64::NAN, 0.0, 0.0], [0.0; 3]);
    assert!(matches!(
        diagnose::diagnose(&tree, &query(), &[nan], &none, &opts),
        Err(DiagnoseError::NonFinitePoint {
            index: 0,
            field: "source",
            ..
        })
    ));
    let inf = p.observed([0.0, f64::INFINITY, 0.0]);
    assert!(matches!(
        diagnose::diagnose(&tree, &query(), &[p, inf], &none, &opts),
        Err(DiagnoseError::NonFinitePoint {
            index: 1,
            field: "observed",
            ..
        })
    ));
    let bad = Options {
        tolerance_m: -1.0,
        ..Options::default()
    };
    assert!(matches!(
        diagnose::diagnose(&tree, &query(), &[p], &none, &bad),
        Err(DiagnoseError::BadTolerance { .. })
    ));
    let unknown = Query::new("odom", "camera_lnk", Stamp::ZERO).unwrap();
    let error = diagnose::diagnose(&tree, &unknown, &[p], &none, &opts).unwrap_err();
    assert!(
        matches!(error, DiagnoseError::Tree(TreeError::UnknownFrame { .. })),
        "{error:?}"
    );
    assert!(error.to_string().contains("camera_lnk"), "{error}");
}

#[test]
fn a_point_nothing_explains_is_declined() {
    // The point is 3 m off in a direction no single mistake on this chain produces.
    let tree = robot(false);
    let p = [1.2, -0.3, 0.4];
    let e = truth(p);
    let d = diagnose::diagnose(
        &tree,
        &query(),
        &[KnownPoint::new(p, [e[0], e[1], e[2] + 3.0])],
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap();
    assert!(!d.explained, "{d}");
    assert!(d.best().is_none());
    assert!(d.to_string().contains("not explained"), "{d}");
}
