//! The `frame-audit` command line.
//!
//! `frame-audit demo` runs the robot loop of `frame_audit::demo` (also run by
//! `examples/robot_loop.rs`) with one injected frame mistake, a recorder attached to its
//! tree, and writes a Rerun recording that shows at which hop the mistake appears.
//! `check`, `lookup`, `trace`, `tree`, `bag` and `diagnose` audit the user's own robot
//! from a tree file, a URDF or a bag; `inspect` and `compare` read recordings and
//! evidence records back, `export` hands them to tf2 and `ros2 bag play` (one file per
//! command under `commands/`).

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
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
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let out = output::Output::new(&cli.output);
    if let Some(why) = matches
        .subcommand_name()
        .and_then(|name| output::refusal(name, &cli.output))
    {
        return output::Outcome::Err(output::BadInput(anyhow::anyhow!(why))).report(&out);
    }
    match cli.command {
        Command::Audit(command) => command.run(&out).report(&out),
        other => match run_builtin(other, &cli.output) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => output::Outcome::Err(output::BadInput(e)).report(&out),
        },
    }
}

fn run_builtin(command: Command, output: &output::OutputArgs) -> anyhow::Result<()> {
    match command {
        #[cfg(feature = "rerun")]
        Command::Demo { mistake, out } => {
            let outcome = demo::run(mistake, &out, output.evidence.as_deref())?;
            if output.json {
                println!(
                    "{}",
                    answer::to_json(&serde_json::json!({
                        "ok": true,
                        "mistake": mistake.to_string(),
                        "worst_miss_m": outcome.worst_miss_m,
                        "dropped_records": outcome.dropped_records,
                        "recording": out.display().to_string(),
                        "evidence": output.evidence.as_ref().map(|p| p.display().to_string()),
                    }))
                );
                return Ok(());
            }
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

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use super::Cli;
    use crate::output::HONOURED;

    /// A command missing from the table would take every global option silently.
    #[test]
    fn every_command_says_which_global_options_it_honours() {
        let commands: Vec<String> = Cli::command()
            .get_subcommands()
            .map(|c| c.get_name().to_owned())
            .filter(|name| name != "help")
            .collect();
        for name in &commands {
            assert!(
                HONOURED.iter().any(|(n, _)| n == name),
                "`{name}` is not in output::HONOURED"
            );
        }
        for (name, _) in HONOURED {
            // A feature-gated command (demo, inspect, replay) may be absent from this build.
            if !["demo", "inspect", "replay"].contains(name) {
                assert!(commands.iter().any(|c| c == name), "no command `{name}`");
            }
        }
    }
}
