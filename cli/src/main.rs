//! The `frame-audit` command line.
//!
//! `frame-audit demo` runs the robot loop of `frame_audit::demo` (also run by
//! `examples/robot_loop.rs`) with one injected frame mistake, a recorder attached to its
//! tree, and writes a Rerun recording that shows at which hop the mistake appears.
//! `check`, `lookup`, `trace`, `tree`, `bag` and `diagnose` audit the user's own robot
//! from a tree file, a URDF or a bag; `inspect` and `compare` read recordings and
//! evidence records back (one file per command under `commands/`).

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use output::Report as _;

mod answer;
mod commands;
#[cfg(feature = "rerun")]
mod demo;
mod input;
mod output;
mod recording;

#[path = "../../examples/worked_fragments.rs"]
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
    #[command(flatten)]
    output: output::OutputArgs,
}

// Parsed once per run: the size of the largest variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Audit a simulated robot (camera mount, optical frame, odometry) with one injected
    /// mistake, and write a recording to open in the Rerun viewer.
    #[cfg(feature = "rerun")]
    Demo {
        /// The mistake to inject: none, mm, optical, inverted, wxyz or stale.
        #[arg(long, default_value = "mm")]
        mistake: demo::Mistake,
        /// Where to write the recording.
        #[arg(long, default_value = "recordings/demo.rrd")]
        out: std::path::PathBuf,
    },
    /// Print the worked fragments of the frame-debugging checklist.
    Fragments,
    #[command(flatten)]
    Audit(commands::Command),
}

/// A closed pipe (`frame-audit inspect F | head`) ends the program quietly, as it does any
/// Unix tool, instead of making the next `println!` panic.
#[cfg(unix)]
fn end_quietly_on_a_closed_pipe() {
    // SAFETY: sets the default disposition of one signal, before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    #[cfg(unix)]
    end_quietly_on_a_closed_pipe();
    let cli = Cli::parse();
    let out = output::Output::new(&cli.output);
    match cli.command {
        Command::Audit(command) => command.run(&out).report(&out),
        other => match run_builtin(other) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {}", output::message_of(&e));
                ExitCode::from(2)
            }
        },
    }
}

fn run_builtin(command: Command) -> anyhow::Result<()> {
    match command {
        #[cfg(feature = "rerun")]
        Command::Demo { mistake, out } => {
            let outcome = demo::run(mistake, &out)?;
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
        // `main` runs the audit commands itself, with their exit statuses.
        Command::Audit(_) => {}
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
