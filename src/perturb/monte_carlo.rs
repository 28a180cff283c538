//! The Monte Carlo run: every edge perturbed at once by draws from its noise, the chain
//! walked exactly (no linearisation), `samples` times from one seed.
//!
//! Draw order, which a replay depends on: for each sample, for each edge in path order,
//! the three components of `dt` and then the three of `dtheta`, each a standard normal
//! scaled by the edge's sigma (drawn even when the sigma is zero, so an edge's sigma does
//! not shift the others' draws).

use serde::{Deserialize, Serialize};

use super::chain::PathChain;
use super::mat3::{self, Mat3};
use super::noise::NoiseModel;
use super::rng::Normals;
use crate::frame::FrameId;

/// The 95 % quantile of the chi-square distribution with 3 degrees of freedom: the
/// ellipsoid `xᵀ Σ⁻¹ x <= 7.8147` holds 95 % of a 3-D normal.
pub const CHI_SQUARE_3_DOF_95: f64 = 7.814_727_903_251_178;

/// How many draws, from which seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Draws {
    /// Samples (the CLI's default is 10,000).
    pub samples: usize,
    /// The seed of the generator (xoshiro256** seeded through SplitMix64).
    pub seed: u64,
}

/// One edge's share of the variance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VarianceShare {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// The variance (trace of the covariance) of the point when only this edge is
    /// perturbed, by the same draws, over the sum of those of every edge: 0 to 1, summing
    /// to 1 (all 0 when nothing moves).
    pub share: f64,
}

/// What the run found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarlo {
    /// Samples drawn.
    pub samples: usize,
    /// The seed.
    pub seed: u64,
    /// The noise model drawn from.
    pub noise: NoiseModel,
    /// The mean landed point (target frame, m).
    pub mean_m: [f64; 3],
    /// The sample covariance (m², row-major, `n - 1` in the denominator).
    pub covariance_m2: [[f64; 3]; 3],
    /// The 95 % ellipsoid's half-axes, longest first (m): `sqrt(7.8147 λ)` for each
    /// eigenvalue `λ` of the covariance.
    pub ellipsoid_95_half_axes_m: [f64; 3],
    /// The half-axes' directions: column `i` is the unit axis of half-axis `i` in the
    /// target frame (a proper rotation, row-major).
    pub ellipsoid_axes: [[f64; 3]; 3],
    /// Each edge's share of the variance, in path order.
    pub variance_share: Vec<VarianceShare>,
    /// Every perturbed landed point (target frame, m), in draw order; not part of the
    /// record (the seed reproduces it).
    #[serde(skip)]
    pub points_m: Vec<[f64; 3]>,
}

pub(crate) fn run(chain: &PathChain, noise: &NoiseModel, draws: Draws) -> MonteCarlo {
    let n_edges = chain.edges.len();
    let sigmas: Vec<_> = chain
        .edges
        .iter()
        .map(|e| noise.sigma_of(e.parent, e.child))
        .collect();
    let landed = chain.landed_m();
    let mut normals = Normals::seeded(draws.seed);
    let mut points_m = Vec::with_capacity(draws.samples);
    // Per edge, the sums of the displacement and of its square when only that edge moves.
    let mut alone_sum = vec![[0.0f64; 3]; n_edges];
    let mut alone_square = vec![0.0f64; n_edges];
    for _ in 0..draws.samples {
        let mut q = chain.point_m;
        for (k, (edge, sigma)) in chain.edges.iter().zip(&sigmas).enumerate() {
            let dt = [(); 3].map(|()| normals.normal() * sigma.translation_m);
            let dtheta = [(); 3].map(|()| normals.normal() * sigma.rotation_rad);
            let exp_dtheta = mat3::exp(dtheta);
            q = edge.apply_with(q, dt, &exp_dtheta);
            let alone = chain.landed_from(k, edge.apply_with(chain.points_m[k], dt, &exp_dtheta));
            let d = [
                alone[0] - landed[0],
                alone[1] - landed[1],
                alone[2] - landed[2],
            ];
            for (sum, d) in alone_sum[k].iter_mut().zip(d) {
                *sum += d;
            }
            alone_square[k] += d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        }
        points_m.push(q);
    }
    let n = draws.samples as f64;
    let denominator = (n - 1.0).max(1.0);
    let alone_variance: Vec<f64> = alone_sum
        .iter()
        .zip(&alone_square)
        .map(|(sum, square)| {
            let mean_square = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]) / n;
            ((square - mean_square) / denominator).max(0.0)
        })
        .collect();
    let total: f64 = alone_variance.iter().sum();
    let variance_share = chain
        .edges
        .iter()
        .zip(&alone_variance)
        .map(|(edge, variance)| VarianceShare {
            parent: edge.parent,
            child: edge.child,
            share: if total > 0.0 { variance / total } else { 0.0 },
        })
        .collect();
    let (mean_m, covariance_m2) = mean_and_covariance(&points_m, landed);
    let (half_axes, ellipsoid_axes) = ellipsoid_95(&covariance_m2);
    MonteCarlo {
        samples: draws.samples,
        seed: draws.seed,
        noise: noise.clone(),
        mean_m,
        covariance_m2,
        ellipsoid_95_half_axes_m: half_axes,
        ellipsoid_axes,
        variance_share,
        points_m,
    }
}

/// Two passes, about `origin` (the nominal point), so a point far from the target's
/// origin with a small spread keeps its digits.
fn mean_and_covariance(points_m: &[[f64; 3]], origin: [f64; 3]) -> ([f64; 3], Mat3) {
    let n = points_m.len() as f64;
    let mut offset = [0.0; 3];
    for p in points_m {
        for ((sum, x), o) in offset.iter_mut().zip(p).zip(origin) {
            *sum += x - o;
        }
    }
    let offset = offset.map(|x| x / n);
    let mean_m = [0, 1, 2].map(|axis| origin[axis] + offset[axis]);
    let mut covariance = mat3::ZERO;
    for p in points_m {
        let d = [0, 1, 2].map(|axis| (p[axis] - origin[axis]) - offset[axis]);
        for (i, row) in covariance.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell += d[i] * d[j];
            }
        }
    }
    let denominator = (n - 1.0).max(1.0);
    (mean_m, mat3::scale(&covariance, 1.0 / denominator))
}

/// The 95 % ellipsoid of a covariance: half-axes (longest first) and their directions.
pub(crate) fn ellipsoid_95(covariance_m2: &Mat3) -> ([f64; 3], Mat3) {
    let (values, axes) = mat3::symmetric_eigen(covariance_m2);
    (
        values.map(|v| (CHI_SQUARE_3_DOF_95 * v.max(0.0)).sqrt()),
        axes,
    )
}
