//! What the tree holds, for people: per-edge provenance, a YAML summary like tf2's
//! `allFramesAsYAML`, a text tree, and a Graphviz DOT graph like `view_frames`.

use std::fmt::Write;

use serde::Serialize;

use super::{FrameTree, Inner, NONE};
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::transform::Authority;

/// One edge's provenance and buffer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EdgeSummary {
    /// The child frame (tf2 keys its summary by child).
    pub child: FrameId,
    /// The parent frame.
    pub parent: FrameId,
    /// The unit the edge is declared in.
    pub unit: LengthUnit,
    /// The authority of its latest sample.
    pub authority: Option<Authority>,
    /// Whether it holds at every time.
    pub is_static: bool,
    /// Samples per second over the buffered span (tf2's formula: count / span).
    pub rate_hz: f64,
    /// The newest buffered stamp.
    pub most_recent: Option<Stamp>,
    /// The oldest buffered stamp.
    pub oldest: Option<Stamp>,
    /// The first stamp ever accepted (before pruning).
    pub first: Option<Stamp>,
    /// Samples in the buffer.
    pub buffered: usize,
    /// Samples accepted over the edge's life.
    pub inserted: u64,
    /// Samples refused over the edge's life.
    pub refused: u64,
}

impl EdgeSummary {
    /// Seconds between the oldest and newest buffered samples.
    pub fn buffered_span_s(&self) -> f64 {
        match (self.oldest, self.most_recent) {
            (Some(o), Some(n)) => n.nanos_since(o) as f64 * 1e-9,
            _ => 0.0,
        }
    }
}

fn summaries(inner: &Inner) -> Vec<EdgeSummary> {
    // Sorted by the names the nodes keep: no interner lock per comparison.
    let mut all: Vec<(&str, EdgeSummary)> = inner
        .nodes
        .iter()
        .filter_map(|n| {
            let edge = n.edge.as_ref()?;
            let (oldest, newest) = (edge.buffer.oldest_ns(), edge.buffer.newest_ns());
            Some((
                n.name,
                EdgeSummary {
                    child: n.frame,
                    parent: inner.nodes[edge.parent as usize].frame,
                    unit: edge.unit,
                    authority: edge.authority.clone(),
                    is_static: edge.is_static,
                    rate_hz: edge.rate_hz(),
                    most_recent: newest.map(Stamp::from_nanos),
                    oldest: oldest.map(Stamp::from_nanos),
                    first: edge.first_stamp,
                    buffered: edge.buffer.len(),
                    inserted: edge.inserted,
                    refused: edge.refused,
                },
            ))
        })
        .collect();
    all.sort_by(|a, b| a.0.cmp(b.0));
    all.into_iter().map(|(_, summary)| summary).collect()
}

fn secs(stamp: Option<Stamp>) -> f64 {
    stamp.map_or(0.0, Stamp::secs_f64)
}

/// At most this many levels of a text tree are drawn as columns; deeper lines start with
/// `[+K] ` for the K columns left out, so every line stays short whatever the depth.
pub const TEXT_TREE_DRAWN_LEVELS: usize = 32;

impl FrameTree {
    /// Every edge's provenance, sorted by child name.
    pub fn edges(&self) -> Vec<EdgeSummary> {
        summaries(&self.read())
    }

    /// A YAML summary keyed by child frame, with tf2's `allFramesAsYAML` fields (its
    /// `broadcaster` is called `authority` here) plus unit, static and lifetime counts.
    /// A child name is a plain key only when it cannot be read as anything else
    /// (`base_link`, never `true`, `123` or `a: b`); other names and every value are
    /// single-quoted, or double-quoted with escapes when they hold a line break or a
    /// character YAML cannot carry raw, so any name reads back as the same string.
    pub fn summary_yaml(&self) -> String {
        let mut out = String::new();
        for e in self.edges() {
            let authority = e.authority.as_deref().unwrap_or("");
            let _ = writeln!(out, "{}:", yaml_key(e.child.as_str()));
            let _ = writeln!(out, "  parent: {}", yaml_string(e.parent.as_str()));
            let _ = writeln!(out, "  authority: {}", yaml_string(authority));
            let _ = writeln!(out, "  unit: {}", e.unit);
            let _ = writeln!(out, "  static: {}", e.is_static);
            let _ = writeln!(out, "  rate: {:.3}", e.rate_hz);
            let _ = writeln!(out, "  most_recent_transform: {:.3}", secs(e.most_recent));
            let _ = writeln!(out, "  oldest_transform: {:.3}", secs(e.oldest));
            let _ = writeln!(out, "  buffer_length: {:.3}", e.buffered_span_s());
            let _ = writeln!(out, "  buffered_samples: {}", e.buffered);
            let _ = writeln!(out, "  inserted: {}", e.inserted);
            let _ = writeln!(out, "  refused: {}", e.refused);
        }
        out
    }

    /// The tree as indented text, one frame per line with its edge's unit, rate and
    /// authority:
    ///
    /// ```text
    /// map
    /// └── odom [m, 50.0 Hz, slam]
    ///     └── base_link [m, 100.0 Hz, wheel_odometry]
    /// ```
    ///
    /// A name or authority that could be misread (a control character such as a newline,
    /// other whitespace than a space, a bracket, a box-drawing character, a leading quote)
    /// is written as a JSON string
    /// literal. Only [`TEXT_TREE_DRAWN_LEVELS`] columns are drawn; a deeper line starts
    /// with `[+K] `, K being the columns left out, so the text grows linearly with the
    /// tree. Built without recursion: any depth prints.
    pub fn text_tree(&self) -> String {
        let inner = self.read();
        let mut out = String::new();
        let by_name = |a: &u32, b: &u32| {
            inner.nodes[*a as usize]
                .name
                .cmp(inner.nodes[*b as usize].name)
        };
        let mut roots: Vec<u32> = (0..inner.nodes.len() as u32)
            .filter(|&n| inner.nodes[n as usize].parent() == NONE)
            .collect();
        roots.sort_by(by_name);
        // (node, depth, last among its siblings); `lasts[i]` is whether the ancestor at
        // depth i + 1 of the current line was the last of its siblings.
        let mut stack: Vec<(u32, usize, bool)> = Vec::new();
        let mut lasts: Vec<bool> = Vec::new();
        for root in roots {
            let _ = writeln!(out, "{}", text_token(inner.nodes[root as usize].name));
            push_children(&inner, root, 1, &mut stack, by_name);
            while let Some((node, depth, last)) = stack.pop() {
                lasts.truncate(depth - 1);
                let hidden = lasts.len().saturating_sub(TEXT_TREE_DRAWN_LEVELS);
                if hidden > 0 {
                    let _ = write!(out, "[+{hidden}] ");
                }
                for &ancestor_last in &lasts[hidden..] {
                    out.push_str(if ancestor_last { "    " } else { "│   " });
                }
                let n = &inner.nodes[node as usize];
                out.push_str(if last { "└── " } else { "├── " });
                out.push_str(&text_token(n.name));
                if let Some(edge) = n.edge.as_ref() {
                    let kind = if edge.is_static {
                        "static".to_owned()
                    } else {
                        format!("{:.1} Hz", edge.rate_hz())
                    };
                    let authority = edge.authority.as_deref().unwrap_or("unknown authority");
                    let _ = write!(out, " [{}, {kind}, {}]", edge.unit, text_token(authority));
                }
                out.push('\n');
                lasts.push(last);
                push_children(&inner, node, depth + 1, &mut stack, by_name);
            }
        }
        out
    }

    /// A Graphviz DOT graph of the tree, one labelled edge per parent/child pair, like
    /// tf2's `view_frames`. A frame is a quoted ID (`"` escaped as `\"`); a name with a
    /// backslash or a control character, which a quoted DOT ID cannot always hold, is an
    /// HTML-string ID (`<...>`) with those characters as `&#N;` entities.
    pub fn to_dot(&self) -> String {
        let mut out = String::from("digraph frames {\n  rankdir=TB;\n  node [shape=box];\n");
        for e in self.edges() {
            let kind = if e.is_static {
                "static".to_owned()
            } else {
                format!("{:.1} Hz", e.rate_hz)
            };
            let _ = writeln!(
                out,
                "  {} -> {} [label=\"{}\\n{}, {}\\nmost recent {:.3} s\\nbuffer {:.3} s\"];",
                dot_id(e.parent.as_str()),
                dot_id(e.child.as_str()),
                dot_label_text(e.authority.as_deref().unwrap_or("unknown authority")),
                e.unit,
                kind,
                secs(e.most_recent),
                e.buffered_span_s()
            );
        }
        out.push_str("}\n");
        out
    }
}

fn push_children(
    inner: &Inner,
    node: u32,
    depth: usize,
    stack: &mut Vec<(u32, usize, bool)>,
    by_name: impl Fn(&u32, &u32) -> std::cmp::Ordering,
) {
    let mut children = inner.nodes[node as usize].children.clone();
    children.sort_by(by_name);
    // Pushed last-first so they pop in name order.
    let count = children.len();
    for (i, &child) in children.iter().enumerate().rev() {
        stack.push((child, depth, i + 1 == count));
    }
}

/// A name or authority as the text tree writes it: as is when it cannot be misread, else
/// as a JSON string literal.
fn text_token(text: &str) -> std::borrow::Cow<'_, str> {
    let plain = !text.starts_with('"')
        && !text.chars().any(|c| {
            c.is_control()
                || (c.is_whitespace() && c != ' ')
                || matches!(c, '[' | ']' | '\u{2500}'..='\u{257f}')
        });
    if plain {
        std::borrow::Cow::Borrowed(text)
    } else {
        std::borrow::Cow::Owned(json_quoted(text))
    }
}

/// A JSON string literal for `text` that shows no raw line break of any kind: control
/// characters and every whitespace but the space are `\uXXXX` escapes (all of them are
/// in the basic plane).
fn json_quoted(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() || (c.is_whitespace() && c != ' ') => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A mapping key for `text`: plain when no YAML reader can take it for anything but that
/// string, else quoted as [`yaml_string`] quotes it.
fn yaml_key(text: &str) -> String {
    let mut chars = text.chars();
    let plain = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/'))
        && !matches!(
            text.to_ascii_lowercase().as_str(),
            "y" | "n" | "yes" | "no" | "on" | "off" | "true" | "false" | "null"
        );
    if plain {
        text.to_owned()
    } else {
        yaml_string(text)
    }
}

/// A quoted YAML scalar for `text`: single-quoted (as tf2 writes them) when every
/// character is printable and none is a line break, else double-quoted with escapes.
fn yaml_string(text: &str) -> String {
    let single = text.chars().all(|c| {
        matches!(c, ' '..='\u{7e}') || (yaml_printable(c) && !matches!(c, '\u{2028}' | '\u{2029}'))
    });
    if single {
        format!("'{}'", text.replace('\'', "''"))
    } else {
        yaml_quoted(text)
    }
}

/// A YAML 1.2 double-quoted scalar holding exactly `text`: quotes, backslashes, line
/// breaks and every character outside YAML's printable set are escaped.
pub(crate) fn yaml_quoted(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{85}' => out.push_str("\\N"),
            '\u{2028}' => out.push_str("\\L"),
            '\u{2029}' => out.push_str("\\P"),
            ' '..='\u{7e}' => out.push(c),
            c if yaml_printable(c) => out.push(c),
            c if (c as u32) <= 0xff => {
                let _ = write!(out, "\\x{:02X}", c as u32);
            }
            c if (c as u32) <= 0xffff => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => {
                let _ = write!(out, "\\U{:08X}", c as u32);
            }
        }
    }
    out.push('"');
    out
}

/// YAML's `c-printable` above ASCII, less the byte order mark (allowed only at the start
/// of a stream by some parsers).
fn yaml_printable(c: char) -> bool {
    matches!(c, '\u{a0}'..='\u{d7ff}' | '\u{e000}'..='\u{fffd}' | '\u{10000}'..) && c != '\u{feff}'
}

/// A DOT node ID for a frame name (see [`FrameTree::to_dot`]).
fn dot_id(name: &str) -> String {
    if name.chars().any(|c| c == '\\' || c.is_control()) {
        let mut out = String::from("<");
        for c in name.chars() {
            if c.is_control() || matches!(c, '\\' | '&' | '<' | '>' | '"') {
                let _ = write!(out, "&#{};", c as u32);
            } else {
                out.push(c);
            }
        }
        out.push('>');
        out
    } else {
        format!("\"{}\"", name.replace('"', "\\\""))
    }
}

/// Text inside a quoted DOT label: Graphviz reads `\\` as a backslash and `\n` as a line
/// break there; the label never ends with a backslash, so `\\` cannot swallow its quote.
fn dot_label_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '"' => out.push_str("\\\""),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out
}
