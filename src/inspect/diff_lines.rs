//! A diff's recording (`diff --rrd`) read back: its two sides, from the `diff/sides`
//! document and the labels of each side's frames, and its difference lines, from the
//! `diff/differences` log, most consequential first as `diff` printed them.

use serde::Serialize;

use super::columns::Table;
use super::logged::severity_of_level;

/// The entity of a diff's recording that names its two sides (a text document, one line
/// per side: `left (grey): PATH (KIND)`, `right (blue): PATH (KIND)`).
pub const DIFF_SIDES: &str = "diff/sides";
/// The entity of a diff's recording that holds its difference lines (a text log,
/// `SEVERITY KIND: MESSAGE` at the level of the severity, on the `difference` sequence
/// timeline in `diff`'s order), or one info line when the trees are equal.
pub const DIFF_LINES: &str = "diff/differences";
/// The timeline that orders a diff's difference lines.
pub const DIFF_TIMELINE: &str = "difference";
/// The entities of a diff's recording that draw each side's frames (points labelled with
/// the frames' names).
pub const DIFF_LEFT_FRAMES: &str = "diff/left/frames";
/// See [`DIFF_LEFT_FRAMES`].
pub const DIFF_RIGHT_FRAMES: &str = "diff/right/frames";

/// One side of a diff, as its recording names it.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct DiffSideRow {
    /// The path `diff` was given.
    pub path: String,
    /// What it was read as: `tree_file`, `urdf`, `bag`, `recording`.
    pub kind: String,
    /// The frames the side names, sorted.
    pub frames: Vec<String>,
}

/// One difference line of a diff's recording.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct DiffLine {
    /// `info`, `warn` or `error`.
    pub severity: String,
    /// The difference's kind (`static_changed`, `reparented`, ...).
    pub kind: String,
    /// The difference in words, with its numbers, as `diff` printed it.
    pub message: String,
}

impl DiffLine {
    /// Warnings and errors: the trees differ.
    pub fn is_problem(&self) -> bool {
        super::findings::is_problem_severity(&self.severity)
    }
}

/// What a diff's recording holds: its sides and its difference lines.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct DiffRow {
    /// The left side (grey in the view): the run that worked.
    pub left: DiffSideRow,
    /// The right side (coloured): the run that failed.
    pub right: DiffSideRow,
    /// The difference lines, most consequential first; empty when the trees are equal
    /// within the tolerances.
    pub differences: Vec<DiffLine>,
    /// Each line's place on the `difference` timeline, to sort them (chunks may come in
    /// any order).
    #[serde(skip)]
    order: Vec<i64>,
}

impl DiffRow {
    /// `true` when a difference is a warning or an error (`diff` exited 1).
    pub fn is_problem(&self) -> bool {
        self.differences.iter().any(DiffLine::is_problem)
    }

    /// The sides' paths and kinds from one `diff/sides` chunk.
    pub(super) fn add_sides(&mut self, t: &Table<'_>) {
        for row in 0..t.rows() {
            let Some(text) = t.text("TextDocument:text", row) else {
                continue;
            };
            for line in text.lines() {
                let (side, named) = if let Some(named) = line.strip_prefix("left (grey): ") {
                    (&mut self.left, named)
                } else if let Some(named) = line.strip_prefix("right (blue): ") {
                    (&mut self.right, named)
                } else {
                    continue;
                };
                (side.path, side.kind) = path_and_kind(named);
            }
        }
    }

    /// One side's frames from one chunk of its labelled points.
    pub(super) fn add_frames(&mut self, left: bool, t: &Table<'_>) {
        let side = if left {
            &mut self.left
        } else {
            &mut self.right
        };
        for row in 0..t.rows() {
            side.frames.extend(t.texts("Points3D:labels", row));
        }
        side.frames.sort();
        side.frames.dedup();
    }

    /// The difference lines of one `diff/differences` chunk. The static line an equal
    /// pair has (no `difference` time) is no difference.
    pub(super) fn add_lines(&mut self, t: &Table<'_>) {
        for row in 0..t.rows() {
            let Some(order) = t.time(DIFF_TIMELINE, row) else {
                continue;
            };
            let Some(text) = t.text("TextLog:text", row) else {
                continue;
            };
            let severity = t
                .text("TextLog:level", row)
                .map_or("info", |l| severity_of_level(&l));
            let Some(line) = parse_line(severity, &text) else {
                log::debug!("inspect: a diff line that is not `SEVERITY KIND: MESSAGE`: {text}");
                continue;
            };
            let at = self.order.partition_point(|o| *o <= order);
            self.order.insert(at, order);
            self.differences.insert(at, line);
        }
    }
}

/// `PATH (KIND)`: the kind is in the last parentheses, so a path may hold some.
fn path_and_kind(text: &str) -> (String, String) {
    match text.strip_suffix(')').and_then(|t| t.rsplit_once(" (")) {
        Some((path, kind)) => (path.to_owned(), kind.to_owned()),
        None => (text.to_owned(), String::new()),
    }
}

/// `SEVERITY KIND: MESSAGE`, its severity as the line's level gives it.
fn parse_line(severity: &str, text: &str) -> Option<DiffLine> {
    let rest = text.strip_prefix(severity)?.strip_prefix(' ')?;
    let (kind, message) = rest.split_once(": ")?;
    (!kind.is_empty() && !kind.contains(' ')).then(|| DiffLine {
        severity: severity.to_owned(),
        kind: kind.to_owned(),
        message: message.to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_side_keeps_parentheses_in_its_path() {
        let (path, kind) = path_and_kind("runs/robot (copy).mcap (bag)");
        assert_eq!(path, "runs/robot (copy).mcap");
        assert_eq!(kind, "bag");
    }

    #[test]
    fn a_line_gives_its_kind_and_message() {
        let line = parse_line("warn", "warn static_changed: camera moved 3.0 mm: along x")
            .expect("a line");
        assert_eq!(line.kind, "static_changed");
        assert_eq!(line.message, "camera moved 3.0 mm: along x");
        assert!(line.is_problem());
        assert!(parse_line("warn", "error static_changed: a level that disagrees").is_none());
        assert!(parse_line("info", "info equal within the tolerances").is_none());
    }
}
