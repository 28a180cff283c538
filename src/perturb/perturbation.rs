//! One whole perturbation test of a point, as a command runs it and the evidence record
//! keeps it: what was asked (the point, the noise model, the draws, the latency) and what
//! came out, from one read of the chain.

use serde::{Deserialize, Serialize};

use super::chain::PathChain;
use super::error::PerturbError;
use super::latency::{self, Latency};
use super::linearized::Linearized;
use super::monte_carlo::{self, Draws, MonteCarlo};
use super::noise::NoiseModel;
use super::recorded::{self, RecordedHop};
use super::sensitivity::Sensitivity;
use crate::frame::{FrameId, Stamp};
use crate::tree::{FrameTree, LookupTime};

/// What a perturbation test asks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerturbRequest {
    /// The frame the point lands in.
    pub target: FrameId,
    /// The frame the point is given in.
    pub source: FrameId,
    /// The point, in the source frame (m).
    pub point_m: [f64; 3],
    /// The query time (ns); `None` for the latest common time.
    pub at_ns: Option<i64>,
    /// The noise of every edge.
    pub noise: NoiseModel,
    /// How many draws, from which seed.
    pub draws: Draws,
    /// The latency to test (ms), if any.
    pub latency_ms: Option<f64>,
}

impl PerturbRequest {
    /// The query time as a lookup takes it.
    pub fn lookup_time(&self) -> LookupTime {
        match self.at_ns {
            Some(ns) => LookupTime::At(Stamp::from_nanos(ns)),
            None => LookupTime::Latest,
        }
    }
}

/// What a perturbation test found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Perturbation {
    /// What was asked.
    pub request: PerturbRequest,
    /// The closed-form derivatives, ranked.
    pub sensitivity: Sensitivity,
    /// The covariance they predict under the noise model.
    pub linearized: Linearized,
    /// The Monte Carlo run.
    pub monte_carlo: MonteCarlo,
    /// The latency, when one was asked.
    pub latency: Option<Latency>,
    /// The path's hops as read (exact values and their samples), for a replay.
    pub path: Vec<RecordedHop>,
}

impl Perturbation {
    /// Runs `request` on `tree`: the sensitivity, the linearised covariance, the Monte
    /// Carlo run and the latency, all on one read of the chain (and, for the latency, one
    /// lookup of the same path at `t - L`).
    ///
    /// # Errors
    ///
    /// As [`super::sensitivity`], [`super::monte_carlo`] and [`super::latency`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, LookupTime};
    /// use frame_audit::{Stamp, Transform};
    /// let tree = FrameTree::new();
    /// for (t, x) in [(1.0, 0.0), (2.0, 1.0)] {
    ///     tree.set_transform(&Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(Stamp::from_secs_f64(t)?).build()?)?;
    /// }
    /// tree.set_static_transform(&Transform::builder("base_link", "camera").translation_m([0.2, 0.0, 0.5]).build()?)?;
    /// use frame_audit::FrameId;
    /// use frame_audit::perturb::{Draws, EdgeSigma, NoiseModel, PerturbRequest, Perturbation};
    /// let request = PerturbRequest {
    ///     target: FrameId::new("odom")?,
    ///     source: FrameId::new("camera")?,
    ///     point_m: [1.0, 0.0, 0.0],
    ///     at_ns: Some(1_500_000_000),
    ///     noise: NoiseModel::new(EdgeSigma::from_mm_deg(1.0, 0.1))?,
    ///     draws: Draws { samples: 1000, seed: 3 },
    ///     latency_ms: Some(30.0),
    /// };
    /// let result = Perturbation::run(&tree, &request)?;
    /// assert!((result.latency.as_ref().unwrap().moved_m - 0.03).abs() < 1e-9);
    /// // Again from the path it read, as a replay does: the same bits.
    /// assert!(result.same_bits(&result.rerun()?));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn run(tree: &FrameTree, request: &PerturbRequest) -> Result<Perturbation, PerturbError> {
        check_request(request)?;
        let mut chain = PathChain::read(
            tree,
            request.target,
            request.source,
            request.point_m,
            request.lookup_time(),
        )?;
        if let Some(latency_ms) = request.latency_ms {
            latency::read_late(tree, &mut chain, latency_ms)?;
        }
        Perturbation::compute(request, &chain)
    }

    /// Runs the same request again from the edges this run read ([`Perturbation::path`]),
    /// exactly as recorded, as a replay of the evidence record does: the same seed gives
    /// the same draws, so a build that computes as this one did gives the same bits.
    ///
    /// # Errors
    ///
    /// As [`Perturbation::run`] for a request or path that is not valid (a record edited
    /// by hand).
    ///
    /// # Examples
    ///
    /// See [`Perturbation::run`]: `result.rerun()?` gives `result`'s bits again.
    ///
    /// ```
    /// # use frame_audit::perturb::Perturbation;
    /// fn reproduces(p: &Perturbation) -> bool {
    ///     p.rerun().is_ok_and(|again| p.same_bits(&again))
    /// }
    /// ```
    pub fn rerun(&self) -> Result<Perturbation, PerturbError> {
        check_request(&self.request)?;
        if self.path.is_empty() {
            return Err(PerturbError::NoEdges {
                frame: self.request.source,
            });
        }
        let mut chain = PathChain::from_edges(
            self.sensitivity.target,
            self.sensitivity.source,
            self.sensitivity.at_ns,
            self.request.point_m,
            recorded::edges_now(&self.path),
        );
        chain.recorded = self.path.clone();
        Perturbation::compute(&self.request, &chain)
    }

    fn compute(request: &PerturbRequest, chain: &PathChain) -> Result<Perturbation, PerturbError> {
        let sensitivity = Sensitivity::of(chain);
        let linearized = Linearized::of(&sensitivity, &request.noise);
        let monte_carlo = monte_carlo::run(chain, &request.noise, request.draws);
        let latency = request
            .latency_ms
            .map(|latency_ms| latency::compute(chain, latency_ms))
            .transpose()?;
        Ok(Perturbation {
            request: request.clone(),
            sensitivity,
            linearized,
            monte_carlo,
            latency,
            path: chain.recorded.clone(),
        })
    }

    /// Whether `other` holds the same numbers, bit for bit (every f64 by its bits, so
    /// `-0.0` and `0.0` differ), the Monte Carlo points included.
    pub fn same_bits(&self, other: &Perturbation) -> bool {
        // serde_json writes every f64 as its shortest round-trip decimal (and -0.0 as
        // such), so equal text is equal bits.
        let text = |p: &Perturbation| serde_json::to_string(p).ok();
        let bits = |p: &Perturbation| {
            p.monte_carlo
                .points_m
                .iter()
                .flat_map(|q| q.map(f64::to_bits))
                .collect::<Vec<u64>>()
        };
        text(self).is_some() && text(self) == text(other) && bits(self) == bits(other)
    }
}

fn check_request(request: &PerturbRequest) -> Result<(), PerturbError> {
    request.noise.validate()?;
    check_draws(request.draws)?;
    if let Some(latency_ms) = request.latency_ms {
        latency::latency_ns(latency_ms)?;
    }
    if request.point_m.iter().any(|x| !x.is_finite()) {
        return Err(PerturbError::NonFinitePoint {
            point_m: request.point_m,
        });
    }
    Ok(())
}

pub(crate) fn check_draws(draws: Draws) -> Result<(), PerturbError> {
    if draws.samples < 2 {
        return Err(PerturbError::TooFewSamples {
            samples: draws.samples,
        });
    }
    Ok(())
}
