//! Split bags: a rosbag2 directory of several files (`ros2 bag record --max-bag-size` or
//! `--max-bag-duration` cuts one `NAME_0.mcap`, `NAME_1.mcap`, ...). The audit reads the
//! files in order into one state, so a static edge recorded only in the first file is
//! carried to the others, as `ros2 bag play` of the directory carries it. Playing one
//! later file alone does not: `/tf_static` is latched by its publisher, and a recorder
//! that joined once wrote it once, in the file that was open then.

use super::edge::EdgeState;
use super::finding::{BagCheck, FindingSet};
use crate::check::Severity;

/// One file of a bag directory: its name and the log times of its messages.
#[derive(Debug, Clone)]
pub(crate) struct FileSpan {
    pub(crate) name: String,
    pub(crate) first_log_ns: Option<i64>,
    pub(crate) last_log_ns: i64,
}

impl FileSpan {
    pub(crate) fn new(name: &str) -> FileSpan {
        FileSpan {
            name: name.to_owned(),
            first_log_ns: None,
            last_log_ns: i64::MIN,
        }
    }

    pub(crate) fn extend(&mut self, log_ns: i64) {
        self.first_log_ns = Some(self.first_log_ns.map_or(log_ns, |f| f.min(log_ns)));
        self.last_log_ns = self.last_log_ns.max(log_ns);
    }
}

/// Notes that a sample of a static edge was read from file number `file`.
pub(crate) fn observe(edge: &mut EdgeState, file: u32) {
    if edge.files.last() != Some(&file) {
        edge.files.push(file);
    }
}

fn list(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// For each static edge, the later files that lack it although an earlier file has it:
/// one informational finding per edge naming those files. A directory whose statics
/// are sent again in every file gets none.
pub(crate) fn finish(edges: &[EdgeState], files: &[FileSpan], findings: &mut FindingSet) {
    if files.len() < 2 {
        return;
    }
    for edge in edges.iter().filter(|e| e.is_static) {
        let Some(&first) = edge.files.first() else {
            continue;
        };
        let lacking: Vec<(u32, &FileSpan)> = files
            .iter()
            .enumerate()
            .filter_map(|(k, span)| Some((u32::try_from(k).ok()?, span)))
            .filter(|(k, _)| *k > first && !edge.files.contains(k))
            .collect();
        let (Some(earliest), Some(latest)) = (lacking.first(), lacking.last()) else {
            continue;
        };
        let sent_in: Vec<&str> = edge
            .files
            .iter()
            .filter_map(|&k| files.get(k as usize).map(|s| s.name.as_str()))
            .collect();
        let lost_in: Vec<&str> = lacking.iter().map(|(_, s)| s.name.as_str()).collect();
        let (parent, child, topic) = (&edge.parent, &edge.child, &edge.topic);
        let first_ns = earliest.1.first_log_ns.unwrap_or(edge.first_log_ns);
        let last_ns = latest.1.last_log_ns.max(first_ns);
        findings.add_many(
            BagCheck::StaticNotInLaterFile,
            Severity::Info,
            parent,
            child,
            lacking.len() as u64,
            (first_ns, last_ns),
            lacking.len() as f64,
            || {
                format!(
                    "static {parent} -> {child} on {topic} is recorded in {} only (of the \
                     bag's {} files): ros2 bag play of {} alone never sends it, so every \
                     lookup through {child} fails there. The directory as a whole is \
                     complete; to share one file, re-publish the statics at each split",
                    sent_in.join(", "),
                    files.len(),
                    list(&lost_in)
                )
            },
        );
    }
}
