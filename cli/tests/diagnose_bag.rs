//! `frame-audit diagnose BAG` (issue 17): the tree a bag holds at `--at`, read as a stamp
//! or a log time and said which, diagnosed as a tree file is. The bags and their tree
//! files are made by `tests/bags/make_diagnose_bag.py` (rosbags), not by frame-audit.

mod common;

use common::{Run, data, json, numbers, run};

/// Log time of the bags' first message, ns; every stamp is 2 ms before its log time.
const START_NS: i64 = 1_700_000_000_000_000_000;
const S: i64 = 1_000_000_000;
const DELAY_NS: i64 = 2_000_000;
/// The last odometry sample is logged at 2.95 s.
const ODOM_NEWEST_NS: i64 = START_NS + 2_950_000_000 - DELAY_NS;
const POINT: &str = "0.2,-0.1,2.0";

fn ns(t: i64) -> String {
    format!("{t}ns")
}

/// Where `point` in `source` lands in `target` by the robot's true tree at `at_ns`.
fn truth(target: &str, source: &str, at_ns: i64, point: &str) -> Vec<f64> {
    let out = run(&[
        "--json",
        "trace",
        &data("diagnose/bag_truth.yaml"),
        "--target",
        target,
        "--source",
        source,
        "--at",
        &ns(at_ns),
        "--point",
        point,
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    numbers(&json(&out)["landed_m"])
}

fn csv(p: &[f64]) -> String {
    p.iter()
        .map(|v| format!("{v:.17}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn diagnose(input: &str, at: &str, expect: &str, extra: &[&str]) -> Run {
    let mut args = vec![
        "--json",
        "diagnose",
        input,
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--at",
        at,
        "--point",
        POINT,
        "--expect",
        expect,
    ];
    args.extend_from_slice(extra);
    run(&args)
}

/// `(parent, child, mistake, stored_chain)` of the best hypothesis.
fn best(doc: &serde_json::Value) -> (String, String, String, String) {
    let h = &doc["hypotheses"][0];
    let s = |v: &serde_json::Value| v.as_str().unwrap_or_default().to_owned();
    (
        s(&h["parent"]),
        s(&h["child"]),
        s(&h["mistake"]),
        s(&h["parameters"]["stored_chain"]),
    )
}

#[test]
fn a_bag_names_the_same_edge_and_mistake_as_its_tree_file() {
    let at = START_NS + 2 * S;
    let expect = csv(&truth("map", "camera_optical_frame", at, POINT));
    let file = diagnose(&data("diagnose/bag_mm_mount.yaml"), &ns(at), &expect, &[]);
    assert_eq!(file.status, 1, "{}", file.stderr);
    let file_doc = json(&file);
    assert_eq!(file_doc["explained"], true);
    assert_eq!(
        best(&file_doc),
        (
            "base_link".into(),
            "camera_link".into(),
            "translation_mm_as_m".into(),
            "has_mistake".into()
        )
    );
    for bag in ["bags/diagnose_mm_mount.mcap", "bags/diagnose_mm_mount.db3"] {
        let out = diagnose(&data(bag), &ns(at), &expect, &[]);
        assert_eq!(out.status, 1, "{bag}: {}", out.stderr);
        let doc = json(&out);
        assert_eq!(doc["explained"], true, "{bag}: {doc}");
        assert_eq!(best(&doc), best(&file_doc), "{bag}");
        let residual = doc["hypotheses"][0]["residual_after_m"].as_f64().unwrap();
        assert!(residual < 1e-6, "{bag}: {residual}");
        // Said which clock, and why.
        assert_eq!(doc["bag"]["clock"], "stamp", "{bag}");
        assert_eq!(doc["bag"]["lookup_ns"], at, "{bag}");
        assert_eq!(doc["bag"]["at_ns"], at, "{bag}");
        assert!(
            doc["bag"]["reason"]
                .as_str()
                .unwrap()
                .contains("inside the bag's stamp range"),
            "{bag}: {doc}"
        );
        assert_eq!(
            doc["bag"]["stamp_range_ns"],
            serde_json::json!([START_NS - DELAY_NS, START_NS + 3_900_000_000 - DELAY_NS])
        );
        assert_eq!(
            doc["bag"]["log_range_ns"],
            serde_json::json!([START_NS, START_NS + 3_900_000_000])
        );
        // The human form says it too, and names the same edge and mistake.
        let text = run(&[
            "diagnose",
            &data(bag),
            "--target",
            "map",
            "--source",
            "camera_optical_frame",
            "--at",
            &ns(at),
            "--point",
            POINT,
            "--expect",
            &expect,
        ]);
        assert_eq!(text.status, 1);
        for words in [
            "read as a stamp",
            "base_link -> camera_link: translation_mm_as_m explains",
        ] {
            assert!(
                text.stdout.contains(words),
                "{bag}: {words}: {}",
                text.stdout
            );
        }
    }
}

#[test]
fn a_time_past_the_stamps_and_inside_the_log_times_is_a_log_time() {
    // 3.899 s: after the last stamp (3.898 s), before the last log time (3.900 s). The
    // tree is what was logged by then; the chain is looked up at its latest common time,
    // the newest odometry stamp.
    let at = START_NS + 3_899_000_000;
    let expect = csv(&truth("map", "camera_optical_frame", ODOM_NEWEST_NS, POINT));
    let out = diagnose(&data("bags/diagnose_mm_mount.mcap"), &ns(at), &expect, &[]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    let doc = json(&out);
    assert_eq!(doc["bag"]["clock"], "log", "{doc}");
    assert_eq!(doc["bag"]["lookup_ns"], ODOM_NEWEST_NS, "{doc}");
    assert!(
        doc["bag"]["reason"]
            .as_str()
            .unwrap()
            .contains("outside the bag's stamp range"),
        "{doc}"
    );
    assert_eq!(best(&doc).2, "translation_mm_as_m", "{doc}");
    assert_eq!(doc["explained"], true);
}

#[test]
fn the_clock_can_be_forced() {
    // 2 s as a log time: each edge as logged by then, looked up at the newest common stamp
    // (the samples logged at 2 s, stamped 2 ms before).
    let at = START_NS + 2 * S;
    let lookup = at - DELAY_NS;
    let expect = csv(&truth("map", "camera_optical_frame", lookup, POINT));
    let out = diagnose(
        &data("bags/diagnose_mm_mount.mcap"),
        &ns(at),
        &expect,
        &["--clock", "log"],
    );
    assert_eq!(out.status, 1, "{}", out.stderr);
    let doc = json(&out);
    assert_eq!(doc["bag"]["clock"], "log", "{doc}");
    assert_eq!(doc["bag"]["lookup_ns"], lookup, "{doc}");
    assert_eq!(best(&doc).2, "translation_mm_as_m", "{doc}");
    // A stamp outside the stamp range, asked for as a stamp, is refused.
    let out = diagnose(
        &data("bags/diagnose_mm_mount.mcap"),
        &ns(START_NS + 3_899_000_000),
        &expect,
        &["--clock", "stamp"],
    );
    assert_eq!(out.status, 2, "{}", out.stdout);
    assert!(
        out.stderr.contains("not a stamp of the bag"),
        "{}",
        out.stderr
    );
}

#[test]
fn a_time_in_neither_range_is_bad_input_naming_both_ranges() {
    let expect = csv(&truth(
        "map",
        "camera_optical_frame",
        START_NS + 2 * S,
        POINT,
    ));
    let out = diagnose(
        &data("bags/diagnose_mm_mount.mcap"),
        &ns(START_NS + 10 * S),
        &expect,
        &[],
    );
    assert_eq!(out.status, 2, "{}", out.stdout);
    for words in [
        "in neither range",
        "1699999999.998000000s",
        "1700000003.898000000s",
        "1700000000.000000000s",
        "1700000003.900000000s",
    ] {
        assert!(out.stderr.contains(words), "{words}: {}", out.stderr);
    }
    // A file that is no bag is bad input too, named.
    let dir = tempfile::tempdir().unwrap();
    let garbage = dir.path().join("garbage.mcap");
    std::fs::write(&garbage, b"not a bag at all").unwrap();
    let out = diagnose(garbage.to_str().unwrap(), "1.0", &expect, &[]);
    assert_eq!(out.status, 2, "{}", out.stdout);
    assert!(out.stderr.contains("garbage.mcap"), "{}", out.stderr);
}

#[test]
fn the_newest_odometry_used_past_its_data_is_named_from_a_bag() {
    // The mount is right; the odometry ends at 2.948 s and the program asked at 3.5 s:
    // it used map -> odom at 3.5 s and the newest odometry.
    let at = START_NS + 3_500_000_000;
    let in_odom = truth("odom", "camera_optical_frame", ODOM_NEWEST_NS, POINT);
    let observed: Vec<f64> = truth("map", "odom", at, &csv(&in_odom))
        .iter()
        .map(|v| (v * 1000.0).round() / 1000.0)
        .collect();
    let expect = csv(&truth("map", "camera_optical_frame", at, POINT));
    let out = diagnose(
        &data("bags/diagnose_stale_odom.mcap"),
        &ns(at),
        &expect,
        &["--observed", &csv(&observed)],
    );
    assert_eq!(out.status, 1, "{}", out.stderr);
    let doc = json(&out);
    assert_eq!(doc["bag"]["clock"], "stamp");
    assert_eq!(doc["explained"], true, "{doc}");
    assert_eq!(
        best(&doc),
        (
            "odom".into(),
            "base_link".into(),
            "stale_timestamp".into(),
            "correct".into()
        ),
        "{doc}"
    );
    let p = &doc["hypotheses"][0]["parameters"];
    assert_eq!(p["stamp_used_ns"], ODOM_NEWEST_NS);
    assert_eq!(p["stamp_right_ns"], at);
    assert_eq!(p["extrapolated"], true);
    assert!(doc["hypotheses"][0]["residual_after_m"].as_f64().unwrap() < 1e-3);
}

#[test]
fn the_recording_says_how_the_time_was_read_and_inspect_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("bag_diagnosis.rrd");
    let at = START_NS + 2 * S;
    let expect = csv(&truth("map", "camera_optical_frame", at, POINT));
    let rrd_arg = rrd.display().to_string();
    let (bag, at_arg) = (data("bags/diagnose_mm_mount.mcap"), ns(at));
    let args = [
        "--rrd",
        rrd_arg.as_str(),
        "diagnose",
        &bag,
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--at",
        &at_arg,
        "--point",
        POINT,
        "--expect",
        &expect,
    ];
    let out = run(&args);
    assert_eq!(out.status, 1, "{}", out.stderr);
    let inspected = run(&["inspect", "--json", &rrd_arg]);
    assert_eq!(inspected.status, 1, "{}", inspected.stderr);
    let doc = json(&inspected);
    assert_eq!(doc["kind"], "diagnosis");
    let lines = doc["program_lines"].as_array().unwrap();
    assert!(
        lines.iter().any(|l| {
            let text = l["text"].as_str().unwrap_or_default();
            text.contains("bag_time") && text.contains("read as a stamp")
        }),
        "{doc}"
    );
    assert!(
        doc.to_string().contains("translation_mm_as_m"),
        "inspect names the mistake: {doc}"
    );
}

/// The answers of Debian's tf2 (`BufferCore`) fed the same samples, by
/// `tests/bags/tf2_diagnose_answers.py`.
fn tf2_answers() -> serde_json::Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/diagnose_bag_tf2.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_bags_tree_answers_as_tf2_does_at_a_stamp_and_at_a_log_time() {
    let answers = tf2_answers();
    let bag = data(answers["bag"].as_str().unwrap());
    let point = csv(&numbers(&answers["point_m"]));
    let mut checked = 0;
    for case in answers["cases"].as_array().unwrap() {
        let clock = case["clock"].as_str().unwrap();
        let at = case["at_ns"].as_i64().map_or("latest".to_owned(), ns);
        let mut args = vec![
            "diagnose",
            &bag,
            "--target",
            "map",
            "--source",
            "camera_optical_frame",
            "--at",
            &at,
            "--point",
            &point,
        ];
        if case["at_ns"].is_i64() {
            args.extend(["--clock", clock]);
        }
        if case.get("error").is_some() {
            // tf2 refuses to extrapolate; the diagnosis takes the edge at its newest
            // sample instead, and says so.
            args.extend(["--expect", "0,0,0"]);
            let out = run(&args);
            assert_eq!(out.status, 1, "{at}: {}", out.stderr);
            assert!(
                out.stdout
                    .contains("note: odom -> base_link has no data after"),
                "{at}: {}",
                out.stdout
            );
            continue;
        }
        // Within a micrometre: tf2_py carries stamps as double seconds, so it looks up a
        // few hundred nanoseconds off at 1.7e9 s, and the robot moves at 0.5 m/s.
        let expect = csv(&numbers(&case["landed_m"]));
        args.extend(["--expect", &expect, "--tolerance", "1e-6"]);
        args.insert(0, "--json");
        let out = run(&args);
        assert_eq!(out.status, 0, "{clock} {at}: {}{}", out.stdout, out.stderr);
        let doc = json(&out);
        assert_eq!(doc["bag"]["clock"], clock, "{at}");
        let ours = doc["bag"]["lookup_ns"].as_i64().unwrap();
        let theirs = case["stamp_ns"].as_i64().unwrap();
        assert!(
            (ours - theirs).abs() < 1_000,
            "{clock} {at}: {ours} vs {theirs}"
        );
        checked += 1;
    }
    assert_eq!(checked, 7);
}

#[test]
fn the_bag_options_are_refused_on_a_tree_file() {
    let expect = csv(&truth(
        "map",
        "camera_optical_frame",
        START_NS + 2 * S,
        POINT,
    ));
    let tree = data("diagnose/bag_mm_mount.yaml");
    for (flag, value) in [("--cache", "5"), ("--clock", "log")] {
        let out = diagnose(&tree, &ns(START_NS + 2 * S), &expect, &[flag, value]);
        assert_eq!(out.status, 2, "{flag}: {}", out.stdout);
        assert!(
            out.stderr
                .contains(&format!("{flag} applies to a bag input only")),
            "{flag}: {}",
            out.stderr
        );
    }
}
