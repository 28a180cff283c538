//! The noise a Monte Carlo run draws: one sigma pair for every edge, overridden per edge
//! (a tree file's `uncertainty`). Each edge's `dt` and `dtheta` are independent, zero-mean
//! and isotropic: `dt ~ N(0, sigma_t² I)`, `dtheta ~ N(0, sigma_theta² I)`.

use serde::{Deserialize, Serialize};

use super::error::{PerturbError, SigmaKind, SigmaScope};
use crate::frame::FrameId;

/// One edge's standard deviations, per axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeSigma {
    /// Of each component of `dt` (m).
    pub translation_m: f64,
    /// Of each component of `dtheta` (rad).
    pub rotation_rad: f64,
}

impl EdgeSigma {
    /// From the units a person gives (the CLI's `--sigma-mm`, `--sigma-deg`, a tree file's
    /// `uncertainty`).
    pub fn from_mm_deg(translation_mm: f64, rotation_deg: f64) -> EdgeSigma {
        EdgeSigma {
            translation_m: translation_mm / 1000.0,
            rotation_rad: rotation_deg.to_radians(),
        }
    }

    fn checked(self, scope: SigmaScope) -> Result<EdgeSigma, PerturbError> {
        for (kind, value) in [
            (SigmaKind::TranslationM, self.translation_m),
            (SigmaKind::RotationRad, self.rotation_rad),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(PerturbError::BadSigma { scope, kind, value });
            }
        }
        Ok(self)
    }
}

/// An edge's own sigmas.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeNoise {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// Its sigmas.
    pub sigma: EdgeSigma,
}

/// The sigmas of every edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseModel {
    /// For an edge without its own.
    pub default: EdgeSigma,
    /// Edges with their own (a tree file's `uncertainty`).
    pub per_edge: Vec<EdgeNoise>,
}

impl NoiseModel {
    /// Every edge with `default`.
    ///
    /// # Errors
    ///
    /// [`PerturbError::BadSigma`] for a negative or non-finite sigma.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::perturb::{EdgeSigma, NoiseModel};
    /// let noise = NoiseModel::new(EdgeSigma::from_mm_deg(1.0, 0.1))?;
    /// assert_eq!(noise.default.translation_m, 0.001);
    /// assert!(NoiseModel::new(EdgeSigma::from_mm_deg(-1.0, 0.1)).is_err());
    /// # Ok::<(), frame_audit::perturb::PerturbError>(())
    /// ```
    pub fn new(default: EdgeSigma) -> Result<NoiseModel, PerturbError> {
        Ok(NoiseModel {
            default: default.checked(SigmaScope(None))?,
            per_edge: Vec::new(),
        })
    }

    /// The edge `parent -> child` with its own sigmas (a later call for the same edge
    /// replaces an earlier one).
    ///
    /// # Errors
    ///
    /// [`PerturbError::BadSigma`], naming the edge, for a negative or non-finite sigma.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::FrameId;
    /// use frame_audit::perturb::{EdgeSigma, NoiseModel};
    /// let (base, camera) = (FrameId::new("base_link")?, FrameId::new("camera")?);
    /// let noise = NoiseModel::new(EdgeSigma::from_mm_deg(1.0, 0.1))?
    ///     .with_edge(base, camera, EdgeSigma::from_mm_deg(5.0, 0.5))?;
    /// assert_eq!(noise.sigma_of(base, camera).translation_m, 0.005);
    /// let bad = NoiseModel::new(EdgeSigma::from_mm_deg(1.0, 0.1))?.with_edge(base, camera, EdgeSigma::from_mm_deg(f64::NAN, 0.1));
    /// assert!(bad.unwrap_err().to_string().contains("edge base_link -> camera"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_edge(
        mut self,
        parent: FrameId,
        child: FrameId,
        sigma: EdgeSigma,
    ) -> Result<NoiseModel, PerturbError> {
        let sigma = sigma.checked(SigmaScope(Some((parent, child))))?;
        self.per_edge
            .retain(|e| !(e.parent == parent && e.child == child));
        self.per_edge.push(EdgeNoise {
            parent,
            child,
            sigma,
        });
        Ok(self)
    }

    /// The sigmas of the edge `parent -> child`.
    pub fn sigma_of(&self, parent: FrameId, child: FrameId) -> EdgeSigma {
        self.per_edge
            .iter()
            .find(|e| e.parent == parent && e.child == child)
            .map_or(self.default, |e| e.sigma)
    }

    /// Checks a model that did not come through [`NoiseModel::new`] (one read back from an
    /// evidence record).
    pub(crate) fn validate(&self) -> Result<(), PerturbError> {
        self.default.checked(SigmaScope(None))?;
        for edge in &self.per_edge {
            edge.sigma
                .checked(SigmaScope(Some((edge.parent, edge.child))))?;
        }
        Ok(())
    }
}
