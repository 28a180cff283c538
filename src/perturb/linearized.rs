//! The covariance the closed form predicts: `sum over edges of J_t Σ_t J_tᵀ + J_theta
//! Σ_theta J_thetaᵀ`, exact for a chain linear in its perturbations, and the yardstick the
//! Monte Carlo run is checked against on small noise.

use serde::{Deserialize, Serialize};

use super::mat3::{self, Mat3};
use super::noise::NoiseModel;
use super::sensitivity::Sensitivity;

/// The linearised (first-order) covariance of the landed point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Linearized {
    /// The covariance (target frame, m²), row-major.
    pub covariance_m2: [[f64; 3]; 3],
    /// Each edge's own term (path order), for its share of the variance.
    pub per_edge_covariance_m2: Vec<[[f64; 3]; 3]>,
}

impl Linearized {
    /// Propagates `noise` through `sensitivity`'s Jacobians.
    pub fn of(sensitivity: &Sensitivity, noise: &NoiseModel) -> Linearized {
        let per_edge_covariance_m2: Vec<Mat3> = sensitivity
            .edges
            .iter()
            .map(|edge| {
                let sigma = noise.sigma_of(edge.parent, edge.child);
                mat3::add(
                    &mat3::scale(
                        &mat3::outer_self(&edge.d_point_d_translation),
                        sigma.translation_m * sigma.translation_m,
                    ),
                    &mat3::scale(
                        &mat3::outer_self(&edge.d_point_d_rotation),
                        sigma.rotation_rad * sigma.rotation_rad,
                    ),
                )
            })
            .collect();
        let covariance_m2 = per_edge_covariance_m2
            .iter()
            .fold(mat3::ZERO, |sum, c| mat3::add(&sum, c));
        Linearized {
            covariance_m2,
            per_edge_covariance_m2,
        }
    }
}
