//! What a check says: a [`Finding`] with its [`CheckKind`], [`Severity`] and [`Hint`].
//!
//! Below the observation spine (which carries findings to observers) and below the checks
//! that make them; public at `check::Finding` and its siblings.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::frame::{LengthUnit, Stamp};
use crate::transform::{EdgeLabel, Transform};

/// How bad a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Correct, but worth knowing (a chain that mixes declared units).
    Info,
    /// Probably wrong; look at it.
    Warn,
    /// Wrong: the transform cannot be what it claims to be.
    Error,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Info => "info",
            Severity::Warn => "warn",
            Severity::Error => "error",
        })
    }
}

/// Which check produced a finding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum CheckKind {
    /// A value is NaN or infinite.
    Finite,
    /// The quaternion a transform was built from was far from unit length.
    QuaternionNorm,
    /// `det(R)` is not +1 (a reflection, or a scale).
    Determinant,
    /// `|R^T R - I|` is not zero (a scale or a shear).
    Orthonormality,
    /// `T * rigid_inverse(T)` is not the identity.
    InverseRoundTrip,
    /// Distances between probe points change under the transform.
    DistancePreservation,
    /// A translation fits another unit far better than the declared one.
    UnitPlausibility,
    /// A chain composes edges declared in different units (info only).
    MixedUnits,
    /// Something expected to be the identity is not.
    Identity,
    /// A transform differs from its nominal value.
    Nominal,
    /// An edge is older than the query time allows.
    StampAge,
    /// An edge is stamped after the query time.
    StampFuture,
    /// The edges of one chain were stamped too far apart.
    StampSkew,
    /// Stamps that come from different clocks (decades apart).
    ClockDomain,
    /// A known point lands away from where it is known to be.
    KnownPoint,
    /// The stamp ages along a chain move a known point more than its tolerance.
    LatencyBudget,
    /// An optical frame does not relate to its body frame by the REP 103 rotation.
    OpticalConvention,
    /// Three implementations of the same chain disagree.
    Agreement,
}

impl CheckKind {
    /// The snake_case name used in recordings and JSON.
    pub fn name(self) -> &'static str {
        match self {
            CheckKind::Finite => "finite",
            CheckKind::QuaternionNorm => "quaternion_norm",
            CheckKind::Determinant => "determinant",
            CheckKind::Orthonormality => "orthonormality",
            CheckKind::InverseRoundTrip => "inverse_round_trip",
            CheckKind::DistancePreservation => "distance_preservation",
            CheckKind::UnitPlausibility => "unit_plausibility",
            CheckKind::MixedUnits => "mixed_units",
            CheckKind::Identity => "identity",
            CheckKind::Nominal => "nominal",
            CheckKind::StampAge => "stamp_age",
            CheckKind::StampFuture => "stamp_future",
            CheckKind::StampSkew => "stamp_skew",
            CheckKind::ClockDomain => "clock_domain",
            CheckKind::KnownPoint => "known_point",
            CheckKind::LatencyBudget => "latency_budget",
            CheckKind::OpticalConvention => "optical_convention",
            CheckKind::Agreement => "agreement",
        }
    }
}

impl fmt::Display for CheckKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A typed hint that goes with a finding, for tools that act on it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub enum Hint {
    /// The units the translation would be plausible in, best first.
    CandidateUnits(Vec<LengthUnit>),
}

/// One result of one check: what was measured, against which threshold, on which edge.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// The check that produced it.
    pub check: CheckKind,
    /// How bad it is.
    pub severity: Severity,
    /// The edge (or, for a chain-level check, the whole chain end to end) it concerns.
    pub subject: EdgeLabel,
    /// For a finding about one edge of a chain: the edge's index in the chain as given
    /// (composition order, `chain[0]` is the leftmost factor).
    pub hop: Option<usize>,
    /// The time the finding refers to (the edge's stamp, or the query time).
    pub stamp: Stamp,
    /// The measured value, in the unit the message states.
    pub measured: f64,
    /// The threshold it was compared with.
    pub threshold: f64,
    /// What happened and what to do, in words a person can act on.
    pub message: String,
    /// Extra typed information, when the check has any.
    pub hint: Option<Hint>,
}

impl Finding {
    pub(crate) fn new(
        check: CheckKind,
        severity: Severity,
        subject: &Transform,
        measured: f64,
        threshold: f64,
        message: String,
    ) -> Finding {
        Finding {
            check,
            severity,
            subject: subject.label(),
            hop: None,
            stamp: subject.stamp(),
            measured,
            threshold,
            message,
            hint: None,
        }
    }

    pub(crate) fn at_hop(mut self, hop: usize) -> Finding {
        self.hop = Some(hop);
        self
    }

    /// `true` for warnings and errors.
    pub fn is_problem(&self) -> bool {
        self.severity >= Severity::Warn
    }
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}] {} on {}", self.severity, self.check, self.subject)?;
        if let Some(hop) = self.hop {
            write!(f, " (hop {hop})")?;
        }
        write!(f, ": {}", self.message)
    }
}
