//! The `frame-audit` command line.
//!
//! `frame-audit demo` runs the instrumented robot loop of `examples/robot_loop.rs` with one
//! injected frame mistake and writes a Rerun recording that shows at which hop it appears.

use clap::{Parser, Subcommand};

#[cfg(feature = "rerun")]
#[path = "../examples/robot_loop.rs"]
#[allow(dead_code)]
mod robot_loop;

mod bag_command;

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
        /// The mistake to inject.
        #[arg(long, value_enum, default_value = "mm")]
        mistake: robot_loop::Mistake,
        /// Where to write the recording.
        #[arg(long, default_value = "recordings/demo.rrd")]
        out: std::path::PathBuf,
    },
    /// Print the worked fragments of the frame-debugging checklist.
    Fragments,
    /// Audit ROS 2 bags (MCAP, sqlite3 .db3, rosbag2 directories) for every frame problem:
    /// exit 0 when nothing reaches warning, 1 otherwise, 2 on a file that cannot be read.
    Bag(bag_command::BagArgs),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        #[cfg(feature = "rerun")]
        Command::Demo { mistake, out } => {
            let worst_m = robot_loop::run(mistake, &out)?;
            println!(
                "demo: injected mistake {mistake:?}; the gripper misses the cup by up to {worst_m:.3} m"
            );
            println!(
                "recording: {} (open it with `rerun {}`)",
                out.display(),
                out.display()
            );
        }
        Command::Fragments => fragments()?,
        Command::Bag(args) => std::process::exit(bag_command::run(&args)?),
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
