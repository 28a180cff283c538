//! `--rrd PATH` writes a recording the official Rerun CLI accepts; `--spawn` without a
//! viewer says how to get one.

#![cfg(feature = "rerun")]

mod common;

use std::path::{Path, PathBuf};

use common::{data, run, run_with_stdin};

/// The official Rerun CLI: `FRAME_AUDIT_RERUN_CLI`, else the project's shared copy beside
/// the repository.
fn rerun_cli() -> Option<PathBuf> {
    let beside = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/tools/rerun");
    std::env::var_os("FRAME_AUDIT_RERUN_CLI")
        .map(PathBuf::from)
        .into_iter()
        .chain([beside, PathBuf::from("/work/shared/tools/rerun")])
        .find(|p| p.is_file())
}

fn verify(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    assert!(
        bytes.len() > 100,
        "{} holds {} bytes",
        path.display(),
        bytes.len()
    );
    match rerun_cli() {
        Some(cli) => {
            let out = std::process::Command::new(&cli)
                .args(["rrd", "verify"])
                .arg(path)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "rerun rrd verify {}: {}{}",
                path.display(),
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            );
        }
        None => eprintln!(
            "no Rerun CLI here: {} was only checked for content",
            path.display()
        ),
    }
}

#[test]
fn lookup_check_and_trace_write_recordings_rerun_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let robot = data("robot.yaml");
    let cases: [(&str, Vec<&str>); 3] = [
        (
            "lookup",
            vec!["--target", "map", "--source", "camera_optical_frame"],
        ),
        ("check", vec![]),
        (
            "trace",
            vec![
                "--target",
                "map",
                "--source",
                "camera_optical_frame",
                "--point",
                "0,0,1",
                "--expect",
                "3,1,0.3",
            ],
        ),
    ];
    for (command, extra) in cases {
        let path = dir.path().join(format!("{command}.rrd"));
        let mut args = vec![command, robot.as_str()];
        args.extend(extra);
        args.extend(["--rrd", path.to_str().unwrap()]);
        let out = run(&args);
        assert!(out.status <= 1, "{command}: {}", out.stderr);
        assert!(
            out.stderr.contains("recording: "),
            "{command}: {}",
            out.stderr
        );
        verify(&path);
    }
}

#[test]
fn spawn_without_a_viewer_gives_a_hint() {
    let mut command = assert_cmd::Command::cargo_bin("frame-audit").unwrap();
    let out = command
        .args([
            "lookup",
            &data("robot.yaml"),
            "--target",
            "map",
            "--source",
            "odom",
            "--spawn",
        ])
        .env("PATH", "")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the Rerun viewer is not installed"),
        "{stderr}"
    );
    assert!(stderr.contains("pip install rerun-sdk==0.36.3"), "{stderr}");
    let _ = run_with_stdin;
}
