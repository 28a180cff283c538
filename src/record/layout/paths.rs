//! Entity paths: where each thing lives in a recording. The recorder's come first; a bag
//! recording ([`bag`]) and a diagnosis recording ([`diagnosis`]) use the same roots for
//! the same things (`scene`, `tree`, `frames`, `findings`) and add their own. The reader
//! ([`crate::inspect`]) recognises a recording by these same constants.

use rerun::EntityPath;
use rerun::external::re_log_types::EntityPathPart;

use crate::frame::FrameId;

/// The 3D view's origin: holds the world frame the view renders in, and z-up.
pub const SCENE: &str = "scene";
/// Each tree edge, as a `Transform3D` with named parent and child frames: `tree/<child>`.
pub const TREE: &str = "tree";
/// One labelled axes per frame: `frames/<frame>`.
pub const FRAMES: &str = "frames";
/// Each hop of each chain as a segment from frame origin to frame origin, coloured by its
/// residual: `lookup/chain/<target>_from_<source>/<into>_from_<from>`.
pub const CHAIN: &str = "lookup/chain";
/// Where each chain puts the probe point at its end: `lookup/probe/<chain>`.
pub const PROBE: &str = "lookup/probe";
/// Where the reference chain puts it: `lookup/reference_probe/<chain>`.
pub const REFERENCE_PROBE: &str = "lookup/reference_probe";
/// A line from the reference's probe to the chain's: `lookup/miss/<chain>`.
pub const MISS: &str = "lookup/miss";
/// The latest lookup's hops as a table with edge names, residual bars and findings
/// (markdown).
pub const SUMMARY: &str = "lookup/summary";
/// One row per hop, written when the hop first appears in its chain and when it changes.
pub const HOPS: &str = "lookup/hops";
/// One row per lookup.
pub const LOOKUPS: &str = "lookups";
/// Residual per hop against the reference, metres, one series per hop:
/// `checks/residual_m/<chain>/<into>_from_<from>`.
pub const RESIDUAL: &str = "checks/residual_m";
/// The per-edge check values are under `checks/edge/`, a plot per unit, one series per hop
/// of each chain (`checks/edge/<quantity>/<chain>`), named by the hop's edge.
///
/// The translation length per edge, metres (unit plausibility).
pub const EDGE_TRANSLATION: &str = "checks/edge/translation_m";
/// The age per dynamic edge at the lookup's time, seconds.
pub const EDGE_AGE: &str = "checks/edge/age_s";
/// The determinant per edge (no unit).
pub const EDGE_DETERMINANT: &str = "checks/edge/determinant";
/// `|R^T R - I|` per edge (no unit).
pub const EDGE_ORTHONORMALITY: &str = "checks/edge/orthonormality";
/// The findings' text log: a line when a finding first appears, changes or clears.
pub const FINDINGS: &str = "findings";
/// One row per finding per lookup, with parent, child, unit, stamp, order, measured and threshold.
pub const FINDING_TABLE: &str = "findings/table";
/// The recorder's own health: rows dropped rather than blocking.
pub const RECORDER: &str = "recorder/dropped_rows";
/// One row per observed call (every insert, lookup form, clear, composition and check):
/// `seq` (the call order, from 1), `call`, `parent`, `child`, `unit`, `stamp_ns`, `outcome` (`ok` or the error) and
/// `waited_ns` (for `lookup_wait`; -1 otherwise). For a lookup, `parent` is the target
/// frame and `child` the source.
pub const CALLS: &str = "calls";
/// Where the program sent something ([`crate::record::Recorder::log_target`]).
pub const PROGRAM_TARGET: &str = "program/target";
/// Where it ended up ([`crate::record::Recorder::log_observed`]).
pub const PROGRAM_OBSERVED: &str = "program/observed";
/// A line from the program's target to its observed point, when both are logged at one
/// stamp in one frame.
pub const PROGRAM_MISS: &str = "program/miss";
/// The program's own text lines ([`crate::record::Recorder::log_event`]), beside the
/// findings in the same log view.
pub const PROGRAM_EVENTS: &str = "findings/program";

/// The evidence record's header, once, static, first ([`crate::evidence::rows`], which
/// names the evidence entities: the recording-free core reads them too).
pub const EVIDENCE_RUN: &str = crate::evidence::rows::ENTITY_RUN;
/// Each exact edge sample a lookup used, once, as evidence JSON.
pub const EVIDENCE_SAMPLES: &str = crate::evidence::rows::ENTITY_SAMPLES;
/// Each distinct failure label, once, as evidence JSON.
pub const EVIDENCE_LABELS: &str = crate::evidence::rows::ENTITY_LABELS;
/// One evidence JSON row per audited lookup, naming its samples and labels by id.
pub const EVIDENCE_LOOKUPS: &str = crate::evidence::rows::ENTITY_LOOKUPS;
/// The root of every evidence entity: `frame_audit/evidence`.
pub const EVIDENCE: &str = parent(EVIDENCE_RUN);

/// The evidence of a perturbation test, whole, one row per test.
pub const EVIDENCE_PERTURBATION: &str = crate::evidence::rows::ENTITY_PERTURBATION;

/// A perturbation test's own entities (`frame-audit perturb`), each logged static in the
/// target frame.
pub mod perturb {
    /// Every Monte Carlo sample of the landed point.
    pub const CLOUD: &str = "perturb/cloud";
    /// The 95 % ellipsoid around the samples' mean.
    pub const ELLIPSOID: &str = "perturb/ellipsoid";
    /// Where the point lands, labelled.
    pub const POINT: &str = "perturb/point";
    /// The dominant edge, drawn over the chain from frame origin to frame origin.
    pub const DOMINANT: &str = "perturb/dominant_edge";
    /// The report: ranked sensitivities, the Monte Carlo summary, the latency (markdown).
    pub const REPORT: &str = "perturb/report";
    /// The root of them all.
    pub const ROOT: &str = "perturb";
}

/// A bag recording's own entities.
pub mod bag {
    /// A child frame's static edge: `tree/<child>/static` (its dynamic edges share
    /// `tree/<child>`).
    pub const STATIC_EDGE: &str = "static";
    /// Samples per second of each dynamic edge, per second of log time:
    /// `rate_hz/<parent> -> <child>`.
    pub const RATE: &str = "rate_hz";
    /// Mean stamp-to-log delay of each dynamic edge, per second of log time:
    /// `delay_s/<parent> -> <child>`.
    pub const DELAY: &str = "delay_s";
    /// Each edge as a line from its parent's origin to its child's, in the parent's frame,
    /// once per second of log time: `segments/<parent> -> <child>`.
    pub const SEGMENTS: &str = "segments";
    /// How long each sensor message waited for its transform, milliseconds, at its log
    /// time: `sensor_wait_ms/<topic> -> <target>` (messages that never become
    /// transformable have no point).
    pub const SENSOR_WAIT: &str = "sensor_wait_ms";
    /// One text line per sensor message that was late or never transformable, at its log
    /// time, with the reason: `sensor_failures/<topic> -> <target>`.
    pub const SENSOR_FAILURES: &str = "sensor_failures";
}

/// A diagnosis recording's own entities: all static (a diagnosis is one picture, not a
/// time series), under [`diagnosis::SCENE`] but for the findings line
/// ([`super::FINDINGS`]) and the report.
pub mod diagnosis {
    /// The 3D scene's root (z up, in the diagnosis's target frame).
    pub const SCENE: &str = "diagnosis";
    /// Where the known points really are.
    pub const EXPECTED: &str = "diagnosis/points/true";
    /// Where the failing program put them.
    pub const OBSERVED: &str = "diagnosis/points/observed";
    /// A line from each observed point to its true position.
    pub const MISS: &str = "diagnosis/points/miss";
    /// The path's frame origins as the stored chain places them, only the frames the best
    /// hypothesis moves: `<this>/path` (a line) and `<this>/frames` (points).
    pub const STORED_CHAIN: &str = "diagnosis/chain/stored";
    /// Every frame of the path as the stored chain places it, from the source to the
    /// target: `<this>/path` (a line) and `<this>/frames` (labelled points).
    pub const PATH: &str = "diagnosis/chain/all";
    /// The hop the best hypothesis names, red and labelled with the edge and the mistake.
    pub const NAMED_EDGE: &str = "diagnosis/chain/named_edge";
    /// The path's frame origins as the best hypothesis's chain places them.
    pub const CORRECTED_CHAIN: &str = "diagnosis/chain/corrected";
    /// `diagnosis/hypotheses/<rank>`: where each top hypothesis puts the points.
    pub const HYPOTHESES: &str = "diagnosis/hypotheses";
    /// The whole diagnosis as text.
    pub const REPORT: &str = "report";
}

/// `tree/<child>`: a child frame is always logged on the same entity.
pub fn tree_entity(child: FrameId) -> EntityPath {
    EntityPath::from(vec![TREE.into(), child.as_str().into()])
}

/// `frames/<frame>`.
pub fn frame_entity(frame: FrameId) -> EntityPath {
    EntityPath::from(vec![FRAMES.into(), frame.as_str().into()])
}

/// `prefix/name/..`, each name one path part whatever characters it holds.
pub(crate) fn under(prefix: &str, names: &[&str]) -> EntityPath {
    EntityPath::from(prefix).join(&EntityPath::new(
        names.iter().map(|n| EntityPathPart::from(*n)).collect(),
    ))
}

/// Whether `entity` (written without the leading slash) lies below `root`: `root/...`.
pub(crate) fn is_under(entity: &str, root: &str) -> bool {
    entity
        .strip_prefix(root)
        .is_some_and(|rest| rest.starts_with('/'))
}

/// `path` without its last part: `a/b` of `a/b/c`, empty without a `/`.
const fn parent(path: &'static str) -> &'static str {
    let bytes = path.as_bytes();
    let mut end = bytes.len();
    while end > 0 {
        end -= 1;
        if bytes[end] == b'/' {
            return path.split_at(end).0;
        }
    }
    ""
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_evidence_entities_share_one_root() {
        assert_eq!(EVIDENCE, "frame_audit/evidence");
        for entity in [
            EVIDENCE_RUN,
            EVIDENCE_SAMPLES,
            EVIDENCE_LABELS,
            EVIDENCE_LOOKUPS,
            EVIDENCE_PERTURBATION,
        ] {
            assert!(is_under(entity, EVIDENCE), "{entity}");
        }
    }

    #[test]
    fn the_diagnosis_points_and_chains_are_under_its_scene() {
        use diagnosis::*;
        for entity in [
            EXPECTED,
            OBSERVED,
            MISS,
            STORED_CHAIN,
            PATH,
            NAMED_EDGE,
            CORRECTED_CHAIN,
            HYPOTHESES,
        ] {
            assert!(is_under(entity, SCENE), "{entity}");
        }
    }

    #[test]
    fn under_a_root_means_below_it() {
        assert!(is_under("tree/camera", TREE));
        assert!(!is_under("tree", TREE));
        assert!(!is_under("treetop/camera", TREE));
        assert_eq!(parent("a/b/c"), "a/b");
        assert_eq!(parent("abc"), "");
    }
}
