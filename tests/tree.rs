//! The tree's rules: storage, insertion policy, lookups, traces, errors, summaries and
//! thread safety.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use frame_audit::check::CheckKind;
use frame_audit::tree::{
    EdgeSample, EdgeSpec, FrameTree, HopDirection, HopSamples, LookupTime, Side, TreeConfig,
    TreeError,
};
use frame_audit::{FrameId, LengthUnit, Stamp, Transform};

const MS: i64 = 1_000_000;

fn edge(parent: &str, child: &str, x_m: f64, stamp_ns: i64) -> Transform {
    Transform::builder(parent, child)
        .translation_m([x_m, 0.0, 0.0])
        .stamp(Stamp::from_nanos(stamp_ns))
        .authority("test")
        .build()
        .unwrap()
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
}

#[test]
fn the_tree_is_send_and_sync() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<FrameTree>();
}

#[test]
fn a_cycle_is_refused_on_insert_and_names_the_path() {
    let tree = FrameTree::new();
    tree.set_transform(&edge("a", "b", 1.0, 0)).unwrap();
    tree.set_transform(&edge("b", "c", 1.0, 0)).unwrap();
    let error = tree.set_transform(&edge("c", "a", 1.0, 0)).unwrap_err();
    let TreeError::Cycle { path, .. } = &error else {
        panic!("{error}");
    };
    let names: Vec<&str> = path.iter().map(|f| f.as_str()).collect();
    assert_eq!(names, ["a", "b", "c"]);
    assert!(error.to_string().contains("a -> b -> c"), "{error}");
    // The tree is unchanged and still answers.
    assert!(tree.lookup("a", "c", Stamp::ZERO).is_ok());
}

#[test]
fn a_second_parent_is_refused_and_reparent_moves_the_frame() {
    let tree = FrameTree::new();
    tree.set_transform(&edge("table", "cup", 1.0, 0)).unwrap();
    tree.set_static_transform(&edge("world", "table", 2.0, 0))
        .unwrap();
    tree.set_static_transform(&edge("world", "gripper", 5.0, 0))
        .unwrap();
    let error = tree
        .set_transform(&edge("gripper", "cup", 0.1, MS))
        .unwrap_err();
    assert!(matches!(error, TreeError::Reparent { .. }), "{error}");
    assert_eq!(tree.parent_of("cup").unwrap().unwrap().as_str(), "table");

    tree.reparent(&edge("gripper", "cup", 0.1, MS)).unwrap();
    assert_eq!(tree.parent_of("cup").unwrap().unwrap().as_str(), "gripper");
    let world_from_cup = tree.lookup("world", "cup", Stamp::from_nanos(MS)).unwrap();
    assert!(close(world_from_cup.apply_point([0.0; 3]), [5.1, 0.0, 0.0]));
    // The old history went with the old edge.
    assert!(matches!(
        tree.lookup("world", "cup", Stamp::ZERO),
        Err(TreeError::Extrapolation { .. })
    ));
    // Reparenting under its own descendant is a cycle.
    tree.set_transform(&edge("cup", "spoon", 0.0, 0)).unwrap();
    assert!(matches!(
        tree.reparent(&edge("spoon", "cup", 0.0, 0)),
        Err(TreeError::Cycle { .. })
    ));
}

#[test]
fn static_and_dynamic_and_units_belong_to_the_edge() {
    let tree = FrameTree::new();
    tree.set_static_transform(&edge("base_link", "lidar", 0.2, 0))
        .unwrap();
    assert!(matches!(
        tree.set_transform(&edge("base_link", "lidar", 0.2, MS)),
        Err(TreeError::StaticDynamicConflict {
            edge_is_static: true,
            ..
        })
    ));
    let in_mm = Transform::builder("base_link", "lidar")
        .translation([200.0, 0.0, 0.0], LengthUnit::Millimeter)
        .build()
        .unwrap();
    assert!(matches!(
        tree.set_static_transform(&in_mm),
        Err(TreeError::UnitConflict { .. })
    ));
    // A static edge holds at every time, and re-sending it replaces the value.
    let at_any = tree
        .lookup("base_link", "lidar", Stamp::from_nanos(-5))
        .unwrap();
    assert!(close(at_any.apply_point([0.0; 3]), [0.2, 0.0, 0.0]));
    tree.set_static_transform(&edge("base_link", "lidar", 0.3, 7))
        .unwrap();
    let replaced = tree
        .lookup("base_link", "lidar", LookupTime::Latest)
        .unwrap();
    assert!(close(replaced.apply_point([0.0; 3]), [0.3, 0.0, 0.0]));
    assert!(replaced.is_static());
}

#[test]
fn units_are_converted_to_metres_once_at_insert() {
    let tree = FrameTree::new();
    let mount = Transform::builder("base_link", "camera_link")
        .translation([120.0, 0.0, 300.0], LengthUnit::Millimeter)
        .build()
        .unwrap();
    tree.set_static_transform(&mount).unwrap();
    let found = tree
        .lookup("base_link", "camera_link", LookupTime::Latest)
        .unwrap();
    assert!(close(found.apply_point([0.0; 3]), [0.12, 0.0, 0.3]));
    let summary = tree.edges();
    assert_eq!(summary[0].unit, LengthUnit::Millimeter);
}

#[test]
fn bad_samples_are_refused_with_the_edge_and_the_numbers() {
    let tree = FrameTree::new();
    let handle = tree
        .edge_handle("odom", "base_link", EdgeSpec::default())
        .unwrap();
    let sample = |q: [f64; 4], t: [f64; 3]| EdgeSample {
        stamp: Stamp::from_nanos(5),
        rotation_xyzw: q,
        translation: t,
    };
    let nan = tree.insert(&handle, &sample([0.0, 0.0, 0.0, 1.0], [f64::NAN, 0.0, 0.0]));
    assert!(matches!(
        nan,
        Err(TreeError::NonFinite {
            field: "translation",
            ..
        })
    ));
    let inf = tree.insert(&handle, &sample([0.0, 0.0, f64::INFINITY, 1.0], [0.0; 3]));
    assert!(matches!(
        inf,
        Err(TreeError::NonFinite {
            field: "rotation",
            ..
        })
    ));
    let Err(TreeError::DenormalizedQuaternion { norm, .. }) =
        tree.insert(&handle, &sample([0.0, 0.0, 0.0, 1.05], [0.0; 3]))
    else {
        panic!("a quaternion of norm 1.05 must be refused");
    };
    assert!((norm - 1.05).abs() < 1e-12);
    let zero = tree.insert(&handle, &sample([0.0; 4], [0.0; 3]));
    assert!(matches!(
        zero,
        Err(TreeError::DenormalizedQuaternion { .. })
    ));
    // Nearly unit quaternions are accepted and normalised.
    tree.insert(&handle, &sample([0.0, 0.0, 0.0, 1.004], [0.0; 3]))
        .unwrap();
    let (pose, _) = tree
        .lookup_pose(
            FrameId::new("odom").unwrap(),
            FrameId::new("base_link").unwrap(),
            LookupTime::Latest,
        )
        .unwrap();
    assert_eq!(pose.rotation_xyzw, [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(tree.edges()[0].refused, 4);

    let mirrored = Transform::builder("base_link", "camera")
        .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
        .build()
        .unwrap();
    let Err(TreeError::NotRigid { finding, .. }) = tree.set_static_transform(&mirrored) else {
        panic!("a reflection must be refused");
    };
    assert_eq!(finding.check, CheckKind::Determinant);
    assert_eq!(finding.measured, -1.0);
    let selfie = tree.edge_handle("a", "/a", EdgeSpec::default());
    assert!(matches!(selfie, Err(TreeError::SelfParent { .. })));
}

#[test]
fn handles_are_checked_and_batches_report_refusals() {
    let tree = FrameTree::new();
    let other = FrameTree::new();
    let handle = tree.edge_handle("a", "b", EdgeSpec::default()).unwrap();
    let sample = |t_ns: i64| EdgeSample {
        stamp: Stamp::from_nanos(t_ns),
        rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        translation: [t_ns as f64, 0.0, 0.0],
    };
    assert!(matches!(
        other.insert(&handle, &sample(0)),
        Err(TreeError::InvalidHandle { .. })
    ));
    // An edge with a handle but no sample has no data.
    assert!(matches!(
        tree.lookup("a", "b", LookupTime::Latest),
        Err(TreeError::NoData { .. })
    ));
    let report = tree.insert_batch(&handle, &[sample(0), sample(10), sample(10), sample(20)]);
    assert_eq!(report.inserted, 3);
    assert_eq!(report.refused.len(), 1);
    let TreeError::RepeatedStamp { kept, refused, .. } = &report.refused[0] else {
        panic!("{:?}", report.refused);
    };
    assert_eq!(kept.translation_m, refused.translation_m);
    // A reparent invalidates handles to the old edge.
    tree.reparent(&edge("c", "b", 0.0, 0)).unwrap();
    assert!(matches!(
        tree.insert(&handle, &sample(30)),
        Err(TreeError::InvalidHandle { .. })
    ));
}

#[test]
fn the_window_and_the_cap_bound_memory() {
    let tree = FrameTree::with_config(TreeConfig {
        cache_window_ns: 100 * MS,
        max_samples_per_edge: Some(5),
    });
    for k in 0..50 {
        tree.set_transform(&edge("a", "b", k as f64, k * 10 * MS))
            .unwrap();
    }
    let summary = &tree.edges()[0];
    assert_eq!(summary.buffered, 5);
    assert_eq!(summary.oldest, Some(Stamp::from_nanos(450 * MS)));
    assert_eq!(summary.first, Some(Stamp::ZERO));
    assert_eq!(summary.inserted, 50);
    let old = tree.set_transform(&edge("a", "b", 0.0, 300 * MS));
    assert!(
        matches!(old, Err(TreeError::OutsideWindow { .. })),
        "{old:?}"
    );
}

#[test]
fn errors_say_what_to_fix() {
    let tree = FrameTree::new();
    tree.set_transform(&edge("odom", "base_link", 0.0, 1000 * MS))
        .unwrap();
    tree.set_transform(&edge("odom", "base_link", 1.0, 2000 * MS))
        .unwrap();
    tree.set_transform(&edge("map", "landmark", 1.0, 0))
        .unwrap();

    let unknown = tree
        .lookup("odom", "base_lnk", LookupTime::Latest)
        .unwrap_err();
    let TreeError::UnknownFrame { suggestions, .. } = &unknown else {
        panic!("{unknown}");
    };
    assert_eq!(suggestions, &["base_link"]);
    assert!(unknown.to_string().contains("Did you mean base_link?"));

    let no_path = tree
        .lookup("landmark", "base_link", LookupTime::Latest)
        .unwrap_err();
    let text = no_path.to_string();
    assert!(matches!(no_path, TreeError::NoPath { .. }));
    assert!(
        text.contains("rooted at \"map\"") && text.contains("rooted at \"odom\""),
        "{text}"
    );

    let past = tree
        .lookup("odom", "base_link", Stamp::from_nanos(500 * MS))
        .unwrap_err();
    let TreeError::Extrapolation {
        parent,
        child,
        side,
        requested,
        oldest,
        newest,
    } = past
    else {
        panic!("{past}");
    };
    assert_eq!(
        (parent.as_str(), child.as_str(), side),
        ("odom", "base_link", Side::Past)
    );
    assert_eq!(requested, Stamp::from_nanos(500 * MS));
    assert_eq!(
        (oldest, newest),
        (Stamp::from_nanos(1000 * MS), Stamp::from_nanos(2000 * MS))
    );
    let future = tree
        .lookup("base_link", "odom", Stamp::from_nanos(2500 * MS))
        .unwrap_err();
    assert!(
        future
            .to_string()
            .contains("into the future on edge odom -> base_link")
    );
}

#[test]
fn interpolation_exact_stamps_and_the_latest_common_time() {
    let tree = FrameTree::new();
    let yaw = |parent: &str, child: &str, yaw: f64, x: f64, t_ns: i64| {
        Transform::builder(parent, child)
            .rpy(0.0, 0.0, yaw)
            .translation_m([x, 0.0, 0.0])
            .stamp(Stamp::from_nanos(t_ns))
            .build()
            .unwrap()
    };
    tree.set_transform(&yaw("a", "b", 0.0, 0.0, 0)).unwrap();
    tree.set_transform(&yaw("a", "b", 1.0, 2.0, 100 * MS))
        .unwrap();
    tree.set_transform(&yaw("b", "c", 0.0, 1.0, 10 * MS))
        .unwrap();
    tree.set_transform(&yaw("b", "c", 0.0, 1.0, 60 * MS))
        .unwrap();
    let quarter = tree.lookup("a", "b", Stamp::from_nanos(25 * MS)).unwrap();
    assert!((quarter.rpy().unwrap()[2] - 0.25).abs() < 1e-12);
    assert!(close(quarter.apply_point([0.0; 3]), [0.5, 0.0, 0.0]));
    let exact = tree.lookup("a", "b", Stamp::from_nanos(100 * MS)).unwrap();
    assert!((exact.rpy().unwrap()[2] - 1.0).abs() < 1e-15);
    // The earliest newest stamp on the path: b -> c ends at 60 ms.
    assert_eq!(
        tree.latest_common_time("a", "c").unwrap(),
        Stamp::from_nanos(60 * MS)
    );
    let latest = tree.lookup("a", "c", LookupTime::Latest).unwrap();
    assert_eq!(latest.stamp(), Stamp::from_nanos(60 * MS));
    let itself = tree.lookup("c", "c", LookupTime::Latest).unwrap();
    assert!(itself.is_rigid() && close(itself.apply_point([1.0, 2.0, 3.0]), [1.0, 2.0, 3.0]));
}

#[test]
fn the_walk_stops_at_the_lowest_common_ancestor() {
    let tree = FrameTree::new();
    // The edge above the common ancestor has no data: a lookup that composed it would fail.
    tree.edge_handle("world", "base", EdgeSpec::default())
        .unwrap();
    tree.set_transform(&edge("base", "left", 1.0, 0)).unwrap();
    tree.set_transform(&edge("base", "right", -1.0, 0)).unwrap();
    let trace = tree.lookup_traced("left", "right", Stamp::ZERO).unwrap();
    assert_eq!(trace.hops.len(), 2);
    assert!(close(
        trace.transform.apply_point([0.0; 3]),
        [-2.0, 0.0, 0.0]
    ));
    assert_eq!(
        tree.chain("left", "right")
            .unwrap()
            .iter()
            .map(|f| f.as_str())
            .collect::<Vec<_>>(),
        ["right", "base", "left"]
    );
    assert!(tree.lookup("world", "left", Stamp::ZERO).is_err());
}

#[test]
fn a_traced_lookup_names_every_hop() {
    let tree = FrameTree::new();
    tree.set_transform(&edge("map", "odom", 1.0, 0)).unwrap();
    tree.set_transform(&edge("map", "odom", 3.0, 100 * MS))
        .unwrap();
    tree.set_static_transform(
        &Transform::builder("odom", "camera")
            .translation([50.0, 0.0, 0.0], LengthUnit::Centimeter)
            .authority("urdf")
            .build()
            .unwrap(),
    )
    .unwrap();
    let at = Stamp::from_nanos(25 * MS);
    let trace = tree.lookup_traced("camera", "map", at).unwrap();
    let plain = tree.lookup("camera", "map", at).unwrap();
    assert_eq!(trace.transform, plain);
    assert_eq!(trace.hops.len(), 2);
    let first = &trace.hops[0];
    assert_eq!(
        (first.parent.as_str(), first.child.as_str()),
        ("map", "odom")
    );
    assert_eq!(first.direction, HopDirection::Down);
    let HopSamples::Between {
        earlier,
        later,
        factor,
        ..
    } = first.samples
    else {
        panic!("{:?}", first.samples);
    };
    assert_eq!((earlier, later), (Stamp::ZERO, Stamp::from_nanos(100 * MS)));
    assert!((factor - 0.25).abs() < 1e-15);
    assert_eq!(first.authority.as_deref(), Some("test"));
    let second = &trace.hops[1];
    assert_eq!(second.unit, LengthUnit::Centimeter);
    assert!(matches!(second.samples, HopSamples::Static { .. }));
    // The hops, composed, are the answer.
    let composed = frame_audit::check::compose_chain(&trace.chain()).unwrap();
    assert!((composed.to_matrix4() - plain.to_matrix4()).norm() < 1e-12);
    assert_eq!(composed.into_frame().as_str(), "camera");
}

/// Every plain lookup (the pose-only walk, with the reporting walk for errors) answers
/// exactly as the traced lookup, to the bit and error for error: in a tree with branches on
/// both sides of the common ancestor, a static edge, jittered and uneven stamps, at times
/// inside, at and outside the edges' ranges, with and without an edge's data.
#[test]
fn plain_and_traced_lookups_answer_alike() {
    let tree = FrameTree::new();
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    // Frame k hangs below a random earlier frame: a tree of 40 frames, 39 edges.
    let names: Vec<String> = (0..40).map(|k| format!("f{k}")).collect();
    for k in 1..names.len() {
        let parent = &names[(next() % k as u64) as usize];
        if k == 7 {
            let t = Transform::builder(parent.as_str(), names[k].as_str())
                .translation_m([0.1, 0.2, 0.3])
                .static_edge()
                .build()
                .unwrap();
            tree.set_static_transform(&t).unwrap();
            continue;
        }
        let samples = if k == 11 { 1 } else { 50 };
        let mut stamp = 1_000 * MS + (next() % 10) as i64 * MS;
        for j in 0..samples {
            let angle = 0.01 * (j as f64 + k as f64);
            let t = Transform::builder(parent.as_str(), names[k].as_str())
                .quat_xyzw([0.0, (angle / 2.0).sin(), 0.0, (angle / 2.0).cos()])
                .translation_m([k as f64, j as f64 * 0.01, -0.5])
                .stamp(Stamp::from_nanos(stamp))
                .build()
                .unwrap();
            tree.set_transform(&t).unwrap();
            // Mostly 10 ms, sometimes jittered, once in a while a long gap.
            stamp += match next() % 10 {
                0 => 37 * MS,
                1 => 10 * MS + (next() % 1000) as i64,
                _ => 10 * MS,
            };
        }
    }
    let mut compared = (0, 0);
    for _ in 0..4000 {
        let target = names[(next() % 40) as usize].as_str();
        let source = names[(next() % 40) as usize].as_str();
        let at = match next() % 8 {
            0 => LookupTime::Latest,
            1 => LookupTime::At(Stamp::from_nanos(900 * MS)),
            _ => LookupTime::At(Stamp::from_nanos(
                1_000 * MS + (next() % (700 * MS as u64)) as i64,
            )),
        };
        let plain = tree.lookup(target, source, at);
        let traced = tree.lookup_traced(target, source, at).map(|t| t.transform);
        assert_eq!(plain, traced, "{target} <- {source} at {at:?}");
        let pose = tree.lookup_pose(
            FrameId::new(target).unwrap(),
            FrameId::new(source).unwrap(),
            at,
        );
        assert_eq!(pose.is_ok(), plain.is_ok());
        if plain.is_ok() {
            compared.0 += 1
        } else {
            compared.1 += 1
        }
    }
    assert!(compared.0 > 500 && compared.1 > 500, "{compared:?}");
}

#[test]
fn time_travel_goes_through_the_fixed_frame() {
    let tree = FrameTree::new();
    // The robot drives 1 m/s along x in odom; the camera sits 0.5 m ahead of it.
    for k in 0..=10 {
        tree.set_transform(&edge("odom", "base_link", k as f64 * 0.1, k * 100 * MS))
            .unwrap();
    }
    tree.set_static_transform(&edge("base_link", "camera", 0.5, 0))
        .unwrap();
    // Where is a point seen by the camera at 0.2 s, relative to the robot at 0.7 s?
    let then_to_now = tree
        .lookup_at_times(
            "base_link",
            Stamp::from_nanos(700 * MS),
            "camera",
            Stamp::from_nanos(200 * MS),
            "odom",
        )
        .unwrap();
    assert!(close(then_to_now.apply_point([0.0; 3]), [0.0, 0.0, 0.0]));
    assert_eq!(then_to_now.stamp(), Stamp::from_nanos(700 * MS));
}

#[test]
fn a_waiting_lookup_sees_data_inserted_by_another_thread() {
    let tree = Arc::new(FrameTree::new());
    tree.set_transform(&edge("odom", "base_link", 0.0, 0))
        .unwrap();
    let writer = {
        let tree = Arc::clone(&tree);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(50));
            tree.set_transform(&edge("odom", "base_link", 1.0, 100 * MS))
                .unwrap();
        })
    };
    let found = tree
        .lookup_wait(
            "odom",
            "base_link",
            Stamp::from_nanos(50 * MS),
            Duration::from_secs(10),
        )
        .unwrap();
    assert!(close(found.apply_point([0.0; 3]), [0.5, 0.0, 0.0]));
    writer.join().unwrap();
    // Data that will never come times out; the past fails at once.
    let timeout = tree.lookup_wait(
        "odom",
        "base_link",
        Stamp::from_nanos(1000 * MS),
        Duration::from_millis(20),
    );
    assert!(
        matches!(timeout, Err(TreeError::Timeout { .. })),
        "{timeout:?}"
    );
    let past = tree.lookup_wait(
        "odom",
        "base_link",
        Stamp::from_nanos(-1),
        Duration::from_secs(60),
    );
    assert!(matches!(
        past,
        Err(TreeError::Extrapolation {
            side: Side::Past,
            ..
        })
    ));
    assert!(tree.can_transform("odom", "base_link", Stamp::from_nanos(50 * MS)));
    assert!(!tree.can_transform("odom", "nowhere", LookupTime::Latest));
}

#[test]
fn summaries_show_provenance() {
    let tree = FrameTree::new();
    for k in 0..=10 {
        tree.set_transform(&edge("odom", "base_link", 0.0, k * 10 * MS))
            .unwrap();
    }
    tree.set_static_transform(
        &Transform::builder("base_link", "camera_link")
            .translation([120.0, 0.0, 0.0], LengthUnit::Millimeter)
            .authority("robot.urdf")
            .build()
            .unwrap(),
    )
    .unwrap();
    let yaml = tree.summary_yaml();
    for line in [
        "base_link:",
        "  parent: 'odom'",
        "  authority: 'test'",
        "  rate: 110.000",
        "  most_recent_transform: 0.100",
        "  buffer_length: 0.100",
        "camera_link:",
        "  authority: 'robot.urdf'",
        "  unit: mm",
        "  static: true",
    ] {
        assert!(
            yaml.lines().any(|l| l == line),
            "missing {line:?} in\n{yaml}"
        );
    }
    let text = tree.text_tree();
    assert!(
        text.starts_with("odom\n└── base_link [m, 110.0 Hz, test]\n"),
        "{text}"
    );
    assert!(
        text.contains("    └── camera_link [mm, static, robot.urdf]"),
        "{text}"
    );
    let dot = tree.to_dot();
    assert!(dot.contains("\"odom\" -> \"base_link\""), "{dot}");
    assert!(dot.contains("robot.urdf"), "{dot}");
    assert_eq!(tree.frames().len(), 3);
}

/// Writers insert, in order, samples whose values are exact functions of their stamps:
/// edge i has translation x = (i + 1) * k m and yaw = 0.01 * k rad at k * 10 ms. Linear
/// interpolation and slerp about a fixed axis keep those functions exact between samples,
/// so any consistent snapshot answers a lookup at time t with one value: the function at t.
/// Readers check every answer against it while the writers run.
#[test]
fn concurrent_writers_and_readers_see_consistent_snapshots() {
    const EDGES: usize = 4;
    const SAMPLES: i64 = 20_000;
    let tree = Arc::new(FrameTree::new());
    let frames: Vec<String> = (0..=EDGES).map(|i| format!("f{i}")).collect();
    let value_at = |edge: usize, t_ns: f64| {
        let k = t_ns / (10.0 * MS as f64);
        ((edge + 1) as f64 * k, 0.01 * k)
    };
    let handles: Vec<_> = (0..EDGES)
        .map(|i| {
            tree.edge_handle(
                frames[i].as_str(),
                frames[i + 1].as_str(),
                EdgeSpec::default(),
            )
            .unwrap()
        })
        .collect();
    let done = Arc::new(AtomicBool::new(false));
    let checked = Arc::new(AtomicUsize::new(0));
    let writers: Vec<_> = handles
        .into_iter()
        .enumerate()
        .map(|(i, handle)| {
            let (tree, checked) = (Arc::clone(&tree), Arc::clone(&checked));
            std::thread::spawn(move || {
                for k in 0..SAMPLES {
                    if k == SAMPLES - 1 {
                        // On a loaded machine the writers can finish before a reader is
                        // scheduled: hold the last sample back until readers have checked
                        // answers while writing was still under way (or give up after 10 s,
                        // and the assertion below reports it).
                        let deadline = std::time::Instant::now() + Duration::from_secs(10);
                        while checked.load(Ordering::Relaxed) == 0
                            && std::time::Instant::now() < deadline
                        {
                            std::thread::yield_now();
                        }
                    }
                    let t_ns = k * 10 * MS;
                    let (x, yaw) = value_at(i, t_ns as f64);
                    let sample = EdgeSample {
                        stamp: Stamp::from_nanos(t_ns),
                        rotation_xyzw: [0.0, 0.0, (yaw / 2.0).sin(), (yaw / 2.0).cos()],
                        translation: [x, 0.0, 0.0],
                    };
                    tree.insert(&handle, &sample).unwrap();
                }
            })
        })
        .collect();
    let readers: Vec<_> = (0..3)
        .map(|r| {
            let (tree, done, checked, frames) = (
                Arc::clone(&tree),
                Arc::clone(&done),
                Arc::clone(&checked),
                frames.clone(),
            );
            std::thread::spawn(move || {
                let mut seed = 0x9e37_79b9_7f4a_7c15u64 ^ r;
                let mut next = move || {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    seed
                };
                while !done.load(Ordering::Acquire) {
                    let t_ns = (next() % (SAMPLES as u64 * 10 * MS as u64)) as i64;
                    let at = if next() % 4 == 0 {
                        LookupTime::Latest
                    } else {
                        LookupTime::At(Stamp::from_nanos(t_ns))
                    };
                    match tree.lookup(frames[0].as_str(), frames[EDGES].as_str(), at) {
                        Ok(found) => {
                            // Compose the expected functions at the answer's own time.
                            let t = found.stamp().nanos() as f64;
                            let mut yaw_total = 0.0;
                            let mut point = [0.0f64; 3];
                            for edge in (0..EDGES).rev() {
                                let (x, yaw) = value_at(edge, t);
                                let (s, c) = yaw.sin_cos();
                                point = [
                                    c * point[0] - s * point[1] + x,
                                    s * point[0] + c * point[1],
                                    0.0,
                                ];
                                yaw_total += yaw;
                            }
                            let got = found.apply_point([0.0; 3]);
                            assert!(
                                (0..3).all(|i| (got[i] - point[i]).abs() < 1e-6),
                                "inconsistent answer at {t}: {got:?} vs {point:?}"
                            );
                            let got_yaw = found.rpy().unwrap()[2];
                            let wrapped = (yaw_total + std::f64::consts::PI)
                                .rem_euclid(2.0 * std::f64::consts::PI)
                                - std::f64::consts::PI;
                            assert!((got_yaw - wrapped).abs() < 1e-9, "{got_yaw} vs {wrapped}");
                            checked.fetch_add(1, Ordering::Relaxed);
                        }
                        // Not yet written, or already pruned from the 10 s window.
                        Err(TreeError::Extrapolation { .. }) | Err(TreeError::NoData { .. }) => {}
                        Err(other) => panic!("unexpected error {other}"),
                    }
                }
            })
        })
        .collect();
    for w in writers {
        w.join().unwrap();
    }
    let checked_while_writing = checked.load(Ordering::Relaxed);
    done.store(true, Ordering::Release);
    for r in readers {
        r.join().unwrap();
    }
    assert!(
        checked_while_writing > 0,
        "lookups proceeded while writers inserted"
    );
    assert_eq!(
        tree.edges().iter().map(|e| e.buffered).sum::<usize>(),
        EDGES * 1001
    );
}
