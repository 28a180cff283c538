//! Diagnosis: from one wrong point to the edge and the mistake that explain it.
//!
//! The checks in [`crate::check`] say that something is wrong; a debugger also wants to
//! know *what*. Give [`diagnose`] a chain (a [`FrameTree`], a target and a source frame,
//! a time), one or more physical points known in the source frame with where they really
//! are in the target frame, and optionally where the failing program put them. It tries
//! every mistake of the [catalogue](Mistake) on every edge of the path, one edge at a
//! time, recomputes the chain with the mistake undone, and ranks the hypotheses by how
//! well they explain the points.
//!
//! ```
//! use frame_audit::diagnose::{self, KnownPoint, Mistake, Options, Provenance, Query};
//! use frame_audit::tree::FrameTree;
//! use frame_audit::{Direction, Stamp, Transform};
//!
//! // The camera mount was stored the wrong way round (it holds camera_from_base).
//! let mount = || {
//!     Transform::builder("base_link", "camera_link")
//!         .rpy(0.0, 0.3, 0.1)
//!         .translation_m([0.12, 0.0, 0.31])
//! };
//! let base_from_camera = mount().build()?;
//! let tree = FrameTree::new();
//! tree.set_static_transform(&mount().direction(Direction::ChildFromParent).build()?)?;
//!
//! // A marker 1.5 m ahead of the camera, whose true position on the base is surveyed.
//! let marker_in_camera = [1.5, 0.2, -0.1];
//! let point = KnownPoint::new(marker_in_camera, base_from_camera.apply_point(marker_in_camera));
//! let query = Query::new("base_link", "camera_link", Stamp::ZERO)?;
//! let diagnosis = diagnose::diagnose(&tree, &query, &[point], &Provenance::new(), &Options::default())?;
//!
//! let best = diagnosis.best().expect("explained");
//! assert_eq!((best.parent.as_str(), best.child.as_str()), ("base_link", "camera_link"));
//! assert_eq!(best.mistake, Mistake::InvertedEdge);
//! println!("{diagnosis}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Two readings of a wrong point
//! - **The stored chain holds the mistake** (a typo in a URDF, a mount stored inverted):
//!   the stored chain reproduces the failure, so the observed point can be left out (it
//!   defaults to where the stored chain puts the point). A hypothesis fits when *undoing*
//!   the mistake moves the point onto its expected position.
//! - **The stored chain is right and the program misused it** (it read a stale sample, it
//!   read the quaternion in the wrong order): give the observed point
//!   ([`KnownPoint::observed`]). A hypothesis fits when *making* the mistake moves the
//!   point onto the observed position.
//!
//! Every hypothesis is scored in both readings and keeps the better; its
//! [`Parameters::stored_chain`] says which. The residual after combines both halves (see
//! [`Hypothesis::residual_after_m`]), so a reading that only explains one of the two
//! points never looks good.
//!
//! # What the answer means
//! - A chain whose points land within [`Options::tolerance_m`] gets **no diagnosis at
//!   all**: no hypothesis, [`Diagnosis::chain_is_correct`].
//! - `explained: true` when the best hypothesis brings every point within the tolerance.
//!   Its confidence is the margin to the next one: two hypotheses that fit equally well
//!   (a mistake that one point cannot tell from another) both show, with confidence 0,
//!   each naming the others by rank ([`Hypothesis::tied_with`], "tie with #2"). Among
//!   them, one on an edge whose own checks fail ([`Hypothesis::edge_findings`]: a 450 m
//!   mount, an optical frame without its rotation) ranks first, then the catalogue's
//!   order decides.
//! - `explained: false` when nothing fits: then the closest hypotheses are listed for
//!   reference, and none of them should be believed.
//! - When no single hypothesis fits, pairs of mistakes on two edges are tried; a pair
//!   that fits is reported as one hypothesis whose `parameters.together_with` names the
//!   second edge and mistake.
//!
//! # Foot-guns
//! - **One point cannot see everything.** A rotation mistake on an edge moves nothing if
//!   the point sits on the edge's rotation axis or at the edge's origin; a
//!   `left_handed_flip` about z of an edge whose translation lies along z is an
//!   `inverted_edge` of the same edge if its rotation is the identity. Such ties come out
//!   with confidence 0; add a second point, off the axis, to split them.
//! - **A mistake that moves nothing is no mistake.** `rotation_transposed` and
//!   `translation_in_child_frame` on an edge with zero rotation leave every point where it
//!   was, so the chain reads as correct.
//! - **The stale-sample search looks at every sample.** With a single noisy point, a
//!   moving edge can pass close to the point at some stamp by chance; the confidence
//!   shows how close the next explanation is.
//! - **A query past an edge's data** takes the edge at its newest sample. With observed
//!   points, "the program used the newest sample" is a reading of its own
//!   (`stale_timestamp`, `stored_chain: correct`, `extrapolated: true`), scored by how
//!   exactly the newest sample reproduces the observed points and by how far the expected
//!   points lie beyond the edge's motion (its value at the query time is in no buffer, so
//!   a miss of the size of the motion is accounted for; a larger one is not).
//! - **Provenance the tree cannot store.** `degrees_as_radians` needs the roll-pitch-yaw
//!   numbers as written, `wrong_multiplication_order` the two factors: give them in
//!   [`EdgeProvenance`], or those hypotheses are not tried.

mod chain;
pub mod correction;
mod edge_checks;
mod error;
mod mistake;
mod provenance;
mod result;
mod score;

pub use error::DiagnoseError;
pub use mistake::{Axis, EdgeSide, Mistake};
pub use provenance::{
    AngleUnit, Composition, EdgeProvenance, Provenance, QuaternionOrder, RotationForm,
};
pub use result::{Companion, Diagnosis, Hypothesis, Parameters, PointUsed, StoredChain};

use crate::check::Tolerances;
use crate::frame::{FrameError, FrameId, FrameRef, Stamp};
use crate::tree::{FrameTree, LookupTime};
use chain::{Chain, Clamp};

/// A physical point known in the source frame, where it really is in the target frame,
/// and (optionally) where the failing program put it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownPoint {
    /// The point in the source frame (metres).
    pub source_m: [f64; 3],
    /// Where it really is in the target frame (metres), e.g. measured.
    pub expected_m: [f64; 3],
    /// Where the failing program put it in the target frame. `None`: where the stored
    /// chain puts it (the stored chain reproduces the failure).
    pub observed_m: Option<[f64; 3]>,
}

impl KnownPoint {
    /// A point whose failure the stored chain reproduces.
    pub fn new(source_m: [f64; 3], expected_m: [f64; 3]) -> KnownPoint {
        KnownPoint {
            source_m,
            expected_m,
            observed_m: None,
        }
    }

    /// The same point with where the failing program put it.
    pub fn observed(mut self, observed_m: [f64; 3]) -> KnownPoint {
        self.observed_m = Some(observed_m);
        self
    }
}

/// Which chain to diagnose: `target_from_source` at a time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Query {
    /// The frame the expected points are in.
    pub target: FrameId,
    /// The frame the known points are given in.
    pub source: FrameId,
    /// When the failing program evaluated the chain.
    pub at: LookupTime,
}

impl Query {
    /// `target_from_source` at `at`.
    ///
    /// # Errors
    ///
    /// [`FrameError::EmptyName`] or [`FrameError::Whitespace`] when a frame name is
    /// refused.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::diagnose::Query;
    /// use frame_audit::tree::LookupTime;
    /// let query = Query::new("base_link", "camera_link", LookupTime::Latest)?;
    /// assert_eq!(query.target.as_str(), "base_link");
    /// assert!(Query::new("", "camera_link", LookupTime::Latest).is_err());
    /// # Ok::<(), frame_audit::FrameError>(())
    /// ```
    pub fn new(
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<Query, FrameError> {
        Ok(Query {
            target: target.to_frame_id()?,
            source: source.to_frame_id()?,
            at: at.into(),
        })
    }
}

/// How the points are judged.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// A point within this distance of where it should be is right (metres; default
    /// 0.02, for points measured to a few millimetres).
    pub tolerance_m: f64,
    /// How many hypotheses to report (default 5).
    pub max_hypotheses: usize,
    /// Whether to try pairs of mistakes when no single one fits (default true).
    pub search_pairs: bool,
    /// The tolerances of the checks run on each edge of the chain (default
    /// [`Tolerances::default`]): hypotheses that fit equally well are ranked by whether
    /// their edge's own checks fail (see [`Hypothesis::edge_findings`]).
    pub checks: Tolerances,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tolerance_m: 0.02,
            max_hypotheses: 5,
            search_pairs: true,
            checks: Tolerances::default(),
        }
    }
}

fn check_finite(index: usize, field: &'static str, values: [f64; 3]) -> Result<(), DiagnoseError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(DiagnoseError::NonFinitePoint {
            index,
            field,
            values,
        })
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Names the edge and the mistake that best explain where `points` landed, ranked with
/// the alternatives (see the [module docs](self)).
///
/// `provenance` holds what the tree does not store about each edge (the form its rotation
/// was given in, the product it was composed from); pass [`Provenance::new`] when there
/// is none.
///
/// # Errors
/// No point, a non-finite point, a tolerance that is not a positive number, an unknown
/// frame or no path between the frames ([`DiagnoseError::Tree`], naming them), or an
/// empty edge on the path.
///
/// # Examples
/// ```
/// use frame_audit::diagnose::{self, KnownPoint, Mistake, Options, Provenance, Query};
/// use frame_audit::tree::FrameTree;
/// use frame_audit::{LengthUnit, Stamp, Transform};
///
/// // The lidar mount was typed in millimetres and declared as metres.
/// let tree = FrameTree::new();
/// tree.set_static_transform(
///     &Transform::builder("base_link", "lidar").translation_m([250.0, 0.0, 400.0]).build()?,
/// )?;
/// let point = KnownPoint::new([2.0, 1.0, 0.0], [2.25, 1.0, 0.4]);
/// let query = Query::new("base_link", "lidar", Stamp::ZERO)?;
/// let found = diagnose::diagnose(&tree, &query, &[point], &Provenance::new(), &Options::default())?;
/// assert!(found.explained);
/// assert_eq!(found.hypotheses[0].mistake, Mistake::TranslationMmAsM);
/// assert!(found.hypotheses[0].residual_after_m < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn diagnose(
    tree: &FrameTree,
    query: &Query,
    points: &[KnownPoint],
    provenance: &Provenance,
    options: &Options,
) -> Result<Diagnosis, DiagnoseError> {
    if points.is_empty() {
        return Err(DiagnoseError::NoPoints);
    }
    if !(options.tolerance_m.is_finite() && options.tolerance_m > 0.0) {
        return Err(DiagnoseError::BadTolerance {
            tolerance_m: options.tolerance_m,
        });
    }
    for (i, p) in points.iter().enumerate() {
        check_finite(i, "source", p.source_m)?;
        check_finite(i, "expected", p.expected_m)?;
        if let Some(observed) = p.observed_m {
            check_finite(i, "observed", observed)?;
        }
    }
    let stamp = match query.at {
        LookupTime::At(stamp) => stamp,
        LookupTime::Latest => tree.latest_common_time(query.target, query.source)?,
    };
    let chain = Chain::read(tree, query.target, query.source, stamp)?;
    let stored: Vec<[f64; 3]> = points
        .iter()
        .map(|p| {
            chain
                .edges
                .iter()
                .fold(p.source_m, |x, e| e.hop(&e.value).apply_point(x))
        })
        .collect();
    let used: Vec<PointUsed> = points
        .iter()
        .zip(&stored)
        .map(|(p, &stored_m)| PointUsed {
            source_m: p.source_m,
            expected_m: p.expected_m,
            observed_m: p.observed_m.unwrap_or(stored_m),
            stored_m,
        })
        .collect();
    let residual_before_m = (used
        .iter()
        .map(|p| distance(p.observed_m, p.expected_m).powi(2))
        .sum::<f64>()
        / used.len() as f64)
        .sqrt();
    let past_data = chain
        .edges
        .iter()
        .filter_map(|e| match e.clamp {
            Some(Clamp::PastNewest(ns)) => Some((e.parent, e.child, Stamp::from_nanos(ns))),
            _ => None,
        })
        .collect();
    let mut path = vec![query.source];
    path.extend(chain.edges.iter().map(|e| match e.direction {
        crate::tree::HopDirection::Up => e.parent,
        crate::tree::HopDirection::Down => e.child,
    }));
    let stored_origins_m = (0..=chain.edges.len())
        .map(|start| {
            chain.edges[start..]
                .iter()
                .fold([0.0; 3], |x, e| e.hop(&e.value).apply_point(x))
        })
        .collect();
    let mut diagnosis = Diagnosis {
        explained: false,
        hypotheses: Vec::new(),
        target: query.target,
        source: query.source,
        query: stamp,
        points: used,
        residual_before_m,
        tolerance_m: options.tolerance_m,
        past_data,
        path,
        stored_origins_m,
        chain_correct: false,
    };
    // A chain that puts every point where it should be is not diagnosed at all.
    let every_point_lands = diagnosis
        .points
        .iter()
        .all(|p| distance(p.observed_m, p.expected_m) <= options.tolerance_m);
    if every_point_lands {
        diagnosis.chain_correct = true;
        return Ok(diagnosis);
    }
    let sources: Vec<[f64; 3]> = points.iter().map(|p| p.source_m).collect();
    let scorer = score::Scorer::new(tree, &chain, provenance, points)
        .with_edge_checks(edge_checks::failing_checks(&chain, &options.checks));
    let ranking = score::rank(
        &scorer,
        options.tolerance_m,
        options.max_hypotheses,
        options.search_pairs,
        residual_before_m,
        &sources,
        &stored,
    );
    diagnosis.explained = ranking.explained;
    diagnosis.hypotheses = ranking.hypotheses;
    Ok(diagnosis)
}
