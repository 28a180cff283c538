//! Findings a recording holds only as lines of its findings log: a bag audit's
//! (`findings`), written by `record::record_bag` as
//! `[severity] check parent -> child xCOUNT: message` at the first occurrence's log time
//! and, for a finding that repeats, `[severity] check parent -> child: last of COUNT
//! occurrences` at the last one's; and the program's own lines (`findings/program`),
//! among them what a command found in its input file (a joint past its limits).

use serde::Serialize;

use super::columns::Table;
use crate::record::layout::TIMELINE_BAG_LOG_TIME;

/// One finding of a bag audit, as its log lines tell it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct LoggedFinding {
    /// The check's name (`stall`, `two_parents`, ...).
    pub check: String,
    /// `info`, `warn` or `error`.
    pub severity: String,
    /// The edge's parent frame (empty for a finding about one frame or the whole bag).
    pub parent: String,
    /// The edge's child frame, or the frame the finding is about.
    pub child: String,
    /// How often it occurred.
    pub count: u64,
    /// The bag's log time of the first occurrence, ns.
    pub first_log_time_ns: Option<i64>,
    /// The bag's log time of the last occurrence, ns.
    pub last_log_time_ns: Option<i64>,
    /// The finding in words.
    pub message: String,
}

impl LoggedFinding {
    /// Warnings and errors.
    pub fn is_problem(&self) -> bool {
        super::findings::is_problem_severity(&self.severity)
    }

    /// The edge as the bag audit names it: `parent -> child`, or the frame alone.
    pub fn edge(&self) -> String {
        if self.parent.is_empty() {
            self.child.clone()
        } else {
            format!("{} -> {}", self.parent, self.child)
        }
    }
}

/// A line, split: its severity, check, edge and what follows the edge.
struct Line<'a> {
    severity: &'a str,
    check: &'a str,
    parent: &'a str,
    child: &'a str,
    rest: Tail<'a>,
}

enum Tail<'a> {
    /// ` xCOUNT: message`.
    First { count: u64, message: &'a str },
    /// `: last of COUNT occurrences`.
    Last,
}

fn split_edge(edge: &str) -> (&str, &str) {
    edge.split_once(" -> ").unwrap_or(("", edge))
}

/// The first ` xCOUNT: ` in `text`: where it starts, the count, and where the message
/// starts.
fn count_marker(text: &str) -> Option<(usize, u64, usize)> {
    for (at, _) in text.match_indices(" x") {
        let digits_start = at + 2;
        let digits = text[digits_start..]
            .bytes()
            .take_while(u8::is_ascii_digit)
            .count();
        if digits == 0 {
            continue;
        }
        let digits_end = digits_start + digits;
        if text[digits_end..].starts_with(": ") {
            let count = text[digits_start..digits_end].parse().ok()?;
            return Some((at, count, digits_end + 2));
        }
    }
    None
}

const LAST_OF: &str = ": last of ";

fn parse(text: &str) -> Option<Line<'_>> {
    let rest = text.strip_prefix('[')?;
    let (severity, rest) = rest.split_once("] ")?;
    let (check, rest) = rest.split_once(' ')?;
    if let Some((at, count, message_at)) = count_marker(rest) {
        let (parent, child) = split_edge(&rest[..at]);
        return Some(Line {
            severity,
            check,
            parent,
            child,
            rest: Tail::First {
                count,
                message: &rest[message_at..],
            },
        });
    }
    let at = rest.find(LAST_OF)?;
    let (parent, child) = split_edge(&rest[..at]);
    Some(Line {
        severity,
        check,
        parent,
        child,
        rest: Tail::Last,
    })
}

/// The findings the bag audit's log lines in one `findings` chunk add to `found`: a
/// first line opens a finding, a "last of" line gives its last time. Lines that are
/// neither are not the audit's and are left out.
pub(super) fn add_bag_lines(t: &Table<'_>, found: &mut Vec<LoggedFinding>) {
    for row in 0..t.rows() {
        let Some(text) = t.text("TextLog:text", row) else {
            continue;
        };
        let Some(line) = parse(&text) else {
            continue;
        };
        let time = t.time(TIMELINE_BAG_LOG_TIME, row);
        match line.rest {
            Tail::First { count, message } => found.push(LoggedFinding {
                check: line.check.to_owned(),
                severity: line.severity.to_owned(),
                parent: line.parent.to_owned(),
                child: line.child.to_owned(),
                count,
                first_log_time_ns: time,
                last_log_time_ns: time,
                message: message.to_owned(),
            }),
            Tail::Last => {
                let same = found.iter_mut().rev().find(|f| {
                    f.check == line.check && f.parent == line.parent && f.child == line.child
                });
                if let Some(finding) = same {
                    finding.last_log_time_ns = time.or(finding.last_log_time_ns);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_first_line_gives_the_edge_count_and_message() {
        let line = parse("[warn] stall odom -> base_link x3: no sample for 2.0 s x4: not this")
            .expect("a line");
        assert_eq!(
            (line.severity, line.check, line.parent, line.child),
            ("warn", "stall", "odom", "base_link")
        );
        match line.rest {
            Tail::First { count, message } => {
                assert_eq!(count, 3);
                assert_eq!(message, "no sample for 2.0 s x4: not this");
            }
            Tail::Last => panic!("a first line"),
        }
    }

    #[test]
    fn a_frame_alone_and_a_last_line_are_told_apart() {
        let line = parse("[error] leading_slash /base_link x1: drop the slash").expect("a line");
        assert_eq!((line.parent, line.child), ("", "/base_link"));
        let last = parse("[warn] stall odom -> base_link: last of 3 occurrences").expect("a line");
        assert!(matches!(last.rest, Tail::Last));
        assert_eq!((last.parent, last.child), ("odom", "base_link"));
        assert!(parse("a line another program wrote").is_none());
        assert!(parse("[warn] stall odom -> base_link xx: no count").is_none());
    }
}

/// A line the program logged itself (`findings/program`, `Recorder::log_event`): what a
/// command found in its input file (a joint past its limits, an angle in degrees), or
/// any line a program writes. A warning or an error among them is a problem of the
/// recording, as the command that wrote it counted it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ProgramLine {
    /// `info`, `warn` or `error`.
    pub severity: String,
    /// The line.
    pub text: String,
}

impl ProgramLine {
    /// Warnings and errors.
    pub fn is_problem(&self) -> bool {
        super::findings::is_problem_severity(&self.severity)
    }
}

/// Rerun's text log levels, as frame-audit's severities.
pub(super) fn severity_of_level(level: &str) -> &'static str {
    match level.to_ascii_uppercase().as_str() {
        "ERROR" | "CRITICAL" => "error",
        "WARN" | "WARNING" => "warn",
        _ => "info",
    }
}

/// The lines of one `findings/program` chunk, added to `found`.
pub(super) fn add_program_lines(t: &Table<'_>, found: &mut Vec<ProgramLine>) {
    for row in 0..t.rows() {
        let Some(text) = t.text("TextLog:text", row) else {
            continue;
        };
        let severity = t
            .text("TextLog:level", row)
            .map_or("info", |l| severity_of_level(&l));
        found.push(ProgramLine {
            severity: severity.to_owned(),
            text,
        });
    }
}
