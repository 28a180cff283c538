//! Running the real `frame-audit` binary on the files in `tests/data/`.

#![allow(dead_code)]

use std::path::PathBuf;

use assert_cmd::Command;

/// A file under the repository's `tests/data/`.
pub fn data(relative: &str) -> String {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/data");
    root.join(relative).display().to_string()
}

/// What one run printed and how it exited.
pub struct Run {
    pub status: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `frame-audit ARGS` with colours and progress off (its stdout is a pipe anyway).
pub fn run(args: &[&str]) -> Run {
    run_with_stdin(args, None)
}

pub fn run_with_stdin(args: &[&str], stdin: Option<&str>) -> Run {
    let mut command = Command::cargo_bin("frame-audit").expect("the binary is built");
    command.args(args).env("NO_COLOR", "1");
    if let Some(input) = stdin {
        command.write_stdin(input);
    }
    let output = command.output().expect("the binary runs");
    Run {
        status: output.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

/// The JSON document of a `--json` run.
pub fn json(run: &Run) -> serde_json::Value {
    serde_json::from_str(run.stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "not one JSON document ({e}):\n{}\nstderr: {}",
            run.stdout, run.stderr
        )
    })
}

pub fn numbers(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap_or_else(|| panic!("not an array: {value}"))
        .iter()
        .map(|v| v.as_f64().unwrap_or_else(|| panic!("not a number: {v}")))
        .collect()
}
