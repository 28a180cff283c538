//! A perturbation test in a recording: [`Recorder::perturbation`] sends the result to the
//! writer thread, which draws it (`record::layout::perturb`) and keeps it whole in the
//! evidence (`frame_audit/evidence/perturbation`), so `inspect` and `replay` read it back.

use super::model::Record;
use super::recorder::Recorder;
use crate::perturb::Perturbation;

impl Recorder {
    /// Logs a perturbation test: the Monte Carlo cloud around the point, its 95 %
    /// ellipsoid and the dominant edge in the target frame, the report as text, and the
    /// whole result (seed, noise model, the path as read) in the evidence record. Open the
    /// recorder with [`super::RecordingLayout::Perturbation`] for the view that shows them;
    /// record the perturbed lookup itself as any other (`recorder.lookup`) to draw its
    /// chain.
    pub fn perturbation(&self, perturbation: &Perturbation) {
        if let Some(inner) = &self.inner {
            Recorder::push(inner, Record::Perturbation(Box::new(perturbation.clone())));
        }
    }
}
