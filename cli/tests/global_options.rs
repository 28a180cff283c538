//! Every command either honours each global option (`--json`, `--rrd`, `--spawn`,
//! `--evidence`) or refuses it with exit 2 and a sentence naming the option, and writes no
//! file it was asked for: an option is never silently ignored.

mod common;

use std::path::Path;

use common::{data, run};

/// Each command with arguments it succeeds (or reports findings) on, and which global
/// options it honours: `[--json, --rrd, --spawn, --evidence]`.
fn commands(dir: &Path) -> Vec<(&'static str, Vec<String>, [bool; 4])> {
    let robot = data("robot.yaml");
    let evidence = data("evidence/lookup_robot.json");
    let mut list = vec![
        ("fragments", vec![], [false, false, false, false]),
        ("check", vec![robot.clone()], [true; 4]),
        (
            "lookup",
            vec![robot.clone()]
                .into_iter()
                .chain(
                    ["--target", "odom", "--source", "base_link", "--at", "1.1"].map(String::from),
                )
                .collect(),
            [true; 4],
        ),
        (
            "trace",
            vec![robot.clone()]
                .into_iter()
                .chain(
                    [
                        "--target",
                        "odom",
                        "--source",
                        "base_link",
                        "--at",
                        "1.1",
                        "--point",
                        "1,2,3",
                    ]
                    .map(String::from),
                )
                .collect(),
            [true; 4],
        ),
        ("tree", vec![robot.clone()], [true; 4]),
        (
            "diagnose",
            [
                data("diagnose/inverted_mount.yaml").as_str(),
                "--target",
                "odom",
                "--source",
                "camera_link",
                "--at",
                "2.0",
                "--point",
                "0.5,0.2,2.0",
                "--expect",
                "3.0,0.2,0.3",
            ]
            .map(String::from)
            .to_vec(),
            [true; 4],
        ),
        (
            "bag",
            vec![data("bags/clean.mcap")],
            [true, true, false, false],
        ),
        (
            "compare",
            vec![evidence.clone(), evidence.clone()],
            [true, false, false, false],
        ),
    ];
    if cfg!(feature = "rerun") {
        let demo_out = dir.join("demo_out.rrd").display().to_string();
        list.push((
            "demo",
            vec!["--mistake".into(), "none".into(), "--out".into(), demo_out],
            [true, false, false, true],
        ));
        list.push((
            "inspect",
            vec![data("rrd/correct_before_evidence.rrd")],
            [true, false, false, false],
        ));
        list.push(("replay", vec![evidence], [true, true, false, true]));
    }
    list
}

#[test]
fn every_command_honours_or_refuses_every_global_option() {
    let dir = tempfile::tempdir().unwrap();
    for (command, args, honours) in commands(dir.path()) {
        for (column, option) in ["--json", "--rrd", "--spawn", "--evidence"]
            .iter()
            .enumerate()
        {
            let honoured = honours[column];
            // Spawning a viewer needs a display; only its refusal is tried.
            if honoured && *option == "--spawn" {
                continue;
            }
            let file = dir.path().join(format!("{command}{option}.out"));
            let mut argv: Vec<String> = vec![command.to_owned()];
            argv.extend(args.iter().cloned());
            argv.push((*option).to_owned());
            if matches!(*option, "--rrd" | "--evidence") {
                argv.push(file.display().to_string());
            }
            let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
            let out = run(&argv);
            let context = format!("{argv:?}\nstdout: {}\nstderr: {}", out.stdout, out.stderr);
            if honoured {
                assert_ne!(out.status, 2, "{context}");
                assert!(!out.stderr.contains("cannot honour"), "{context}");
                match *option {
                    "--json" => {
                        for line in out.stdout.lines().filter(|l| !l.trim().is_empty()) {
                            // One document, or one per line: either way each is JSON.
                            if serde_json::from_str::<serde_json::Value>(out.stdout.trim()).is_err()
                            {
                                serde_json::from_str::<serde_json::Value>(line)
                                    .unwrap_or_else(|e| panic!("{e}: {context}"));
                            }
                        }
                        assert!(!out.stdout.trim().is_empty(), "{context}");
                    }
                    "--evidence" => {
                        // A record that reads back, not merely a file.
                        frame_audit::evidence::EvidenceRecord::read_file(&file)
                            .unwrap_or_else(|e| panic!("{e}: {context}"));
                    }
                    _ => assert!(file.is_file(), "no {} written: {context}", file.display()),
                }
            } else {
                assert_eq!(out.status, 2, "{context}");
                assert!(
                    out.stderr
                        .contains(&format!("`frame-audit {command}` cannot honour {option}: ")),
                    "{context}"
                );
                assert!(
                    !file.exists(),
                    "{} written anyway: {context}",
                    file.display()
                );
            }
        }
    }
}

#[cfg(feature = "rerun")]
#[test]
fn demo_json_is_one_document_and_its_evidence_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("demo.rrd");
    let evidence = dir.path().join("demo.json");
    let out = run(&[
        "demo",
        "--mistake",
        "mm",
        "--out",
        rrd.to_str().unwrap(),
        "--evidence",
        evidence.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let doc = common::json(&out);
    assert_eq!(doc["ok"], true);
    assert_eq!(doc["mistake"], "mm");
    // A camera mount in millimetres read as metres misses by far more than a centimetre.
    assert!(doc["worst_miss_m"].as_f64().unwrap() > 0.01, "{doc}");
    assert_eq!(doc["recording"], rrd.display().to_string());
    let record = frame_audit::evidence::EvidenceRecord::read_file(&evidence).unwrap();
    assert_eq!(record.lookups.len(), 30);
    // The same evidence the recording carries: compare finds them equal.
    let same = run(&["compare", evidence.to_str().unwrap(), rrd.to_str().unwrap()]);
    assert_eq!(same.status, 0, "{}\n{}", same.stdout, same.stderr);
}
