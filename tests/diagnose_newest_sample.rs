//! The reading "the program used the edge's newest sample" for a query time past the
//! edge's data (issue 17): with the observed points given, it is scored by how exactly the
//! newest sample reproduces them, like the other readings; it wins when it reproduces them
//! to the millimetre, and a unit mistake that explains the points better still wins.

use frame_audit::diagnose::{
    self, Diagnosis, KnownPoint, Mistake, Options, Provenance, Query, StoredChain,
};
use frame_audit::tree::FrameTree;
use frame_audit::{Stamp, Transform};

const POINTS: [[f64; 3]; 2] = [[1.5, 0.2, -0.1], [0.8, -0.4, 0.3]];

fn at(s: f64) -> Stamp {
    Stamp::from_secs_f64(s).unwrap()
}

fn mount(translation_m: [f64; 3]) -> Transform {
    Transform::builder("base_link", "camera_link")
        .rpy(0.0, 0.3, 0.1)
        .translation_m(translation_m)
        .build()
        .unwrap()
}

fn odom(yaw: f64, xy: [f64; 2], stamp: Stamp) -> Transform {
    Transform::builder("odom", "base_link")
        .rpy(0.0, 0.0, yaw)
        .translation_m([xy[0], xy[1], 0.0])
        .stamp(stamp)
        .build()
        .unwrap()
}

/// The robot of `tests/data/diagnose/correct_mount.yaml`: odometry at 1 s and 2 s, then
/// nothing; the camera mount as given (in metres, or its numbers in millimetres).
fn robot(mount_m: [f64; 3]) -> FrameTree {
    let tree = FrameTree::new();
    tree.set_static_transform(&mount(mount_m)).unwrap();
    tree.set_transform(&odom(0.0, [1.0, 0.5], at(1.0))).unwrap();
    tree.set_transform(&odom(0.2, [1.5, 0.5], at(2.0))).unwrap();
    tree
}

const MOUNT_M: [f64; 3] = [0.12, 0.0, 0.31];

/// `odom_from_camera` with the given odometry and mount.
fn chain(odom: &Transform, mount: &Transform) -> impl Fn([f64; 3]) -> [f64; 3] + use<> {
    let (odom, mount) = (odom.clone(), mount.clone());
    move |p| odom.apply_point(mount.apply_point(p))
}

fn to_mm(p: [f64; 3]) -> [f64; 3] {
    p.map(|v| (v * 1000.0).round() / 1000.0)
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

fn run(tree: &FrameTree, query_s: f64, points: &[KnownPoint]) -> Diagnosis {
    let query = Query::new("odom", "camera_link", at(query_s)).unwrap();
    diagnose::diagnose(
        tree,
        &query,
        points,
        &Provenance::new(),
        &Options::default(),
    )
    .unwrap()
}

/// The newest-sample hypothesis of a diagnosis, if listed.
fn newest_reading(d: &Diagnosis) -> Option<(usize, &diagnose::Hypothesis)> {
    d.hypotheses.iter().enumerate().find(|(_, h)| {
        h.mistake == Mistake::StaleTimestamp
            && h.parameters.extrapolated == Some(true)
            && h.parameters.stored_chain == StoredChain::Correct
    })
}

#[test]
fn the_newest_sample_wins_when_it_reproduces_the_observed_points() {
    // The program asked at 2.5 s and got the 2 s odometry; the robot had slowed and turned
    // less than its last velocity says, so the extrapolation alone misses by centimetres.
    let tree = robot(MOUNT_M);
    let truth = chain(&odom(0.26, [1.70, 0.56], at(2.5)), &mount(MOUNT_M));
    let used = chain(&odom(0.2, [1.5, 0.5], at(2.0)), &mount(MOUNT_M));
    let extrapolated = chain(&odom(0.3, [1.75, 0.5], at(2.5)), &mount(MOUNT_M));
    for count in [1, 2] {
        let points: Vec<KnownPoint> = POINTS[..count]
            .iter()
            .map(|&p| KnownPoint::new(p, truth(p)).observed(to_mm(used(p))))
            .collect();
        // The case the extrapolation alone could not explain: it misses by more than the
        // 2 cm tolerance.
        assert!(
            POINTS[..count]
                .iter()
                .any(|&p| distance(extrapolated(p), truth(p)) > 0.02)
        );
        let d = run(&tree, 2.5, &points);
        assert!(d.explained, "{d}");
        let best = &d.hypotheses[0];
        assert_eq!(
            (best.parent.as_str(), best.child.as_str(), best.mistake),
            ("odom", "base_link", Mistake::StaleTimestamp),
            "{d}"
        );
        assert_eq!(best.parameters.stored_chain, StoredChain::Correct, "{d}");
        assert_eq!(best.parameters.extrapolated, Some(true));
        assert_eq!(best.parameters.stamp_used_ns, Some(at(2.0).nanos()));
        assert_eq!(best.parameters.stamp_right_ns, Some(at(2.5).nanos()));
        // Scored by how exactly the newest sample reproduces the observed points: the
        // millimetre rounding is all that is left.
        assert!(best.residual_after_m < 1e-3, "{d}");
        for (k, &p) in POINTS[..count].iter().enumerate() {
            assert!(distance(best.predicted_m()[k], used(p)) < 1e-9);
            assert!(distance(best.corrected_m[k], extrapolated(p)) < 1e-9);
        }
        assert!(
            d.to_string().contains("the program used its newest sample"),
            "{d}"
        );
    }
}

#[test]
fn the_newest_sample_does_not_explain_a_miss_far_beyond_the_motion() {
    // The same observed points, but the expected ones a metre further: odometry that
    // moved the points about 0.3 m in the half second cannot account for that.
    let tree = robot(MOUNT_M);
    let truth = chain(&odom(0.26, [1.70, 0.56], at(2.5)), &mount(MOUNT_M));
    let used = chain(&odom(0.2, [1.5, 0.5], at(2.0)), &mount(MOUNT_M));
    let points: Vec<KnownPoint> = POINTS
        .iter()
        .map(|&p| {
            let mut expected = truth(p);
            expected[0] += 1.0;
            KnownPoint::new(p, expected).observed(to_mm(used(p)))
        })
        .collect();
    let d = run(&tree, 2.5, &points);
    if let Some((_, h)) = newest_reading(&d) {
        assert!(h.residual_after_m > 0.3, "{d}");
    }
    assert!(
        !d.explained || d.hypotheses[0].mistake != Mistake::StaleTimestamp,
        "{d}"
    );
}

#[test]
fn a_unit_mistake_that_explains_the_points_better_wins() {
    // The mount was typed in millimetres and declared as metres; the program used the
    // stored tree 20 ms past the odometry, so it also used the newest sample.
    let mount_mm = MOUNT_M.map(|v| v * 1000.0);
    let tree = robot(mount_mm);
    let truth = chain(&odom(0.204, [1.505, 0.5], at(2.02)), &mount(MOUNT_M));
    let used = chain(&odom(0.2, [1.5, 0.5], at(2.0)), &mount(mount_mm));
    let points: Vec<KnownPoint> = POINTS
        .iter()
        .map(|&p| KnownPoint::new(p, truth(p)).observed(to_mm(used(p))))
        .collect();
    let d = run(&tree, 2.02, &points);
    assert!(d.explained, "{d}");
    let best = &d.hypotheses[0];
    assert_eq!(
        (best.parent.as_str(), best.child.as_str(), best.mistake),
        ("base_link", "camera_link", Mistake::TranslationMmAsM),
        "{d}"
    );
    assert_eq!(best.parameters.stored_chain, StoredChain::HasMistake);
    if let Some((rank, h)) = newest_reading(&d) {
        assert!(
            rank > 0 && h.residual_after_m > best.residual_after_m,
            "{d}"
        );
    }
}

#[test]
fn a_unit_mistake_the_program_made_past_the_data_wins() {
    // The stored mount is right; the program read its metres as millimetres-as-metres
    // (1000 times too long) and used the newest odometry 20 ms past it.
    let tree = robot(MOUNT_M);
    let truth = chain(&odom(0.204, [1.505, 0.5], at(2.02)), &mount(MOUNT_M));
    let used = chain(
        &odom(0.2, [1.5, 0.5], at(2.0)),
        &mount(MOUNT_M.map(|v| v * 1000.0)),
    );
    let points: Vec<KnownPoint> = POINTS
        .iter()
        .map(|&p| KnownPoint::new(p, truth(p)).observed(to_mm(used(p))))
        .collect();
    let d = run(&tree, 2.02, &points);
    assert!(d.explained, "{d}");
    let best = &d.hypotheses[0];
    assert_eq!(
        (
            best.parent.as_str(),
            best.mistake,
            best.parameters.stored_chain
        ),
        ("base_link", Mistake::TranslationMmAsM, StoredChain::Correct),
        "{d}"
    );
    if let Some((rank, h)) = newest_reading(&d) {
        assert!(
            rank > 0 && h.residual_after_m > best.residual_after_m,
            "{d}"
        );
    }
}

#[test]
fn without_observed_points_the_stored_chain_reading_is_unchanged() {
    // No --observed: the stored chain reproduces the failure by assumption, so the
    // newest-sample reading (which needs the observed points) is not offered; the
    // extrapolation is judged against the expected points alone.
    let tree = robot(MOUNT_M);
    let truth = chain(&odom(0.26, [1.70, 0.56], at(2.5)), &mount(MOUNT_M));
    let points: Vec<KnownPoint> = POINTS
        .iter()
        .map(|&p| KnownPoint::new(p, truth(p)))
        .collect();
    let d = run(&tree, 2.5, &points);
    assert!(newest_reading(&d).is_none(), "{d}");
    let stale = d
        .hypotheses
        .iter()
        .find(|h| h.mistake == Mistake::StaleTimestamp)
        .unwrap_or_else(|| panic!("{d}"));
    assert_eq!(stale.parameters.stored_chain, StoredChain::HasMistake);
    assert_eq!(stale.parameters.extrapolated, Some(true));
}
