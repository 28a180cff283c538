//! The tf2/SciPy case script: a self-contained Python 3 program holding the exact samples
//! of each exported lookup, which asks tf2's `BufferCore` and SciPy the same lookups and
//! prints one point and one direction from each beside frame-audit's recorded answer.
//!
//! The comparison itself is `tf2_case.py` beside this file, the same for every case; this
//! file writes the case above it as Python literals (`python_literal.rs`).

use std::fmt::Write as _;
use std::path::Path;

use crate::evidence::{EdgeEvidence, HopSource, QueryTime, SampleEvidence};
use crate::tree::HopDirection;

use super::python_literal::{float, floats, optional_string, string};
use super::{Case, ExportError, ExportedLookup};

/// How close the three answers must be, metres for the point, unit-vector components for
/// the direction.
pub const AGREEMENT_TOLERANCE: f64 = 1e-9;

const COMPARISON: &str = include_str!("tf2_case.py");

fn time(time: QueryTime) -> String {
    match time {
        QueryTime::Latest => "None".to_owned(),
        QueryTime::At(ns) => ns.to_string(),
    }
}

fn sample(s: &SampleEvidence) -> String {
    format!(
        "({}, {}, {})",
        s.stamp_ns,
        floats(&s.pose.quat_xyzw),
        floats(&s.pose.translation_m)
    )
}

fn edge(out: &mut String, e: &EdgeEvidence) {
    let (samples, factor) = match &e.source {
        HopSource::Static(s) | HopSource::Exact(s) => (vec![sample(s)], "None".to_owned()),
        HopSource::Between {
            earlier,
            later,
            factor,
        } => (vec![sample(earlier), sample(later)], float(*factor)),
    };
    let _ = writeln!(
        out,
        "            {{\"parent\": {}, \"child\": {}, \"up\": {}, \"static\": {}, \"unit\": {}, \
         \"authority\": {},\n             \"samples\": [{}], \"factor\": {}}},",
        string(&e.parent),
        string(&e.child),
        if e.direction == HopDirection::Up {
            "True"
        } else {
            "False"
        },
        if e.is_static { "True" } else { "False" },
        string(e.unit.symbol()),
        optional_string(e.authority.as_deref()),
        samples.join(", "),
        factor,
    );
}

fn lookup(out: &mut String, exported: &ExportedLookup) {
    let l = &exported.lookup;
    let q = &l.query;
    let Some(output) = &l.output else {
        return; // the case holds answered lookups only
    };
    let travel = match &q.time_travel {
        Some(t) => format!("({}, {})", time(t.source_time), string(&t.fixed)),
        None => "None".to_owned(),
    };
    let _ = writeln!(
        out,
        "    {{\n        \"number\": {}, \"seq\": {}, \"kind\": {},\n        \"target\": {}, \
         \"source\": {}, \"time_ns\": {}, \"time_travel\": {},\n        \"point\": {}, \
         \"direction\": {},\n        \"frame_audit\": {{\"point\": {}, \"direction\": {}}},\n        \
         \"edges\": [  # in the order applied, source side first",
        exported.number,
        l.seq,
        string(&q.kind),
        string(&q.target),
        string(&q.source),
        time(q.time),
        travel,
        floats(&output.probe_in_source_m),
        floats(&exported.direction_in_source),
        floats(&output.probe_in_target_m),
        floats(&exported.direction_in_target),
    );
    for e in &l.edges {
        edge(out, e);
    }
    out.push_str("        ],\n    },\n");
}

/// The script of `case`; `origin` names where the record came from in its docstring.
pub fn tf2_script(case: &Case, origin: &str) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "#!/usr/bin/python3
\"\"\"The case of {origin}, through ROS tf2 and SciPy.

Written by frame-audit {version} (`frame-audit export`). For each of the {n} lookups
below, it loads the exact edge samples frame-audit used (every f64 as recorded, bit for
bit) into a tf2 BufferCore and into SciPy Rotation compositions, asks the same lookup,
and prints one point and one direction vector from tf2, SciPy and frame-audit side by
side.

    /usr/bin/python3 THIS_FILE                # Debian: apt-get install python3-tf2 python3-scipy
    /usr/bin/python3 THIS_FILE --sample-bits  # every loaded number as its IEEE-754 bits

Exit status: 0 when the three agree to {tolerance:e} on every lookup, 1 when one does not
(the lookup and the numbers are printed), 2 when tf2 or SciPy is missing.
\"\"\"

# The case, as recorded.
TOLERANCE = {tolerance:e}
LOOKUPS = [
",
        origin = origin.replace('\\', "/").replace("\"\"\"", "'''"),
        version = env!("CARGO_PKG_VERSION"),
        n = case.lookups.len(),
        tolerance = AGREEMENT_TOLERANCE,
    );
    for exported in &case.lookups {
        lookup(&mut out, exported);
    }
    out.push_str("]\n\n# Records of the evidence that tf2 is not asked: (number, kind, why).\nNOT_EXPORTED = [\n");
    for n in &case.not_exported {
        let _ = writeln!(
            out,
            "    ({}, {}, {}),",
            n.number,
            string(&n.kind),
            string(&n.reason)
        );
    }
    out.push_str("]\n\n");
    out.push_str(COMPARISON);
    out
}

/// Writes [`tf2_script`] to `path`, executable on Unix.
///
/// # Errors
///
/// [`ExportError::Write`] naming the path when it cannot be written.
///
/// # Examples
///
/// ```
/// use frame_audit::check::Tolerances;
/// use frame_audit::evidence::{EvidenceRecord, LookupEvidence, QueryTime};
/// use frame_audit::export::{self, Case, ExportError};
/// use frame_audit::tree::{FrameTree, LookupTime};
/// use frame_audit::Transform;
///
/// let tree = FrameTree::new();
/// tree.set_static_transform(&Transform::builder("base_link", "lidar").translation_m([0.2, 0.0, 0.4]).build()?)?;
/// let trace = tree.lookup_traced("base_link", "lidar", LookupTime::Latest)?;
/// let mut record = EvidenceRecord::new(Tolerances::default(), [1.0, 0.0, 0.0]);
/// record.lookups.push(LookupEvidence::from_trace(&trace, QueryTime::Latest, [1.0, 0.0, 0.0], &[]));
/// let case = Case::of(&record)?;
///
/// let path = std::env::temp_dir().join("frame-audit-export-doc.py");
/// export::write_tf2_script(&case, "the lidar mount", &path)?;
/// assert!(std::fs::read_to_string(&path)?.starts_with("#!/usr/bin/python3"));
/// let nowhere = export::write_tf2_script(&case, "x", "/no/such/dir/case.py".as_ref());
/// assert!(matches!(nowhere, Err(ExportError::Write { .. })));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_tf2_script(case: &Case, origin: &str, path: &Path) -> Result<(), ExportError> {
    let error = |e: std::io::Error| ExportError::Write {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    std::fs::write(path, tf2_script(case, origin)).map_err(error)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).map_err(error)?;
    }
    Ok(())
}
