//! The library's layering, checked from its sources: each top-level module names
//! (`crate::module`) only the modules of the layers below it, so the module graph has no
//! cycle. The layers are the guide's table in `src/lib.rs`; in particular the vocabulary
//! the observation spine carries (frames, transforms, findings, a tree's answers) sits
//! below the spine, and the operations that report (composition, the checks, the tree)
//! sit above it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Top-level modules, lowest layer first; a module may name those in earlier layers.
const LAYERS: &[&[&str]] = &[
    &["frame"],
    &["transform"],
    &["convention", "finding"],
    &["tree_vocab"],
    &["observe"],
    &["composition", "check"],
    &["tree"],
    // Below the evidence record, which keeps a perturbation test's result.
    &["perturb"],
    &["diagnose", "evidence", "spec", "bag"],
    &["record"],
    &["inspect"],
    &["replay"],
    &["diff"],
    &["export"],
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The file's code without comments (doc links may point anywhere).
fn code_of(text: &str) -> String {
    text.lines()
        .map(|line| match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Which top-level module names which, from every `crate::module` in the code.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in files {
        let relative = file.strip_prefix(&src).unwrap();
        let module = relative
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_owned();
        if module == "lib" {
            continue; // the root declares every module
        }
        let code = code_of(&std::fs::read_to_string(&file).unwrap());
        let names = graph.entry(module.clone()).or_default();
        for (i, _) in code.match_indices("crate::") {
            let named: String = code[i + "crate::".len()..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !named.is_empty() && named != module {
                names.insert(named);
            }
        }
    }
    graph
}

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

#[test]
fn every_module_names_only_modules_below_it() {
    let graph = module_graph();
    let mut upward = Vec::new();
    for (module, names) in &graph {
        let here = layer_of(module).unwrap_or_else(|| {
            panic!("src/{module} is in no layer: add it to LAYERS and to the guide in src/lib.rs")
        });
        for named in names {
            // Names that are not modules (crate::Stamp at the root) are the vocabulary's.
            let Some(there) = layer_of(named) else {
                continue;
            };
            if there >= here {
                upward.push(format!(
                    "{module} (layer {here}) names {named} (layer {there})"
                ));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "upward or sideways names:\n{}",
        upward.join("\n")
    );
}

#[test]
fn the_spine_carries_only_the_vocabulary() {
    let graph = module_graph();
    let spine = &graph["observe"];
    let allowed: BTreeSet<String> = ["frame", "transform", "finding", "tree_vocab"]
        .map(String::from)
        .into();
    assert!(spine.is_subset(&allowed), "observe names {spine:?}");
    // And nothing the spine carries calls up into it.
    for vocabulary in ["frame", "transform", "finding", "tree_vocab"] {
        assert!(
            !graph[vocabulary].contains("observe"),
            "{vocabulary} names the spine: {:?}",
            graph[vocabulary]
        );
    }
}
