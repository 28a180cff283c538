//! The interpreters the export tests run exported cases with, found the way the Rerun CLI
//! is (`FRAME_AUDIT_RERUN_CLI`): an environment variable, else the usual place.
//!
//! - `FRAME_AUDIT_TF2_PYTHON`: an interpreter with ROS tf2's Python bindings and SciPy
//!   (default `/usr/bin/python3`, Debian's, with `python3-tf2` and `python3-scipy`).
//! - `FRAME_AUDIT_MCAP_PYTHON`: an interpreter with PyPI's `mcap` and
//!   `mcap-ros2-support` (a venv; no default).
//!
//! When the variable is set (CI sets both) and the interpreter cannot import what it
//! needs, the test fails; when it is not set and the default cannot, the test says so on
//! stderr and passes without running Python.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

fn usable(python: &PathBuf, imports: &str) -> Result<(), String> {
    let output = Command::new(python)
        .args(["-c", &format!("import {imports}")])
        .output()
        .map_err(|e| format!("{} does not run: {e}", python.display()))?;
    if output.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{} cannot import {imports}: {}",
            python.display(),
            String::from_utf8_lossy(&output.stderr).trim()
        ))
    }
}

fn find(variable: &str, default: Option<&str>, imports: &str) -> Option<PathBuf> {
    if let Some(given) = std::env::var_os(variable) {
        let python = PathBuf::from(given);
        if let Err(why) = usable(&python, imports) {
            panic!("{variable} is set but unusable: {why}");
        }
        return Some(python);
    }
    let python = PathBuf::from(default?);
    match usable(&python, imports) {
        Ok(()) => Some(python),
        Err(why) => {
            eprintln!("skipped: {why} (set {variable} to run this part)");
            None
        }
    }
}

/// The interpreter with tf2 and SciPy, or `None` (said on stderr) when it is not set and
/// the default lacks them.
pub fn tf2_python() -> Option<PathBuf> {
    find(
        "FRAME_AUDIT_TF2_PYTHON",
        Some("/usr/bin/python3"),
        "tf2_py, rospy, geometry_msgs.msg, numpy, scipy.spatial.transform",
    )
}

/// The interpreter with the independent MCAP reader, or `None` when it is not set.
pub fn mcap_python() -> Option<PathBuf> {
    find("FRAME_AUDIT_MCAP_PYTHON", None, "mcap, mcap_ros2.decoder")
}

/// What one run of a script printed and how it exited.
pub struct Ran {
    pub status: i32,
    pub stdout: String,
    pub stderr: String,
}

pub fn run(python: &PathBuf, args: &[&str]) -> Ran {
    let output = Command::new(python)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{} does not run: {e}", python.display()));
    Ran {
        status: output.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}
