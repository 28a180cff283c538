//! Lookups: [`LookupTime`], `target_from_source` at a time, traced lookups, time travel
//! through a fixed frame, waiting for data, and the chain between two frames.

use std::time::Duration;

use super::names::rank_suggestions;
use super::walk::result_transform;
use super::{FrameTree, LookupTrace, TreeError};
use super::{LookupTime, Pose};
use crate::frame::{FrameId, FrameName, FrameRef, Stamp};
use crate::transform::Transform;

impl FrameTree {
    /// `target_from_source` at `at`: maps points in `source` into `target`, as tf2's
    /// `lookupTransform(target, source, time)`. Rotations are slerped and translations
    /// interpolated linearly between the two samples around the time; static edges hold
    /// at every time. Allocates nothing. Names given as `&str` are resolved through the
    /// tree's own table and never interned, so looking up names from outside costs no
    /// memory.
    ///
    /// # Errors
    ///
    /// [`TreeError::UnknownFrame`] (with close names), [`TreeError::NoPath`] (frames in
    /// different trees), [`TreeError::Extrapolation`] (a time outside an edge's buffered
    /// range, with the range), [`TreeError::NoData`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, TreeError};
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let at = |s| Stamp::from_secs_f64(s);
    /// for (t, x) in [(1.0, 0.0), (2.0, 2.0)] {
    ///     tree.set_transform(
    ///         &Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(at(t)?).build()?,
    ///     )?;
    /// }
    /// let odom_from_base = tree.lookup("odom", "base_link", at(1.5)?)?;
    /// assert_eq!(odom_from_base.apply_point([0.0; 3]), [1.0, 0.0, 0.0]);
    /// assert!(matches!(tree.lookup("odom", "base_link", at(3.0)?), Err(TreeError::Extrapolation { .. })));
    /// assert!(matches!(tree.lookup("odom", "base_lnk", at(1.5)?), Err(TreeError::UnknownFrame { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn lookup(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<Transform, TreeError> {
        // Every argument is converted before the lock is taken: a conversion that touches
        // the tree must not deadlock.
        let at = at.into();
        if let Some(observed) = self.observed() {
            return observed.lookup(self, target, source, at, None);
        }
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        self.lookup_names(target, source, at)
            .map_err(|e| self.suggest(e))
    }

    // The generic wrapper only converts its arguments: the walk is compiled here, in this
    // crate (instantiated in each caller's crate it was measurably slower).
    fn lookup_names(
        &self,
        target: FrameName<'_>,
        source: FrameName<'_>,
        at: LookupTime,
    ) -> Result<Transform, TreeError> {
        let inner = self.read();
        let (t, s) = (inner.resolve(target)?, inner.resolve(source)?);
        let (pose, stamp, is_static) = inner.evaluate(t, s, at)?;
        let (target, source) = (inner.nodes[t as usize].frame, inner.nodes[s as usize].frame);
        drop(inner);
        Ok(result_transform(target, source, stamp, &pose, is_static))
    }

    /// An unknown-frame error with its "did you mean" suggestions, ranked without the
    /// lock (only a bounded set of names is copied under it).
    #[cold]
    pub(crate) fn suggest(&self, error: TreeError) -> TreeError {
        match error {
            TreeError::UnknownFrame { frame, suggestions } if suggestions.is_empty() => {
                let candidates = self.read().names.candidates(&frame);
                let suggestions = rank_suggestions(&frame, &candidates);
                TreeError::UnknownFrame { frame, suggestions }
            }
            TreeError::Timeout { waited_ns, last } => TreeError::Timeout {
                waited_ns,
                last: Box::new(self.suggest(*last)),
            },
            other => other,
        }
    }

    /// [`FrameTree::lookup`] as a bare pose (rotation and translation in metres) with the
    /// time it was evaluated at: the cheapest form of a lookup.
    ///
    /// # Errors
    ///
    /// As [`FrameTree::lookup`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, LookupTime};
    /// use frame_audit::{FrameId, Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let at = |s| Stamp::from_secs_f64(s);
    /// for (t, x) in [(1.0, 0.0), (2.0, 2.0)] {
    ///     tree.set_transform(
    ///         &Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(at(t)?).build()?,
    ///     )?;
    /// }
    /// let (odom, base) = (FrameId::new("odom")?, FrameId::new("base_link")?);
    /// let (pose, stamp) = tree.lookup_pose(odom, base, LookupTime::Latest)?;
    /// assert_eq!((pose.translation_m, stamp), ([2.0, 0.0, 0.0], at(2.0)?));
    /// assert!(tree.lookup_pose(odom, FrameId::new("map")?, LookupTime::Latest).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lookup_pose(
        &self,
        target: FrameId,
        source: FrameId,
        at: LookupTime,
    ) -> Result<(Pose, Stamp), TreeError> {
        if let Some(observed) = self.observed() {
            return observed.lookup_pose(self, target, source, at);
        }
        let found = {
            let inner = self.read();
            inner
                .resolve_id(target)
                .and_then(|t| Ok((t, inner.resolve_id(source)?)))
                .and_then(|(t, s)| inner.evaluate(t, s, at))
        };
        match found {
            Ok((pose, stamp, _)) => Ok((pose, stamp)),
            Err(e) => Err(self.suggest(e)),
        }
    }

    /// The same answer as [`FrameTree::lookup`], with every hop: the edge, its unit and
    /// authority, the samples interpolated between, the factor and the stamps.
    ///
    /// # Errors
    ///
    /// As [`FrameTree::lookup`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, HopSamples};
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let at = |s| Stamp::from_secs_f64(s);
    /// for (t, x) in [(1.0, 0.0), (2.0, 2.0)] {
    ///     tree.set_transform(
    ///         &Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(at(t)?).build()?,
    ///     )?;
    /// }
    /// let trace = tree.lookup_traced("odom", "base_link", at(1.5)?)?;
    /// assert_eq!(trace.transform.apply_point([0.0; 3]), [1.0, 0.0, 0.0]);
    /// assert_eq!(trace.hops.len(), 1);
    /// assert!(matches!(trace.hops[0].samples, HopSamples::Between { .. }));
    /// assert!(tree.lookup_traced("odom", "base_link", at(0.5)?).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lookup_traced(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<LookupTrace, TreeError> {
        let at = at.into();
        if let Some(observed) = self.observed() {
            return observed.lookup_traced(self, target, source, at);
        }
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        self.lookup_traced_names(target, source, at)
            .map_err(|e| self.suggest(e))
    }

    fn lookup_traced_names(
        &self,
        target: FrameName<'_>,
        source: FrameName<'_>,
        at: LookupTime,
    ) -> Result<LookupTrace, TreeError> {
        self.traced_names(target, source, at)
            .map(|(_, trace)| trace)
    }

    /// The traced walk behind every observed lookup: the pose and its trace from one read
    /// of the tree, so what an observer hears is exactly what the caller gets.
    pub(super) fn traced_names(
        &self,
        target: FrameName<'_>,
        source: FrameName<'_>,
        at: LookupTime,
    ) -> Result<(Pose, LookupTrace), TreeError> {
        let inner = self.read();
        let (t, s) = (inner.resolve(target)?, inner.resolve(source)?);
        inner.traced(t, s, at)
    }

    /// Time travel, as tf2's advanced `lookupTransform`: `fixed_from_source` at
    /// `source_time`, then `target_from_fixed` at `target_time`. Use it to compare where
    /// something seen at one time is at another, through a frame that does not move
    /// (`odom`, `map`). The answer is stamped with the target side's time.
    ///
    /// # Errors
    ///
    /// As [`FrameTree::lookup`], for either side.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let at = |s| Stamp::from_secs_f64(s);
    /// for (t, x) in [(1.0, 0.0), (2.0, 2.0)] {
    ///     tree.set_transform(
    ///         &Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(at(t)?).build()?,
    ///     )?;
    /// }
    /// // Where the base was at 1 s, seen from the base at 2 s: two metres behind.
    /// let then_from_now = tree.lookup_at_times("base_link", at(2.0)?, "base_link", at(1.0)?, "odom")?;
    /// assert_eq!(then_from_now.apply_point([0.0; 3]), [-2.0, 0.0, 0.0]);
    /// assert!(tree.lookup_at_times("base_link", at(2.0)?, "base_link", at(1.0)?, "map").is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lookup_at_times(
        &self,
        target: impl FrameRef,
        target_time: impl Into<LookupTime>,
        source: impl FrameRef,
        source_time: impl Into<LookupTime>,
        fixed: impl FrameRef,
    ) -> Result<Transform, TreeError> {
        let (target_time, source_time) = (target_time.into(), source_time.into());
        if let Some(observed) = self.observed() {
            return observed
                .lookup_at_times(self, (target, target_time), (source, source_time), fixed)
                .map(|trace| trace.transform);
        }
        let (target, source, fixed) = (
            target.frame_name()?,
            source.frame_name()?,
            fixed.frame_name()?,
        );
        self.lookup_at_times_names(target, target_time, source, source_time, fixed)
            .map_err(|e| self.suggest(e))
    }

    fn lookup_at_times_names(
        &self,
        target: FrameName<'_>,
        target_time: LookupTime,
        source: FrameName<'_>,
        source_time: LookupTime,
        fixed: FrameName<'_>,
    ) -> Result<Transform, TreeError> {
        let inner = self.read();
        let (t, s, f) = (
            inner.resolve(target)?,
            inner.resolve(source)?,
            inner.resolve(fixed)?,
        );
        let (fixed_from_source, _, source_static) = inner.evaluate(f, s, source_time)?;
        let (target_from_fixed, stamp, target_static) = inner.evaluate(t, f, target_time)?;
        let (target, source) = (inner.nodes[t as usize].frame, inner.nodes[s as usize].frame);
        drop(inner);
        Ok(result_transform(
            target,
            source,
            stamp,
            &target_from_fixed.compose(&fixed_from_source),
            source_static && target_static,
        ))
    }

    /// [`FrameTree::lookup_at_times`] with every hop: the source side's hops (to the fixed
    /// frame, at `source_time`), then the target side's (at `target_time`). The trace's
    /// stamp is the target side's.
    ///
    /// # Errors
    ///
    /// As [`FrameTree::lookup`], for either side.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let at = |s| Stamp::from_secs_f64(s);
    /// for (t, x) in [(1.0, 0.0), (2.0, 1.0)] {
    ///     tree.set_transform(
    ///         &Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(at(t)?).build()?,
    ///     )?;
    /// }
    /// // Where the base was at 1 s, seen from the base at 2 s: one metre behind.
    /// let trace = tree.lookup_at_times_traced("base_link", at(2.0)?, "base_link", at(1.0)?, "odom")?;
    /// assert_eq!(trace.transform.apply_point([0.0; 3]), [-1.0, 0.0, 0.0]);
    /// assert_eq!(trace.hops.len(), 2); // up to odom at 1 s, down from odom at 2 s
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lookup_at_times_traced(
        &self,
        target: impl FrameRef,
        target_time: impl Into<LookupTime>,
        source: impl FrameRef,
        source_time: impl Into<LookupTime>,
        fixed: impl FrameRef,
    ) -> Result<LookupTrace, TreeError> {
        let (target_time, source_time) = (target_time.into(), source_time.into());
        if let Some(observed) = self.observed() {
            return observed.lookup_at_times(
                self,
                (target, target_time),
                (source, source_time),
                fixed,
            );
        }
        let (target, source, fixed) = (
            target.frame_name()?,
            source.frame_name()?,
            fixed.frame_name()?,
        );
        self.at_times_traced_names(target, target_time, source, source_time, fixed)
            .map_err(|e| self.suggest(e))
    }

    /// Both sides of a time-travel lookup, traced under one read of the tree.
    pub(super) fn at_times_traced_names(
        &self,
        target: FrameName<'_>,
        target_time: LookupTime,
        source: FrameName<'_>,
        source_time: LookupTime,
        fixed: FrameName<'_>,
    ) -> Result<LookupTrace, TreeError> {
        let inner = self.read();
        let (t, s, f) = (
            inner.resolve(target)?,
            inner.resolve(source)?,
            inner.resolve(fixed)?,
        );
        let (fixed_from_source, source_side) = inner.traced(f, s, source_time)?;
        let (target_from_fixed, target_side) = inner.traced(t, f, target_time)?;
        let (target, source) = (inner.nodes[t as usize].frame, inner.nodes[s as usize].frame);
        drop(inner);
        Ok(LookupTrace {
            transform: result_transform(
                target,
                source,
                target_side.stamp,
                &target_from_fixed.compose(&fixed_from_source),
                source_side.transform.is_static() && target_side.transform.is_static(),
            ),
            stamp: target_side.stamp,
            hops: source_side
                .hops
                .into_iter()
                .chain(target_side.hops)
                .collect(),
        })
    }

    /// Whether [`FrameTree::lookup`] would succeed now.
    pub fn can_transform(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> bool {
        let at = at.into();
        if let Some(observed) = self.observed() {
            return observed.can_transform(self, target, source, at);
        }
        let (Ok(target), Ok(source)) = (target.frame_name(), source.frame_name()) else {
            return false;
        };
        let inner = self.read();
        let (Ok(t), Ok(s)) = (inner.resolve(target), inner.resolve(source)) else {
            return false;
        };
        inner.evaluate(t, s, at).is_ok()
    }

    /// [`FrameTree::lookup`], waiting up to `timeout` for data another thread is about to
    /// insert (as tf2_ros's `lookupTransform` with a timeout). Errors that more data cannot
    /// fix (extrapolation into the past, say) return at once. Each retry is an ordinary
    /// lookup (suggestions are ranked once, at the end). A lookup waiting on a frame or a
    /// path that does not exist yet is woken only by structural changes (a new edge, a
    /// reparent), so it costs a publisher of samples into existing edges one atomic load
    /// per insert.
    ///
    /// # Errors
    ///
    /// [`TreeError::Timeout`] with how long it waited and the last attempt's error; an
    /// error more data cannot fix at once, as [`FrameTree::lookup`].
    ///
    /// # Examples
    ///
    /// ```
    /// use std::time::Duration;
    /// use frame_audit::tree::{FrameTree, TreeError};
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let stamp = Stamp::from_secs_f64(1.0)?;
    /// std::thread::scope(|scope| {
    ///     scope.spawn(|| {
    ///         std::thread::sleep(Duration::from_millis(20));
    ///         let t = Transform::builder("odom", "base_link").stamp(stamp).build().unwrap();
    ///         tree.set_transform(&t).unwrap();
    ///     });
    ///     // Waits for the publisher's sample.
    ///     assert!(tree.lookup_wait("odom", "base_link", stamp, Duration::from_secs(10)).is_ok());
    /// });
    /// // A frame no one publishes: the wait runs out.
    /// let missing = tree.lookup_wait("odom", "camera", stamp, Duration::from_millis(10));
    /// assert!(matches!(missing, Err(TreeError::Timeout { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lookup_wait(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
        timeout: Duration,
    ) -> Result<Transform, TreeError> {
        let at = at.into();
        if let Some(observed) = self.observed() {
            return observed.lookup_wait(self, target, source, at, timeout);
        }
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        let result = self
            .waiters
            .wait(timeout, || self.lookup_names(target, source, at));
        result.map_err(|e| self.suggest(e))
    }

    /// tf2's latest common time between two frames (see [`LookupTime::Latest`]); zero
    /// when every edge on the path is static.
    ///
    /// # Errors
    ///
    /// [`TreeError::Frame`] for a refused name, [`TreeError::UnknownFrame`] (with close
    /// names), [`TreeError::NoPath`] (frames in different trees), [`TreeError::NoData`]
    /// (an edge on the path holds no sample yet).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let at = |s| Stamp::from_secs_f64(s);
    /// for (t, x) in [(1.0, 0.0), (2.0, 2.0)] {
    ///     tree.set_transform(
    ///         &Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(at(t)?).build()?,
    ///     )?;
    /// }
    /// tree.set_static_transform(&Transform::builder("base_link", "camera").build()?)?;
    /// assert_eq!(tree.latest_common_time("odom", "camera")?, at(2.0)?);
    /// assert_eq!(tree.latest_common_time("base_link", "camera")?, Stamp::from_nanos(0));
    /// assert!(tree.latest_common_time("odom", "map").is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn latest_common_time(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
    ) -> Result<Stamp, TreeError> {
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        let found = {
            let inner = self.read();
            inner
                .resolve(target)
                .and_then(|t| Ok((t, inner.resolve(source)?)))
                .and_then(|(t, s)| {
                    if t == s {
                        let (_, stamp, _) = inner.evaluate(t, s, LookupTime::Latest)?;
                        return Ok(stamp);
                    }
                    Ok(inner.common_time(t, s)?.stamp())
                })
        };
        found.map_err(|e| self.suggest(e))
    }

    /// The frames a lookup passes through, from `source` to `target`.
    ///
    /// # Errors
    ///
    /// [`TreeError::Frame`] for a refused name, [`TreeError::UnknownFrame`] (with close
    /// names), [`TreeError::NoPath`] (frames in different trees).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::Transform;
    /// let tree = FrameTree::new();
    /// tree.set_static_transform(&Transform::builder("base_link", "arm").build()?)?;
    /// tree.set_static_transform(&Transform::builder("base_link", "camera").build()?)?;
    /// let names: Vec<&str> = tree.chain("camera", "arm")?.iter().map(|f| f.as_str()).collect();
    /// assert_eq!(names, ["arm", "base_link", "camera"]);
    /// assert!(tree.chain("camera", "gripper").is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn chain(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
    ) -> Result<Vec<FrameId>, TreeError> {
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        let found = {
            let inner = self.read();
            inner
                .resolve(target)
                .and_then(|t| Ok((t, inner.resolve(source)?)))
                .and_then(|(t, s)| inner.chain_between(t, s))
        };
        found.map_err(|e| self.suggest(e))
    }

    /// Every frame the tree knows, parents that never had an edge of their own included.
    pub fn frames(&self) -> Vec<FrameId> {
        self.read().nodes.iter().map(|n| n.frame).collect()
    }

    /// The parent of `frame`, `None` for a root.
    ///
    /// # Errors
    ///
    /// [`TreeError::Frame`] for a refused name; [`TreeError::UnknownFrame`] (with close
    /// names) for a frame the tree has never seen.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, TreeError};
    /// use frame_audit::Transform;
    /// let tree = FrameTree::new();
    /// tree.set_static_transform(&Transform::builder("base_link", "camera").build()?)?;
    /// assert_eq!(tree.parent_of("camera")?.map(|f| f.as_str()), Some("base_link"));
    /// assert_eq!(tree.parent_of("base_link")?, None);
    /// assert!(matches!(tree.parent_of("camra"), Err(TreeError::UnknownFrame { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn parent_of(&self, frame: impl FrameRef) -> Result<Option<FrameId>, TreeError> {
        let frame = frame.frame_name()?;
        let found = {
            let inner = self.read();
            inner.resolve(frame).map(|n| {
                inner.nodes[n as usize]
                    .edge
                    .as_ref()
                    .map(|e| inner.nodes[e.parent as usize].frame)
            })
        };
        found.map_err(|e| self.suggest(e))
    }
}
