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
    let mut all: Vec<EdgeSummary> = inner
        .nodes
        .iter()
        .filter_map(|n| {
            let edge = n.edge.as_ref()?;
            let (oldest, newest) = (edge.buffer.oldest_ns(), edge.buffer.newest_ns());
            Some(EdgeSummary {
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
            })
        })
        .collect();
    all.sort_by(|a, b| a.child.as_str().cmp(b.child.as_str()));
    all
}

fn secs(stamp: Option<Stamp>) -> f64 {
    stamp.map_or(0.0, Stamp::secs_f64)
}

impl FrameTree {
    /// Every edge's provenance, sorted by child name.
    pub fn edges(&self) -> Vec<EdgeSummary> {
        summaries(&self.read())
    }

    /// A YAML summary keyed by child frame, with tf2's `allFramesAsYAML` fields (its
    /// `broadcaster` is called `authority` here) plus unit, static and lifetime counts.
    pub fn summary_yaml(&self) -> String {
        let mut out = String::new();
        for e in self.edges() {
            let authority = e.authority.as_deref().unwrap_or("");
            let _ = writeln!(out, "{}:", e.child);
            let _ = writeln!(out, "  parent: '{}'", e.parent);
            let _ = writeln!(out, "  authority: '{}'", authority.replace('\'', "''"));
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
    pub fn text_tree(&self) -> String {
        let inner = self.read();
        let mut out = String::new();
        let mut roots: Vec<u32> = (0..inner.nodes.len() as u32)
            .filter(|&n| inner.nodes[n as usize].parent() == NONE)
            .collect();
        roots.sort_by_key(|&n| inner.nodes[n as usize].frame.as_str());
        for root in roots {
            let _ = writeln!(out, "{}", inner.nodes[root as usize].frame);
            write_children(&inner, root, "", &mut out);
        }
        out
    }

    /// A Graphviz DOT graph of the tree, one labelled edge per parent/child pair, like
    /// tf2's `view_frames`.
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
                "  \"{}\" -> \"{}\" [label=\"{}\\n{}, {}\\nmost recent {:.3} s\\nbuffer {:.3} s\"];",
                escape(e.parent.as_str()),
                escape(e.child.as_str()),
                escape(e.authority.as_deref().unwrap_or("unknown authority")),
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

fn escape(text: &str) -> String {
    text.replace('\\', "\\\\").replace('"', "\\\"")
}

fn write_children(inner: &Inner, node: u32, indent: &str, out: &mut String) {
    let mut children = inner.nodes[node as usize].children.clone();
    children.sort_by_key(|&c| inner.nodes[c as usize].frame.as_str());
    for (i, &child) in children.iter().enumerate() {
        let last = i + 1 == children.len();
        let n = &inner.nodes[child as usize];
        let Some(edge) = n.edge.as_ref() else {
            continue; // a child always has its edge
        };
        let kind = if edge.is_static {
            "static".to_owned()
        } else {
            format!("{:.1} Hz", edge.rate_hz())
        };
        let authority = edge.authority.as_deref().unwrap_or("unknown authority");
        let _ = writeln!(
            out,
            "{indent}{} {} [{}, {kind}, {authority}]",
            if last { "└──" } else { "├──" },
            n.frame,
            edge.unit
        );
        let deeper = format!("{indent}{}", if last { "    " } else { "│   " });
        write_children(inner, child, &deeper, out);
    }
}
