//! The auditor: fed the channels and messages of a bag in log-time order by a container
//! reader, it keeps per-edge state (constant memory per edge) and grouped findings, and
//! turns them into a [`BagReport`] at the end.

use std::collections::{BTreeMap, HashMap};

use super::cdr::{TransformSample, decode_header, decode_tf_message};
use super::chain_delay::ChainDelay;
use super::channel::{ChannelRole, role_of};
use super::edge::EdgeState;
use super::edge_lookup::{EdgeLookup, KnownEdge};
use super::finding::{BagCheck, FindingSet};
use super::options::BagOptions;
use super::report::{BagReport, BagSummary};
use super::sensor_readiness::{MessageOutcome, ReadinessOptions, SensorRecorder};
use super::sensor_summary::SensorSummary;
use super::split_checks::FileSpan;
use super::structure_checks::{self, NameUse};
use super::{authority_checks, split_checks};
use super::{geometry_checks, sample_checks, static_checks, time_checks};
use crate::check::Severity;

/// A schema as the container gives it: a type name, an encoding, its text.
#[derive(Debug, Clone)]
struct Schema {
    name: String,
    text: Option<String>,
}

/// Sees every accepted sample as the audit streams it (the Rerun recording of a bag).
pub(crate) trait SampleObserver {
    /// One sample of edge number `edge` (stable for the bag), accepted by the sample
    /// checks; `rotation_xyzw` as published.
    fn sample(&mut self, edge: usize, is_static: bool, sample: &TransformSample<'_>, log_ns: i64);

    /// What became of one sensor message against one target (at the end of the bag, in
    /// the messages' log-time order).
    fn sensor(&mut self, _outcome: &MessageOutcome<'_>) {}
}

/// Streams one bag (possibly several files of one bag directory) through the checks.
pub(crate) struct Auditor<'o> {
    observer: Option<&'o mut dyn SampleObserver>,
    options: BagOptions,
    schemas: HashMap<u32, Schema>,
    channels: HashMap<u32, ChannelRole>,
    frame_index: HashMap<String, u32>,
    edge_lookup: EdgeLookup,
    edges: Vec<EdgeState>,
    /// Uses of each frame, by the frame's number in `frame_index`.
    frame_uses: Vec<NameUse>,
    header_uses: BTreeMap<String, NameUse>,
    findings: FindingSet,
    messages: u64,
    transforms: u64,
    first_log_ns: Option<i64>,
    last_log_ns: i64,
    saw_transform_topic: bool,
    /// The files of a bag directory read so far, the current one last (empty for a
    /// single file).
    files: Vec<FileSpan>,
    /// The chain whose net delay is measured, when one was asked for.
    chain: Option<ChainDelay>,
    /// Sensor messages and the transforms they are judged against.
    sensors: SensorRecorder,
}

impl<'o> Auditor<'o> {
    pub(crate) fn new(options: BagOptions) -> Auditor<'o> {
        let chain = options.chain.as_ref().map(|(source, target)| {
            ChainDelay::new(source, target, options.tolerances.clock_domain_gap_ns)
        });
        let sensors = SensorRecorder::new(ReadinessOptions {
            target_frames: options.target_frames.clone(),
            cache_ns: options.cache_ns,
            wait_ns: options.wait_ns,
        });
        Auditor {
            sensors,
            observer: None,
            options,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            frame_index: HashMap::new(),
            edge_lookup: EdgeLookup::default(),
            edges: Vec::new(),
            frame_uses: Vec::new(),
            header_uses: BTreeMap::new(),
            findings: FindingSet::default(),
            messages: 0,
            transforms: 0,
            first_log_ns: None,
            last_log_ns: 0,
            saw_transform_topic: false,
            files: Vec::new(),
            chain,
        }
    }

    /// Lets `observer` see every accepted sample.
    pub(crate) fn observe_with(&mut self, observer: &'o mut dyn SampleObserver) {
        self.observer = Some(observer);
    }

    /// Starts the next file of a bag directory (`name` as the report names it).
    pub(crate) fn begin_file(&mut self, name: &str) {
        // Schema and channel ids are numbered per file: a later file defines its own.
        self.schemas.clear();
        self.channels.clear();
        self.files.push(FileSpan::new(name));
    }

    /// Registers a schema (MCAP: before the channels that use it).
    pub(crate) fn schema(&mut self, id: u32, name: &str, encoding: &str, data: &[u8]) {
        let text = (encoding == "ros2msg").then(|| String::from_utf8_lossy(data).into_owned());
        self.schemas.insert(
            id,
            Schema {
                name: name.to_owned(),
                text,
            },
        );
    }

    /// Registers a channel; `type_name` overrides the schema's name (sqlite3 has no
    /// schema records).
    pub(crate) fn channel(
        &mut self,
        id: u32,
        topic: &str,
        schema_id: Option<u32>,
        type_name: Option<&str>,
        message_encoding: &str,
    ) {
        let schema = schema_id.and_then(|s| self.schemas.get(&s));
        let name = type_name.or(schema.map(|s| s.name.as_str())).unwrap_or("");
        let text = schema.and_then(|s| s.text.as_deref());
        let role = role_of(topic, name, message_encoding, text, &self.options);
        if let ChannelRole::Header { topic } = &role {
            self.sensors.channel(id, topic, name);
        }
        if !matches!(role, ChannelRole::Skip | ChannelRole::Header { .. }) {
            self.saw_transform_topic = true;
        }
        self.channels.insert(id, role);
    }

    /// Audits one message of a channel, logged at `log_ns`.
    pub(crate) fn message(&mut self, channel_id: u32, log_ns: i64, data: &[u8]) {
        self.messages += 1;
        self.first_log_ns = Some(self.first_log_ns.map_or(log_ns, |f| f.min(log_ns)));
        self.last_log_ns = self.last_log_ns.max(log_ns);
        if let Some(file) = self.files.last_mut() {
            file.extend(log_ns);
        }
        let Some(role) = self.channels.get(&channel_id) else {
            return;
        };
        match role {
            ChannelRole::Transforms { topic, is_static } => {
                let (topic, is_static) = (topic.clone(), *is_static);
                match decode_tf_message(data) {
                    Ok(samples) => {
                        for sample in &samples {
                            self.sample(sample, &topic, is_static, log_ns);
                        }
                    }
                    Err(error) => self.findings.add(
                        BagCheck::Undecodable,
                        Severity::Warn,
                        "",
                        &topic,
                        log_ns,
                        0.0,
                        || {
                            format!(
                                "a message on {topic} ({} bytes) is not a valid CDR TFMessage: \
                                 {error}; its transforms are missing from the audit",
                                data.len()
                            )
                        },
                    ),
                }
            }
            ChannelRole::Header { topic } => {
                if let Ok((frame_id, stamp_ns)) = decode_header(data) {
                    self.sensors.message(channel_id, frame_id, stamp_ns, log_ns);
                    if let Some(used) = self.header_uses.get_mut(frame_id) {
                        used.add(log_ns, topic);
                    } else {
                        let mut used = NameUse::default();
                        used.add(log_ns, topic);
                        self.header_uses.insert(frame_id.to_owned(), used);
                    }
                }
            }
            ChannelRole::UnknownSchema { topic, found } => {
                let (topic, found) = (topic.clone(), found.clone());
                self.findings.add(
                    BagCheck::UnknownSchema,
                    Severity::Warn,
                    "",
                    &topic,
                    log_ns,
                    0.0,
                    || {
                        format!(
                            "{topic} carries {found}, not {} in CDR: its messages are not \
                             audited",
                            super::channel::TF_MESSAGE
                        )
                    },
                );
            }
            ChannelRole::Skip => {}
        }
    }

    fn frame(&mut self, name: &str, log_ns: i64, topic: &str) -> u32 {
        let id = match self.frame_index.get(name) {
            Some(&id) => id,
            None => {
                let id = self.frame_uses.len() as u32;
                self.frame_index.insert(name.to_owned(), id);
                self.frame_uses.push(NameUse::default());
                id
            }
        };
        if let Some(used) = self.frame_uses.get_mut(id as usize) {
            used.add(log_ns, topic);
        }
        id
    }

    fn sample(&mut self, sample: &TransformSample<'_>, topic: &str, is_static: bool, log_ns: i64) {
        self.transforms += 1;
        if !sample_checks::accept(sample, topic, log_ns, &self.options, &mut self.findings) {
            self.sensors.refused_transform(
                sample.parent,
                sample.child,
                (sample.translation_m, sample.rotation_xyzw),
                sample.stamp_ns,
                log_ns,
                is_static,
            );
            return;
        }
        // A known edge in one lookup, its frames' uses counted as `frame` counts them; a new
        // one numbers its frames (parent first) and takes the next edge index.
        let index = match self.edge_lookup.get(sample.parent, sample.child, is_static) {
            Some(known) => {
                for id in [known.parent, known.child] {
                    if let Some(used) = self.frame_uses.get_mut(id as usize) {
                        used.add(log_ns, topic);
                    }
                }
                known.edge
            }
            None => {
                let parent = self.frame(sample.parent, log_ns, topic);
                let child = self.frame(sample.child, log_ns, topic);
                self.edges.push(EdgeState::new(
                    sample.parent,
                    sample.child,
                    is_static,
                    topic,
                ));
                let edge = self.edges.len() - 1;
                let known = KnownEdge {
                    edge,
                    parent,
                    child,
                };
                self.edge_lookup
                    .insert(sample.parent, sample.child, is_static, known);
                edge
            }
        };
        self.sensors.transform(
            index,
            sample.parent,
            sample.child,
            sample.rotation_xyzw,
            sample.stamp_ns,
            log_ns,
            is_static,
        );
        let Some(edge) = self.edges.get_mut(index) else {
            return;
        };
        if is_static {
            let [x, y, z, w] = sample.rotation_xyzw;
            let norm = (x * x + y * y + z * z + w * w).sqrt();
            let unit = [x / norm, y / norm, z / norm, w / norm];
            if let Some(file) = self.files.len().checked_sub(1) {
                split_checks::observe(edge, u32::try_from(file).unwrap_or(u32::MAX));
            }
            static_checks::observe(
                edge,
                sample.stamp_ns,
                sample.translation_m,
                unit,
                log_ns,
                &self.options,
                &mut self.findings,
            );
        } else {
            time_checks::observe(
                edge,
                sample.stamp_ns,
                log_ns,
                &self.options,
                &mut self.findings,
            );
            edge.publishers.observe(sample, log_ns);
        }
        geometry_checks::observe(edge, sample, log_ns, &self.options, &mut self.findings);
        if let Some(chain) = self.chain.as_mut() {
            let names = (sample.parent, sample.child, is_static);
            chain.sample(index, names, sample.stamp_ns, log_ns);
        }
        if let Some(observer) = self.observer.as_deref_mut() {
            observer.sample(index, is_static, sample, log_ns);
        }
    }

    /// Notes that reading stopped early (a truncated or corrupt file).
    /// `at` says where (`"byte 1200 of 5000 of run.mcap"`).
    pub(crate) fn stopped(&mut self, at: &str, reason: &str) {
        let at_ns = self.last_log_ns;
        let messages = self.messages;
        self.findings.add(
            BagCheck::Truncated,
            Severity::Warn,
            "",
            "",
            at_ns,
            0.0,
            || {
                format!(
                    "reading stopped at {at}: {reason}. The audit covers \
                     the {messages} message(s) read, up to log time {:.3} s (a recorder that \
                     crashed leaves no summary or footer)",
                    at_ns as f64 * 1e-9
                )
            },
        );
    }

    /// Runs the end-of-bag checks and builds the report.
    pub(crate) fn finish(mut self, path: &str, storage: &str) -> BagReport {
        let bag_first = self.first_log_ns.unwrap_or(0);
        for edge in &self.edges {
            if edge.is_static {
                static_checks::finish(edge, bag_first, &self.options, &mut self.findings);
            } else {
                time_checks::finish(edge, &self.options, &mut self.findings);
                authority_checks::finish(edge, &mut self.findings);
            }
        }
        split_checks::finish(&self.edges, &self.files, &mut self.findings);
        geometry_checks::optical_not_judged(&self.edges, &mut self.findings);
        for edge in self.edges.iter().filter(|e| e.is_static) {
            let twin = self
                .edges
                .iter()
                .find(|d| !d.is_static && d.parent == edge.parent && d.child == edge.child);
            if let Some(dynamic) = twin {
                static_checks::static_and_dynamic(edge, dynamic, &mut self.findings);
            }
        }
        structure_checks::two_parents(&self.edges, &mut self.findings);
        structure_checks::cycles(&self.edges, &mut self.findings);
        structure_checks::disconnected(&self.edges, &mut self.findings);
        let frame_uses: BTreeMap<String, NameUse> = self
            .frame_index
            .iter()
            .filter_map(|(name, &id)| {
                let used = self.frame_uses.get(id as usize)?;
                Some((name.clone(), used.clone()))
            })
            .collect();
        structure_checks::leading_slash(&frame_uses, &mut self.findings);
        structure_checks::frames_not_in_tree(&self.header_uses, &frame_uses, &mut self.findings);
        if !self.saw_transform_topic {
            let messages = self.messages;
            self.findings.add(
                BagCheck::NoTransforms,
                Severity::Warn,
                "",
                "",
                bag_first,
                0.0,
                || {
                    format!(
                        "the bag has no /tf or /tf_static topic (and no --topic named one): \
                         {messages} message(s), no transform to audit"
                    )
                },
            );
        }
        let mut summary = SensorSummary::default();
        let mut observer = self.observer.take();
        self.sensors.decide(|outcome| {
            summary.add(&outcome);
            if let Some(observer) = observer.as_deref_mut() {
                observer.sensor(&outcome);
            }
        });
        let sensors = summary.finish(
            self.options.wait_ns,
            self.options.cache_ns,
            &mut self.findings,
        );
        let mut edges: Vec<_> = self.edges.iter().map(EdgeState::report).collect();
        edges.sort_by(|a, b| {
            (&a.parent, &a.child, a.is_static).cmp(&(&b.parent, &b.child, b.is_static))
        });
        let mut report = BagReport {
            bag: BagSummary {
                path: path.to_owned(),
                storage: storage.to_owned(),
                duration_s: self.last_log_ns.saturating_sub(bag_first) as f64 * 1e-9,
                messages: self.messages,
                transforms: self.transforms,
                first_log_time_ns: bag_first,
            },
            edges,
            sensors,
            findings: self.findings.into_sorted(),
            chain: None,
        };
        report.chain = self.chain.as_ref().and_then(|c| c.report(&report.edges));
        report
    }
}
