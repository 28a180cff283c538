//! Which layout a recording opens on.

/// The layout the recorder's blueprint lays a recording out in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum RecordingLayout {
    /// Lookups: the chain in 3D, the residual or the edge checks per hop, the findings and
    /// the latest lookup's hops (every recording but a diagnosis's).
    #[default]
    Lookups,
    /// A diagnosis: its scene (the known points, the chain with the named edge), the
    /// findings, the report and the diagnosed lookup's hops. Log the diagnosis itself
    /// with [`crate::record::log_diagnosis_rows`], which sends no blueprint of its own:
    /// two blueprints would race for the first screen.
    Diagnosis,
    /// A perturbation test: the lookups' layout with the Monte Carlo cloud, its 95 %
    /// ellipsoid and the dominant edge in the 3D view, and the perturbation's report first
    /// among the texts. Log the test with [`crate::record::Recorder::perturbation`].
    Perturbation,
}
