//! `frame-audit bag --chain SOURCE TARGET`: the chain's net delay in the human report and
//! under `"chain"` in `--json`; a chain the bag's tree does not have is exit 2 with a
//! sentence naming both frames.

mod common;

use common::{data, json, run};

#[test]
fn the_chain_is_in_the_report_and_the_json() {
    let path = data("bags/chain_delay.mcap");
    let out = run(&["bag", "--chain", "camera_link", "map", &path]);
    assert_eq!(out.status, 0, "{}", out.stdout);
    assert!(
        out.stdout
            .contains("chain camera_link -> map: camera_link -> base_link -> odom -> map"),
        "{}",
        out.stdout
    );
    assert!(out.stdout.contains("net delay avg"), "{}", out.stdout);
    let out = run(&["--json", "bag", "--chain", "camera_link", "map", &path]);
    assert_eq!(out.status, 0);
    let json = json(&out);
    assert_eq!(json["chain"]["source"], "camera_link");
    assert_eq!(json["chain"]["target"], "map");
    assert_eq!(json["chain"]["edges"].as_array().unwrap().len(), 3);
    assert!(json["chain"]["net_delay_max_ms"].as_f64().unwrap() > 30.0);
}

#[test]
fn a_chain_with_no_path_is_exit_2_naming_both_frames() {
    let path = data("bags/fault_disconnected.mcap");
    let out = run(&[
        "bag",
        "--chain",
        "camera_optical_frame",
        "robot2/base_link",
        &path,
    ]);
    assert_eq!(out.status, 2, "{}", out.stderr);
    assert!(
        out.stderr
            .contains("\"camera_optical_frame\" is connected to"),
        "{}",
        out.stderr
    );
    assert!(
        out.stderr
            .contains("\"robot2/base_link\" is connected to robot2/odom"),
        "{}",
        out.stderr
    );
}
