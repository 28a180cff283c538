//! `frame-audit diagnose`: from known points that land in the wrong place to the edge and
//! the mistake that explain it (`frame_audit::diagnose`), with the tree file's provenance
//! (the rotation form each edge was written in, the product it was composed from).

use anyhow::Context as _;
use frame_audit::Stamp;
use frame_audit::diagnose::{
    self, AngleUnit, Composition, EdgeProvenance, KnownPoint, Options, Provenance, QuaternionOrder,
    Query, RotationForm,
};
use frame_audit::spec::{EdgeEntry, PoseEntry, Rotation, TreeFile};
use frame_audit::tree::{LookupTime, Pose};

use super::{parse_point, parse_time};
use crate::input::{InputArgs, ToleranceArgs};
use crate::output::{Outcome, Output, Status};
use crate::recording;

/// How many hypotheses the recording shows.
const RECORDED_HYPOTHESES: usize = 3;

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Points: give --point and --expect once per known point, in the same order (the k-th \
--expect belongs to the k-th --point). --observed is optional: give it for no point (the \
stored chain reproduces the failure) or for every point (the k-th --observed belongs to \
the k-th --point); any other count is refused.

Exit status: 0 when every point lands within the tolerance (no diagnosis), 1 when there \
is a diagnosis (explained or not), 2 on bad input.")]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
    /// The frame the expected points are in.
    #[arg(long)]
    target: String,
    /// The frame the points are given in.
    #[arg(long)]
    source: String,
    /// When the failing program evaluated the chain: `latest`, seconds or nanoseconds
    /// (`1500000000ns`).
    #[arg(long, value_name = "T", default_value = "latest", value_parser = parse_time)]
    at: LookupTime,
    /// A known point in the source frame, metres: `X,Y,Z`. Repeat for more points.
    #[arg(long = "point", value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true, required = true)]
    points: Vec<[f64; 3]>,
    /// Where the k-th point really is in the target frame, metres: `X,Y,Z`. One per
    /// --point.
    #[arg(long = "expect", value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true, required = true)]
    expects: Vec<[f64; 3]>,
    /// Where the failing program put the k-th point in the target frame, metres:
    /// `X,Y,Z`. None, or one per --point.
    #[arg(long = "observed", value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    observed: Vec<[f64; 3]>,
    /// A point within this distance of where it should be is right (metres).
    #[arg(long, value_name = "M", default_value_t = 0.02)]
    tolerance: f64,
    /// How many hypotheses to report (at least 1).
    #[arg(long, value_name = "N", default_value_t = 5)]
    top: usize,
    /// The checks that break ties between hypotheses judge each edge with these.
    #[command(flatten)]
    judged: ToleranceArgs,
}

impl Args {
    /// The known points, pairing the k-th --point with the k-th --expect and --observed.
    fn known_points(&self) -> anyhow::Result<Vec<KnownPoint>> {
        if self.top == 0 {
            anyhow::bail!("--top 0 would report nothing: give at least 1");
        }
        let n = self.points.len();
        if self.expects.len() != n {
            anyhow::bail!(
                "{n} --point but {} --expect: give one --expect per --point, in the same order",
                self.expects.len()
            );
        }
        if !self.observed.is_empty() && self.observed.len() != n {
            anyhow::bail!(
                "{n} --point but {} --observed: give --observed for no point or for every point, in the same order",
                self.observed.len()
            );
        }
        Ok(self
            .points
            .iter()
            .zip(&self.expects)
            .enumerate()
            .map(|(k, (&point, &expect))| {
                let known = KnownPoint::new(point, expect);
                match self.observed.get(k) {
                    Some(&observed) => known.observed(observed),
                    None => known,
                }
            })
            .collect())
    }

    pub fn run(self, out: &Output) -> Outcome {
        let points = self.known_points()?;
        let loaded = self.input.load()?;
        let checks = self.judged.tolerances()?;
        let recorder = recording::open_diagnosis(out, &loaded, &checks)?;
        let query = Query::new(self.target.as_str(), self.source.as_str(), self.at)?;
        let options = Options {
            tolerance_m: self.tolerance,
            max_hypotheses: self.top,
            checks,
            ..Options::default()
        };
        let diagnosis = diagnose::diagnose(
            &loaded.tree,
            &query,
            &points,
            &provenance(&loaded.file),
            &options,
        )
        .with_context(|| format!("{}: cannot diagnose", loaded.name))?;
        if out.json {
            println!("{}", serde_json::to_string(&diagnosis)?);
        } else {
            print!("{diagnosis}");
        }
        recording::diagnosis(&recorder, &loaded.tree, &diagnosis, RECORDED_HYPOTHESES)?;
        recording::finish(&recorder, out)?;
        Ok(if diagnosis.chain_is_correct() {
            Status::Clean
        } else {
            Status::Findings
        })
    }
}

/// What a tree file (or a URDF read as one) says about where each edge's numbers came
/// from, for the diagnosis:
/// - the rotation form, when every sample of the edge was written in the same one:
///   `quat_xyzw` / `quat_wxyz` give the quaternion order; `matrix` gives a matrix;
///   `rpy` / `rpy_deg` give the numbers as written with their unit, but only for an edge
///   with one value (the numbers of a moving edge change from sample to sample); an
///   `axis_angle`, a moving roll-pitch-yaw edge or mixed forms give none;
/// - `composed_from`, its two factors in the edge's unit (left out when a factor cannot
///   be built; `check` reports that).
fn provenance(file: &TreeFile) -> Provenance {
    let mut provenance = Provenance::new();
    for edge in &file.edges {
        let entry = EdgeProvenance {
            rotation: rotation_form(edge),
            composed_from: composition(edge),
        };
        if entry == EdgeProvenance::default() {
            continue;
        }
        // A frame name the tree accepted is not empty; a refused one has no edge to
        // diagnose.
        let _ = provenance.insert(edge.parent.as_str(), edge.child.as_str(), entry);
    }
    provenance
}

fn rotation_form(edge: &EdgeEntry) -> Option<RotationForm> {
    let mut forms = edge.samples.iter().map(|s| match s.pose.rotation {
        Rotation::QuatXyzw(_) => Some(RotationForm::Quaternion {
            order: QuaternionOrder::Xyzw,
        }),
        Rotation::QuatWxyz(_) => Some(RotationForm::Quaternion {
            order: QuaternionOrder::Wxyz,
        }),
        Rotation::Rpy(values) => Some(RotationForm::Rpy {
            values,
            unit: AngleUnit::Rad,
        }),
        Rotation::RpyDeg(values) => Some(RotationForm::Rpy {
            values,
            unit: AngleUnit::Deg,
        }),
        Rotation::Matrix3(_) | Rotation::Matrix4(_) => Some(RotationForm::Matrix),
        Rotation::AxisAngle { .. } => None,
    });
    let first = forms.next()??;
    if edge.samples.len() > 1 && matches!(first, RotationForm::Rpy { .. }) {
        return None;
    }
    forms.all(|f| f.as_ref() == Some(&first)).then_some(first)
}

fn composition(edge: &EdgeEntry) -> Option<Composition> {
    let [first, second] = edge.composed_from.as_ref()?;
    let pose = |entry: &PoseEntry| -> Option<Pose> {
        let t = entry
            .transform(
                &edge.parent,
                &edge.child,
                edge.unit,
                Stamp::ZERO,
                edge.is_static,
                None,
            )
            .ok()?;
        let m = t.translation_m();
        Some(Pose {
            rotation_xyzw: t.quat_xyzw().ok()?,
            translation_m: [m.x, m.y, m.z],
        })
    };
    Some(Composition {
        first: pose(first)?,
        second: pose(second)?,
    })
}
