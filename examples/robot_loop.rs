//! Auditing an existing robot loop by adding one line. The loop (in
//! `demo::reach_loop` in `cli/src/demo.rs`, shown below in outline) is ordinary tf-style code: a
//! camera sees a cup, the detection is mapped into the odometry frame with
//! `tree.lookup(..)`, and the gripper reaches for it. It knows nothing of recording.
//!
//! ```text
//! tree.set_static_transform(&robot.mount()?)?;
//! tree.set_static_transform(&robot.optical()?)?;
//! for tick in 0..TICKS {
//!     tree.set_transform(&robot.odom_from_base(tick)?)?;
//!     let odom_from_optical = tree.lookup("odom", "camera_optical_frame", stamp(tick))?;
//!     let target = odom_from_optical.apply_point(robot.detect(tick)?);
//!     // ... send the gripper to `target`
//! }
//! ```
//!
//! ```sh
//! cargo run --release --example robot_loop -- --mistake mm --out recordings/mm_as_m.rrd
//! ```
//!
//! `--mistake` injects one frame mistake (`none`, `mm`, `optical`, `inverted`, `wxyz`,
//! `stale`); the recording shows at which hop the reach goes wrong. `frame-audit demo`
//! runs the same loop.

use std::path::PathBuf;

use anyhow::Context as _;
// The demo robot is the command line's; the example shares its file.
#[path = "../cli/src/demo.rs"]
#[allow(dead_code)] // the command line uses the rest
mod demo;

use demo::{Mistake, SimulatedRobot};
use frame_audit::record::Recorder;
use frame_audit::tree::FrameTree;

#[derive(clap::Parser)]
struct Args {
    /// The frame mistake to inject: none, mm, optical, inverted, wxyz or stale.
    #[arg(long, default_value = "mm")]
    mistake: Mistake,
    /// Where to write the recording.
    #[arg(long, default_value = "recordings/robot_loop.rrd")]
    out: PathBuf,
}

fn main() -> anyhow::Result<()> {
    let args = <Args as clap::Parser>::parse();
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let recorder = Recorder::to_file(&args.out, demo::recorder_options()?)
        .with_context(|| format!("opening {}", args.out.display()))?;

    let tree = FrameTree::new();
    tree.attach(&recorder); // <- the one added line: every insert and lookup is recorded

    let robot = SimulatedRobot::new(args.mistake);
    // Optional: the program's own view on the same timelines (the gripper's goal, the cup,
    // a line when the reaches start missing): `Recorder::log_target`, `log_observed` and
    // `log_event`.
    let mut log = demo::ReachLog::new(&recorder);
    let worst_m = demo::reach_loop(&tree, &robot, |reach| log.reach(reach))?;
    log.finish(worst_m);
    recorder.flush()?;
    println!(
        "mistake {}: the gripper misses the cup by up to {worst_m:.3} m; recording written to {}",
        args.mistake,
        args.out.display()
    );
    Ok(())
}
