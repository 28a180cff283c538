//! A perturbation test kept in an evidence record, run again from the path it read (its
//! exact edge values) with the same request and seed, and compared bit for bit.

use crate::evidence::EvidenceRecord;
use crate::perturb::{PerturbError, Perturbation};
use crate::record::Recorder;

/// What replaying a record's perturbation test gave.
#[derive(Debug, Clone)]
pub struct PerturbationReplay {
    /// The seed the record's test drew from (and the replay did again).
    pub seed: u64,
    /// Its samples.
    pub samples: usize,
    /// The replay's result, or why it could not run (a record edited by hand).
    pub outcome: Result<Perturbation, PerturbError>,
    /// Whether the replay gave the record's numbers bit for bit, the Monte Carlo points
    /// (drawn again from the seed) included.
    pub same_bits: bool,
}

/// Replays `record`'s perturbation test, if it holds one, and records the replay's
/// result through `recorder` (so the new recording and its evidence hold it too).
pub(crate) fn replay_perturbation(
    record: &EvidenceRecord,
    recorder: &Recorder,
) -> Option<PerturbationReplay> {
    let original = record.perturbation.as_ref()?;
    let outcome = original.rerun();
    // The record keeps no Monte Carlo points (the seed reproduces them): compare the
    // numbers the record holds, through the record's own round trip.
    let same_bits = outcome.as_ref().is_ok_and(|again| {
        let mut again = again.clone();
        again.monte_carlo.points_m.clear();
        original.same_bits(&again)
    });
    if let Ok(again) = &outcome {
        recorder.perturbation(again);
    }
    Some(PerturbationReplay {
        seed: original.request.draws.seed,
        samples: original.request.draws.samples,
        outcome,
        same_bits,
    })
}
