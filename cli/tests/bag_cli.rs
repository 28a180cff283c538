//! `frame-audit bag`: exit 0 when nothing reaches warning, 1 otherwise, 2 on a file that
//! cannot be read; `--json` prints the documented report.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bag(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/bags")
        .join(name)
}

fn run(args: &[&std::ffi::OsStr]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_frame-audit"))
        .arg("bag")
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn exit_status_follows_the_worst_finding() {
    // The clean robot's points wait 90 ms for their tf: advice at the default wait (a
    // lookup on arrival), nothing with a 100 ms wait.
    let (code, stdout, _) = run(&[bag("clean.mcap").as_os_str()]);
    assert_eq!(code, 0, "{stdout}");
    assert!(
        stdout.contains("[info] sensor_late map -> /target"),
        "{stdout}"
    );
    let (code, stdout, _) = run(&["--wait=100".as_ref(), bag("clean.mcap").as_os_str()]);
    assert_eq!(code, 0, "{stdout}");
    assert!(stdout.contains("no findings"), "{stdout}");
    // Past a wait the user gave, a late message is a warning.
    let (code, stdout, _) = run(&["--wait=50".as_ref(), bag("clean.mcap").as_os_str()]);
    assert_eq!(code, 1, "{stdout}");
    assert!(
        stdout.contains("[warn] sensor_late map -> /target"),
        "{stdout}"
    );
    let (code, stdout, _) = run(&[bag("fault_stall.mcap").as_os_str()]);
    assert_eq!(code, 1, "{stdout}");
    assert!(stdout.contains("stall odom -> base_link"), "{stdout}");
    let (code, _, stderr) = run(&[bag("garbage.mcap").as_os_str()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("garbage.mcap"), "{stderr}");
    let (code, _, stderr) = run(&[bag("empty.mcap").as_os_str()]);
    assert_eq!(code, 2, "{stderr}");
}

#[test]
fn json_report_parses_and_names_the_edge() {
    let (code, stdout, _) = run(&["--json".as_ref(), bag("fault_delay.mcap").as_os_str()]);
    assert_eq!(code, 1);
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("JSON");
    assert_eq!(json["findings"][0]["check"], "delay");
    assert_eq!(json["findings"][0]["parent"], "map");
    assert_eq!(json["findings"][0]["child"], "odom");
    assert!(json["bag"]["transforms"].as_u64().unwrap() > 100);
}

#[test]
fn many_bags_or_a_folder_give_a_combined_report() {
    let (code, stdout, _) = run(&[
        "--json".as_ref(),
        bag("clean.mcap").as_os_str(),
        bag("clean_db3.db3").as_os_str(),
    ]);
    assert_eq!(code, 0, "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("JSON");
    assert_eq!(json["bags"].as_array().unwrap().len(), 2);
    // The whole folder holds garbage and empty files: exit 2, every other bag reported.
    let (code, stdout, _) = run(&[bag("").as_os_str()]);
    assert_eq!(code, 2);
    assert!(stdout.contains("fault_cycle.mcap"), "{stdout}");
    assert!(stdout.contains("unreadable"), "{stdout}");
}

#[test]
fn topic_reads_another_transform_topic() {
    // /target is PointStamped, not TFMessage: named with --topic it is an unknown schema.
    let (code, stdout, _) = run(&[
        "--json".as_ref(),
        "--topic".as_ref(),
        "/target".as_ref(),
        bag("clean.mcap").as_os_str(),
    ]);
    assert_eq!(code, 1, "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("JSON");
    assert_eq!(json["findings"][0]["check"], "unknown_schema");
    assert_eq!(json["findings"][0]["child"], "/target");
}
