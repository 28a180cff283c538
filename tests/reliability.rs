//! The library under hostile input, huge trees and concurrent use (issue 12). Each
//! `defect_NN_*` test covers the defect of that number in the issue and failed on the
//! code before the fix; the property tests at the end check the rules that must hold
//! afterwards, over random input. Speed targets (building a 100k chain, reparenting 100k
//! siblings, the by-name lookup) live in `benches/tree.rs`, not here.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::sync::mpsc;
use std::thread;
use std::time::Duration;

use frame_audit::Direction;
use frame_audit::check::{self, Tolerances};
use frame_audit::tree::{
    EdgeSample, EdgeSpec, FrameTree, LookupTime, MAX_TRANSLATION_M, TEXT_TREE_DRAWN_LEVELS,
    TreeConfig, TreeError,
};
use frame_audit::{FrameError, StampError};
use frame_audit::{FrameId, LengthUnit, Stamp, Transform, TransformError};
use proptest::prelude::*;

fn static_edge(parent: &str, child: &str) -> Transform {
    Transform::builder(parent, child)
        .translation_m([1.0, 0.0, 0.0])
        .static_edge()
        .build()
        .unwrap()
}

fn dynamic_edge(parent: &str, child: &str, stamp_ns: i64) -> Transform {
    Transform::builder(parent, child)
        .translation_m([1.0, 0.0, 0.0])
        .stamp(Stamp::from_nanos(stamp_ns))
        .build()
        .unwrap()
}

/// A static chain `c0 -> c1 -> ... -> c{n}` (n edges), inserted from the root down.
fn static_chain(prefix: &str, edges: usize) -> FrameTree {
    let tree = FrameTree::new();
    for k in 0..edges {
        tree.set_static_transform(&static_edge(
            &format!("{prefix}{k}"),
            &format!("{prefix}{}", k + 1),
        ))
        .unwrap();
    }
    tree
}

// ---------------------------------------------------------------------------------------
// Defect 1: text_tree() recursed once per level; a 10,000-deep chain printed from a
// spawned thread overflowed its stack and aborted the process.
#[test]
fn defect_01_text_tree_of_a_deep_chain_prints_on_a_small_stack() {
    let tree = Arc::new(static_chain("deep", 10_000));
    let printer = {
        let tree = Arc::clone(&tree);
        // Smaller than the 2 MiB default, so the old recursion would fail sooner still.
        thread::Builder::new()
            .stack_size(256 * 1024)
            .spawn(move || tree.text_tree())
            .unwrap()
    };
    let text = printer
        .join()
        .expect("text_tree must not overflow the stack");
    assert_eq!(text.lines().count(), 10_001);
    assert!(text.lines().last().unwrap().contains("deep10000"));
}

// Defect 2: every line was indented by its depth, so the text grew with the square of the
// depth (763 MiB for 20,000 levels, an allocation abort at 30,000).
#[test]
fn defect_02_text_tree_size_is_linear_in_the_tree() {
    let tree = static_chain("lin", 20_000);
    let text = tree.text_tree();
    let longest = text.lines().map(|l| l.len()).max().unwrap();
    // 32 drawn columns of at most 6 bytes, the `[+K] ` marker, the connector, the name and
    // the edge details.
    assert!(
        longest <= TEXT_TREE_DRAWN_LEVELS * 6 + 80,
        "a line of {longest} bytes"
    );
    assert!(text.len() < 20_001 * 300, "{} bytes", text.len());
    let deepest = text.lines().last().unwrap();
    assert!(
        deepest.starts_with(&format!("[+{}] ", 19_999 - TEXT_TREE_DRAWN_LEVELS)),
        "{deepest}"
    );
}

// Defect 3: each new edge walked all its ancestors (cycle check) or its whole subtree
// (depth update), and a detach searched the parent's children: a 100k chain took 40 s and
// reparenting 100k siblings 1.3 s. The timing targets are criterion benchmarks
// (`benches/tree.rs`: `build/chain_*`, `reparent/siblings_100k`); this test checks that the
// new bookkeeping (levels instead of depths, O(1) detach) gives the same answers in both
// insertion orders, and still refuses cycles.
#[test]
fn defect_03_chains_built_in_either_order_answer_alike_and_refuse_cycles() {
    const EDGES: usize = 3_000;
    let top_down = FrameTree::new();
    let bottom_up = FrameTree::new();
    for k in 0..EDGES {
        top_down
            .set_static_transform(&static_edge(&format!("t{k}"), &format!("t{}", k + 1)))
            .unwrap();
        let k = EDGES - 1 - k;
        bottom_up
            .set_static_transform(&static_edge(&format!("b{k}"), &format!("b{}", k + 1)))
            .unwrap();
    }
    for (tree, p) in [(&top_down, "t"), (&bottom_up, "b")] {
        let leaf = format!("{p}{EDGES}");
        let mid = format!("{p}{}", EDGES / 2);
        let root_from_leaf = tree
            .lookup(format!("{p}0").as_str(), leaf.as_str(), LookupTime::Latest)
            .unwrap();
        assert_eq!(root_from_leaf.apply_point([0.0; 3])[0], EDGES as f64);
        let mid_from_leaf = tree
            .lookup(mid.as_str(), leaf.as_str(), LookupTime::Latest)
            .unwrap();
        assert_eq!(mid_from_leaf.apply_point([0.0; 3])[0], (EDGES / 2) as f64);
        assert_eq!(
            tree.chain(mid.as_str(), leaf.as_str()).unwrap().len(),
            EDGES / 2 + 1
        );
        let closing = tree.set_static_transform(&static_edge(&leaf, &format!("{p}0")));
        assert!(
            matches!(closing, Err(TreeError::Cycle { ref path, .. }) if path.len() == EDGES + 1)
        );
    }
    // Moving many siblings, one by one, to another parent.
    let tree = FrameTree::new();
    for k in 0..2_000 {
        tree.set_static_transform(&static_edge("old", &format!("s{k}")))
            .unwrap();
    }
    tree.set_static_transform(&static_edge("root", "old"))
        .unwrap();
    for k in 0..2_000 {
        tree.reparent(&dynamic_edge("root", &format!("s{k}"), 1))
            .unwrap();
    }
    assert_eq!(
        tree.parent_of("s1999").unwrap(),
        Some(FrameId::new("root").unwrap())
    );
    assert!(
        tree.text_tree()
            .lines()
            .nth(1)
            .unwrap()
            .ends_with("old [m, static, unknown authority]")
    );
    // Hanging an existing subtree below a deeper node raises its levels: lookups through it
    // still meet at the right ancestor.
    let tree = FrameTree::new();
    tree.set_static_transform(&static_edge("x1", "x2")).unwrap();
    tree.set_static_transform(&static_edge("x0", "x1")).unwrap();
    for k in 0..50 {
        tree.set_static_transform(&static_edge(&format!("y{k}"), &format!("y{}", k + 1)))
            .unwrap();
    }
    tree.set_static_transform(&static_edge("y50", "x0"))
        .unwrap();
    let found = tree.lookup("y25", "x2", LookupTime::Latest).unwrap();
    assert_eq!(found.apply_point([0.0; 3])[0], 28.0);
    assert_eq!(tree.chain("x1", "y3").unwrap().len(), 50 - 3 + 3);
}

// Defect 4: stamp, duration and tolerance arithmetic overflowed.
#[test]
fn defect_04_stamp_arithmetic_saturates_or_refuses() {
    assert_eq!(Stamp::from_secs_nanos(i64::MAX, 0), Stamp::MAX);
    assert_eq!(Stamp::from_secs_nanos(i64::MIN, 0), Stamp::MIN);
    assert_eq!(Stamp::checked_from_secs_nanos(i64::MAX, 0), None);
    assert_eq!(
        Stamp::checked_from_secs_nanos(3, 7),
        Some(Stamp::from_nanos(3_000_000_007))
    );
    assert!(matches!(
        Stamp::from_secs_f64(f64::NAN),
        Err(StampError::NotFinite { .. })
    ));
    assert!(matches!(
        Stamp::from_secs_f64(f64::INFINITY),
        Err(StampError::NotFinite { .. })
    ));
    assert!(matches!(
        Stamp::from_secs_f64(9.3e9),
        Err(StampError::OutOfRange { .. })
    ));
    assert_eq!(
        Stamp::from_secs_f64(-1.5).unwrap(),
        Stamp::from_nanos(-1_500_000_000)
    );

    // After a sample at i64::MIN, later stamps on the edge computed a gap that overflowed
    // (a panic under the write lock in debug builds).
    let tree = FrameTree::with_config(TreeConfig {
        cache_window_ns: i64::MAX,
        max_samples_per_edge: None,
    });
    for stamp_ns in [i64::MIN, 0, 5, i64::MAX] {
        tree.set_transform(&dynamic_edge("odom", "base", stamp_ns))
            .unwrap();
    }
    // The window (i64::MAX) keeps everything from the newest minus i64::MAX on: the sample
    // at i64::MIN is pruned once 0 arrives.
    let between = tree
        .lookup("odom", "base", Stamp::from_nanos(i64::MAX / 2))
        .unwrap();
    assert!(between.apply_point([0.0; 3]).iter().all(|v| v.is_finite()));
    assert_eq!(tree.edges()[0].buffered, 3);
    assert!(tree.edges()[0].rate_hz.is_finite());

    // A tolerance of i64::MIN and stamps at the ends of i64 must not overflow the check.
    let tolerances = Tolerances {
        clock_domain_gap_ns: i64::MIN,
        max_future_ns: i64::MIN,
        max_age_ns: i64::MIN,
        max_skew_ns: i64::MIN,
        ..Tolerances::default()
    };
    let chain = [
        dynamic_edge("a", "b", i64::MAX),
        dynamic_edge("b", "c", i64::MIN),
    ];
    let findings = check::timestamps(&chain, Stamp::MIN, &tolerances).unwrap();
    assert!(findings.iter().all(|f| f.measured.is_finite()));
    assert!(!findings.is_empty());
}

// Defect 5: a negative window or a cap of zero samples was accepted, and every insert then
// returned Ok and stored nothing.
#[test]
fn defect_05_a_configuration_that_stores_nothing_is_refused() {
    for config in [
        TreeConfig {
            cache_window_ns: -1,
            max_samples_per_edge: None,
        },
        TreeConfig {
            cache_window_ns: 10,
            max_samples_per_edge: Some(0),
        },
    ] {
        assert!(matches!(
            FrameTree::try_with_config(config.clone()),
            Err(TreeError::InvalidConfig { .. })
        ));
        let tree = FrameTree::with_config(config);
        let refused = tree.set_transform(&dynamic_edge("a", "b", 1));
        assert!(
            matches!(refused, Err(TreeError::InvalidConfig { .. })),
            "{refused:?}"
        );
        assert!(tree.edge_handle("a", "b", EdgeSpec::default()).is_err());
        assert!(tree.frames().is_empty());
    }
    let zero_window = FrameTree::try_with_config(TreeConfig {
        cache_window_ns: 0,
        max_samples_per_edge: Some(1),
    })
    .unwrap();
    zero_window
        .set_transform(&dynamic_edge("a", "b", 1))
        .unwrap();
    assert_eq!(zero_window.edges()[0].buffered, 1);
}

// Defect 6: a determinant that overflowed (1e300 * I, ChildFromParent) passed the
// singularity guard and the inverse was full of NaN; a NaN determinant passed as
// non-singular; quaternions and axes whose squared norm overflowed were called singular.
#[test]
fn defect_06_no_transform_built_or_inverted_holds_a_non_finite_number() {
    let huge = [[1e300, 0.0, 0.0], [0.0, 1e300, 0.0], [0.0, 0.0, 1e300]];
    let inverted = Transform::builder("world", "camera")
        .matrix3_row_major(huge)
        .direction(Direction::ChildFromParent)
        .build();
    assert!(
        matches!(
            inverted,
            Err(TransformError::Overflow {
                operation: "determinant",
                ..
            })
        ),
        "{inverted:?}"
    );
    let direct = Transform::builder("a", "b").matrix3_row_major(huge).build();
    assert!(
        matches!(direct, Err(TransformError::Overflow { .. })),
        "{direct:?}"
    );
    // inf - inf: a NaN determinant from finite entries.
    let nan_determinant = Transform::builder("a", "b")
        .matrix3_row_major([[1e200, 1e200, 0.0], [1e200, 1e200, 0.0], [0.0, 0.0, 1.0]])
        .build();
    assert!(matches!(
        nan_determinant,
        Err(TransformError::Overflow { .. })
    ));
    // A large but representable scale still builds and inverts to finite numbers.
    let scaled = Transform::builder("a", "b")
        .matrix3_row_major([[1e100, 0.0, 0.0], [0.0, 1e100, 0.0], [0.0, 0.0, 1e100]])
        .build()
        .unwrap();
    let inverse = scaled.inverse().unwrap();
    assert!(inverse.linear().iter().all(|v| v.is_finite()));
    // Composing finite transforms whose product overflows is refused.
    let big = Transform::builder("a", "b")
        .translation_m([1e308, 0.0, 0.0])
        .build()
        .unwrap();
    let bigger = Transform::builder("b", "c")
        .translation_m([1e308, 0.0, 0.0])
        .build()
        .unwrap();
    assert!(matches!(
        big.compose(&bigger),
        Err(TransformError::Overflow {
            operation: "composition",
            ..
        })
    ));
    // A quaternion and an axis of norm 1e200 define a rotation; their norm is reported.
    let q = Transform::builder("a", "b")
        .quat_xyzw([1e200, 0.0, 0.0, 0.0])
        .build()
        .unwrap();
    assert_eq!(q.quaternion_norm(), Some(1e200));
    let v = q.apply_vector([0.0, 1.0, 0.0]);
    assert!((v[1] + 1.0).abs() < 1e-12, "half turn about x: {v:?}");
    let axis = Transform::builder("a", "b")
        .axis_angle([0.0, 0.0, 1e200], std::f64::consts::FRAC_PI_2)
        .build()
        .unwrap();
    assert!((axis.apply_vector([1.0, 0.0, 0.0])[1] - 1.0).abs() < 1e-12);
    // Components whose norm itself does not fit in f64.
    let beyond = Transform::builder("a", "b")
        .quat_xyzw([f64::MAX, f64::MAX, 0.0, 0.0])
        .build();
    assert!(
        matches!(beyond, Err(TransformError::Overflow { .. })),
        "{beyond:?}"
    );
}

/// Child name -> parent name, from YAML text, with a real YAML parser.
fn yaml_parents(yaml: &str) -> BTreeMap<String, String> {
    let docs = yaml_rust2::YamlLoader::load_from_str(yaml)
        .unwrap_or_else(|e| panic!("YAML does not parse: {e}\n{yaml}"));
    let mut parents = BTreeMap::new();
    let Some(yaml_rust2::Yaml::Hash(map)) = docs.first() else {
        assert!(yaml.is_empty(), "not a mapping:\n{yaml}");
        return parents;
    };
    for (key, value) in map {
        let yaml_rust2::Yaml::String(child) = key else {
            panic!("key {key:?} is not a string in\n{yaml}");
        };
        let yaml_rust2::Yaml::String(parent) = &value["parent"] else {
            panic!("parent of {child:?} is not a string in\n{yaml}");
        };
        parents.insert(child.clone(), parent.clone());
    }
    parents
}

// Defect 7: summary_yaml() wrote names unquoted or unescaped (a name with `: `, ` #`, `'`,
// a leading `*` or a newline gave YAML that did not parse or injected keys; `true` and
// `123` read back as a bool and a number), and text_tree() printed a newline in a name
// raw, drawing fake tree lines.
#[test]
fn defect_07_yaml_and_the_text_tree_carry_any_name() {
    let awkward = [
        "a: b",
        "x #comment",
        "it's",
        "*alias",
        "line\nbreak",
        "true",
        "123",
        "null",
        "~",
        "- item",
        "[list]",
        "{map}",
        "\"quoted\"",
        "back\\slash",
        "tab\there",
        "&anchor",
        "!tag",
        "%directive",
        "@at",
        "`tick",
        "? key",
        "| block",
        "> folded",
        "x\u{85}next",
        "x\u{2028}sep",
        "\u{feff}bom",
        "ok",
    ];
    let tree = FrameTree::new();
    for name in awkward {
        tree.set_static_transform(&static_edge("root", name))
            .unwrap();
    }
    let parents = yaml_parents(&tree.summary_yaml());
    let expected: BTreeMap<String, String> = awkward
        .iter()
        .map(|n| (n.to_string(), "root".to_owned()))
        .collect();
    assert_eq!(parents, expected);
    let text = tree.text_tree();
    assert_eq!(text.lines().count(), awkward.len() + 1, "{text}");
    assert!(text.contains("── \"line\\nbreak\" [m, static"), "{text}");
    assert!(text.contains("── \"x\\u2028sep\" [m, static"), "{text}");
}

// Defect 8: an unknown frame was compared with every known name with no cut-off, under
// the read lock (0.9 s for eight 10 kB names), and ranked poorly (`frame_5000x` suggested
// `frame_5`, `frame_50`, `frame_500` before `frame_5000`).
#[test]
fn defect_08_unknown_frames_are_ranked_by_closeness_within_bounds() {
    let tree = FrameTree::new();
    for k in [5, 50, 500, 5000] {
        tree.set_static_transform(&static_edge("world", &format!("frame_{k}")))
            .unwrap();
    }
    let Err(TreeError::UnknownFrame { suggestions, .. }) =
        tree.lookup("frame_5000x", "world", LookupTime::Latest)
    else {
        panic!("frame_5000x is unknown");
    };
    assert_eq!(suggestions, ["frame_5000", "frame_500", "frame_50"]);

    // Eight 10 kB names: the ranking only bands a limited edit distance, so this is quick
    // (the old full distance took 0.9 s in release builds, minutes in debug ones).
    let long = FrameTree::new();
    let base: String = "x".repeat(10_000);
    for k in 0..8 {
        long.set_static_transform(&static_edge("world", &format!("{base}{k}")))
            .unwrap();
    }
    let wanted = format!("{base}9");
    let Err(TreeError::UnknownFrame { suggestions, .. }) =
        long.lookup(wanted.as_str(), "world", LookupTime::Latest)
    else {
        panic!("unknown");
    };
    assert!(
        suggestions.is_empty(),
        "names this long get no edit-distance suggestions"
    );

    // A large tree offers its sorted neighbours of the name.
    let big = FrameTree::new();
    for k in 0..5_000 {
        big.set_static_transform(&static_edge("world", &format!("frame_{k}")))
            .unwrap();
    }
    let Err(TreeError::UnknownFrame { suggestions, .. }) =
        big.lookup("frame_4999x", "world", LookupTime::Latest)
    else {
        panic!("unknown");
    };
    assert_eq!(suggestions.first().map(String::as_str), Some("frame_4999"));
}

// Defect 9: a waiting lookup on an unknown frame recomputed suggestions on every insert
// (10.7 k instead of 17.9 M inserts per 2 s in a 100k tree). The throughput is measured by
// `benches/tree.rs` (`waiter/insert_with_waiter`); here: retries are plain lookups and
// the suggestions are ranked once, for the error that is returned.
#[test]
fn defect_09_a_waiter_gets_its_suggestions_once_at_the_end() {
    let tree = Arc::new(FrameTree::new());
    tree.set_static_transform(&static_edge("map", "camera_link"))
        .unwrap();
    let publisher = {
        let tree = Arc::clone(&tree);
        thread::spawn(move || {
            for k in 1..=2_000 {
                tree.set_transform(&dynamic_edge("map", "odom", k)).unwrap();
            }
        })
    };
    let waited = tree.lookup_wait(
        "camera_lnk",
        "map",
        LookupTime::Latest,
        Duration::from_millis(50),
    );
    publisher.join().unwrap();
    let Err(TreeError::Timeout { last, .. }) = waited else {
        panic!("{waited:?}");
    };
    let TreeError::UnknownFrame { suggestions, .. } = *last else {
        panic!("{last:?}");
    };
    assert_eq!(suggestions, ["camera_link"]);
}

// Defect 9, the rest: a waiter on a frame that does not exist is woken only by structural
// changes (unit test in src/tree/waiters.rs counts its retries under 1000 sample inserts).
// Every way a frame can appear must still wake it: a first sample, an edge handle (before
// any data), a reparent.
/// A named way to make `map -> gripper` appear.
type Appearance = (&'static str, fn(&FrameTree));

#[test]
fn defect_09_every_way_a_frame_appears_wakes_a_waiter_for_it() {
    let appear: [Appearance; 3] = [
        ("set_transform", |tree| {
            tree.set_transform(&dynamic_edge("map", "gripper", 5))
                .unwrap();
        }),
        ("edge_handle + insert", |tree| {
            let handle = tree
                .edge_handle("map", "gripper", EdgeSpec::default())
                .unwrap();
            tree.insert(
                &handle,
                &EdgeSample {
                    stamp: Stamp::from_nanos(5),
                    rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
                    translation: [0.0; 3],
                },
            )
            .unwrap();
        }),
        ("reparent", |tree| {
            tree.reparent(&dynamic_edge("map", "gripper", 5)).unwrap();
        }),
    ];
    for (how, make_it_appear) in appear {
        let tree = Arc::new(FrameTree::new());
        tree.set_transform(&dynamic_edge("map", "odom", 5)).unwrap();
        let waiter = {
            let tree = Arc::clone(&tree);
            thread::spawn(move || {
                tree.lookup_wait(
                    "gripper",
                    "map",
                    LookupTime::Latest,
                    Duration::from_secs(30),
                )
            })
        };
        // Let the waiter fail once and go to sleep, then keep a publisher of samples busy.
        thread::sleep(Duration::from_millis(30));
        for k in 6..200 {
            tree.set_transform(&dynamic_edge("map", "odom", k)).unwrap();
        }
        make_it_appear(&tree);
        let started = std::time::Instant::now();
        let answer = waiter.join().unwrap();
        assert!(answer.is_ok(), "{how}: {answer:?}");
        // Woken by the change, not by the 30 s timeout.
        assert!(started.elapsed() < Duration::from_secs(15), "{how}");
    }
}

/// A user's time type whose conversion inserts into the tree it is used with.
struct SideEffectTime<'a>(&'a FrameTree);

impl From<SideEffectTime<'_>> for LookupTime {
    fn from(time: SideEffectTime<'_>) -> Self {
        let _ = time.0.set_transform(&dynamic_edge("map", "side_effect", 7));
        LookupTime::Latest
    }
}

/// Runs `f` on a thread and fails (instead of hanging) if it does not finish.
fn finishes_within(seconds: u64, f: impl FnOnce() + Send + 'static) {
    let (done, finished) = mpsc::channel();
    thread::spawn(move || {
        f();
        let _ = done.send(());
    });
    assert!(
        finished.recv_timeout(Duration::from_secs(seconds)).is_ok(),
        "deadlock: did not finish within {seconds} s"
    );
}

// Defect 10: lookup_traced, can_transform and lookup_at_times converted their time after
// taking the read lock, so a conversion that touches the tree deadlocked.
#[test]
fn defect_10_time_conversions_run_before_the_lock() {
    finishes_within(20, || {
        let tree = FrameTree::new();
        tree.set_static_transform(&static_edge("map", "odom"))
            .unwrap();
        tree.lookup_traced("map", "odom", SideEffectTime(&tree))
            .unwrap();
        assert!(tree.can_transform("map", "odom", SideEffectTime(&tree)));
        tree.lookup_at_times(
            "map",
            SideEffectTime(&tree),
            "odom",
            SideEffectTime(&tree),
            "map",
        )
        .unwrap();
        tree.lookup("map", "odom", SideEffectTime(&tree)).unwrap();
        tree.lookup_wait("map", "odom", SideEffectTime(&tree), Duration::ZERO)
            .unwrap();
        assert!(
            tree.frames()
                .contains(&FrameId::new("side_effect").unwrap())
        );
    });
}

// Defect 11: after `table -> cup`, the refused `ghost -> cup` left `ghost` in frames(),
// the text tree and the suggestions, and `lookup("ghost", "ghost")` succeeded.
#[test]
fn defect_11_a_refused_insert_leaves_no_frame_behind() {
    let tree = FrameTree::new();
    tree.set_static_transform(&static_edge("table", "cup"))
        .unwrap();
    let before = (tree.frames(), tree.text_tree(), tree.summary_yaml());
    let refused = tree.set_static_transform(&static_edge("ghost", "cup"));
    assert!(matches!(refused, Err(TreeError::Reparent { .. })));
    let unit = tree.set_transform(
        &Transform::builder("table", "cup")
            .translation([1.0, 0.0, 0.0], LengthUnit::Millimeter)
            .build()
            .unwrap(),
    );
    assert!(unit.is_err());
    let handle = tree.edge_handle("phantom", "cup", EdgeSpec::default());
    assert!(handle.is_err());
    assert_eq!(
        (tree.frames(), tree.text_tree(), tree.summary_yaml()),
        before
    );
    assert!(matches!(
        tree.lookup("ghost", "ghost", LookupTime::Latest),
        Err(TreeError::UnknownFrame { .. })
    ));
    let Err(TreeError::UnknownFrame { suggestions, .. }) =
        tree.lookup("ghos", "table", LookupTime::Latest)
    else {
        panic!("ghos is unknown");
    };
    assert!(suggestions.is_empty(), "{suggestions:?}");
    // A refused reparent (a cycle) changes nothing either.
    tree.set_static_transform(&static_edge("cup", "spoon"))
        .unwrap();
    let before = (tree.frames(), tree.text_tree());
    assert!(matches!(
        tree.reparent(&dynamic_edge("spoon", "table", 1)),
        Err(TreeError::Cycle { .. })
    ));
    assert_eq!((tree.frames(), tree.text_tree()), before);
}

// Defect 12 (unbounded memory) is in `tests/reliability_memory.rs`: it counts the
// allocator's bytes, so it runs alone in its own binary.

// ---------------------------------------------------------------------------------------
// Decided and documented (`docs/tf2-differences.md`).

#[test]
fn names_with_surrounding_whitespace_are_refused() {
    for name in [" ", "\t", "a ", " a", "/ a", "a\n"] {
        assert!(
            matches!(FrameId::new(name), Err(FrameError::Whitespace { .. })),
            "{name:?}"
        );
        assert!(Transform::builder("root", name).build().is_err());
    }
    assert!(
        FrameId::new("a b").is_ok(),
        "inner spaces are part of a name"
    );
    let tree = FrameTree::new();
    tree.set_static_transform(&static_edge("root", "a"))
        .unwrap();
    assert!(matches!(
        tree.lookup("a ", "root", LookupTime::Latest),
        Err(TreeError::Frame(FrameError::Whitespace { .. }))
    ));
}

#[test]
fn translations_that_could_overflow_a_chain_are_refused() {
    let tree = FrameTree::new();
    let far = Transform::builder("a", "b")
        .translation_m([1e308, 0.0, 0.0])
        .static_edge()
        .build()
        .unwrap();
    assert!(matches!(
        tree.set_static_transform(&far),
        Err(TreeError::TranslationTooLarge { .. })
    ));
    assert!(tree.frames().is_empty());
    // The limit itself is accepted, and a chain of such edges stays finite.
    for k in 0..100 {
        let edge = Transform::builder(format!("f{k}").as_str(), format!("f{}", k + 1).as_str())
            .translation_m([MAX_TRANSLATION_M, -MAX_TRANSLATION_M, MAX_TRANSLATION_M])
            .static_edge()
            .build()
            .unwrap();
        tree.set_static_transform(&edge).unwrap();
    }
    let end = tree.lookup("f0", "f100", LookupTime::Latest).unwrap();
    assert!(end.apply_point([0.0; 3]).iter().all(|v| v.is_finite()));
    assert!(end.inverse().is_ok());
}

#[test]
fn disconnected_frames_report_no_path_whatever_the_time() {
    let tree = FrameTree::new();
    for k in 1..=3 {
        tree.set_transform(&dynamic_edge("map", "robot", k * 10))
            .unwrap();
    }
    tree.set_static_transform(&static_edge("other_world", "other_robot"))
        .unwrap();
    for at in [
        Stamp::from_nanos(0),
        Stamp::from_nanos(100),
        Stamp::from_nanos(20),
    ] {
        let error = tree.lookup("robot", "other_robot", at).unwrap_err();
        assert!(
            matches!(error, TreeError::NoPath { .. }),
            "at {at}: {error}"
        );
        let error = tree.lookup("other_robot", "robot", at).unwrap_err();
        assert!(
            matches!(error, TreeError::NoPath { .. }),
            "at {at}: {error}"
        );
    }
    assert!(matches!(
        tree.latest_common_time("robot", "other_robot"),
        Err(TreeError::NoPath { .. })
    ));
}

// ---------------------------------------------------------------------------------------
// Properties.

/// A frame name the policy accepts, drawn from anything (control characters, quotes,
/// YAML and DOT syntax, box drawing, non-ASCII) and from a list of known troublemakers.
fn frame_name() -> impl Strategy<Value = String> {
    let awkward = prop::sample::select(vec![
        "true",
        "false",
        "yes",
        "no",
        "on",
        "123",
        "1e3",
        "0x1F",
        ".inf",
        "null",
        "~",
        "a: b",
        "a #b",
        "'",
        "''",
        "\"",
        "*a",
        "&a",
        "!a",
        "%a",
        "@a",
        "`a",
        "- a",
        "? a",
        "| a",
        "> a",
        "[a]",
        "{a}",
        "a,b",
        "a\nb",
        "a\r\nb",
        "a\\",
        "\\",
        "\\\"",
        "a\\\"b",
        "<a>",
        "a&#38;b",
        "└── a",
        "│   a",
        "[+3] a",
        "a [m, static, x]",
        "\u{85}",
        "\u{2028}",
        "\u{feff}",
        "\u{7f}",
        "\u{1}",
        "é",
        "カメラ",
        "a\u{0}b",
        "//a",
        "a//b",
        "#",
    ])
    .prop_map(str::to_owned);
    prop_oneof![awkward, any::<String>(), "[a-z_]{1,8}"]
        .prop_filter_map("the name policy refuses it", |name| {
            FrameId::new(&name).ok().map(|id| id.as_str().to_owned())
        })
}

/// `(parent, child)` pairs read back from the text tree with the format's own rules.
fn text_tree_pairs(text: &str) -> BTreeSet<(String, String)> {
    let token = |rest: &str, child_line: bool| -> String {
        if rest.starts_with('"') {
            let mut values = serde_json::Deserializer::from_str(rest).into_iter::<String>();
            match values.next() {
                Some(Ok(name)) => name,
                other => panic!("bad quoted token {other:?} in {rest:?}"),
            }
        } else if child_line {
            rest[..rest.find(" [").unwrap_or(rest.len())].to_owned()
        } else {
            rest.to_owned()
        }
    };
    let mut path: Vec<String> = Vec::new();
    let mut pairs = BTreeSet::new();
    for line in text.lines() {
        let (hidden, mut rest) = match line.strip_prefix("[+") {
            Some(marked) => {
                let end = marked.find("] ").unwrap();
                (marked[..end].parse::<usize>().unwrap(), &marked[end + 2..])
            }
            None => (0, line),
        };
        let mut columns = 0;
        while let Some(r) = rest
            .strip_prefix("    ")
            .or_else(|| rest.strip_prefix("│   "))
        {
            columns += 1;
            rest = r;
        }
        let (depth, name) = match rest
            .strip_prefix("├── ")
            .or_else(|| rest.strip_prefix("└── "))
        {
            Some(r) => (hidden + columns + 1, token(r, true)),
            None => {
                assert_eq!((hidden, columns), (0, 0), "line {line:?}");
                (0, token(rest, false))
            }
        };
        path.truncate(depth);
        assert_eq!(path.len(), depth, "line {line:?} skips a level");
        if let Some(parent) = path.last() {
            pairs.insert((parent.clone(), name.clone()));
        }
        path.push(name);
    }
    pairs
}

/// A DOT ID back to its name: a quoted ID unescapes `\"`, an HTML ID decodes `&#N;`.
fn dot_name(id: &str) -> String {
    if let Some(quoted) = id.strip_prefix('"').and_then(|s| s.strip_suffix('"')) {
        quoted.replace("\\\"", "\"")
    } else if let Some(html) = id.strip_prefix('<').and_then(|s| s.strip_suffix('>')) {
        let mut out = String::new();
        let mut rest = html;
        while let Some(at) = rest.find("&#") {
            out.push_str(&rest[..at]);
            let end = rest[at..].find(';').unwrap() + at;
            let code: u32 = rest[at + 2..end].parse().unwrap();
            out.push(char::from_u32(code).unwrap());
            rest = &rest[end + 1..];
        }
        out.push_str(rest);
        out
    } else {
        id.to_owned()
    }
}

fn dot_pairs(dot: &str) -> BTreeSet<(String, String)> {
    let graph = dot_parser::ast::Graph::try_from(dot)
        .unwrap_or_else(|e| panic!("DOT does not parse: {e}\n{dot}"));
    let graph = dot_parser::canonical::Graph::from(graph);
    graph
        .edges
        .set
        .iter()
        .map(|e| (dot_name(&e.from), dot_name(&e.to)))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, .. ProptestConfig::default() })]

    /// Every text output parses back with a real parser (YAML: yaml-rust2; DOT:
    /// dot-parser; JSON: serde_json; the text tree: its documented format) and gives the
    /// exact names back, whatever the characters.
    #[test]
    fn every_text_output_round_trips_frame_names(
        names in prop::collection::btree_set(frame_name(), 2..12),
        shape in prop::collection::vec(any::<prop::sample::Index>(), 12),
        statics in prop::collection::vec(any::<bool>(), 12),
        authority in any::<String>(),
    ) {
        let names: Vec<String> = names.into_iter().collect();
        let tree = FrameTree::new();
        let mut expected = BTreeSet::new();
        for (i, child) in names.iter().enumerate().skip(1) {
            let parent = &names[shape[i].index(i)];
            let builder = Transform::builder(parent.as_str(), child.as_str())
                .translation_m([0.5, 0.0, 0.0])
                .authority(authority.as_str());
            if statics[i] {
                tree.set_static_transform(&builder.static_edge().build().unwrap()).unwrap();
            } else {
                tree.set_transform(&builder.stamp(Stamp::from_nanos(i as i64)).build().unwrap())
                    .unwrap();
            }
            expected.insert((parent.clone(), child.clone()));
        }
        let from_yaml: BTreeSet<(String, String)> = yaml_parents(&tree.summary_yaml())
            .into_iter()
            .map(|(child, parent)| (parent, child))
            .collect();
        prop_assert_eq!(&from_yaml, &expected);
        prop_assert_eq!(&dot_pairs(&tree.to_dot()), &expected);
        prop_assert_eq!(&text_tree_pairs(&tree.text_tree()), &expected);
        let json: serde_json::Value = serde_json::from_str(&serde_json::to_string(&tree.edges()).unwrap()).unwrap();
        let from_json: BTreeSet<(String, String)> = json
            .as_array()
            .unwrap()
            .iter()
            .map(|e| (e["parent"].as_str().unwrap().to_owned(), e["child"].as_str().unwrap().to_owned()))
            .collect();
        prop_assert_eq!(&from_json, &expected);
    }

    /// The text tree of a deep random tree keeps its structure past the drawn columns.
    #[test]
    fn deep_text_trees_parse_back(depth in 30usize..120, branch in 0usize..30) {
        let tree = FrameTree::new();
        let mut expected = BTreeSet::new();
        for k in 0..depth {
            tree.set_static_transform(&static_edge(&format!("n{k}"), &format!("n{}", k + 1))).unwrap();
            expected.insert((format!("n{k}"), format!("n{}", k + 1)));
        }
        tree.set_static_transform(&static_edge(&format!("n{branch}"), "side")).unwrap();
        expected.insert((format!("n{branch}"), "side".to_owned()));
        prop_assert_eq!(text_tree_pairs(&tree.text_tree()), expected);
    }
}

/// What the model says about one edge.
#[derive(Debug, Clone, PartialEq)]
struct ModelEdge {
    parent: usize,
    is_static: bool,
    millimetres: bool,
    stamps: BTreeSet<i64>,
}

/// The tree's rules, written the simple way: a map from child to edge.
#[derive(Debug, Default)]
struct Model {
    frames: BTreeSet<usize>,
    edges: BTreeMap<usize, ModelEdge>,
}

impl Model {
    fn is_ancestor(&self, ancestor: usize, mut node: usize) -> bool {
        loop {
            if node == ancestor {
                return true;
            }
            match self.edges.get(&node) {
                Some(edge) => node = edge.parent,
                None => return false,
            }
        }
    }

    fn set(
        &mut self,
        parent: usize,
        child: usize,
        is_static: bool,
        millimetres: bool,
        stamp: i64,
    ) -> bool {
        if let Some(edge) = self.edges.get_mut(&child) {
            if edge.parent != parent
                || edge.is_static != is_static
                || edge.millimetres != millimetres
            {
                return false;
            }
            if is_static {
                edge.stamps = BTreeSet::from([stamp]);
                return true;
            }
            return edge.stamps.insert(stamp);
        }
        if self.is_ancestor(child, parent) {
            return false;
        }
        self.frames.extend([parent, child]);
        self.edges.insert(
            child,
            ModelEdge {
                parent,
                is_static,
                millimetres,
                stamps: BTreeSet::from([stamp]),
            },
        );
        true
    }

    fn reparent(&mut self, parent: usize, child: usize, stamp: i64) -> bool {
        if self.is_ancestor(child, parent) {
            return false;
        }
        self.frames.extend([parent, child]);
        self.edges.insert(
            child,
            ModelEdge {
                parent,
                is_static: false,
                millimetres: false,
                stamps: BTreeSet::from([stamp]),
            },
        );
        true
    }
}

const POOL: [&str; 6] = ["a", "b", "c", "d", "e", "f"];

#[derive(Debug, Clone)]
enum Op {
    Set {
        parent: usize,
        child: usize,
        is_static: bool,
        millimetres: bool,
        stamp: i64,
    },
    Reparent {
        parent: usize,
        child: usize,
        stamp: i64,
    },
    Handle {
        parent: usize,
        child: usize,
        stamp: i64,
    },
    Lookup {
        target: usize,
        source: usize,
        stamp: Option<i64>,
    },
    Unknown {
        name: String,
    },
}

fn op() -> impl Strategy<Value = Op> {
    let frame = 0..POOL.len();
    prop_oneof![
        4 => (frame.clone(), frame.clone(), any::<bool>(), any::<bool>(), 0i64..8).prop_map(
            |(parent, child, is_static, millimetres, stamp)| Op::Set { parent, child, is_static, millimetres, stamp }
        ),
        1 => (frame.clone(), frame.clone(), 0i64..8).prop_map(|(parent, child, stamp)| Op::Reparent { parent, child, stamp }),
        1 => (frame.clone(), frame.clone(), 0i64..8).prop_map(|(parent, child, stamp)| Op::Handle { parent, child, stamp }),
        2 => (frame.clone(), frame, prop::option::of(0i64..8)).prop_map(|(target, source, stamp)| Op::Lookup { target, source, stamp }),
        1 => "[a-g ]{0,3}".prop_map(|name| Op::Unknown { name }),
    ]
}

/// One edge as observed: child, parent, unit, static, buffered samples, newest and oldest
/// stamps, samples accepted over its life.
type EdgeView = (
    String,
    String,
    LengthUnit,
    bool,
    usize,
    Option<Stamp>,
    Option<Stamp>,
    u64,
);

/// Everything observable about the tree's content (counters of refusals excluded: they
/// exist to count refusals).
#[derive(Debug, PartialEq)]
struct Snapshot {
    frames: BTreeSet<String>,
    edges: Vec<EdgeView>,
    text: String,
}

fn snapshot(tree: &FrameTree) -> Snapshot {
    let frames = tree
        .frames()
        .iter()
        .map(|f| f.as_str().to_owned())
        .collect();
    let edges = tree
        .edges()
        .into_iter()
        .map(|e| {
            (
                e.child.as_str().to_owned(),
                e.parent.as_str().to_owned(),
                e.unit,
                e.is_static,
                e.buffered,
                e.most_recent,
                e.oldest,
                e.inserted,
            )
        })
        .collect();
    Snapshot {
        frames,
        edges,
        text: tree.text_tree(),
    }
}

/// Child -> (parent, static, samples), as the model or the tree says.
type EdgeTable = BTreeMap<String, (String, bool, usize)>;

fn model_snapshot(model: &Model) -> (BTreeSet<String>, EdgeTable) {
    (
        model.frames.iter().map(|&f| POOL[f].to_owned()).collect(),
        model
            .edges
            .iter()
            .map(|(&c, e)| {
                (
                    POOL[c].to_owned(),
                    (POOL[e.parent].to_owned(), e.is_static, e.stamps.len()),
                )
            })
            .collect(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// Random operations, many of them refused: every decision matches the model, the
    /// content always equals the model's, and a refused or read-only operation leaves the
    /// tree exactly as it was.
    #[test]
    fn refused_operations_leave_the_tree_as_it_was(ops in prop::collection::vec(op(), 1..60)) {
        let tree = FrameTree::try_with_config(TreeConfig { cache_window_ns: i64::MAX, max_samples_per_edge: None }).unwrap();
        let mut model = Model::default();
        for op in ops {
            let before = snapshot(&tree);
            let changed = match &op {
                Op::Set { parent, child, is_static, millimetres, stamp } => {
                    let unit = if *millimetres { LengthUnit::Millimeter } else { LengthUnit::Meter };
                    let mut builder = Transform::builder(POOL[*parent], POOL[*child])
                        .translation([1.0, 2.0, 3.0], unit)
                        .stamp(Stamp::from_nanos(*stamp));
                    if *is_static {
                        builder = builder.static_edge();
                    }
                    match builder.build() {
                        Err(_) => { prop_assert_eq!(parent, child); false }
                        Ok(t) => {
                            let result = if *is_static { tree.set_static_transform(&t) } else { tree.set_transform(&t) };
                            let expected = model.set(*parent, *child, *is_static, *millimetres, *stamp);
                            prop_assert_eq!(result.is_ok(), expected, "{:?}: {:?}", op, result);
                            expected
                        }
                    }
                }
                Op::Reparent { parent, child, stamp } => {
                    match Transform::builder(POOL[*parent], POOL[*child]).stamp(Stamp::from_nanos(*stamp)).build() {
                        Err(_) => false,
                        Ok(t) => {
                            let result = tree.reparent(&t);
                            let expected = model.reparent(*parent, *child, *stamp);
                            prop_assert_eq!(result.is_ok(), expected, "{:?}: {:?}", op, result);
                            expected
                        }
                    }
                }
                Op::Handle { parent, child, stamp } => {
                    // A handle for a missing edge creates it empty; only check refusals here.
                    let exists = model.edges.get(child).is_some_and(|e| e.parent == *parent && !e.is_static && !e.millimetres);
                    if !exists {
                        false
                    } else {
                        let handle = tree.edge_handle(POOL[*parent], POOL[*child], EdgeSpec::default()).unwrap();
                        let sample = frame_audit::tree::EdgeSample { stamp: Stamp::from_nanos(*stamp), rotation_xyzw: [0.0, 0.0, 0.0, 1.0], translation: [1.0, 2.0, 3.0] };
                        let result = tree.insert(&handle, &sample);
                        let expected = model.set(*parent, *child, false, false, *stamp);
                        prop_assert_eq!(result.is_ok(), expected, "{:?}: {:?}", op, result);
                        expected
                    }
                }
                Op::Lookup { target, source, stamp } => {
                    let at = stamp.map_or(LookupTime::Latest, |s| LookupTime::At(Stamp::from_nanos(s)));
                    let found = tree.lookup(POOL[*target], POOL[*source], at);
                    let traced = tree.lookup_traced(POOL[*target], POOL[*source], at);
                    prop_assert_eq!(found.is_ok(), traced.is_ok());
                    prop_assert_eq!(tree.can_transform(POOL[*target], POOL[*source], at), found.is_ok());
                    let known = model.frames.contains(target) && model.frames.contains(source);
                    if !known {
                        prop_assert!(matches!(found, Err(TreeError::UnknownFrame { .. })), "{:?}", found);
                    }
                    if let Ok(t) = found {
                        prop_assert!(t.apply_point([0.0; 3]).iter().all(|v| v.is_finite()));
                    }
                    false
                }
                Op::Unknown { name } => {
                    let _ = tree.lookup(name.as_str(), "a", LookupTime::Latest);
                    let _ = tree.chain(name.as_str(), "a");
                    let _ = tree.parent_of(name.as_str());
                    false
                }
            };
            let after = snapshot(&tree);
            if !changed {
                prop_assert_eq!(&after, &before, "{:?} changed the tree", op);
            }
            let (frames, edges) = model_snapshot(&model);
            prop_assert_eq!(&after.frames, &frames);
            let tree_edges: EdgeTable = after.edges.iter()
                .map(|(c, p, _, s, n, ..)| (c.clone(), (p.clone(), *s, *n)))
                .collect();
            prop_assert_eq!(&tree_edges, &edges);
            prop_assert_eq!(after.text.lines().count(), frames.len());
        }
    }
}
