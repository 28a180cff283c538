//! `frame-audit perturb` on the repository's robots: the JSON contract of issue 19, the
//! numbers against the tree's own lookups, the seed, the tree file's `uncertainty`, the
//! exit statuses, and the evidence and recording that `replay` reproduces bit for bit.

mod common;

use std::collections::BTreeSet;

use common::{data, json, numbers, run};
use frame_audit::tree::LookupTime;
use frame_audit::{Stamp, spec};
use serde_json::Value;

const ROBOT: &str = "robot.yaml";

fn perturb(extra: &[&str]) -> common::Run {
    let file = data(ROBOT);
    let mut args = vec![
        "perturb",
        file.as_str(),
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--point",
        "0.1,-0.2,2.0",
        "--at",
        "1.15",
    ];
    args.extend_from_slice(extra);
    run(&args)
}

fn keys(value: &Value) -> BTreeSet<String> {
    value
        .as_object()
        .unwrap_or_else(|| panic!("not an object: {value}"))
        .keys()
        .cloned()
        .collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| (*s).to_owned()).collect()
}

fn matrix(value: &Value) -> [[f64; 3]; 3] {
    let rows = value.as_array().expect("rows");
    assert_eq!(rows.len(), 3, "{value}");
    std::array::from_fn(|i| {
        let row = numbers(&rows[i]);
        assert_eq!(row.len(), 3, "{value}");
        [row[0], row[1], row[2]]
    })
}

#[test]
fn json_has_exactly_the_issue_fields() {
    let out = perturb(&["--json", "--samples", "2000"]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let v = json(&out);
    assert_eq!(
        keys(&v),
        set(&[
            "target",
            "source",
            "at_ns",
            "point_m",
            "landed_m",
            "edges",
            "dominant",
            "linearized",
            "monte_carlo",
            "latency"
        ])
    );
    assert_eq!(
        v["latency"],
        Value::Null,
        "no --latency-ms: latency is null"
    );
    assert_eq!(v["at_ns"], 1_150_000_000_i64);
    let edges = v["edges"].as_array().unwrap();
    assert_eq!(edges.len(), 4);
    for edge in edges {
        assert_eq!(
            keys(edge),
            set(&[
                "parent",
                "child",
                "d_point_d_translation",
                "d_point_d_rotation",
                "translation_gain",
                "rotation_gain_m_per_rad"
            ])
        );
        matrix(&edge["d_point_d_translation"]);
        matrix(&edge["d_point_d_rotation"]);
        // A rigid chain carries a translation through rotations: 1 m per m.
        assert!((edge["translation_gain"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    }
    // Path order from the source: the first edge's child is the source frame.
    assert_eq!(edges[0]["child"], "camera_optical_frame");
    assert_eq!(edges[3]["parent"], "map");
    assert_eq!(keys(&v["dominant"]), set(&["parent", "child"]));
    assert_eq!(keys(&v["linearized"]), set(&["covariance_m2"]));
    let mc = &v["monte_carlo"];
    assert_eq!(
        keys(mc),
        set(&[
            "samples",
            "seed",
            "mean_m",
            "covariance_m2",
            "ellipsoid_95_half_axes_m",
            "variance_share"
        ])
    );
    assert_eq!(mc["samples"], 2000);
    assert_eq!(mc["seed"], 0);
    for share in mc["variance_share"].as_array().unwrap() {
        assert_eq!(keys(share), set(&["parent", "child", "share"]));
    }
    let with_latency = json(&perturb(&[
        "--json",
        "--samples",
        "100",
        "--latency-ms",
        "30",
    ]));
    let latency = &with_latency["latency"];
    assert_eq!(keys(latency), set(&["latency_ms", "moved_m", "per_edge"]));
    for edge in latency["per_edge"].as_array().unwrap() {
        assert_eq!(keys(edge), set(&["parent", "child", "moved_m"]));
    }
}

/// The robot's tree, as the command reads it.
fn tree() -> frame_audit::tree::FrameTree {
    let path = data(ROBOT);
    let file = spec::read_path(std::path::Path::new(&path)).unwrap();
    spec::to_tree(&file, &path).unwrap()
}

fn landed(at_s: f64) -> [f64; 3] {
    tree()
        .lookup(
            "map",
            "camera_optical_frame",
            LookupTime::At(Stamp::from_secs_f64(at_s).unwrap()),
        )
        .unwrap()
        .apply_point([0.1, -0.2, 2.0])
}

#[test]
fn the_numbers_agree_with_the_trees_own_lookups() {
    let v = json(&perturb(&[
        "--json",
        "--latency-ms",
        "30",
        "--samples",
        "20000",
    ]));
    let at = landed(1.15);
    let got = numbers(&v["landed_m"]);
    for (g, a) in got.iter().zip(at) {
        assert!((g - a).abs() < 1e-12, "{got:?} vs {at:?}");
    }
    // odom -> base_link is the only dynamic edge: 30 ms late is the chain at 1.12 s.
    let then = landed(1.12);
    let moved = (0..3)
        .map(|i| (then[i] - at[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let latency = &v["latency"];
    assert!((latency["moved_m"].as_f64().unwrap() - moved).abs() < 1e-12);
    let per_edge = latency["per_edge"].as_array().unwrap();
    assert_eq!(per_edge.len(), 1);
    assert_eq!(
        (&per_edge[0]["parent"], &per_edge[0]["child"]),
        (&Value::from("odom"), &Value::from("base_link"))
    );
    // The Monte Carlo mean stays on the point within 5 standard errors of the linearised
    // spread, and the two covariances' traces agree within 5 standard errors of a trace.
    let (linear, sampled) = (
        matrix(&v["linearized"]["covariance_m2"]),
        matrix(&v["monte_carlo"]["covariance_m2"]),
    );
    let n = 20000.0;
    let trace = |c: &[[f64; 3]; 3]| c[0][0] + c[1][1] + c[2][2];
    let mean = numbers(&v["monte_carlo"]["mean_m"]);
    for (i, (m, a)) in mean.iter().zip(at).enumerate() {
        assert!((m - a).abs() < 5.0 * (linear[i][i] / n).sqrt());
    }
    assert!((trace(&sampled) - trace(&linear)).abs() < 5.0 * trace(&linear) * (2.0 / n).sqrt());
    // The 95 % half-axes: sqrt(7.8147 λ), their squares summing to 7.8147 × the trace.
    let axes = numbers(&v["monte_carlo"]["ellipsoid_95_half_axes_m"]);
    assert!(axes.windows(2).all(|w| w[0] >= w[1]));
    let sum: f64 = axes.iter().map(|a| a * a).sum();
    assert!((sum - 7.814_727_903_251_178 * trace(&sampled)).abs() < 1e-9 * sum);
}

#[test]
fn a_seed_gives_the_same_run_and_another_seed_another() {
    let a = perturb(&["--json", "--samples", "500", "--seed", "9"]);
    let b = perturb(&["--json", "--samples", "500", "--seed", "9"]);
    let c = perturb(&["--json", "--samples", "500", "--seed", "10"]);
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(json(&a)["monte_carlo"], json(&c)["monte_carlo"]);
    assert_eq!(json(&a)["edges"], json(&c)["edges"]);
}

#[test]
fn the_tree_files_uncertainty_sets_its_edges_noise() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(data(ROBOT)).unwrap().replace(
        "    authority: calibration.yaml\n",
        "    authority: calibration.yaml\n    uncertainty: {translation_mm: 20.0, rotation_deg: 2.0}\n",
    );
    let path = dir.path().join("robot.yaml");
    std::fs::write(&path, text).unwrap();
    let path = path.display().to_string();
    let args = |file: &str| {
        vec![
            "perturb".to_owned(),
            file.to_owned(),
            "--target".into(),
            "map".into(),
            "--source".into(),
            "camera_optical_frame".into(),
            "--point".into(),
            "0.1,-0.2,2.0".into(),
            "--at".into(),
            "1.15".into(),
            "--samples".into(),
            "4000".into(),
            "--json".into(),
        ]
    };
    let share_of_mount = |file: &str| {
        let a = args(file);
        let v = json(&run(&a.iter().map(String::as_str).collect::<Vec<_>>()));
        v["monte_carlo"]["variance_share"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["child"] == "camera_link")
            .unwrap()["share"]
            .as_f64()
            .unwrap()
    };
    let (plain, uncertain) = (share_of_mount(&data(ROBOT)), share_of_mount(&path));
    assert!(plain < 0.4, "with every edge alike the mount has {plain}");
    assert!(
        uncertain > 0.95,
        "with its own 20 mm, 2 deg the mount has {uncertain}"
    );
    let text = run(&args(&path)[..12]
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>())
    .stdout;
    assert!(
        text.contains("1 with the tree file's own uncertainty"),
        "{text}"
    );
}

#[test]
fn the_human_report_ranks_names_the_dominant_edge_and_the_lag() {
    let out = perturb(&["--samples", "1000", "--latency-ms", "30"]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let text = out.stdout;
    assert!(text.contains("Dominant edge: map -> odom"), "{text}");
    assert!(text.contains("95 % ellipsoid half-axes"), "{text}");
    assert!(
        text.contains("A 30 ms lag on odom -> base_link moves the point"),
        "{text}"
    );
}

#[test]
fn bad_input_exits_2_and_an_unanswerable_lookup_exits_1() {
    for (extra, named) in [
        (&["--sigma-mm", "-1"][..], "--sigma-mm -1"),
        (&["--sigma-deg", "nan"], "--sigma-deg NaN"),
        (&["--samples", "0"], "at least 2 samples, got 0"),
        (&["--latency-ms", "-5"], "got -5"),
    ] {
        let out = perturb(extra);
        assert_eq!(out.status, 2, "{extra:?}: {}", out.stderr);
        assert!(out.stderr.contains(named), "{extra:?}: {}", out.stderr);
    }
    // Past the data (1.0 s .. 1.2 s): the lookup refuses to extrapolate.
    let late = run(&[
        "perturb",
        &data(ROBOT),
        "--target",
        "map",
        "--source",
        "camera_link",
        "--point",
        "0,0,0",
        "--at",
        "1.5",
    ]);
    assert_eq!(late.status, 1, "{}", late.stderr);
    // 300 ms before 1.15 s is before the oldest sample.
    let lag = perturb(&["--latency-ms", "300"]);
    assert_eq!(lag.status, 1, "{}", lag.stderr);
    assert!(lag.stderr.contains("odom -> base_link"), "{}", lag.stderr);
}

#[test]
fn a_urdf_arm_runs_with_every_gain_one_per_metre() {
    let out = run(&[
        "perturb",
        &data("urdf/arm.urdf"),
        "--target",
        "world",
        "--source",
        "tool0",
        "--point",
        "0,0,0.1",
        "--joint",
        "shoulder_pan_joint=0.5",
        "--samples",
        "1000",
        "--json",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let v = json(&out);
    let edges = v["edges"].as_array().unwrap();
    assert!(edges.len() >= 6);
    assert!(
        edges
            .iter()
            .all(|e| (e["translation_gain"].as_f64().unwrap() - 1.0).abs() < 1e-9)
    );
}

#[test]
fn the_evidence_and_the_recording_replay_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, evidence) = (dir.path().join("p.rrd"), dir.path().join("p.json"));
    let (rrd, evidence) = (rrd.display().to_string(), evidence.display().to_string());
    let out = perturb(&[
        "--samples",
        "3000",
        "--seed",
        "5",
        "--latency-ms",
        "30",
        "--rrd",
        &rrd,
        "--evidence",
        &evidence,
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let record = frame_audit::evidence::EvidenceRecord::read_file(&evidence).unwrap();
    let kept = record
        .perturbation
        .as_ref()
        .expect("the perturbation is in the evidence");
    assert_eq!(kept.request.draws.seed, 5);
    assert_eq!(kept.monte_carlo.samples, 3000);
    for file in [&evidence, &rrd] {
        let replayed = run(&["replay", file, "--json"]);
        assert_eq!(replayed.status, 0, "{file}: {}", replayed.stdout);
        let v = json(&replayed);
        assert_eq!(v["perturbation"]["reproduced"], true, "{file}: {v}");
        assert_eq!(v["perturbation"]["seed"], 5);
        let text = run(&["replay", file]).stdout;
        assert!(
            text.contains("perturbation test (seed 5, 3000 samples): reproduced bit for bit"),
            "{text}"
        );
    }
    // inspect reads the recording and shows its perturbation test, as perturb printed it.
    let inspected = run(&["inspect", &rrd]);
    assert!(
        inspected.status == 0 || inspected.status == 1,
        "{}",
        inspected.stderr
    );
    assert!(
        inspected
            .stdout
            .contains("perturbation test (seed 5, 3000 samples):"),
        "{}",
        inspected.stdout
    );
    let inspected = json(&run(&["inspect", &rrd, "--json"]));
    assert_eq!(inspected["perturbation"]["monte_carlo"]["seed"], 5);
    let dominant = kept.sensitivity.dominant().expect("a dominant edge");
    assert_eq!(
        inspected["perturbation"]["dominant"]["child"],
        dominant.child.as_str(),
        "{inspected}"
    );
    // A number changed by one ulp in the record is found.
    let mut edited: Value =
        serde_json::from_str(&std::fs::read_to_string(&evidence).unwrap()).unwrap();
    let x = edited["perturbation"]["monte_carlo"]["mean_m"][0]
        .as_f64()
        .unwrap();
    edited["perturbation"]["monte_carlo"]["mean_m"][0] =
        Value::from(f64::from_bits(x.to_bits() + 1));
    let edited_path = dir.path().join("edited.json");
    std::fs::write(&edited_path, edited.to_string()).unwrap();
    let replayed = run(&["replay", &edited_path.display().to_string(), "--json"]);
    assert_eq!(replayed.status, 1, "{}", replayed.stdout);
    assert_eq!(json(&replayed)["perturbation"]["reproduced"], false);
}

#[test]
fn the_recording_input_makes_the_tree_from_its_recorded_edges() {
    let dir = tempfile::tempdir().unwrap();
    let evidence = dir.path().join("lookup.json").display().to_string();
    let looked = run(&[
        "lookup",
        &data(ROBOT),
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--at",
        "1.15",
        "--evidence",
        &evidence,
    ]);
    assert_eq!(looked.status, 0, "{}", looked.stderr);
    let from_file = json(&perturb(&["--json", "--samples", "200"]));
    let from_record = run(&[
        "perturb",
        &evidence,
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--point",
        "0.1,-0.2,2.0",
        "--at",
        "1.15",
        "--samples",
        "200",
        "--json",
    ]);
    assert_eq!(from_record.status, 0, "{}", from_record.stderr);
    let from_record = json(&from_record);
    assert_eq!(from_record["landed_m"], from_file["landed_m"]);
    assert_eq!(from_record["monte_carlo"], from_file["monte_carlo"]);
}

#[test]
fn an_older_evidence_record_without_a_perturbation_still_reads() {
    for name in ["evidence/lookup_robot.json", "evidence/check_mistakes.json"] {
        let record = frame_audit::evidence::EvidenceRecord::read_file(data(name)).unwrap();
        assert!(record.perturbation.is_none());
    }
}

#[test]
fn a_bag_is_perturbed_at_its_tree_as_diagnose_reads_it() {
    let out = run(&[
        "perturb",
        &data("bags/diagnose_stale_odom.mcap"),
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--point",
        "1,0,0",
        "--latency-ms",
        "30",
        "--samples",
        "1000",
        "--json",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let v = json(&out);
    let edges: Vec<(&str, &str)> = v["edges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["parent"].as_str().unwrap(), e["child"].as_str().unwrap()))
        .collect();
    assert_eq!(edges, [("base_link", "camera_link"), ("odom", "base_link")]);
    // Only odometry is dynamic; read 30 ms late it moves the point.
    let per_edge = v["latency"]["per_edge"].as_array().unwrap();
    assert_eq!(per_edge.len(), 1);
    assert_eq!(per_edge[0]["child"], "base_link");
    assert!(v["latency"]["moved_m"].as_f64().unwrap() > 0.0);
}
