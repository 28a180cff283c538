//! `frame-audit tree`: the tree as indented text (unit, static or dynamic, authority and
//! sample range per edge), Graphviz DOT, tf2-style YAML, or JSON.

use std::collections::BTreeMap;

use frame_audit::spec::{EdgeEntry, TreeFile};
use serde_json::json;

use crate::input::{InputArgs, Loaded};
use crate::output::{Outcome, Output, Status};
use crate::recording;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
    /// Print a Graphviz DOT graph (like tf2's view_frames).
    #[arg(long, conflicts_with = "yaml")]
    dot: bool,
    /// Print tf2-style YAML (allFramesAsYAML's keys).
    #[arg(long)]
    yaml: bool,
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let loaded = self.input.load()?;
        let recorder = recording::open(out, &loaded)?;
        if out.json {
            println!("{}", tree_json(&loaded));
        } else if self.dot {
            print!("{}", loaded.tree.to_dot());
        } else if self.yaml {
            print!("{}", loaded.tree.summary_yaml());
        } else {
            print!("{}", tree_text(&loaded.file, out));
        }
        recording::finish(&recorder, out)?;
        Ok(Status::Clean)
    }
}

fn convention_of<'a>(file: &'a TreeFile, frame: &str) -> Option<&'a str> {
    file.frames
        .iter()
        .find(|f| f.name == frame)
        .map(|f| f.convention.name())
}

fn roots(file: &TreeFile) -> Vec<String> {
    let mut roots: Vec<String> = file
        .edges
        .iter()
        .map(|e| e.parent.clone())
        .filter(|p| !file.edges.iter().any(|e| &e.child == p))
        .collect();
    roots.sort();
    roots.dedup();
    roots
}

fn edge_text(edge: &EdgeEntry) -> String {
    let kind = if edge.is_static {
        "static".to_owned()
    } else {
        match edge.stamp_range() {
            Some((oldest, newest)) => format!(
                "dynamic, {} sample{} {oldest} .. {newest}",
                edge.samples.len(),
                if edge.samples.len() == 1 { "" } else { "s" }
            ),
            None => "dynamic, no samples".to_owned(),
        }
    };
    format!(
        "[{}, {kind}, {}]",
        edge.unit,
        edge.authority.as_deref().unwrap_or("unknown authority")
    )
}

type Pending<'a> = Vec<(&'a EdgeEntry, String, bool)>;

fn push_children<'a>(
    children: &BTreeMap<&str, Vec<&'a EdgeEntry>>,
    stack: &mut Pending<'a>,
    parent: &str,
    indent: &str,
) {
    if let Some(list) = children.get(parent) {
        for (i, edge) in list.iter().enumerate().rev() {
            stack.push((edge, indent.to_owned(), i + 1 == list.len()));
        }
    }
}

/// The tree, one frame per line under its parent.
fn tree_text(file: &TreeFile, out: &Output) -> String {
    let mut children: BTreeMap<&str, Vec<&EdgeEntry>> = BTreeMap::new();
    for edge in &file.edges {
        children.entry(edge.parent.as_str()).or_default().push(edge);
    }
    for list in children.values_mut() {
        list.sort_by(|a, b| a.child.cmp(&b.child));
    }
    let name = |frame: &str| match convention_of(file, frame) {
        Some(convention) => format!("{} ({convention})", out.bold(frame)),
        None => out.bold(frame),
    };
    let mut text = String::new();
    // Iterative, depth first: the file was validated to be a forest.
    for root in roots(file) {
        text.push_str(&name(&root));
        text.push('\n');
        let mut stack: Pending<'_> = Vec::new();
        push_children(&children, &mut stack, &root, "");
        while let Some((edge, indent, last)) = stack.pop() {
            text.push_str(&format!(
                "{indent}{} {}  {}\n",
                if last { "└──" } else { "├──" },
                name(&edge.child),
                edge_text(edge)
            ));
            let deeper = format!("{indent}{}", if last { "    " } else { "│   " });
            push_children(&children, &mut stack, &edge.child, &deeper);
        }
    }
    text
}

fn tree_json(loaded: &Loaded) -> serde_json::Value {
    let file = &loaded.file;
    let edges: Vec<_> = file
        .edges
        .iter()
        .map(|e| {
            let range = e.stamp_range();
            json!({
                "parent": e.parent,
                "child": e.child,
                "unit": e.unit.symbol(),
                "static": e.is_static,
                "authority": e.authority,
                "samples": e.samples.len(),
                "oldest_ns": range.map(|r| r.0.nanos()),
                "newest_ns": range.map(|r| r.1.nanos()),
                "rotation_form": e.samples.first().map(|s| s.pose.rotation.field()),
                "composed_from": e.composed_from.is_some(),
            })
        })
        .collect();
    let frames: Vec<_> = file
        .frames
        .iter()
        .map(|f| json!({"name": f.name, "convention": f.convention.name()}))
        .collect();
    json!({
        "file": loaded.name,
        "roots": roots(file),
        "frames": frames,
        "edges": edges,
    })
}
