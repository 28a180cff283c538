//! Where and how results are printed: JSON or text, colours only on a terminal, and the
//! exit status.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use frame_audit::check::Severity;

/// The flags every command takes.
#[derive(Debug, Clone, clap::Args)]
pub struct OutputArgs {
    /// Print one JSON document on stdout (one per line for `lookup --queries`).
    #[arg(long, global = true)]
    pub json: bool,
    /// Record what the command did to this Rerun file (.rrd).
    #[arg(long, global = true, value_name = "PATH")]
    pub rrd: Option<PathBuf>,
    /// Open the Rerun viewer and stream what the command did to it.
    #[arg(long, global = true)]
    pub spawn: bool,
    /// Also write the recording's evidence record (exact edges, queries, outputs,
    /// tolerances, findings) as one JSON file here.
    #[arg(long, global = true, value_name = "PATH")]
    pub evidence: Option<PathBuf>,
}

/// The options every command takes (`OutputArgs`), in the order of [`HONOURED`]'s columns.
pub const GLOBAL_OPTIONS: [&str; 4] = ["--json", "--rrd", "--spawn", "--evidence"];

/// What a command does with one global option.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Support {
    /// The command does what the option asks.
    Honoured,
    /// The command cannot, for this reason (it exits 2 before doing anything).
    Refused(&'static str),
}

use Support::{Honoured, Refused};

const NO_RECORDING: &str = "it reads recordings and writes none";
const NO_EVIDENCE_READ: &str = "it reads evidence and writes none";

/// Which command honours which global option (`--json`, `--rrd`, `--spawn`, `--evidence`):
/// the one place that says so. An option a command cannot honour is refused with exit 2
/// instead of being ignored: a user who asked for a file and got none was told nothing.
pub const HONOURED: &[(&str, [Support; 4])] = &[
    (
        "demo",
        [
            Honoured,
            Refused("it writes its recording to --out PATH"),
            Refused("it writes its recording to --out PATH; open it with `rerun PATH`"),
            Honoured,
        ],
    ),
    (
        "fragments",
        [
            Refused("it prints the checklist's worked fragments as prose"),
            Refused("it prints text and records nothing"),
            Refused("it prints text and records nothing"),
            Refused("it prints text and records nothing"),
        ],
    ),
    ("check", [Honoured; 4]),
    ("lookup", [Honoured; 4]),
    ("trace", [Honoured; 4]),
    ("tree", [Honoured; 4]),
    ("diagnose", [Honoured; 4]),
    ("perturb", [Honoured; 4]),
    (
        "bag",
        [
            Honoured,
            Honoured,
            Refused(
                "it writes its recording to a file only; give --rrd PATH and open it with `rerun PATH`",
            ),
            Refused(
                "a bag audit makes no lookups, so it has no evidence record; its findings are in --json",
            ),
        ],
    ),
    (
        "diff",
        [
            Honoured,
            Honoured,
            Refused(
                "it writes its recording to a file only; give --rrd PATH and open it with `rerun PATH`",
            ),
            Refused(
                "a diff makes no lookups, so it has no evidence record; its differences are in --json",
            ),
        ],
    ),
    (
        "inspect",
        [
            Honoured,
            Refused(NO_RECORDING),
            Refused(NO_RECORDING),
            Refused("it reads recordings and writes no evidence; replay --evidence PATH does"),
        ],
    ),
    (
        "compare",
        [
            Honoured,
            Refused(NO_EVIDENCE_READ),
            Refused(NO_EVIDENCE_READ),
            Refused(NO_EVIDENCE_READ),
        ],
    ),
    (
        "replay",
        [
            Honoured,
            Honoured,
            Refused(
                "it writes its recording to a file only; give --rrd PATH and open it with `rerun PATH`",
            ),
            Honoured,
        ],
    ),
    (
        "export",
        [
            Honoured,
            Refused("it writes a tf2 script (--tf2) and a bag (--mcap), not a recording"),
            Refused("it writes a tf2 script (--tf2) and a bag (--mcap), not a recording"),
            Refused("it reads evidence and writes none"),
        ],
    ),
];

/// The first global option given to `command` that it cannot honour, as the sentence to
/// print: `` `frame-audit bag` cannot honour --evidence: ... ``. `None` when every option
/// given is honoured (or `command` is not in the table, which a test rules out).
pub fn refusal(command: &str, args: &OutputArgs) -> Option<String> {
    let (_, supports) = HONOURED.iter().find(|(name, _)| *name == command)?;
    let given = [
        args.json,
        args.rrd.is_some(),
        args.spawn,
        args.evidence.is_some(),
    ];
    GLOBAL_OPTIONS
        .iter()
        .zip(given)
        .zip(supports)
        .find_map(|((option, given), support)| match support {
            Refused(why) if given => Some(format!(
                "`frame-audit {command}` cannot honour {option}: {why}"
            )),
            _ => None,
        })
}

/// How a command prints.
#[derive(Debug, Clone)]
pub struct Output {
    /// JSON instead of text.
    pub json: bool,
    /// Colours (stdout is a terminal and `NO_COLOR` is not set).
    pub color: bool,
    /// Whether long runs may show a progress bar (stdout and stderr are terminals).
    pub progress: bool,
    /// `--rrd`.
    pub rrd: Option<PathBuf>,
    /// `--spawn`.
    pub spawn: bool,
    /// `--evidence`.
    pub evidence: Option<PathBuf>,
}

impl Output {
    pub fn new(args: &OutputArgs) -> Output {
        let terminal = std::io::stdout().is_terminal();
        Output {
            json: args.json,
            color: terminal && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()),
            progress: terminal && std::io::stderr().is_terminal(),
            rrd: args.rrd.clone(),
            spawn: args.spawn,
            evidence: args.evidence.clone(),
        }
    }

    /// `text` in the severity's colour, on a terminal.
    pub fn severity(&self, severity: Severity, text: &str) -> String {
        let code = match severity {
            Severity::Error => "1;31",
            Severity::Warn => "33",
            Severity::Info => "36",
        };
        self.paint(code, text)
    }

    /// `text` in bold, on a terminal.
    pub fn bold(&self, text: &str) -> String {
        self.paint("1", text)
    }

    fn paint(&self, code: &str, text: &str) -> String {
        if self.color {
            format!("\x1b[{code}m{text}\x1b[0m")
        } else {
            text.to_owned()
        }
    }

    /// A progress bar on stderr for `len` steps, shown only on a terminal and only when
    /// the run is long enough to need one.
    pub fn progress_bar(&self, len: usize, what: &str) -> indicatif::ProgressBar {
        const WORTH_A_BAR: usize = 2_000;
        if !self.progress || self.json || len < WORTH_A_BAR {
            return indicatif::ProgressBar::hidden();
        }
        let bar = indicatif::ProgressBar::new(len as u64);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_owned());
        bar
    }
}

/// What a command concluded: the exit status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Nothing reached the failure threshold (exit 0).
    Clean,
    /// A finding or a failed answer (exit 1).
    Findings,
    /// Some input could not be read, and the command has already said so in its report
    /// (exit 2; a combined bag report with unreadable bags).
    Unreadable,
}

/// A command's outcome: a status, or input it could not use (exit 2).
pub type Outcome = Result<Status, BadInput>;

/// Input the command could not use: a malformed file, an unknown flag value.
#[derive(Debug)]
pub struct BadInput(pub anyhow::Error);

impl<E: Into<anyhow::Error>> From<E> for BadInput {
    fn from(error: E) -> BadInput {
        BadInput(error.into())
    }
}

pub trait Report {
    fn report(self, out: &Output) -> ExitCode;
}

impl Report for Outcome {
    fn report(self, out: &Output) -> ExitCode {
        match self {
            Ok(Status::Clean) => ExitCode::SUCCESS,
            Ok(Status::Findings) => ExitCode::from(1),
            Ok(Status::Unreadable) => ExitCode::from(2),
            Err(BadInput(error)) => {
                let message = message_of(&error);
                if out.json {
                    println!("{}", crate::answer::error_json("invalid_input", &message));
                }
                eprintln!("error: {message}");
                ExitCode::from(2)
            }
        }
    }
}

/// The error and its causes on one line, like `{error:#}`, but without a cause the line
/// already holds: the library's messages name their source, so `{:#}` would print it twice.
pub fn message_of(error: &anyhow::Error) -> String {
    let mut message = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if message.contains(&text) {
            continue;
        }
        if !message.is_empty() {
            message.push_str(": ");
        }
        message.push_str(&text);
    }
    message
}

#[cfg(test)]
mod tests {
    use super::message_of;

    /// An error whose message names its source, as the library's errors do.
    #[derive(Debug)]
    struct Outer {
        source: std::io::Error,
    }

    impl std::fmt::Display for Outer {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "outer: {}", self.source)
        }
    }

    impl std::error::Error for Outer {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.source)
        }
    }

    #[test]
    fn a_cause_the_message_already_names_is_not_repeated() {
        let io = std::io::Error::other("disk on fire");
        let error = anyhow::Error::new(Outer { source: io }).context("reading f.rrd");
        assert_eq!(message_of(&error), "reading f.rrd: outer: disk on fire");
        let plain = anyhow::anyhow!("inner").context("outer");
        assert_eq!(message_of(&plain), "outer: inner");
    }
}
