//! Any bytes as a tree file, YAML and JSON: a typed error or a file, never a panic; a file
//! that reads also builds a tree (or a typed refusal), writes, and reads back the same.

use frame_audit::spec::{self, FileFormat};
use frame_audit::tree::export::EdgeSamples;

/// The edges that hold samples (an edge whose every sample was refused has nothing to
/// write), by name.
fn sorted(mut edges: Vec<EdgeSamples>) -> Vec<EdgeSamples> {
    edges.retain(|e| !e.samples.is_empty());
    edges.sort_by(|a, b| {
        (a.parent.as_str(), a.child.as_str()).cmp(&(b.parent.as_str(), b.child.as_str()))
    });
    edges
}

pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for format in [FileFormat::Yaml, FileFormat::Json] {
        let Ok(file) = spec::read_str("fuzz", text, format) else {
            continue;
        };
        let (tree, _refused) = spec::to_tree_lenient(&file, "fuzz");
        let _ =
            spec::declared_convention_findings(&file, &frame_audit::check::Tolerances::default());
        for edge in &file.edges {
            for sample in &edge.samples {
                let _ = edge.transform(sample);
            }
        }
        // What the tree accepted goes to a file and back unchanged.
        let exported = spec::from_tree(&tree);
        for out_format in [FileFormat::Yaml, FileFormat::Json] {
            let written = spec::to_string(&exported, out_format).expect("a tree's file writes");
            let again =
                spec::read_str("again", &written, out_format).expect("a written file reads");
            let rebuilt = spec::to_tree(&again, "again").expect("a written file builds");
            assert_eq!(sorted(rebuilt.export_edges()), sorted(tree.export_edges()));
        }
    }
}
