//! The tree gives tf2's answers on tf2's data: every scenario in
//! `tests/fixtures/tf2_reference.json` (made by `tests/tf2/generate_fixtures.py` from
//! Debian's tf2 0.7.6) is replayed, and every query must agree to 1e-9 in translation and
//! rotation (quaternions up to sign), in stamp, and in error kind.
//!
//! Where frame-audit deliberately differs from tf2 (`docs/tf2-differences.md`), the
//! query is classified and our documented behaviour is asserted instead.

use std::collections::HashMap;

use frame_audit::tree::{FrameTree, LookupTime, Side, TreeError};
use frame_audit::{FrameId, Stamp, Transform};
use serde_json::Value;

const TOLERANCE: f64 = 1e-9;

fn fixtures() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/tf2_reference.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// JSON numbers, plus the generator's strings for non-finite values.
fn number(v: &Value) -> f64 {
    match v {
        Value::Number(n) => n.as_f64().unwrap(),
        Value::String(s) if s == "NaN" => f64::NAN,
        Value::String(s) if s == "Infinity" => f64::INFINITY,
        Value::String(s) if s == "-Infinity" => f64::NEG_INFINITY,
        other => panic!("not a number: {other}"),
    }
}

fn numbers<const N: usize>(v: &Value) -> [f64; N] {
    let a = v.as_array().unwrap();
    std::array::from_fn(|i| number(&a[i]))
}

fn at(time_ns: i64) -> LookupTime {
    // tf2 spells "latest" as time 0.
    if time_ns == 0 {
        LookupTime::Latest
    } else {
        LookupTime::At(Stamp::from_nanos(time_ns))
    }
}

fn str_of<'a>(q: &'a Value, key: &str) -> &'a str {
    q[key].as_str().unwrap()
}

/// The error kinds the generator names, for our errors.
fn kind_of(error: &TreeError) -> &'static str {
    match error {
        TreeError::UnknownFrame { .. } => "lookup",
        TreeError::NoPath { .. } => "connectivity",
        TreeError::Extrapolation { oldest, newest, .. } if oldest == newest => "extrapolation",
        TreeError::Extrapolation {
            side: Side::Past, ..
        } => "extrapolation_past",
        TreeError::Extrapolation {
            side: Side::Future, ..
        } => "extrapolation_future",
        TreeError::Frame(_) => "invalid_argument",
        _ => "other",
    }
}

/// Why a query's answer may differ from tf2's, by policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Difference {
    /// Leading slashes are stripped everywhere.
    LeadingSlash,
    /// A frame against itself is the identity only when the frame is known.
    SelfLookupOfUnknown,
    /// A child keeps one parent; the samples under the new parent were refused.
    Reparent,
    /// Infinities are refused on insert.
    Infinity,
    /// An edge is static or dynamic for life.
    StaticDynamic,
    /// Quaternions are normalised on insert.
    Normalised,
}

fn difference(scenario: &str, q: &Value, tree: &FrameTree) -> Option<Difference> {
    let frames: Vec<&str> = ["target", "source", "fixed"]
        .iter()
        .filter_map(|k| q.get(*k).and_then(Value::as_str))
        .collect();
    if frames
        .iter()
        .any(|f| f.starts_with('/') || f.contains("double_slash"))
    {
        return Some(Difference::LeadingSlash);
    }
    let (target, source) = (str_of(q, "target"), str_of(q, "source"));
    let known = |f: &str| FrameId::new(f).is_ok_and(|id| tree.frames().contains(&id));
    // tf2's latest_common_time refuses an unknown frame against itself, as we do.
    if target == source && !known(target) && str_of(q, "kind") != "latest_common_time" {
        return Some(Difference::SelfLookupOfUnknown);
    }
    match scenario {
        "insert_edge_cases" if frames.iter().any(|f| ["c", "pa", "pb"].contains(f)) => {
            Some(Difference::Reparent)
        }
        "insert_edge_cases" if frames.contains(&"inf_t") => Some(Difference::Infinity),
        "insert_edge_cases"
            if frames
                .iter()
                .any(|f| ["st_then_dyn", "dyn_then_st"].contains(f)) =>
        {
            Some(Difference::StaticDynamic)
        }
        "denormalised_quaternion" => Some(Difference::Normalised),
        _ => None,
    }
}

/// Replays a scenario's inserts; checks that each is accepted exactly when tf2 accepted it,
/// or refused for a documented reason.
fn build(scenario: &Value) -> FrameTree {
    let tree = FrameTree::new();
    let name = str_of(scenario, "name");
    for insert in scenario["inserts"].as_array().unwrap() {
        let (parent, child) = (str_of(insert, "parent"), str_of(insert, "child"));
        let is_static = insert["static"].as_bool().unwrap();
        let transform = Transform::builder(parent, child)
            .quat_xyzw(numbers(&insert["rotation_xyzw"]))
            .translation_m(numbers(&insert["translation"]))
            .stamp(Stamp::from_nanos(insert["stamp_ns"].as_i64().unwrap()))
            .authority(str_of(insert, "authority"));
        let result = match transform.build() {
            Ok(t) if is_static => tree.set_static_transform(&t).map_err(|e| e.to_string()),
            Ok(t) => tree.set_transform(&t).map_err(|e| e.to_string()),
            Err(e) => Err(e.to_string()),
        };
        let tf2_accepted = insert["accepted"].as_bool().unwrap();
        let ours = result.is_ok();
        if ours == tf2_accepted {
            continue;
        }
        let why = result.as_ref().err().cloned().unwrap_or_default();
        let documented = match (name, child) {
            ("insert_edge_cases", "c") => why.contains("already has parent"),
            ("insert_edge_cases", "inf_t") => why.contains("not finite"),
            ("insert_edge_cases", "st_then_dyn" | "dyn_then_st") => {
                why.contains("either static or dynamic")
            }
            _ => false,
        };
        assert!(
            documented,
            "{name}: insert {parent} -> {child} at {}: tf2 accepted={tf2_accepted}, ours={result:?}",
            insert["stamp_ns"]
        );
    }
    tree
}

fn assert_pose_matches(context: &str, ours: &Transform, expect: &Value, tolerance: (f64, f64)) {
    let (tolerance_m, tolerance_q) = tolerance;
    let t_expected: [f64; 3] = numbers(&expect["translation"]);
    let q_expected: [f64; 4] = numbers(&expect["rotation_xyzw"]);
    let t_ours = ours.translation_m();
    let q_ours = ours.quat_xyzw().unwrap();
    for i in 0..3 {
        assert!(
            (t_ours[i] - t_expected[i]).abs() <= tolerance_m,
            "{context}: translation {t_ours:?} vs tf2 {t_expected:?}"
        );
    }
    let norm = q_expected.iter().map(|v| v * v).sum::<f64>().sqrt();
    let q_expected = q_expected.map(|v| v / norm);
    let same = (0..4).all(|i| (q_ours[i] - q_expected[i]).abs() <= tolerance_q);
    let negated = (0..4).all(|i| (q_ours[i] + q_expected[i]).abs() <= tolerance_q);
    assert!(
        same || negated,
        "{context}: rotation {q_ours:?} vs tf2 {q_expected:?}"
    );
    assert_eq!(
        ours.stamp().nanos(),
        expect["stamp_ns"].as_i64().unwrap(),
        "{context}: stamp"
    );
}

#[derive(Debug)]
enum Answer {
    Pose(Result<Transform, TreeError>),
    Time(Result<Stamp, TreeError>),
    Bool(bool),
}

fn ask(tree: &FrameTree, q: &Value) -> Answer {
    let (target, source) = (str_of(q, "target"), str_of(q, "source"));
    match str_of(q, "kind") {
        "lookup" => Answer::Pose(tree.lookup(target, source, at(q["time_ns"].as_i64().unwrap()))),
        "lookup_full" => Answer::Pose(tree.lookup_at_times(
            target,
            at(q["target_time_ns"].as_i64().unwrap()),
            source,
            at(q["source_time_ns"].as_i64().unwrap()),
            str_of(q, "fixed"),
        )),
        "latest_common_time" => Answer::Time(tree.latest_common_time(target, source)),
        "can_transform" => {
            Answer::Bool(tree.can_transform(target, source, at(q["time_ns"].as_i64().unwrap())))
        }
        other => panic!("unknown query kind {other}"),
    }
}

/// Asserts that our answer is tf2's.
fn assert_same(context: &str, answer: &Answer, expect: &Value, tolerance: (f64, f64)) {
    let ok = expect["ok"].as_bool().unwrap();
    match answer {
        Answer::Pose(Ok(t)) if ok => assert_pose_matches(context, t, expect, tolerance),
        Answer::Time(Ok(stamp)) if ok => {
            assert_eq!(
                stamp.nanos(),
                expect["stamp_ns"].as_i64().unwrap(),
                "{context}"
            )
        }
        Answer::Bool(b) => assert_eq!(*b, expect["value"].as_bool().unwrap(), "{context}"),
        Answer::Pose(Err(e)) | Answer::Time(Err(e)) if !ok => {
            assert_eq!(kind_of(e), str_of(expect, "error"), "{context}: ours {e}")
        }
        other => panic!("{context}: ours {other:?}, tf2 {expect}"),
    }
}

/// Asserts our documented behaviour where it differs from tf2's.
fn assert_documented(context: &str, difference: Difference, answer: &Answer, q: &Value) {
    let expect = &q["expect"];
    match (difference, answer) {
        // The stripped name is the frame itself: the lookup succeeds (or fails for a
        // reason of its own, never for the slash).
        (Difference::LeadingSlash, Answer::Pose(r)) => {
            assert!(!matches!(r, Err(TreeError::Frame(_))), "{context}: {r:?}")
        }
        (Difference::LeadingSlash, Answer::Time(r)) => assert!(r.is_ok(), "{context}: {r:?}"),
        (Difference::LeadingSlash, Answer::Bool(b)) => assert!(*b, "{context}"),
        (Difference::SelfLookupOfUnknown, Answer::Pose(r)) => assert!(
            matches!(r, Err(TreeError::UnknownFrame { .. } | TreeError::Frame(_))),
            "{context}: {r:?}"
        ),
        (Difference::SelfLookupOfUnknown, Answer::Bool(b)) => assert!(!b, "{context}"),
        // The samples under the new parent were refused, so the old era answers as in
        // tf2, "latest" is the old parent's last sample, and the new era is out of range.
        (Difference::Reparent, Answer::Pose(Ok(t))) => {
            const LAST_UNDER_PA_NS: i64 = 1_400_005_555;
            let latest = q.get("time_ns").and_then(Value::as_i64) == Some(0);
            if latest {
                assert_eq!(t.stamp().nanos(), LAST_UNDER_PA_NS, "{context}");
            } else if q["kind"] == "lookup" {
                assert!(t.stamp().nanos() <= LAST_UNDER_PA_NS, "{context}");
                assert_same(
                    context,
                    &Answer::Pose(Ok(t.clone())),
                    expect,
                    (TOLERANCE, TOLERANCE),
                )
            }
        }
        (Difference::Reparent, Answer::Pose(Err(e))) => assert!(
            matches!(
                e,
                TreeError::Extrapolation { .. } | TreeError::NoPath { .. }
            ),
            "{context}: {e}"
        ),
        (Difference::Reparent, Answer::Time(r)) => assert!(
            r.is_ok() || matches!(r, Err(TreeError::NoPath { .. })),
            "{context}: {r:?}"
        ),
        (Difference::Infinity, Answer::Pose(r)) => assert!(
            matches!(r, Err(TreeError::UnknownFrame { .. })),
            "{context}: {r:?}"
        ),
        // st_then_dyn keeps its static value at every time; dyn_then_st keeps its dynamic
        // samples and nothing after them.
        (Difference::StaticDynamic, Answer::Pose(r)) => match r {
            Ok(t) if t.to_string().contains("st_then_dyn") => assert!(t.is_static(), "{context}"),
            Ok(_) => {}
            Err(e) => assert!(
                matches!(
                    e,
                    TreeError::Extrapolation {
                        side: Side::Future,
                        ..
                    }
                ),
                "{context}: {e}"
            ),
        },
        (Difference::StaticDynamic, Answer::Time(r)) => assert!(r.is_ok(), "{context}"),
        // tf2 rotates vectors by an unnormalised q as q v q*, scaling them by |q|^2 (up
        // to 1.01 per edge here), and slerps unnormalised quaternions (which bends the
        // path between samples of different norms), so answers agree only to that factor.
        (Difference::Normalised, answer) => {
            let length_m = expect
                .get("translation")
                .map(|t| numbers::<3>(t).iter().map(|v| v * v).sum::<f64>().sqrt())
                .unwrap_or(0.0);
            assert_same(context, answer, expect, (TOLERANCE + 0.03 * length_m, 1e-3));
            if let Answer::Pose(Ok(t)) = answer {
                let q = t.quat_xyzw().unwrap();
                let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                assert!((norm - 1.0).abs() < 1e-12, "{context}: ours is unit");
            }
        }
        (difference, answer) => panic!("{context}: {difference:?} with {answer:?}"),
    }
}

#[test]
fn every_scenario_agrees_with_tf2() {
    let fixtures = fixtures();
    assert_eq!(fixtures["tf2_version"], "0.7.6");
    let mut same = 0usize;
    let mut documented: HashMap<Difference, usize> = HashMap::new();
    for scenario in fixtures["scenarios"].as_array().unwrap() {
        let name = str_of(scenario, "name");
        let tree = build(scenario);
        for (i, q) in scenario["queries"].as_array().unwrap().iter().enumerate() {
            let context = format!(
                "{name} #{i} {} {} <- {} {}",
                str_of(q, "kind"),
                str_of(q, "target"),
                str_of(q, "source"),
                q.get("note").and_then(Value::as_str).unwrap_or("")
            );
            let answer = ask(&tree, q);
            match difference(name, q, &tree) {
                None => {
                    assert_same(&context, &answer, &q["expect"], (TOLERANCE, TOLERANCE));
                    same += 1;
                }
                Some(d) => {
                    assert_documented(&context, d, &answer, q);
                    *documented.entry(d).or_default() += 1;
                }
            }
        }
    }
    println!("queries identical to tf2: {same}; documented differences: {documented:?}");
    assert!(same > 600, "most queries are compared exactly ({same})");
}

#[test]
fn the_kept_duplicate_is_the_first_sample() {
    let scenario = fixtures()["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "insert_edge_cases")
        .unwrap()
        .clone();
    let tree = FrameTree::new();
    let inserts = scenario["inserts"].as_array().unwrap();
    let dup: Vec<&Value> = inserts.iter().filter(|i| i["child"] == "dup").collect();
    let mut errors = Vec::new();
    for insert in &dup {
        let t = Transform::builder("root", "dup")
            .quat_xyzw(numbers(&insert["rotation_xyzw"]))
            .translation_m(numbers(&insert["translation"]))
            .stamp(Stamp::from_nanos(insert["stamp_ns"].as_i64().unwrap()))
            .build()
            .unwrap();
        if let Err(e) = tree.set_transform(&t) {
            errors.push(e);
        }
    }
    // The refusal names the edge and both values.
    let Some(TreeError::RepeatedStamp {
        parent,
        child,
        kept,
        refused,
        ..
    }) = errors.first()
    else {
        panic!("{errors:?}");
    };
    assert_eq!((parent.as_str(), child.as_str()), ("root", "dup"));
    assert_eq!(kept.translation_m, numbers::<3>(&dup[0]["translation"]));
    assert_eq!(refused.translation_m, numbers::<3>(&dup[2]["translation"]));
}
