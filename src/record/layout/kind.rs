//! Which layout a recording opens on.

/// The layout the recorder's blueprint lays a recording out in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum RecordingLayout {
    /// Lookups: the chain in 3D, the residual or the edge checks per hop, the findings and
    /// the latest lookup's hops (every recording but a diagnosis's).
    #[default]
    Lookups,
    /// A diagnosis ([`crate::record::log_diagnosis`]): its scene (the known points, the
    /// chain with the named edge), the findings, the report and the diagnosed lookup's
    /// hops. The recorder then sends the same layout `log_diagnosis` sends, so whichever
    /// the viewer applies, the first screen is the diagnosis.
    Diagnosis,
}
