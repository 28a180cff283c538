//! A chain's net delay, as `tf2_monitor A B` measures it live: the age of the newest
//! transform from A to B.
//!
//! `tf2_monitor` looks up `B <- A` at the latest time every half second and takes "now"
//! minus the stamp of the answer; the stamp of a latest-time lookup is the oldest of the
//! newest stamps of the chain's dynamic edges (tf2's latest common time; static edges
//! have no age). From a bag the same is computed at every accepted sample of a dynamic
//! edge on the chain: its log time minus the oldest newest-stamp of the chain's dynamic
//! edges, once each has a sample. Per edge the delay is the edge's own log time minus
//! stamp (`tf2_monitor`'s per-frame "Average Delay" and "Max Delay"). Samples stamped on
//! another clock than the log time (`clock_domain`) are left out, as for the edge delay.
//!
//! The chain is the path in the tree as read so far (found again when an edge appears),
//! so a chain that exists only from some time on is measured from then.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::edge::EdgeReport;

/// One edge of a chain, source side first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainEdge {
    /// Parent frame, as published.
    pub parent: String,
    /// Child frame, as published.
    pub child: String,
    /// Whether it came on a static topic.
    #[serde(rename = "static")]
    pub is_static: bool,
    /// Mean of log time minus stamp, milliseconds (`null` for a static edge).
    pub delay_avg_ms: Option<f64>,
    /// Largest log time minus stamp, milliseconds (`null` for a static edge).
    pub delay_max_ms: Option<f64>,
}

/// A chain's net delay (`--chain SOURCE TARGET`), as `tf2_monitor SOURCE TARGET` gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainReport {
    /// The frame the chain starts at.
    pub source: String,
    /// The frame it ends at.
    pub target: String,
    /// Its edges from `source` to `target` (at the end of the bag).
    pub edges: Vec<ChainEdge>,
    /// Mean net delay, milliseconds (`null` when the chain has no dynamic edge or never
    /// had a sample on each).
    pub net_delay_avg_ms: Option<f64>,
    /// Largest net delay, milliseconds.
    pub net_delay_max_ms: Option<f64>,
    /// How many times the net delay was taken (one per sample of a dynamic chain edge).
    pub evaluations: u64,
}

/// Streaming state of the net delay of one chain.
#[derive(Debug, Clone)]
pub(crate) struct ChainDelay {
    source: String,
    target: String,
    clock_domain_gap_ns: i64,
    /// Every edge seen, by the auditor's edge number: parent, child, static.
    edges: Vec<(String, String, bool)>,
    /// The edge that last named each frame as its child.
    parent_edge: HashMap<String, usize>,
    /// Newest stamp of each edge (by edge number), `i64::MIN` before the first.
    newest_stamp_ns: Vec<i64>,
    /// Whether each edge (by number) is on the current chain.
    on_chain: Vec<bool>,
    /// The current chain's dynamic edges.
    dynamic_chain: Vec<usize>,
    net_sum_ms: f64,
    net_max_ns: i64,
    evaluations: u64,
}

impl ChainDelay {
    pub(crate) fn new(source: &str, target: &str, clock_domain_gap_ns: i64) -> ChainDelay {
        ChainDelay {
            source: source.to_owned(),
            target: target.to_owned(),
            clock_domain_gap_ns,
            edges: Vec::new(),
            parent_edge: HashMap::new(),
            newest_stamp_ns: Vec::new(),
            on_chain: Vec::new(),
            dynamic_chain: Vec::new(),
            net_sum_ms: 0.0,
            net_max_ns: i64::MIN,
            evaluations: 0,
        }
    }

    /// The edges from `from` up to the root, as edge numbers, and the frames visited.
    fn up(&self, from: &str) -> (Vec<usize>, Vec<String>) {
        let mut frames = vec![from.to_owned()];
        let mut path = Vec::new();
        let mut frame = from;
        while let Some(&index) = self.parent_edge.get(frame) {
            // A cycle would loop for ever: stop at the first frame seen twice.
            let Some((parent, _, _)) = self.edges.get(index) else {
                break;
            };
            if frames.iter().any(|f| f == parent) || path.len() > self.edges.len() {
                break;
            }
            path.push(index);
            frames.push(parent.clone());
            frame = parent;
        }
        (path, frames)
    }

    /// The chain from source to target as edge numbers (source side first), if there
    /// is a path.
    fn path(&self) -> Option<Vec<usize>> {
        let (up_source, frames_source) = self.up(&self.source);
        let (up_target, frames_target) = self.up(&self.target);
        let (i, j) = frames_source
            .iter()
            .enumerate()
            .find_map(|(i, f)| frames_target.iter().position(|g| g == f).map(|j| (i, j)))?;
        let mut chain: Vec<usize> = up_source.get(..i)?.to_vec();
        chain.extend(up_target.get(..j)?.iter().rev());
        Some(chain)
    }

    fn find_chain(&mut self) {
        self.on_chain.iter_mut().for_each(|b| *b = false);
        self.dynamic_chain.clear();
        for index in self.path().unwrap_or_default() {
            if let Some(b) = self.on_chain.get_mut(index) {
                *b = true;
            }
            if self.edges.get(index).is_some_and(|e| !e.2) {
                self.dynamic_chain.push(index);
            }
        }
    }

    /// One accepted sample of edge number `index` (numbers are given in order of first
    /// sample, so a new edge is the next number).
    pub(crate) fn sample(
        &mut self,
        index: usize,
        (parent, child, is_static): (&str, &str, bool),
        stamp_ns: i64,
        log_ns: i64,
    ) {
        if index >= self.edges.len() {
            self.edges
                .push((parent.to_owned(), child.to_owned(), is_static));
            self.newest_stamp_ns.push(i64::MIN);
            self.on_chain.push(false);
            self.parent_edge.insert(child.to_owned(), index);
            self.find_chain();
        }
        if is_static
            || log_ns.saturating_sub(stamp_ns).unsigned_abs()
                > self.clock_domain_gap_ns.unsigned_abs()
        {
            return;
        }
        if let Some(newest) = self.newest_stamp_ns.get_mut(index) {
            *newest = (*newest).max(stamp_ns);
        }
        if !self.on_chain.get(index).copied().unwrap_or(false) {
            return;
        }
        let mut oldest = i64::MAX;
        for &e in &self.dynamic_chain {
            let newest = self.newest_stamp_ns.get(e).copied().unwrap_or(i64::MIN);
            if newest == i64::MIN {
                return; // an edge of the chain has no sample yet: tf2 cannot look it up
            }
            oldest = oldest.min(newest);
        }
        let net_ns = log_ns.saturating_sub(oldest);
        self.net_sum_ms += net_ns as f64 * 1e-6;
        self.net_max_ns = self.net_max_ns.max(net_ns);
        self.evaluations += 1;
    }

    /// The report at the end of the bag (`edges` as the bag report gives them), or
    /// `None` when the bag's tree has no path from source to target.
    pub(crate) fn report(&self, edges: &[EdgeReport]) -> Option<ChainReport> {
        let named = |frame: &str| self.edges.iter().any(|e| e.0 == frame || e.1 == frame);
        if !named(&self.source) || !named(&self.target) {
            return None;
        }
        let chain = self.path()?;
        let ms = |s: Option<f64>| s.map(|s| s * 1e3);
        let chain_edges = chain
            .iter()
            .filter_map(|&i| self.edges.get(i))
            .map(|(parent, child, is_static)| {
                let edge = edges.iter().find(|e| {
                    &e.parent == parent && &e.child == child && e.is_static == *is_static
                });
                ChainEdge {
                    parent: parent.clone(),
                    child: child.clone(),
                    is_static: *is_static,
                    delay_avg_ms: ms(edge.and_then(|e| e.delay_mean_s)),
                    delay_max_ms: ms(edge.and_then(|e| e.delay_max_s)),
                }
            })
            .collect();
        let measured = self.evaluations > 0;
        Some(ChainReport {
            source: self.source.clone(),
            target: self.target.clone(),
            edges: chain_edges,
            net_delay_avg_ms: measured.then(|| self.net_sum_ms / self.evaluations as f64),
            net_delay_max_ms: measured.then_some(self.net_max_ns as f64 * 1e-6),
            evaluations: self.evaluations,
        })
    }
}

/// Why there is no chain from `source` to `target` in a bag with these edges: each
/// frame's tree (its root and size), or that no transform names it.
pub(crate) fn no_path_reason(edges: &[EdgeReport], source: &str, target: &str) -> String {
    let mut parent: HashMap<&str, &str> = HashMap::new();
    for edge in edges {
        parent.insert(&edge.child, &edge.parent);
    }
    let root_of = |frame: &str| -> String {
        let mut at = frame;
        let mut steps = 0;
        while let Some(&p) = parent.get(at) {
            at = p;
            steps += 1;
            if steps > edges.len() {
                break; // a cycle
            }
        }
        at.to_owned()
    };
    let named = |frame: &str| edges.iter().any(|e| e.parent == frame || e.child == frame);
    let describe = |frame: &str| -> String {
        if !named(frame) {
            return format!("no transform in the bag names \"{frame}\"");
        }
        let root = root_of(frame);
        let size = edges
            .iter()
            .map(|e| e.child.as_str())
            .filter(|c| root_of(c) == root)
            .count()
            + 1;
        let mut near: Vec<&str> = edges
            .iter()
            .filter_map(|e| {
                if e.child == frame {
                    Some(e.parent.as_str())
                } else if e.parent == frame {
                    Some(e.child.as_str())
                } else {
                    None
                }
            })
            .collect();
        near.sort_unstable();
        near.dedup();
        format!(
            "\"{frame}\" is connected to {} in the tree rooted at \"{root}\" ({size} frames)",
            near.join(", ")
        )
    };
    format!(
        "no chain from \"{source}\" to \"{target}\" in the bag's tree: {}; {}",
        describe(source),
        describe(target)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_net_delay_is_log_time_minus_the_oldest_newest_stamp() {
        let mut chain = ChainDelay::new("base_link", "map", i64::MAX);
        // map -> odom at 0 and 100 ms, stamped 30 ms late; odom -> base_link every 50 ms,
        // 5 ms late.
        chain.sample(0, ("map", "odom", false), -30, 0);
        chain.sample(1, ("odom", "base_link", false), -5, 0);
        chain.sample(1, ("odom", "base_link", false), 45, 50);
        chain.sample(0, ("map", "odom", false), 70, 100);
        chain.sample(1, ("odom", "base_link", false), 95, 100);
        // Net delays: 0 - (-30), 50 - (-30), 100 - 45, 100 - 70.
        assert_eq!(chain.evaluations, 4);
        assert_eq!(chain.net_max_ns, 80);
        let report = chain.report(&[]).unwrap();
        assert_eq!(report.edges.len(), 2);
        assert_eq!(report.edges[0].child, "base_link");
        assert_eq!(report.edges[1].child, "odom");
        let avg = report.net_delay_avg_ms.unwrap() * 1e6;
        assert!(
            (avg - (30.0 + 80.0 + 55.0 + 30.0) / 4.0).abs() < 1e-6,
            "{avg}"
        );
    }

    #[test]
    fn a_chain_goes_up_to_the_common_frame_and_down() {
        let mut chain = ChainDelay::new("laser", "camera", i64::MAX);
        chain.sample(0, ("base", "laser", true), 0, 0);
        chain.sample(1, ("base", "camera", true), 0, 0);
        let report = chain.report(&[]).unwrap();
        let names: Vec<&str> = report.edges.iter().map(|e| e.child.as_str()).collect();
        assert_eq!(names, ["laser", "camera"]);
        assert_eq!(report.net_delay_avg_ms, None);
        assert!(ChainDelay::new("laser", "moon", 0).report(&[]).is_none());
        // A frame to itself is a chain of no edge, if the bag names the frame.
        assert!(ChainDelay::new("moon", "moon", 0).report(&[]).is_none());
        let mut itself = ChainDelay::new("laser", "laser", 0);
        itself.sample(0, ("base", "laser", true), 0, 0);
        assert!(itself.report(&[]).is_some_and(|r| r.edges.is_empty()));
    }
}
