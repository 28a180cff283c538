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
}

impl Perturbation {
    /// Runs `request` on `tree`: the sensitivity, the linearised covariance, the Monte
    /// Carlo run and the latency, all on one read of the chain.
    ///
    /// # Errors
    ///
    /// As [`super::sensitivity`], [`super::monte_carlo`] and [`super::latency`].
    pub fn run(tree: &FrameTree, request: &PerturbRequest) -> Result<Perturbation, PerturbError> {
        request.noise.validate()?;
        check_draws(request.draws)?;
        if let Some(latency_ms) = request.latency_ms {
            latency::latency_ns(latency_ms)?;
        }
        let chain = PathChain::read(
            tree,
            request.target,
            request.source,
            request.point_m,
            request.lookup_time(),
        )?;
        let sensitivity = Sensitivity::of(&chain);
        let linearized = Linearized::of(&sensitivity, &request.noise);
        let monte_carlo = monte_carlo::run(&chain, &request.noise, request.draws);
        let latency = request
            .latency_ms
            .map(|latency_ms| latency::run(tree, &chain, latency_ms))
            .transpose()?;
        Ok(Perturbation {
            request: request.clone(),
            sensitivity,
            linearized,
            monte_carlo,
            latency,
        })
    }
}

pub(crate) fn check_draws(draws: Draws) -> Result<(), PerturbError> {
    if draws.samples < 2 {
        return Err(PerturbError::TooFewSamples {
            samples: draws.samples,
        });
    }
    Ok(())
}
