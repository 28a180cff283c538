//! The recorder's explicit wrappers: `recorder.lookup(&tree, ..)`, inserts, compositions,
//! chains, single checks and known points, each audited and recorded.

use std::sync::atomic::Ordering;

use super::recorder::Inner;
use super::{Recorder, model};
use crate::check::{self, Finding, KnownPointReport};
use crate::frame::{FrameId, FrameRef, Stamp};
use crate::observe::Quiet;
use crate::transform::{Transform, TransformError};
use crate::tree::observer::{InsertEvent, InsertForm};
use crate::tree::{FrameTree, LookupTime, TreeError};

impl Recorder {
    /// [`FrameTree::lookup`], audited: the chain hop by hop, the probe point after each
    /// hop, the residual per hop against the nominal tree, every check, and the findings.
    /// The answer is the tree's, recorded or not. (With the recorder attached to the tree,
    /// a plain `tree.lookup(..)` records the same.)
    ///
    /// # Errors
    ///
    /// The tree's [`TreeError`], unchanged: an unknown frame, no path, extrapolation.
    pub fn lookup(
        &self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<Transform, TreeError> {
        let _quiet = Quiet::enter();
        let Some(inner) = &self.inner else {
            return tree.lookup(target, source, at);
        };
        let (target, source, at) = (target.to_frame_id()?, source.to_frame_id()?, at.into());
        Recorder::audited_lookup(inner, tree, target, source, at, None)
    }

    /// A lookup at [`LookupTime::Latest`] used for data stamped `data_time` (an image, a
    /// scan): the answer is the tree's latest, and the stamps are checked against
    /// `data_time`, so a publisher that stopped shows as a stale edge instead of passing
    /// silently.
    ///
    /// # Errors
    ///
    /// The tree's [`TreeError`], unchanged.
    pub fn lookup_latest_for(
        &self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        data_time: Stamp,
    ) -> Result<Transform, TreeError> {
        let _quiet = Quiet::enter();
        let Some(inner) = &self.inner else {
            return tree.lookup(target, source, LookupTime::Latest);
        };
        let (target, source) = (target.to_frame_id()?, source.to_frame_id()?);
        Recorder::audited_lookup(
            inner,
            tree,
            target,
            source,
            LookupTime::Latest,
            Some(data_time),
        )
    }

    fn audited_lookup(
        inner: &Inner,
        tree: &FrameTree,
        target: FrameId,
        source: FrameId,
        at: LookupTime,
        data_time: Option<Stamp>,
    ) -> Result<Transform, TreeError> {
        let answer = tree.lookup_traced(target, source, at);
        Recorder::record_trace(
            inner,
            "lookup",
            (target, source, at),
            answer.as_ref(),
            data_time,
            true,
        );
        answer.map(|trace| trace.transform)
    }

    /// Records a traced lookup or its failure; stamps are checked against `data_time`
    /// (default: the lookup's own time) when `check_stamps`.
    fn record_trace(
        inner: &Inner,
        kind: &'static str,
        (target, source, at): (FrameId, FrameId, LookupTime),
        outcome: Result<&crate::tree::LookupTrace, &TreeError>,
        data_time: Option<Stamp>,
        check_stamps: bool,
    ) -> i64 {
        let mut record = match outcome {
            Ok(trace) => model::lookup_record(
                trace,
                target,
                source,
                data_time.unwrap_or(trace.stamp),
                &inner.options,
                check_stamps,
            ),
            Err(error) => {
                let query = match (data_time, at) {
                    (Some(stamp), _) | (None, LookupTime::At(stamp)) => stamp,
                    (None, LookupTime::Latest) => Stamp::ZERO,
                };
                model::failure_record(kind, target, source, query, error.to_string())
            }
        };
        record.kind = kind;
        record.asked(at, None);
        Recorder::push_chain_returning(inner, record)
    }

    fn push_chain_returning(inner: &Inner, chain: model::ChainRecord) -> i64 {
        let seq = inner.lookups.load(Ordering::Relaxed) + 1;
        Recorder::push_chain(inner, chain);
        seq
    }

    /// [`FrameTree::set_transform`], recorded: the edge as a `Transform3D` with its
    /// parent and child frames, or the refusal with its reason and finding. (With the
    /// recorder attached to the tree, a plain `tree.set_transform(..)` records the same.)
    ///
    /// # Errors
    ///
    /// The tree's refusal, unchanged.
    pub fn set_transform(
        &self,
        tree: &FrameTree,
        parent_from_child: &Transform,
    ) -> Result<(), TreeError> {
        self.insert(tree, parent_from_child, false)
    }

    /// [`FrameTree::set_static_transform`], recorded.
    ///
    /// # Errors
    ///
    /// The tree's refusal, unchanged.
    pub fn set_static_transform(
        &self,
        tree: &FrameTree,
        parent_from_child: &Transform,
    ) -> Result<(), TreeError> {
        self.insert(tree, parent_from_child, true)
    }

    fn insert(&self, tree: &FrameTree, t: &Transform, is_static: bool) -> Result<(), TreeError> {
        let _quiet = Quiet::enter();
        let result = if is_static {
            tree.set_static_transform(t)
        } else {
            tree.set_transform(t)
        };
        if let Some(inner) = &self.inner {
            let form = if is_static {
                InsertForm::SetStaticTransform
            } else {
                InsertForm::SetTransform
            };
            let event = InsertEvent::of_transform(form, t, is_static, result.as_ref().map(|_| ()));
            Recorder::push_insert(inner, model::insert_record(&event));
        }
        result
    }

    /// Audits a chain of your own transforms (composition order: `chain[0] * chain[1] *
    /// ...`) exactly as a lookup is audited: every check, the timestamps at `query`, the
    /// probe point after each hop and, with a `reference` chain of the same frames, the
    /// residual per hop. Returns the findings, the same with recording on or off.
    ///
    /// # Errors
    ///
    /// [`TransformError::FrameMismatch`] when the chain does not compose or the reference
    /// names other frames; [`TransformError::EmptyChain`] for an empty chain.
    pub fn audit_chain(
        &self,
        chain: &[Transform],
        query: Option<Stamp>,
        reference: Option<&[Transform]>,
    ) -> Result<Vec<Finding>, TransformError> {
        let _quiet = Quiet::enter();
        let composed = check::compose_chain(chain)?;
        if let Some(reference) = reference {
            same_frames(chain, reference)?;
        }
        let Some(inner) = &self.inner else {
            return Ok(model::chain_findings(
                chain,
                reference,
                query,
                &self.options().tolerances,
            ));
        };
        let record = model::chain_record(
            model::OwnChain {
                kind: "chain",
                composed: &composed,
                chain,
                reference,
                query,
                probe_m: inner.options.probe_m,
            },
            Vec::new(),
            &inner.options.tolerances,
        );
        let findings = record.findings.clone();
        Recorder::push_chain(inner, record);
        Ok(findings)
    }

    /// `a_from_b.compose(b_from_c)`, recorded as a two-hop chain with its checks. (With
    /// the recorder as the default, a plain `compose` records the same.)
    ///
    /// # Errors
    ///
    /// [`TransformError::FrameMismatch`] when `a_from_b`'s from-frame is not `b_from_c`'s
    /// into-frame.
    pub fn compose(
        &self,
        a_from_b: &Transform,
        b_from_c: &Transform,
    ) -> Result<Transform, TransformError> {
        let _quiet = Quiet::enter();
        let composed = a_from_b.compose(b_from_c);
        if let Some(inner) = &self.inner {
            Recorder::record_composition(inner, &[a_from_b, b_from_c], composed.as_ref());
        }
        composed
    }

    pub(super) fn record_composition(
        inner: &Inner,
        factors: &[&Transform],
        composed: Result<&Transform, &TransformError>,
    ) {
        let kind = if factors.len() == 2 {
            "compose"
        } else {
            "compose_chain"
        };
        let record = match composed {
            Ok(composed) => {
                let chain: Vec<Transform> = factors.iter().map(|t| (*t).clone()).collect();
                model::chain_record(
                    model::OwnChain {
                        kind,
                        composed,
                        chain: &chain,
                        reference: None,
                        query: None,
                        probe_m: inner.options.probe_m,
                    },
                    Vec::new(),
                    &inner.options.tolerances,
                )
            }
            Err(error) => {
                let (Some(first), Some(last)) = (factors.first(), factors.last()) else {
                    return;
                };
                let stamp = factors.iter().map(|t| t.stamp()).max().unwrap_or_default();
                model::failure_record(
                    kind,
                    first.into_frame(),
                    last.from_frame(),
                    stamp,
                    error.to_string(),
                )
            }
        };
        Recorder::push_chain(inner, record);
    }

    /// Every single-transform check on one transform, recorded as a one-hop chain. The
    /// findings are the same with recording on or off.
    pub fn check(&self, transform: &Transform) -> Vec<Finding> {
        let _quiet = Quiet::enter();
        let Some(inner) = &self.inner else {
            return check::audit_transform(transform, &self.options().tolerances);
        };
        let record = model::chain_record(
            model::OwnChain {
                kind: "check",
                composed: transform,
                chain: std::slice::from_ref(transform),
                reference: None,
                query: None,
                probe_m: inner.options.probe_m,
            },
            Vec::new(),
            &inner.options.tolerances,
        );
        let findings = record.findings.clone();
        Recorder::push_chain(inner, record);
        findings
    }

    /// [`check::known_point`], recorded: the known point is the probe, so the recording
    /// shows it after each hop, and the finding names the edge where it departs from the
    /// reference.
    ///
    /// # Errors
    ///
    /// [`TransformError::FrameMismatch`] when the chain does not compose or the reference
    /// names other frames.
    pub fn known_point(
        &self,
        chain: &[Transform],
        point_in_source_m: [f64; 3],
        expected_in_target_m: [f64; 3],
        reference: Option<&[Transform]>,
    ) -> Result<KnownPointReport, TransformError> {
        let _quiet = Quiet::enter();
        let report = check::known_point(
            chain,
            point_in_source_m,
            expected_in_target_m,
            reference,
            &self.options().tolerances,
        )?;
        if let Some(inner) = &self.inner {
            let composed = check::compose_chain(chain)?;
            let mut record = model::chain_record(
                model::OwnChain {
                    kind: "known_point",
                    composed: &composed,
                    chain,
                    reference,
                    query: None,
                    probe_m: point_in_source_m,
                },
                report.findings.clone(),
                &inner.options.tolerances,
            );
            record.expected_m = Some(expected_in_target_m);
            let (target, stamp) = (composed.into_frame(), record.query);
            Recorder::push_chain(inner, record);
            // The known point and where the chain puts it, with the miss between them: what
            // the 3D view can show even without a reference chain.
            let _ = self.log_target("known point", target, expected_in_target_m, stamp);
            let _ = self.log_observed(
                "where the chain puts it",
                target,
                composed.apply_point(point_in_source_m),
                stamp,
            );
        }
        Ok(report)
    }
}

fn same_frames(chain: &[Transform], reference: &[Transform]) -> Result<(), TransformError> {
    let same = chain.len() == reference.len()
        && chain
            .iter()
            .zip(reference)
            .all(|(c, r)| c.into_frame() == r.into_frame() && c.from_frame() == r.from_frame());
    if same {
        return Ok(());
    }
    let (c, r) = (
        check::compose_chain(chain)?,
        check::compose_chain(reference)?,
    );
    Err(TransformError::FrameMismatch {
        left_into: c.into_frame(),
        left_from: c.from_frame(),
        right_into: r.into_frame(),
        right_from: r.from_frame(),
    })
}
