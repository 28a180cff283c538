//! `frame-audit bag --chain SOURCE TARGET`: the chain's net delay in the human report and
//! under `"chain"` in `--json`; a chain the bag's tree does not have is exit 2 with a
//! sentence naming both frames.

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
fn the_chain_is_in_the_report_and_the_json() {
    let chain = ["--chain".as_ref(), "camera_link".as_ref(), "map".as_ref()];
    let path = bag("chain_delay.mcap");
    let mut args: Vec<&std::ffi::OsStr> = chain.to_vec();
    args.push(path.as_os_str());
    let (code, stdout, _) = run(&args);
    assert_eq!(code, 0, "{stdout}");
    assert!(
        stdout.contains("chain camera_link -> map: camera_link -> base_link -> odom -> map"),
        "{stdout}"
    );
    assert!(stdout.contains("net delay avg"), "{stdout}");
    args.insert(0, "--json".as_ref());
    let (code, stdout, _) = run(&args);
    assert_eq!(code, 0);
    let json: serde_json::Value = serde_json::from_str(&stdout).expect("JSON");
    assert_eq!(json["chain"]["source"], "camera_link");
    assert_eq!(json["chain"]["target"], "map");
    assert_eq!(json["chain"]["edges"].as_array().unwrap().len(), 3);
    assert!(json["chain"]["net_delay_max_ms"].as_f64().unwrap() > 30.0);
}

#[test]
fn a_chain_with_no_path_is_exit_2_naming_both_frames() {
    let path = bag("fault_disconnected.mcap");
    let (code, _, stderr) = run(&[
        "--chain".as_ref(),
        "camera_optical_frame".as_ref(),
        "robot2/base_link".as_ref(),
        path.as_os_str(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("\"camera_optical_frame\" is connected to"),
        "{stderr}"
    );
    assert!(
        stderr.contains("\"robot2/base_link\" is connected to robot2/odom"),
        "{stderr}"
    );
}
