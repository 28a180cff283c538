//! The `frame-audit` command line.
//!
//! `frame-audit demo` runs the robot loop of `frame_audit::demo` (also run by
//! `examples/robot_loop.rs`) with one injected frame mistake, a recorder attached to its
//! tree, and writes a Rerun recording that shows at which hop the mistake appears.

use clap::{Parser, Subcommand};

#[path = "../examples/worked_fragments.rs"]
#[allow(dead_code)]
mod worked_fragments;

#[derive(Parser)]
#[command(
    name = "frame-audit",
    version,
    about = "Find coordinate-frame bugs in robotics code"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Audit a simulated robot (camera mount, optical frame, odometry) with one injected
    /// mistake, and write a recording to open in the Rerun viewer.
    #[cfg(feature = "rerun")]
    Demo {
        /// The mistake to inject: none, mm, optical, inverted, wxyz or stale.
        #[arg(long, default_value = "mm")]
        mistake: frame_audit::demo::Mistake,
        /// Where to write the recording.
        #[arg(long, default_value = "recordings/demo.rrd")]
        out: std::path::PathBuf,
    },
    /// Print the worked fragments of the frame-debugging checklist.
    Fragments,
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        #[cfg(feature = "rerun")]
        Command::Demo { mistake, out } => {
            let outcome = frame_audit::demo::run(mistake, &out)?;
            println!(
                "demo: injected mistake {mistake}; the gripper misses the cup by up to {:.3} m",
                outcome.worst_miss_m
            );
            if outcome.dropped_records > 0 {
                eprintln!("the recorder dropped {} records", outcome.dropped_records);
            }
            println!(
                "recording: {} (open it with `rerun {}`)",
                out.display(),
                out.display()
            );
        }
        Command::Fragments => fragments()?,
    }
    Ok(())
}

/// The two worked fragments of the checklist, as `examples/worked_fragments.rs` prints them.
fn fragments() -> anyhow::Result<()> {
    for line in worked_fragments::report()? {
        println!("{line}");
    }
    Ok(())
}
