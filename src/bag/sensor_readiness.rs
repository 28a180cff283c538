//! Would tf2 have transformed the bag's sensor messages? For each message (frame `F`,
//! header stamp `S`, log time `L`) and each target frame `T`, the earliest log time
//! `R >= L` at which the transforms logged up to `R` let tf2 transform `F` into `T` at
//! `S`, and otherwise the reason tf2 gives at `L + wait`.
//!
//! The default target is the root of `F`'s tree at the end of the bag, so nothing can be
//! decided while the bag streams. What is kept instead, and replayed at the end:
//!
//! - every transform tf2 would not refuse outright, as `(log_ns, stamp_ns, edge)` (24 bytes
//!   each), from the bag's first sensor message on. Before it, the transforms go into a
//!   running model of tf2's buffer ([`Tf2Buffer`], at most one cache length of stamps per
//!   frame), which the replay starts from; a bag without sensor messages therefore keeps
//!   nothing per transform (transforms logged before the first sensor message but written
//!   after it in the file, which recorders do not do, are taken in file order);
//! - every sensor message as `(log_ns, stamp_ns, topic, frame)` (24 bytes), its header only;
//! - per edge and per frame name, a few words.
//!
//! So memory grows by 24 bytes per transform and per sensor message, only for a bag that
//! has sensor messages (2.4 M transforms: about 57 MB; measured, 56 MB more peak memory
//! than the same bag without its camera).
//!
//! The replay is exact and cheap: the transforms are fed to the model in log-time order
//! (file order for ties); a message is first tried at `L` with everything logged up to
//! `L`; a lookup that fails is tried again only at the log time of a transform into a
//! frame its failed walk read, because a walk's answer depends on nothing else. After the
//! message's deadline `L + wait` (its reason then fixed), it waits only for what could
//! turn the failure into a success: a sample for a frame that could not answer (not one
//! whose newest stamp is already more than the cache length past `S`: it never will), a
//! cache for a frame that had none, another parent for a frame that answered.

use std::collections::HashMap;

use super::tf2_buffer::{Extrapolation, LookupFailure, Read, Tf2Buffer};

/// tf2's tolerance on `| |q|^2 - 1 |` (`QUATERNION_NORMALIZATION_TOLERANCE`).
const TF2_QUATERNION_TOLERANCE: f64 = 10e-3;

/// Why tf2 could not transform a message (the exception it raises), in the words of the
/// JSON report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) enum NeverReason {
    /// `LookupException` or `InvalidArgumentException`: a frame tf2 does not know, an
    /// empty `frame_id`, one with a leading `/`, or a loop in the tree.
    UnknownFrame,
    /// `ConnectivityException`: the frame and the target are in separate trees.
    NoPath,
    /// `ExtrapolationException` "into the past": the stamp is older than the cache holds.
    ExtrapolationPast,
    /// `ExtrapolationException` "into the future": the stamp is newer than the newest tf.
    ExtrapolationFuture,
    /// `ExtrapolationException` "only time ... is in the buffer": an edge holds one sample
    /// at another time.
    NoData,
}

impl NeverReason {
    /// The name used in JSON and findings.
    pub(crate) fn name(self) -> &'static str {
        match self {
            NeverReason::UnknownFrame => "unknown_frame",
            NeverReason::NoPath => "no_path",
            NeverReason::ExtrapolationPast => "extrapolation_past",
            NeverReason::ExtrapolationFuture => "extrapolation_future",
            NeverReason::NoData => "no_data",
        }
    }

    fn of(failure: LookupFailure) -> NeverReason {
        match failure {
            LookupFailure::Loop => NeverReason::UnknownFrame,
            LookupFailure::NoPath => NeverReason::NoPath,
            LookupFailure::Extrapolation(Extrapolation::Past) => NeverReason::ExtrapolationPast,
            LookupFailure::Extrapolation(Extrapolation::Future) => NeverReason::ExtrapolationFuture,
            LookupFailure::Extrapolation(Extrapolation::OnlyTime) => NeverReason::NoData,
        }
    }
}

/// What became of one message against one target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Outcome {
    /// Transformable after `wait_ns` (0: at arrival); `late` when that is past the wait.
    Ready { wait_ns: i64, late: bool },
    /// Never transformable up to the end of the bag, for this reason (at `L + wait`).
    Never(NeverReason),
}

/// One message against one target, as the replay decided it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MessageOutcome<'a> {
    /// The topic.
    pub(crate) topic: &'a str,
    /// The topic's type name.
    pub(crate) type_name: &'a str,
    /// The message's `frame_id`, as written.
    pub(crate) frame: &'a str,
    /// The target frame, `None` when the frame is in no transform at all.
    pub(crate) target: Option<&'a str>,
    /// The message's log time.
    pub(crate) log_ns: i64,
    /// The message's header stamp.
    pub(crate) stamp_ns: i64,
    /// Ready, late or never.
    pub(crate) outcome: Outcome,
}

/// The readiness options: targets, tf2's cache length, how long a lookup may wait.
#[derive(Debug, Clone)]
pub(crate) struct ReadinessOptions {
    /// Target frames; empty: the root of each message's frame at the end of the bag.
    pub(crate) target_frames: Vec<String>,
    /// tf2's cache length.
    pub(crate) cache_ns: i64,
    /// How long after its arrival a message may wait for its transform.
    pub(crate) wait_ns: i64,
}

#[derive(Debug, Clone, Copy)]
struct Insert {
    log_ns: i64,
    stamp_ns: i64,
    edge: u32,
}

#[derive(Debug, Clone, Copy)]
struct Edge {
    child: u32,
    parent: u32,
    is_static: bool,
}

#[derive(Debug, Clone, Copy)]
struct Message {
    log_ns: i64,
    stamp_ns: i64,
    topic: u32,
    frame: u32,
}

/// Interned strings by number.
#[derive(Debug, Default)]
struct Names {
    numbers: HashMap<String, u32>,
    names: Vec<String>,
}

impl Names {
    fn number(&mut self, name: &str) -> u32 {
        if let Some(&n) = self.numbers.get(name) {
            return n;
        }
        let n = self.names.len() as u32;
        self.names.push(name.to_owned());
        self.numbers.insert(name.to_owned(), n);
        n
    }

    fn get(&self, name: &str) -> Option<u32> {
        self.numbers.get(name).copied()
    }

    fn name(&self, n: u32) -> &str {
        self.names.get(n as usize).map_or("", String::as_str)
    }
}

/// tf2 strips one leading `/` from the names of every transform it is given.
fn strip_slash(name: &str) -> &str {
    name.strip_prefix('/').unwrap_or(name)
}

/// Collects the sensor messages and the transforms while the bag streams, and decides
/// every message at the end.
#[derive(Debug)]
pub(crate) struct SensorRecorder {
    options: ReadinessOptions,
    /// tf2's frame names (one `/` stripped), by number.
    frames: Names,
    edges: Vec<Edge>,
    edge_numbers: HashMap<(u32, u32, bool), u32>,
    /// The auditor's edge number -> this edge (`None`: tf2 refuses its names); filled on
    /// first use.
    by_audit_edge: Vec<Option<Option<u32>>>,
    /// The buffer as it stood when recording began (the first sensor topic).
    start: Tf2Buffer,
    recording: bool,
    inserts: Vec<Insert>,
    /// The parent of the last transform of each child frame, by frame number.
    last_parent: Vec<Option<u32>>,
    /// Whether a transform tf2 takes names the frame (as child or parent).
    named: Vec<bool>,
    /// Channel id -> topic number.
    channels: HashMap<u32, u32>,
    /// Topic names and, by the same number, their type names.
    topics: Names,
    topic_types: Vec<String>,
    /// Message `frame_id`s as written.
    message_frames: Names,
    messages: Vec<Message>,
}

impl SensorRecorder {
    pub(crate) fn new(options: ReadinessOptions) -> SensorRecorder {
        let start = Tf2Buffer::new(options.cache_ns).pruning_in_batches();
        SensorRecorder {
            options,
            frames: Names::default(),
            edges: Vec::new(),
            edge_numbers: HashMap::new(),
            by_audit_edge: Vec::new(),
            start,
            recording: false,
            inserts: Vec::new(),
            last_parent: Vec::new(),
            named: Vec::new(),
            channels: HashMap::new(),
            topics: Names::default(),
            topic_types: Vec::new(),
            message_frames: Names::default(),
            messages: Vec::new(),
        }
    }

    /// A sensor topic's channel.
    pub(crate) fn channel(&mut self, id: u32, topic: &str, type_name: &str) {
        let number = self.topics.number(topic);
        if self.topic_types.len() <= number as usize {
            self.topic_types.push(type_name.to_owned());
        }
        self.channels.insert(id, number);
    }

    /// One sensor message's header: from the first on, every transform is kept for the
    /// replay, which starts from the buffer as it stands now.
    pub(crate) fn message(&mut self, channel: u32, frame_id: &str, stamp_ns: i64, log_ns: i64) {
        let Some(&topic) = self.channels.get(&channel) else {
            return;
        };
        self.recording = true;
        let frame = self.message_frames.number(frame_id);
        self.messages.push(Message {
            log_ns,
            stamp_ns,
            topic,
            frame,
        });
    }

    /// The edge tf2 files a transform under, or `None` when it refuses the names (empty
    /// or its own parent once one `/` is stripped from each).
    fn edge_of(&mut self, parent: &str, child: &str, is_static: bool) -> Option<u32> {
        let (parent, child) = (strip_slash(parent), strip_slash(child));
        if parent.is_empty() || child.is_empty() || parent == child {
            return None;
        }
        let (parent, child) = (self.frames.number(parent), self.frames.number(child));
        let next = self.edges.len() as u32;
        let edge = *self
            .edge_numbers
            .entry((parent, child, is_static))
            .or_insert(next);
        if edge == next {
            self.edges.push(Edge {
                child,
                parent,
                is_static,
            });
        }
        Some(edge)
    }

    /// A transform the auditor accepted, on its edge number `audit_edge`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn transform(
        &mut self,
        audit_edge: usize,
        parent: &str,
        child: &str,
        rotation_xyzw: [f64; 4],
        stamp_ns: i64,
        log_ns: i64,
        is_static: bool,
    ) {
        let known = self.by_audit_edge.get(audit_edge).copied().flatten();
        let edge = match known {
            Some(edge) => edge,
            None => {
                let edge = self.edge_of(parent, child, is_static);
                if self.by_audit_edge.len() <= audit_edge {
                    self.by_audit_edge.resize(audit_edge + 1, None);
                }
                if let Some(slot) = self.by_audit_edge.get_mut(audit_edge) {
                    *slot = Some(edge);
                }
                edge
            }
        };
        if let Some(edge) = edge
            && quaternion_accepted(rotation_xyzw)
        {
            self.apply(edge, stamp_ns, log_ns);
        }
    }

    /// A transform the auditor refused: tf2 may still take it (an infinite translation,
    /// a quaternion inside tf2's own tolerance when the audit's is tighter).
    pub(crate) fn refused_transform(
        &mut self,
        parent: &str,
        child: &str,
        values: ([f64; 3], [f64; 4]),
        stamp_ns: i64,
        log_ns: i64,
        is_static: bool,
    ) {
        let (translation, rotation) = values;
        if translation.iter().chain(&rotation).any(|v| v.is_nan()) || !quaternion_accepted(rotation)
        {
            return;
        }
        if let Some(edge) = self.edge_of(parent, child, is_static) {
            self.apply(edge, stamp_ns, log_ns);
        }
    }

    fn apply(&mut self, edge: u32, stamp_ns: i64, log_ns: i64) {
        let Some(&Edge {
            child,
            parent,
            is_static,
        }) = self.edges.get(edge as usize)
        else {
            return;
        };
        if self.last_parent.len() <= child as usize {
            self.last_parent.resize(child as usize + 1, None);
        }
        if let Some(slot) = self.last_parent.get_mut(child as usize) {
            *slot = Some(parent);
        }
        let most = child.max(parent) as usize;
        if self.named.len() <= most {
            self.named.resize(most + 1, false);
        }
        for frame in [child, parent] {
            if let Some(slot) = self.named.get_mut(frame as usize) {
                *slot = true;
            }
        }
        if self.recording {
            self.inserts.push(Insert {
                log_ns,
                stamp_ns,
                edge,
            });
        } else {
            self.start.insert(child, parent, stamp_ns, is_static);
        }
    }

    /// The root of `frame`'s tree (one `/` stripped) in the tree of the last transform of
    /// each child; `None` when no transform tf2 takes names it (one it refuses, for a NaN,
    /// does not count).
    fn default_target(&self, frame: &str) -> Option<u32> {
        let mut at = self.frames.get(strip_slash(frame))?;
        if !self.named.get(at as usize).copied().unwrap_or(false) {
            return None;
        }
        // A loop has no root: stop where it closes.
        let mut seen = std::collections::HashSet::new();
        while let Some(Some(parent)) = self.last_parent.get(at as usize) {
            if !seen.insert(at) {
                break;
            }
            at = *parent;
        }
        Some(at)
    }

    /// Decides every message against its targets, calling `each` with every outcome, in
    /// log-time order of the messages.
    pub(crate) fn decide(mut self, mut each: impl FnMut(MessageOutcome<'_>)) {
        if self.messages.is_empty() {
            return;
        }
        // Targets: the given names (a name not in the tree is still asked, as tf2 would
        // be), or each message frame's root.
        let given: Vec<String> = self.options.target_frames.clone();
        let mut target_names = Names::default();
        for name in &given {
            target_names.number(name);
        }
        let default_targets: Vec<Option<u32>> = (0..self.message_frames.names.len() as u32)
            .map(|f| {
                let root = self.default_target(self.message_frames.name(f))?;
                Some(target_names.number(self.frames.name(root)))
            })
            .collect();
        // A bag is written in log-time order, nearly always: sort only when it is not.
        if !self.inserts.is_sorted_by_key(|i| i.log_ns) {
            self.inserts.sort_by_key(|i| i.log_ns);
        }
        let mut order: Vec<u32> = (0..self.messages.len() as u32).collect();
        order.sort_by_key(|&m| self.messages.get(m as usize).map_or(0, |m| m.log_ns));
        let mut queries: Vec<Query> = Vec::new();
        for &m in &order {
            let Some(message) = self.messages.get(m as usize) else {
                continue;
            };
            if given.is_empty() {
                let target = default_targets
                    .get(message.frame as usize)
                    .copied()
                    .flatten();
                queries.push(Query::new(m, target));
            } else {
                for t in 0..given.len() as u32 {
                    queries.push(Query::new(m, Some(t)));
                }
            }
        }
        let replay = Replay {
            recorder: &self,
            target_names: &target_names,
            buffer: self.start.pruned_exactly(),
            waiters: Vec::new(),
            reads: Vec::new(),
        };
        let queries = replay.run(queries);
        for query in &queries {
            let Some(message) = self.messages.get(query.message as usize) else {
                continue;
            };
            let outcome = match (query.ready_ns, query.target) {
                (_, None) => Outcome::Never(NeverReason::UnknownFrame),
                (Some(ready_ns), Some(_)) => {
                    let wait_ns = ready_ns.saturating_sub(message.log_ns);
                    Outcome::Ready {
                        wait_ns,
                        late: wait_ns > self.options.wait_ns,
                    }
                }
                (None, Some(_)) => Outcome::Never(
                    query
                        .frozen
                        .or(query.last)
                        .unwrap_or(NeverReason::UnknownFrame),
                ),
            };
            each(MessageOutcome {
                topic: self.topics.name(message.topic),
                type_name: self
                    .topic_types
                    .get(message.topic as usize)
                    .map_or("", String::as_str),
                frame: self.message_frames.name(message.frame),
                target: query.target.map(|t| target_names.name(t)),
                log_ns: message.log_ns,
                stamp_ns: message.stamp_ns,
                outcome,
            });
        }
    }
}

/// tf2's quaternion check in `setTransform`.
fn quaternion_accepted([x, y, z, w]: [f64; 4]) -> bool {
    ((w * w + x * x + y * y + z * z) - 1.0).abs() < TF2_QUATERNION_TOLERANCE
}

/// One message against one target, while the replay runs.
#[derive(Debug, Clone)]
struct Query {
    message: u32,
    target: Option<u32>,
    /// Bumped at every evaluation, so older wake-up entries are ignored.
    generation: u32,
    done: bool,
    ready_ns: Option<i64>,
    /// The reason of the latest failed evaluation.
    last: Option<NeverReason>,
    /// The reason at the deadline `L + wait`, once it has passed.
    frozen: Option<NeverReason>,
}

impl Query {
    fn new(message: u32, target: Option<u32>) -> Query {
        Query {
            message,
            target,
            generation: 0,
            done: target.is_none(),
            ready_ns: None,
            last: None,
            frozen: None,
        }
    }
}

/// Who waits on a frame: any insert wakes the first list; an insert whose parent differs
/// from the key wakes a keyed list.
#[derive(Debug, Default, Clone)]
struct Waiters {
    any: Vec<(u32, u32)>,
    parent_not: Vec<(u32, Vec<(u32, u32)>)>,
}

struct Replay<'r> {
    recorder: &'r SensorRecorder,
    target_names: &'r Names,
    buffer: Tf2Buffer,
    waiters: Vec<Waiters>,
    reads: Vec<(u32, Read)>,
}

/// How a failed lookup can change: by inserts into these frames.
enum Failed {
    /// Nothing can change it (a name tf2 refuses, a frame no transform names).
    Forever,
    /// A frame tf2 does not know yet.
    Unknown(u32),
    /// The walk read these frames (`self.reads`).
    Walk,
}

impl Replay<'_> {
    fn run(mut self, mut queries: Vec<Query>) -> Vec<Query> {
        let inserts = &self.recorder.inserts;
        let mut next_query = 0;
        let mut at = 0;
        let mut touched: Vec<(u32, Option<u32>)> = Vec::new();
        let mut woken: Vec<u32> = Vec::new();
        loop {
            let group_ns = inserts.get(at).map(|i| i.log_ns);
            // First tries: messages logged before the next group of transforms.
            while let Some(query) = queries.get(next_query) {
                let log_ns = self.log_of(query);
                if group_ns.is_some_and(|g| log_ns >= g) {
                    break;
                }
                self.evaluate(&mut queries, next_query as u32, log_ns);
                next_query += 1;
            }
            let Some(group_ns) = group_ns else {
                break;
            };
            touched.clear();
            while let Some(insert) = inserts.get(at).filter(|i| i.log_ns == group_ns) {
                at += 1;
                let Some(edge) = self.recorder.edges.get(insert.edge as usize) else {
                    continue;
                };
                let parent_known = self.buffer.exists(edge.parent);
                self.buffer
                    .insert(edge.child, edge.parent, insert.stamp_ns, edge.is_static);
                touched.push((edge.child, Some(edge.parent)));
                if !parent_known {
                    touched.push((edge.parent, None));
                }
            }
            woken.clear();
            for &(frame, parent) in &touched {
                self.wake(frame, parent, &mut queries, &mut woken);
            }
            for &q in &woken {
                self.evaluate(&mut queries, q, group_ns);
            }
        }
        queries
    }

    fn log_of(&self, query: &Query) -> i64 {
        self.recorder
            .messages
            .get(query.message as usize)
            .map_or(0, |m| m.log_ns)
    }

    /// Moves the queries waiting on `frame` that an insert with `parent` (`None`: the
    /// frame only became known) could change into `woken`.
    fn wake(
        &mut self,
        frame: u32,
        parent: Option<u32>,
        queries: &mut [Query],
        woken: &mut Vec<u32>,
    ) {
        let Some(waiters) = self.waiters.get_mut(frame as usize) else {
            return;
        };
        let mut take = |entries: Vec<(u32, u32)>, woken: &mut Vec<u32>| {
            for (q, generation) in entries {
                if let Some(query) = queries.get_mut(q as usize)
                    && !query.done
                    && query.generation == generation
                {
                    // Bump now so a second entry of the same query is stale.
                    query.generation = query.generation.wrapping_add(1);
                    woken.push(q);
                }
            }
        };
        take(std::mem::take(&mut waiters.any), woken);
        if let Some(parent) = parent {
            let lists = std::mem::take(&mut waiters.parent_not);
            for (key, entries) in lists {
                if key == parent {
                    waiters.parent_not.push((key, entries));
                } else {
                    take(entries, woken);
                }
            }
        }
    }

    fn wait_on(&mut self, frame: u32, key: Option<u32>, q: u32, generation: u32) {
        let n = frame as usize + 1;
        if self.waiters.len() < n {
            self.waiters.resize(n, Waiters::default());
        }
        let Some(waiters) = self.waiters.get_mut(frame as usize) else {
            return;
        };
        match key {
            None => waiters.any.push((q, generation)),
            Some(parent) => match waiters.parent_not.iter_mut().find(|(k, _)| *k == parent) {
                Some((_, entries)) => entries.push((q, generation)),
                None => waiters.parent_not.push((parent, vec![(q, generation)])),
            },
        }
    }

    /// Tries query `q` with the transforms logged up to `at_ns`.
    fn evaluate(&mut self, queries: &mut [Query], q: u32, at_ns: i64) {
        let Some(query) = queries.get(q as usize) else {
            return;
        };
        if query.done {
            return;
        }
        let Some(message) = self.recorder.messages.get(query.message as usize).copied() else {
            return;
        };
        let Some(target) = query.target else {
            return;
        };
        let deadline_ns = message.log_ns.saturating_add(self.recorder.options.wait_ns);
        let source = self.recorder.message_frames.name(message.frame);
        let target = self.target_names.name(target);
        self.reads.clear();
        let answer = self.lookup(target, source, message.stamp_ns);
        let Some(query) = queries.get_mut(q as usize) else {
            return;
        };
        if query.frozen.is_none() && at_ns > deadline_ns {
            query.frozen = query.last;
        }
        query.generation = query.generation.wrapping_add(1);
        let failed = match answer {
            Ok(()) => {
                query.ready_ns = Some(at_ns);
                query.done = true;
                return;
            }
            Err((reason, failed)) => {
                query.last = Some(reason);
                if query.frozen.is_none() && at_ns >= deadline_ns {
                    query.frozen = Some(reason);
                }
                failed
            }
        };
        let (generation, relaxed) = (query.generation, query.frozen.is_some());
        match failed {
            Failed::Forever => query.done = true,
            Failed::Unknown(frame) => self.wait_on(frame, None, q, generation),
            Failed::Walk => {
                let reads = std::mem::take(&mut self.reads);
                for &(frame, read) in &reads {
                    let key = match (relaxed, read) {
                        (true, Read::Parent(parent)) => Some(parent),
                        (true, Read::Failed)
                            if message.stamp_ns != 0
                                && self.buffer.never_again(frame, message.stamp_ns) =>
                        {
                            continue;
                        }
                        _ => None,
                    };
                    self.wait_on(frame, key, q, generation);
                }
                self.reads = reads;
            }
        }
    }

    /// `BufferCore::lookupTransform(target, source, stamp)`: names first (identity when
    /// equal, then tf2's `validateFrameId` of the target and the source), then the walk.
    fn lookup(
        &mut self,
        target: &str,
        source: &str,
        stamp_ns: i64,
    ) -> Result<(), (NeverReason, Failed)> {
        if target == source {
            return Ok(());
        }
        let mut numbers = [0u32; 2];
        for (slot, name) in numbers.iter_mut().zip([target, source]) {
            if name.is_empty() || name.starts_with('/') {
                return Err((NeverReason::UnknownFrame, Failed::Forever));
            }
            let Some(number) = self.recorder.frames.get(name) else {
                return Err((NeverReason::UnknownFrame, Failed::Forever));
            };
            if !self.buffer.exists(number) {
                return Err((NeverReason::UnknownFrame, Failed::Unknown(number)));
            }
            *slot = number;
        }
        let [target, source] = numbers;
        self.buffer
            .lookup(target, source, stamp_ns, &mut self.reads)
            .map_err(|failure| (NeverReason::of(failure), Failed::Walk))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: i64 = 1_000_000;
    const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

    fn recorder(targets: &[&str], wait_ms: i64) -> SensorRecorder {
        SensorRecorder::new(ReadinessOptions {
            target_frames: targets.iter().map(|t| (*t).to_owned()).collect(),
            cache_ns: 10_000 * MS,
            wait_ns: wait_ms * MS,
        })
    }

    /// Edge numbers stand for the auditor's: one per (parent, child, static).
    fn tf(
        r: &mut SensorRecorder,
        edge: usize,
        parent: &str,
        child: &str,
        stamp_ms: i64,
        log_ms: i64,
        is_static: bool,
    ) {
        r.transform(
            edge,
            parent,
            child,
            IDENTITY,
            stamp_ms * MS,
            log_ms * MS,
            is_static,
        );
    }

    fn outcomes(r: SensorRecorder) -> Vec<(String, Option<String>, Outcome)> {
        let mut all = Vec::new();
        r.decide(|o| all.push((o.frame.to_owned(), o.target.map(str::to_owned), o.outcome)));
        all
    }

    fn ready(wait_ms: i64, late: bool) -> Outcome {
        Outcome::Ready {
            wait_ns: wait_ms * MS,
            late,
        }
    }

    /// map -> odom dynamic every 100 ms (stamps = log - 5 ms), odom -> camera static.
    fn robot(r: &mut SensorRecorder, until_ms: i64) {
        tf(r, 0, "odom", "camera", 0, 0, true);
        for i in 0..=until_ms / 100 {
            tf(r, 1, "map", "odom", i * 100 - 5, i * 100, false);
        }
    }

    #[test]
    fn a_message_waits_for_the_tf_that_covers_its_stamp() {
        let mut r = recorder(&[], 0);
        r.channel(7, "/image", "sensor_msgs/msg/Image");
        // Stamped 50 ms after the newest map -> odom at its arrival: ready at the next one.
        r.message(7, "camera", 345 * MS, 350 * MS);
        // Covered at arrival.
        r.message(7, "camera", 250 * MS, 350 * MS);
        // Ahead of every tf of the bag.
        r.message(7, "camera", 5000 * MS, 600 * MS);
        // Written after the messages; the replay takes them in log-time order.
        robot(&mut r, 1000);
        let got = outcomes(r);
        assert_eq!(
            got[0],
            ("camera".into(), Some("map".into()), ready(50, true))
        );
        assert_eq!(got[1].2, ready(0, false));
        assert_eq!(got[2].2, Outcome::Never(NeverReason::ExtrapolationFuture));
    }

    #[test]
    fn the_wait_decides_late_and_the_reason_is_taken_at_its_end() {
        let mut r = recorder(&[], 60);
        r.channel(7, "/image", "sensor_msgs/msg/Image");
        r.message(7, "camera", 345 * MS, 350 * MS);
        // Stamped before the oldest tf held (past), never.
        r.message(7, "camera", -100 * MS, 150 * MS);
        // Written after the messages; the replay takes them in log-time order.
        robot(&mut r, 300);
        // In log-time order: the one logged at 150 ms first.
        let got = outcomes(r);
        assert_eq!(got[0].2, Outcome::Never(NeverReason::ExtrapolationPast));
        assert_eq!(got[1].2, Outcome::Never(NeverReason::ExtrapolationFuture));
    }

    #[test]
    fn unknown_slashed_and_unconnected_frames_have_their_reasons() {
        let mut r = recorder(&["map"], 0);
        r.channel(1, "/scan", "sensor_msgs/msg/LaserScan");
        r.message(1, "nowhere", 100 * MS, 100 * MS);
        r.message(1, "/camera", 90 * MS, 100 * MS);
        r.message(1, "laser2", 90 * MS, 100 * MS);
        r.message(1, "map", 90 * MS, 100 * MS);
        // Written after the messages; the replay takes them in log-time order.
        robot(&mut r, 300);
        tf(&mut r, 2, "robot2/odom", "laser2", 0, 0, true);
        let got = outcomes(r);
        let reasons: Vec<Outcome> = got.iter().map(|g| g.2).collect();
        assert_eq!(
            reasons,
            vec![
                Outcome::Never(NeverReason::UnknownFrame),
                Outcome::Never(NeverReason::UnknownFrame),
                Outcome::Never(NeverReason::NoPath),
                ready(0, false),
            ]
        );
    }

    #[test]
    fn a_default_target_is_the_root_and_unknown_frames_have_none() {
        let mut r = recorder(&[], 0);
        r.channel(1, "/scan", "sensor_msgs/msg/LaserScan");
        r.message(1, "nowhere", 100 * MS, 100 * MS);
        r.message(1, "/camera", 200 * MS, 200 * MS);
        // Written after the messages; the replay takes them in log-time order.
        robot(&mut r, 300);
        let got = outcomes(r);
        assert_eq!(
            got[0],
            (
                "nowhere".into(),
                None,
                Outcome::Never(NeverReason::UnknownFrame)
            )
        );
        assert_eq!(got[1].1.as_deref(), Some("map"));
        assert_eq!(got[1].2, Outcome::Never(NeverReason::UnknownFrame));
    }

    #[test]
    fn an_edge_with_one_sample_has_no_data_and_transforms_before_the_sensor_topic_count() {
        let mut r = recorder(&[], 0);
        // The transforms come before the sensor topic is announced: the running model
        // holds them and the replay starts from it.
        tf(&mut r, 0, "map", "odom", 100, 100, false);
        tf(&mut r, 1, "odom", "camera", 0, 0, true);
        r.channel(1, "/image", "sensor_msgs/msg/Image");
        r.message(1, "camera", 150 * MS, 200 * MS);
        r.message(1, "camera", 100 * MS, 200 * MS);
        let got = outcomes(r);
        assert_eq!(got[0].2, Outcome::Never(NeverReason::NoData));
        assert_eq!(got[1].2, ready(0, false));
    }

    #[test]
    fn a_frame_only_in_refused_transforms_has_no_target() {
        let mut r = recorder(&[], 0);
        r.channel(1, "/image", "sensor_msgs/msg/Image");
        r.message(1, "camera", 100 * MS, 100 * MS);
        // tf2 refuses a quaternion this far from unit: the frame stays unknown.
        r.transform(0, "base_link", "camera", [0.0, 0.0, 0.0, 2.0], 0, 0, true);
        let got = outcomes(r);
        assert_eq!(
            got[0],
            (
                "camera".into(),
                None,
                Outcome::Never(NeverReason::UnknownFrame)
            )
        );
    }

    #[test]
    fn nothing_is_kept_per_transform_before_the_first_sensor_message() {
        let mut r = recorder(&[], 0);
        r.channel(1, "/image", "sensor_msgs/msg/Image");
        robot(&mut r, 1000);
        assert!(r.inserts.is_empty());
        r.message(1, "camera", 990 * MS, 1000 * MS);
        tf(&mut r, 1, "map", "odom", 1095, 1100, false);
        assert_eq!(r.inserts.len(), 1);
        // The replay starts from the running model: the message is covered at arrival.
        assert_eq!(outcomes(r)[0].2, ready(0, false));
    }

    #[test]
    fn a_frame_that_appears_later_wakes_its_messages() {
        let mut r = recorder(&[], 0);
        r.channel(1, "/image", "sensor_msgs/msg/Image");
        // laser is first published at 250 ms; a message in it at 100 ms waits for it.
        r.message(1, "laser", 0, 100 * MS);
        // Written after the messages; the replay takes them in log-time order.
        robot(&mut r, 300);
        tf(&mut r, 5, "odom", "laser", 0, 250, true);
        let got = outcomes(r);
        // Stamp 0 asks for the latest common time: the static edge and map -> odom.
        assert_eq!(got[0].2, ready(150, true));
    }
}
