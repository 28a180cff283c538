//! Structure of the bag's tree, judged once the bag is read: a child under two parents,
//! cycles, disconnected trees, leading-slash splits, and message frames never in the tree.

use std::collections::{BTreeMap, HashMap, HashSet};

use super::edge::EdgeState;
use super::finding::{BagCheck, FindingSet};
use crate::check::Severity;

/// How often a name was used, and when.
#[derive(Debug, Clone, Default)]
pub(crate) struct NameUse {
    pub(crate) count: u64,
    pub(crate) first_log_ns: i64,
    pub(crate) last_log_ns: i64,
    /// Where it was used (a topic), the first time.
    pub(crate) topic: String,
}

impl NameUse {
    pub(crate) fn add(&mut self, log_ns: i64, topic: &str) {
        if self.count == 0 {
            self.first_log_ns = log_ns;
            self.last_log_ns = log_ns;
            self.topic = topic.to_owned();
        }
        self.count += 1;
        self.first_log_ns = self.first_log_ns.min(log_ns);
        self.last_log_ns = self.last_log_ns.max(log_ns);
    }
}

/// A child published under more than one parent: one finding per later parent, naming
/// the first parent and the topics that published each.
pub(crate) fn two_parents(edges: &[EdgeState], findings: &mut FindingSet) {
    let mut by_child: BTreeMap<&str, Vec<&EdgeState>> = BTreeMap::new();
    for edge in edges {
        by_child.entry(&edge.child).or_default().push(edge);
    }
    for (child, mut parents) in by_child {
        parents.sort_by_key(|e| e.first_log_ns);
        let Some(first) = parents.first().copied() else {
            continue;
        };
        for later in parents.iter().skip(1) {
            if later.parent == first.parent {
                continue; // the same edge on a static and a dynamic topic
            }
            let parent = &later.parent;
            findings.add_many(
                BagCheck::TwoParents,
                Severity::Error,
                parent,
                child,
                later.count,
                (later.first_log_ns, later.last_log_ns),
                0.0,
                || {
                    format!(
                        "{child} is published under two parents: \"{}\" on {} (from log time \
                         {:.3} s, {} samples) and \"{parent}\" on {} (from {:.3} s, {} samples). \
                         tf2 re-parents the frame at every message, so lookups flip between \
                         the two trees",
                        first.parent,
                        first.topic,
                        first.first_log_ns as f64 * 1e-9,
                        first.count,
                        later.topic,
                        later.first_log_ns as f64 * 1e-9,
                        later.count
                    )
                },
            );
        }
    }
}

/// Cycles in the parent -> child graph: each one reported once, on the edge that was
/// published last (the one that closed it).
pub(crate) fn cycles(edges: &[EdgeState], findings: &mut FindingSet) {
    let mut children: HashMap<&str, Vec<&EdgeState>> = HashMap::new();
    for edge in edges {
        children.entry(&edge.parent).or_default().push(edge);
    }
    let mut reported: HashSet<Vec<String>> = HashSet::new();
    let mut done: HashSet<&str> = HashSet::new();
    let mut starts: Vec<&str> = children.keys().copied().collect();
    starts.sort_unstable();
    for start in starts {
        if done.contains(start) {
            continue;
        }
        // Iterative depth-first search; `path` holds the edges from `start` to the node
        // on top of the stack.
        let mut on_path: HashSet<&str> = HashSet::from([start]);
        let mut path: Vec<&EdgeState> = Vec::new();
        let mut stack: Vec<(&str, usize)> = vec![(start, 0)];
        while let Some((node, next)) = stack.last().copied() {
            let out = children.get(node).map_or(&[][..], |v| v.as_slice());
            let Some(edge) = out.get(next) else {
                stack.pop();
                on_path.remove(node);
                done.insert(node);
                path.pop();
                continue;
            };
            if let Some(top) = stack.last_mut() {
                top.1 += 1;
            }
            let child = edge.child.as_str();
            if on_path.contains(child) {
                let from = path
                    .iter()
                    .position(|e| e.parent == child)
                    .unwrap_or(path.len());
                let mut cycle: Vec<&EdgeState> = path.get(from..).unwrap_or(&[]).to_vec();
                cycle.push(edge);
                report_cycle(&cycle, &mut reported, findings);
            } else if !done.contains(child) {
                on_path.insert(child);
                path.push(edge);
                stack.push((child, 0));
            }
        }
    }
}

fn report_cycle(
    cycle: &[&EdgeState],
    reported: &mut HashSet<Vec<String>>,
    findings: &mut FindingSet,
) {
    let mut key: Vec<String> = cycle.iter().map(|e| e.child.clone()).collect();
    key.sort();
    if !reported.insert(key) {
        return;
    }
    let Some(closing) = cycle.iter().max_by_key(|e| e.first_log_ns) else {
        return;
    };
    let loop_names: Vec<&str> = cycle
        .iter()
        .map(|e| e.parent.as_str())
        .chain(cycle.first().map(|e| e.parent.as_str()))
        .collect();
    let (parent, child) = (&closing.parent, &closing.child);
    findings.add_many(
        BagCheck::Cycle,
        Severity::Error,
        parent,
        child,
        closing.count,
        (closing.first_log_ns, closing.last_log_ns),
        0.0,
        || {
            format!(
                "the edges form a cycle {} ({} edges); it closes when {parent} -> {child} is \
                 first published on {} at log time {:.3} s. tf2 only notices after 1000 hops \
                 and every lookup through it fails",
                loop_names.join(" -> "),
                cycle.len(),
                closing.topic,
                closing.first_log_ns as f64 * 1e-9
            )
        },
    );
}

fn find(parents: &mut [usize], mut i: usize) -> usize {
    while let Some(&p) = parents.get(i) {
        if p == i {
            break;
        }
        let grand = parents.get(p).copied().unwrap_or(p);
        if let Some(slot) = parents.get_mut(i) {
            *slot = grand;
        }
        i = grand;
    }
    i
}

/// More than one tree: one finding per tree besides the largest, naming both roots.
pub(crate) fn disconnected(edges: &[EdgeState], findings: &mut FindingSet) {
    let mut index: BTreeMap<&str, usize> = BTreeMap::new();
    for edge in edges {
        let n = index.len();
        index.entry(&edge.parent).or_insert(n);
        let n = index.len();
        index.entry(&edge.child).or_insert(n);
    }
    let mut parents: Vec<usize> = (0..index.len()).collect();
    for edge in edges {
        if let (Some(&a), Some(&b)) = (
            index.get(edge.parent.as_str()),
            index.get(edge.child.as_str()),
        ) {
            let (ra, rb) = (find(&mut parents, a), find(&mut parents, b));
            if let Some(slot) = parents.get_mut(ra) {
                *slot = rb;
            }
        }
    }
    let has_parent: HashSet<&str> = edges.iter().map(|e| e.child.as_str()).collect();
    // Per component: its frames and its roots (frames nobody is the child of).
    let mut components: BTreeMap<usize, (Vec<&str>, Vec<&str>)> = BTreeMap::new();
    for (&name, &i) in &index {
        let root = find(&mut parents, i);
        let entry = components.entry(root).or_default();
        entry.0.push(name);
        if !has_parent.contains(name) {
            entry.1.push(name);
        }
    }
    if components.len() < 2 {
        return;
    }
    let mut trees: Vec<(Vec<&str>, Vec<&str>)> = components.into_values().collect();
    trees.sort_by(|a, b| b.0.len().cmp(&a.0.len()).then(a.0.cmp(&b.0)));
    let Some((main_frames, main_roots)) = trees.first() else {
        return;
    };
    let main_root = main_roots
        .first()
        .or(main_frames.first())
        .copied()
        .unwrap_or("");
    let tree_count = trees.len();
    let all_frames: HashSet<&str> = index.keys().copied().collect();
    for (frames, roots) in trees.iter().skip(1) {
        let root = roots.first().or(frames.first()).copied().unwrap_or("");
        // A tree rooted at "/x" while "x" exists is a leading-slash split, reported as such.
        let bare = root.trim_start_matches('/');
        if bare.len() != root.len() && all_frames.contains(bare) {
            continue;
        }
        let members: HashSet<&str> = frames.iter().copied().collect();
        let (first, last) = edges
            .iter()
            .filter(|e| members.contains(e.child.as_str()))
            .fold((i64::MAX, i64::MIN), |(f, l), e| {
                (f.min(e.first_log_ns), l.max(e.last_log_ns))
            });
        findings.add_many(
            BagCheck::Disconnected,
            Severity::Warn,
            main_root,
            root,
            frames.len() as u64,
            (first, last),
            0.0,
            || {
                format!(
                    "the bag's frames form {tree_count} separate trees: \"{root}\" ({} frames: \
                     {}) is not connected to \"{main_root}\" ({} frames); no lookup crosses \
                     between them",
                    frames.len(),
                    frames
                        .iter()
                        .take(6)
                        .copied()
                        .collect::<Vec<_>>()
                        .join(", "),
                    main_frames.len()
                )
            },
        );
    }
}

/// The same frame with and without a leading `/`. tf2's `setTransform` strips one leading
/// `/` (ROS 1 Noetic and ROS 2 alike), so the transforms build one tree; but every lookup,
/// message filter target or `frame_id` compared by name elsewhere sees two spellings, and
/// `lookupTransform` refuses the one with the `/`. A warning, not an error: tf2 itself
/// joins them.
pub(crate) fn leading_slash(frame_uses: &BTreeMap<String, NameUse>, findings: &mut FindingSet) {
    for (name, with_slash) in frame_uses {
        let bare = name.trim_start_matches('/');
        if bare.len() == name.len() {
            continue;
        }
        let Some(without) = frame_uses.get(bare) else {
            continue;
        };
        findings.add_many(
            BagCheck::LeadingSlash,
            Severity::Warn,
            name,
            bare,
            with_slash.count,
            (with_slash.first_log_ns, with_slash.last_log_ns),
            0.0,
            || {
                format!(
                    "\"{name}\" ({} uses, first on {}) and \"{bare}\" ({} uses, first on {}) \
                     spell one frame two ways: tf2 strips the '/' when it stores a transform, \
                     but refuses a lookup of \"{name}\" (frame_ids cannot start with a '/'), \
                     and code comparing frame names sees two frames. Drop the leading '/'",
                    with_slash.count, with_slash.topic, without.count, without.topic
                )
            },
        );
    }
}

/// Message `frame_id`s (from the headers of other topics) that no transform names.
pub(crate) fn frames_not_in_tree(
    header_uses: &BTreeMap<String, NameUse>,
    frame_uses: &BTreeMap<String, NameUse>,
    findings: &mut FindingSet,
) {
    if frame_uses.is_empty() {
        return;
    }
    for (frame, used) in header_uses {
        if frame.is_empty() || frame_uses.contains_key(frame) {
            continue;
        }
        let bare = frame.trim_start_matches('/');
        let hint = if frame_uses.contains_key(bare) {
            format!(" (the tree has \"{bare}\": drop the leading '/')")
        } else {
            String::new()
        };
        findings.add_many(
            BagCheck::FrameNotInTree,
            Severity::Warn,
            "",
            frame,
            used.count,
            (used.first_log_ns, used.last_log_ns),
            0.0,
            || {
                format!(
                    "{} message(s) on {} are in frame \"{frame}\", which no transform in the \
                     bag names{hint}: every lookup of that data fails",
                    used.count, used.topic
                )
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(parent: &str, child: &str, first_log_ns: i64) -> EdgeState {
        let mut e = EdgeState::new(parent, child, false, "/tf");
        e.observe(first_log_ns, first_log_ns);
        e
    }

    #[test]
    fn a_rootless_cycle_is_reported_once_on_its_last_edge() {
        let edges = [
            edge("map", "odom", 0),
            edge("x", "y", 10),
            edge("y", "z", 20),
            edge("z", "x", 30),
        ];
        let mut findings = FindingSet::default();
        cycles(&edges, &mut findings);
        let found = findings.into_sorted();
        assert_eq!(found.len(), 1, "{found:#?}");
        assert_eq!(
            (found[0].parent.as_str(), found[0].child.as_str()),
            ("z", "x")
        );
        assert!(found[0].message.contains("3 edges"), "{}", found[0].message);
    }

    #[test]
    fn a_tree_has_no_cycle_and_one_component() {
        let edges = [
            edge("map", "odom", 0),
            edge("odom", "base_link", 0),
            edge("base_link", "laser", 0),
            edge("base_link", "camera", 0),
        ];
        let mut findings = FindingSet::default();
        cycles(&edges, &mut findings);
        disconnected(&edges, &mut findings);
        two_parents(&edges, &mut findings);
        assert!(findings.into_sorted().is_empty());
    }

    #[test]
    fn a_second_tree_names_both_roots() {
        let edges = [edge("map", "odom", 0), edge("r2/odom", "r2/base", 5)];
        let mut findings = FindingSet::default();
        disconnected(&edges, &mut findings);
        let found = findings.into_sorted();
        assert_eq!(found.len(), 1);
        assert_eq!(
            (found[0].parent.as_str(), found[0].child.as_str()),
            ("map", "r2/odom")
        );
    }
}
