//! The recorder's explicit calls: `recorder.lookup(&tree, ..)`, inserts and compositions
//! recorded into this recorder (the same observed calls as an attached tree or a default
//! makes), and the recorder's own audits of chains, single transforms and known points.

use std::sync::Arc;

use super::{Recorder, model};
use crate::check::{self, Finding, KnownPointReport};
use crate::frame::{FrameRef, Stamp};
use crate::observe::{Observer, Quiet, quiet};
use crate::transform::{Transform, TransformError};
use crate::tree::{FrameTree, LookupTime, TreeError};

impl Recorder {
    /// [`FrameTree::lookup`], recorded into this recorder whatever is attached to the
    /// tree: the chain hop by hop, the probe point after each hop, the residual per hop
    /// against the nominal tree, every check, and the findings. It is the observed lookup
    /// an attached tree makes (one traced walk, the same record); the answer is the
    /// tree's, recorded or not.
    ///
    /// # Errors
    ///
    /// The tree's [`TreeError`], unchanged: [`TreeError::UnknownFrame`],
    /// [`TreeError::NoPath`], [`TreeError::Extrapolation`], [`TreeError::NoData`] (the
    /// failed lookup is recorded too).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// let mount = Transform::builder("base_link", "camera_link").translation_m([0.1, 0.0, 0.3]);
    /// tree.set_static_transform(&mount.static_edge().build()?)?;
    /// let base_from_camera = recorder.lookup(&tree, "base_link", "camera_link", Stamp::ZERO)?;
    /// assert_eq!(base_from_camera.apply_point([0.0; 3]), [0.1, 0.0, 0.3]);
    /// assert!(recorder.lookup(&tree, "base_link", "lidar", Stamp::ZERO).is_err());
    /// recorder.flush()?;
    /// assert!(recorder.stats().written_records >= 2); // the failed lookup too
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lookup(
        &self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<Transform, TreeError> {
        self.observed_lookup(tree, target, source, at.into(), None)
    }

    /// A lookup at [`LookupTime::Latest`] used for data stamped `data_time` (an image, a
    /// scan): the answer is the tree's latest, and the stamps are checked against
    /// `data_time`, so a publisher that stopped shows as a stale edge instead of passing
    /// silently.
    ///
    /// # Errors
    ///
    /// The tree's [`TreeError`], unchanged, as [`Recorder::lookup`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// let odom = Transform::builder("odom", "base_link").stamp(Stamp::from_secs_f64(1.0)?).build()?;
    /// tree.set_transform(&odom)?;
    /// // An image stamped 5 s: the answer is the tree's latest (1 s), recorded as 4 s stale.
    /// let image_time = Stamp::from_secs_f64(5.0)?;
    /// let answer = recorder.lookup_latest_for(&tree, "odom", "base_link", image_time)?;
    /// assert_eq!(answer.stamp(), Stamp::from_secs_f64(1.0)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lookup_latest_for(
        &self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        data_time: Stamp,
    ) -> Result<Transform, TreeError> {
        self.observed_lookup(tree, target, source, LookupTime::Latest, Some(data_time))
    }

    /// [`FrameTree::lookup_at_times`] (tf2's time travel), recorded into this recorder
    /// whatever is attached to the tree: the chain up to `fixed` at `source_time` and down
    /// from it at `target_time`, hop by hop, with its evidence, as [`Recorder::lookup`]
    /// records a plain lookup.
    ///
    /// # Errors
    ///
    /// The tree's [`TreeError`], unchanged (see [`FrameTree::lookup_at_times`]); the
    /// failed lookup is recorded too.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// for (t_s, x) in [(1.0, 0.0), (2.0, 1.0)] {
    ///     let odom_from_base = Transform::builder("odom", "base_link")
    ///         .translation_m([x, 0.0, 0.0])
    ///         .stamp(Stamp::from_secs_f64(t_s)?);
    ///     tree.set_transform(&odom_from_base.build()?)?;
    /// }
    /// let (now, then) = (Stamp::from_secs_f64(2.0)?, Stamp::from_secs_f64(1.0)?);
    /// // Where the robot was at 1 s, seen from where it is at 2 s.
    /// let base_now_from_base_then =
    ///     recorder.lookup_at_times(&tree, "base_link", now, "base_link", then, "odom")?;
    /// assert_eq!(base_now_from_base_then.apply_point([0.0; 3]), [-1.0, 0.0, 0.0]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lookup_at_times(
        &self,
        tree: &FrameTree,
        target: impl FrameRef,
        target_time: impl Into<LookupTime>,
        source: impl FrameRef,
        source_time: impl Into<LookupTime>,
        fixed: impl FrameRef,
    ) -> Result<Transform, TreeError> {
        let (target_time, source_time) = (target_time.into(), source_time.into());
        if !self.is_enabled() {
            return quiet(|| tree.lookup_at_times(target, target_time, source, source_time, fixed));
        }
        tree.observed_by(Arc::new(self.clone()))
            .lookup_at_times(tree, (target, target_time), (source, source_time), fixed)
            .map(|trace| trace.transform)
    }

    fn observed_lookup(
        &self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: LookupTime,
        data_time: Option<Stamp>,
    ) -> Result<Transform, TreeError> {
        if !self.is_enabled() {
            return quiet(|| tree.lookup(target, source, at));
        }
        tree.observed_by(Arc::new(self.clone()))
            .lookup(tree, target, source, at, data_time)
    }

    /// [`FrameTree::set_transform`], recorded into this recorder whatever is attached to
    /// the tree: the edge as a `Transform3D` with its parent and child frames, or the
    /// refusal with its reason and finding.
    ///
    /// # Errors
    ///
    /// The tree's refusal, unchanged (see [`FrameTree::set_transform`]): a
    /// [`TreeError::Reparent`], [`TreeError::Cycle`], [`TreeError::RepeatedStamp`] and the
    /// rest; the refusal is recorded too.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// let odom = Transform::builder("odom", "base_link").stamp(Stamp::from_secs_f64(1.0)?).build()?;
    /// recorder.set_transform(&tree, &odom)?;
    /// assert!(tree.can_transform("odom", "base_link", Stamp::from_secs_f64(1.0)?));
    /// assert!(recorder.set_transform(&tree, &odom).is_err()); // the same stamp twice
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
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
    /// The tree's refusal, unchanged (see [`FrameTree::set_static_transform`]).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// let mount = Transform::builder("base_link", "laser").static_edge().build()?;
    /// recorder.set_static_transform(&tree, &mount)?;
    /// assert!(tree.can_transform("base_link", "laser", Stamp::from_secs_f64(100.0)?));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_static_transform(
        &self,
        tree: &FrameTree,
        parent_from_child: &Transform,
    ) -> Result<(), TreeError> {
        self.insert(tree, parent_from_child, true)
    }

    fn insert(&self, tree: &FrameTree, t: &Transform, is_static: bool) -> Result<(), TreeError> {
        if !self.is_enabled() {
            return quiet(|| {
                if is_static {
                    tree.set_static_transform(t)
                } else {
                    tree.set_transform(t)
                }
            });
        }
        tree.observed_by(Arc::new(self.clone()))
            .set_transform(tree, t, is_static)
    }

    /// Audits a chain of your own transforms (composition order: `chain[0] * chain[1] *
    /// ...`) exactly as a lookup is audited: every check, the timestamps at `query`, the
    /// probe point after each hop and, with a `reference` chain of the same frames, the
    /// residual per hop. Returns the findings, the same with recording on or off.
    ///
    /// # Errors
    ///
    /// [`TransformError::FrameMismatch`] when the chain does not compose or the reference
    /// names other frames; [`TransformError::EmptyChain`] for an empty chain;
    /// [`TransformError::Overflow`] when the product leaves f64.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::check::CheckKind;
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::Transform;
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let mirrored = Transform::builder("base_link", "camera_link")
    ///     .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
    ///     .build()?;
    /// let findings = recorder.audit_chain(&[mirrored], None, None)?;
    /// assert!(findings.iter().any(|f| f.check == CheckKind::Determinant));
    /// assert!(recorder.audit_chain(&[], None, None).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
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
    /// into-frame; [`TransformError::Overflow`] when the product leaves f64.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::Transform;
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let a_from_b = Transform::builder("a", "b").translation_m([1.0, 0.0, 0.0]).build()?;
    /// let b_from_c = Transform::builder("b", "c").translation_m([0.0, 1.0, 0.0]).build()?;
    /// let a_from_c = recorder.compose(&a_from_b, &b_from_c)?;
    /// assert_eq!(a_from_c.apply_point([0.0; 3]), [1.0, 1.0, 0.0]);
    /// assert!(recorder.compose(&b_from_c, &a_from_b).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn compose(
        &self,
        a_from_b: &Transform,
        b_from_c: &Transform,
    ) -> Result<Transform, TransformError> {
        let _quiet = Quiet::enter();
        let composed = a_from_b.compose(b_from_c);
        Observer::composed(self, &[a_from_b, b_from_c], &composed);
        composed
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
    /// As [`check::known_point`]: [`TransformError::FrameMismatch`] when the chain does not
    /// compose or the reference names other frames, [`TransformError::EmptyChain`] for an
    /// empty chain, [`TransformError::Overflow`] when a product leaves f64.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::Transform;
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let base_from_camera = Transform::builder("base_link", "camera_link")
    ///     .translation_m([0.1, 0.0, 0.5])
    ///     .build()?;
    /// // Known to be at (1.2, 0, 0.5) in base_link; the chain puts it at (1.1, 0, 0.5).
    /// let report = recorder.known_point(&[base_from_camera], [1.0, 0.0, 0.0], [1.2, 0.0, 0.5], None)?;
    /// assert!((report.residual_m - 0.1).abs() < 1e-12);
    /// assert!(!report.findings.is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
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
