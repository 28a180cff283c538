//! The mistake zoo: every mistake of the catalogue injected into five robots (a mobile
//! base with a camera, an arm with a wrist camera, a multi-sensor rig, a deep chain of 12
//! edges, a wide tree), on every edge of the diagnosed path where it applies, each case
//! diagnosed from one known point, exact and measured to 3 mm.
//!
//! The injections are written here with the public builder and nalgebra, independently
//! of the diagnosis's own `correction` code, as a user's bug would produce them: a
//! quaternion array permuted before `quat_xyzw`, metre numbers given `LengthUnit::Meter`
//! that were millimetres, the numbers of `child_from_parent` handed over as
//! `parent_from_child`, and so on.
//!
//! Each case ends in one of four outcomes, printed per mistake (run with `--nocapture`):
//! - **hit**: the right edge and mistake (and axis) rank first and the point is explained;
//! - **tie**: the right answer is tied for first with another hypothesis that puts the
//!   point at exactly the same place (to 1e-6 m): one point provably cannot tell them
//!   apart, and the confidence says so (it is 0);
//! - **invisible**: the injected mistake moves the point by less than the tolerance
//!   (a unit mistake on a zero translation, a transpose of a zero rotation), so the chain
//!   is correct as far as this point can tell and there is nothing to diagnose;
//! - **miss**: anything else, listed with why.

use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;

use frame_audit::diagnose::{
    self, AngleUnit, Axis, Composition, Diagnosis, EdgeProvenance, KnownPoint, Mistake, Options,
    Provenance, QuaternionOrder, Query, RotationForm,
};
use frame_audit::tree::{FrameTree, Pose};
use frame_audit::{Direction, LengthUnit, Stamp, Transform, convention};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

const QUERY_S: f64 = 1.2345;
const SAMPLE_PERIOD_S: f64 = 0.01;
const SAMPLES: usize = 201;
const STALE_BY_S: f64 = 0.3;
const NOISE_M: f64 = 0.003;

/// A dynamic edge moves one of its roll-pitch-yaw angles and its translation at a
/// constant rate, so an edge whose data stops can be extrapolated exactly.
#[derive(Debug, Clone, Copy)]
struct Motion {
    angle: usize,
    rate_rad_s: f64,
    velocity_m_s: [f64; 3],
}

#[derive(Debug, Clone)]
struct EdgeDef {
    parent: String,
    child: String,
    rpy: [f64; 3],
    t: [f64; 3],
    motion: Option<Motion>,
}

impl EdgeDef {
    fn at(&self, time_s: f64) -> ([f64; 3], [f64; 3]) {
        let (mut rpy, mut t) = (self.rpy, self.t);
        if let Some(m) = self.motion {
            rpy[m.angle] += m.rate_rad_s * time_s;
            for (v, speed) in t.iter_mut().zip(m.velocity_m_s) {
                *v += speed * time_s;
            }
        }
        (rpy, t)
    }
}

#[derive(Debug, Clone)]
struct TreeDef {
    name: &'static str,
    edges: Vec<EdgeDef>,
    target: &'static str,
    source: &'static str,
    point: [f64; 3],
}

fn edge(parent: &str, child: &str, rpy: [f64; 3], t: [f64; 3]) -> EdgeDef {
    EdgeDef {
        parent: parent.into(),
        child: child.into(),
        rpy,
        t,
        motion: None,
    }
}

fn moving(mut e: EdgeDef, angle: usize, rate_rad_s: f64, velocity_m_s: [f64; 3]) -> EdgeDef {
    e.motion = Some(Motion {
        angle,
        rate_rad_s,
        velocity_m_s,
    });
    e
}

const OPTICAL_RPY: [f64; 3] = [-FRAC_PI_2, 0.0, -FRAC_PI_2];

fn mobile_base() -> TreeDef {
    TreeDef {
        name: "mobile base + camera",
        edges: vec![
            edge("map", "odom", [0.0, 0.0, 0.3], [2.0, 1.0, 0.0]),
            moving(
                edge("odom", "base_link", [0.0, 0.0, 0.1], [0.4, -0.2, 0.0]),
                2,
                0.2,
                [0.5, 0.1, 0.0],
            ),
            edge(
                "base_link",
                "camera_link",
                [0.0, 0.25, 0.05],
                [0.12075, 0.02, 0.31],
            ),
            edge("camera_link", "camera_optical_frame", OPTICAL_RPY, [0.0; 3]),
        ],
        target: "map",
        source: "camera_optical_frame",
        point: [0.2, -0.1, 1.5],
    }
}

fn arm() -> TreeDef {
    TreeDef {
        name: "arm + wrist camera",
        edges: vec![
            moving(
                edge(
                    "base_link",
                    "shoulder_link",
                    [0.0, 0.0, 0.4],
                    [0.0, 0.0, 0.33],
                ),
                2,
                0.5,
                [0.0; 3],
            ),
            moving(
                edge(
                    "shoulder_link",
                    "upper_arm_link",
                    [0.0, -0.6, 0.0],
                    [0.05, 0.0, 0.0],
                ),
                1,
                0.3,
                [0.0; 3],
            ),
            moving(
                edge(
                    "upper_arm_link",
                    "forearm_link",
                    [0.0, 1.1, 0.0],
                    [0.4, 0.0, 0.0],
                ),
                1,
                -0.4,
                [0.0; 3],
            ),
            moving(
                edge(
                    "forearm_link",
                    "wrist_link",
                    [0.3, 0.0, 0.0],
                    [0.35, 0.0, 0.02],
                ),
                0,
                0.8,
                [0.0; 3],
            ),
            edge(
                "wrist_link",
                "tool0",
                [0.0, FRAC_PI_2, 0.0],
                [0.0, 0.0, 0.08],
            ),
            edge("tool0", "wrist_camera", [0.0, 0.0, 0.2], [0.03, 0.05, 0.02]),
            edge(
                "wrist_camera",
                "wrist_camera_optical_frame",
                OPTICAL_RPY,
                [0.0; 3],
            ),
        ],
        target: "base_link",
        source: "wrist_camera_optical_frame",
        point: [0.05, 0.02, 0.4],
    }
}

fn rig() -> TreeDef {
    TreeDef {
        name: "multi-sensor rig",
        edges: vec![
            edge("base_link", "rig", [0.0, 0.0, 0.0], [0.2, 0.0, 1.1]),
            edge("rig", "lidar", [0.0, 0.0, 0.02], [0.0, 0.0, 0.15]),
            edge("rig", "imu", [0.0, 0.0, 0.0], [0.01, 0.0, -0.02]),
            moving(
                edge("rig", "camera_left", [0.0, 0.1, 0.3], [0.1, 0.25, -0.05]),
                2,
                0.1,
                [0.0; 3],
            ),
            edge(
                "camera_left",
                "camera_left_optical_frame",
                OPTICAL_RPY,
                [0.0; 3],
            ),
            edge("rig", "camera_right", [0.0, 0.1, -0.3], [0.1, -0.25, -0.05]),
        ],
        target: "lidar",
        source: "camera_left_optical_frame",
        point: [0.3, 0.1, 2.0],
    }
}

fn deep_chain() -> TreeDef {
    let edges = (0..12)
        .map(|k| {
            let f = k as f64;
            let e = edge(
                &format!("link_{k}"),
                &format!("link_{}", k + 1),
                [
                    0.1 * (f % 3.0) - 0.1,
                    0.15 - 0.05 * (f % 4.0),
                    0.2 + 0.13 * f,
                ],
                [0.1 + 0.01 * f, 0.02 * (f % 3.0) - 0.02, 0.05],
            );
            if k % 3 == 1 {
                moving(e, (k % 3) as usize, 0.15, [0.0, 0.0, 0.02])
            } else {
                e
            }
        })
        .collect();
    TreeDef {
        name: "deep chain (12 edges)",
        edges,
        target: "link_0",
        source: "link_12",
        point: [0.4, -0.2, 0.7],
    }
}

fn wide_tree() -> TreeDef {
    let mut edges = Vec::new();
    for i in 0..8 {
        let f = i as f64;
        let robot = format!("robot_{i}");
        edges.push(edge(
            "world",
            &robot,
            [0.0, 0.0, 0.7 * f],
            [3.0 * f, -1.5 + f, 0.0],
        ));
        edges.push(moving(
            edge(
                &robot,
                &format!("arm_{i}"),
                [0.0, 0.0, 0.1 * f],
                [0.2, 0.0, 0.5],
            ),
            2,
            0.4,
            [0.0; 3],
        ));
        edges.push(edge(
            &format!("arm_{i}"),
            &format!("gripper_{i}"),
            [0.0, 0.4, 0.0],
            [0.45, 0.0, 0.0],
        ));
        edges.push(edge(
            &robot,
            &format!("sensor_{i}"),
            [0.0, 0.2, 0.0],
            [0.3, 0.1, 0.8],
        ));
    }
    TreeDef {
        name: "wide tree (33 frames)",
        edges,
        target: "gripper_5",
        source: "sensor_2",
        point: [1.0, 0.5, 0.2],
    }
}

fn trees() -> Vec<TreeDef> {
    vec![mobile_base(), arm(), rig(), deep_chain(), wide_tree()]
}

/// One injected mistake.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Injection {
    Plain(Mistake),
    Flip(Axis),
    /// The program read the sample `STALE_BY_S` older than the query time.
    StaleSample,
    /// The edge's data stops `STALE_BY_S` before the query time.
    StalePastData,
}

impl Injection {
    fn mistake(self) -> Mistake {
        match self {
            Injection::Plain(m) => m,
            Injection::Flip(_) => Mistake::LeftHandedFlip,
            Injection::StaleSample | Injection::StalePastData => Mistake::StaleTimestamp,
        }
    }

    fn label(self) -> String {
        match self {
            Injection::Plain(m) => m.name().to_owned(),
            Injection::Flip(axis) => format!("left_handed_flip ({axis})"),
            Injection::StaleSample => "stale_timestamp (older sample)".to_owned(),
            Injection::StalePastData => "stale_timestamp (past the data)".to_owned(),
        }
    }
}

fn all_injections() -> Vec<Injection> {
    let mut out = Vec::new();
    for m in Mistake::ALL {
        match m {
            Mistake::LeftHandedFlip => out.extend(Axis::ALL.map(Injection::Flip)),
            Mistake::StaleTimestamp => {
                out.push(Injection::StaleSample);
                out.push(Injection::StalePastData);
            }
            _ => out.push(Injection::Plain(m)),
        }
    }
    out
}

fn rotation(rpy: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

fn optical_matrix() -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| convention::body_from_optical()[r][c])
}

fn quaternion_xyzw(rpy: [f64; 3]) -> [f64; 4] {
    let q = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    [q.i, q.j, q.k, q.w]
}

/// The factor `A` of the wrong-order injection: the edge is `A * B`, stored as `B * A`.
fn factor_a() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.05, 0.02, 0.1),
        UnitQuaternion::from_euler_angles(0.2, -0.1, 0.4),
    )
}

fn iso(rpy: [f64; 3], t: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(t)),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn pose_of(i: &Isometry3<f64>) -> Pose {
    let q = i.rotation;
    Pose {
        rotation_xyzw: [q.i, q.j, q.k, q.w],
        translation_m: i.translation.vector.into(),
    }
}

fn optical_side_is_parent(e: &EdgeDef) -> bool {
    convention::optical_stem(&e.parent).is_some() && convention::optical_stem(&e.child).is_none()
}

/// The edge's value as the buggy code stores it.
fn injected(e: &EdgeDef, rpy: [f64; 3], t: [f64; 3], injection: Option<Injection>) -> Transform {
    let b = Transform::builder(e.parent.as_str(), e.child.as_str());
    let r = *rotation(rpy).matrix();
    let tv = Vector3::from(t);
    let built = match injection.map(|i| (i, i.mistake())) {
        None | Some((Injection::StaleSample | Injection::StalePastData, _)) => {
            b.rpy(rpy[0], rpy[1], rpy[2]).translation_m(t)
        }
        Some((Injection::Flip(axis), _)) => {
            let mut f = Matrix3::identity();
            f[(axis.index(), axis.index())] = -1.0;
            b.matrix3_row_major(rows(&(f * r * f)))
                .translation_m((f * tv).into())
        }
        Some((_, m)) => match m {
            Mistake::InvertedEdge => b
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation_m(t)
                .direction(Direction::ChildFromParent),
            Mistake::RotationTransposed => {
                b.matrix3_row_major(rows(&r.transpose())).translation_m(t)
            }
            Mistake::TranslationMmAsM => b
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation(t.map(|v| v * 1000.0), LengthUnit::Meter),
            Mistake::TranslationCmAsM => b
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation(t.map(|v| v * 100.0), LengthUnit::Meter),
            Mistake::TranslationInchesAsM => b
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation(t.map(|v| v / 0.0254), LengthUnit::Meter),
            Mistake::TranslationMAsMm => b
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation(t, LengthUnit::Millimeter),
            Mistake::TranslationMAsCm => b
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation(t, LengthUnit::Centimeter),
            Mistake::TranslationMAsInches => b
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation(t, LengthUnit::Inch),
            Mistake::OpticalAsBody | Mistake::BodyAsOptical => {
                // optical_as_body: the optical rotation is missing; body_as_optical: it is
                // there twice. At the child end it multiplies from the right; at the
                // parent end from the left, turning the translation too.
                let o = optical_matrix();
                let fix = if m == Mistake::OpticalAsBody {
                    o.transpose()
                } else {
                    o
                };
                if optical_side_is_parent(e) {
                    let fix = fix.transpose();
                    b.matrix3_row_major(rows(&(fix * r)))
                        .translation_m((fix * tv).into())
                } else {
                    b.matrix3_row_major(rows(&(r * fix))).translation_m(t)
                }
            }
            Mistake::QuaternionWxyzAsXyzw => {
                let [x, y, z, w] = quaternion_xyzw(rpy);
                b.quat_xyzw([w, x, y, z]).translation_m(t)
            }
            Mistake::QuaternionXyzwAsWxyz => {
                let [x, y, z, w] = quaternion_xyzw(rpy);
                b.quat_wxyz([x, y, z, w]).translation_m(t)
            }
            Mistake::WrongMultiplicationOrder => {
                let a = factor_a();
                let second = a.inverse() * iso(rpy, t);
                let stored = second * a;
                b.isometry(&stored)
            }
            Mistake::TranslationInChildFrame => b
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation_m((r.transpose() * tv).into()),
            Mistake::DegreesAsRadians => {
                let typed = rpy.map(f64::to_degrees);
                b.rpy(typed[0], typed[1], typed[2]).translation_m(t)
            }
            other => panic!("no injection for {other}"),
        },
    };
    built.build().unwrap()
}

/// Builds the tree with `injection` on edge `target_edge`; for the past-data case that
/// edge's samples stop `STALE_BY_S` before the query time.
fn build_tree(
    def: &TreeDef,
    target_edge: Option<usize>,
    injection: Option<Injection>,
) -> FrameTree {
    let injections: Vec<(usize, Injection)> = target_edge.zip(injection).into_iter().collect();
    build_tree_with(def, &injections)
}

fn build_tree_with(def: &TreeDef, injections: &[(usize, Injection)]) -> FrameTree {
    let tree = FrameTree::new();
    for (i, e) in def.edges.iter().enumerate() {
        let inj = injections
            .iter()
            .find(|(k, _)| *k == i)
            .map(|(_, inj)| *inj);
        match e.motion {
            None => {
                let (rpy, t) = e.at(0.0);
                tree.set_static_transform(&injected(e, rpy, t, inj))
                    .unwrap();
            }
            Some(_) => {
                let stop_s = if inj == Some(Injection::StalePastData) {
                    QUERY_S - STALE_BY_S
                } else {
                    f64::INFINITY
                };
                for k in 0..SAMPLES {
                    let time_s = k as f64 * SAMPLE_PERIOD_S;
                    if time_s > stop_s + 1e-9 {
                        break;
                    }
                    let (rpy, t) = e.at(time_s);
                    let sample =
                        injected(e, rpy, t, inj).with_stamp(Stamp::from_secs_f64(time_s).unwrap());
                    tree.set_transform(&sample).unwrap();
                }
            }
        }
    }
    tree
}

/// What a tree file would say about each edge: static edges were written as roll-pitch-
/// yaw in radians; the injected edge says what its injection needs.
fn provenance(
    def: &TreeDef,
    target_edge: Option<usize>,
    injection: Option<Injection>,
) -> Provenance {
    let mut p = Provenance::new();
    for (i, e) in def.edges.iter().enumerate() {
        let mut edge_provenance = EdgeProvenance {
            rotation: e.motion.is_none().then_some(RotationForm::Rpy {
                values: e.rpy,
                unit: AngleUnit::Rad,
            }),
            composed_from: None,
        };
        if Some(i) == target_edge {
            edge_provenance.rotation = match injection.map(Injection::mistake) {
                Some(Mistake::QuaternionWxyzAsXyzw) => Some(RotationForm::Quaternion {
                    order: QuaternionOrder::Xyzw,
                }),
                Some(Mistake::QuaternionXyzwAsWxyz) => Some(RotationForm::Quaternion {
                    order: QuaternionOrder::Wxyz,
                }),
                Some(Mistake::DegreesAsRadians) => Some(RotationForm::Rpy {
                    values: e.rpy.map(f64::to_degrees),
                    unit: AngleUnit::Rad,
                }),
                Some(Mistake::RotationTransposed | Mistake::LeftHandedFlip) => {
                    Some(RotationForm::Matrix)
                }
                _ => None,
            };
            if injection == Some(Injection::Plain(Mistake::WrongMultiplicationOrder)) {
                let a = factor_a();
                let second = a.inverse() * iso(e.rpy, e.t);
                edge_provenance.composed_from = Some(Composition {
                    first: pose_of(&a),
                    second: pose_of(&second),
                });
            }
        }
        p.insert(e.parent.as_str(), e.child.as_str(), edge_provenance)
            .unwrap();
    }
    p
}

/// Indices of the edges on the diagnosed path.
fn path_edges(def: &TreeDef) -> Vec<usize> {
    let tree = build_tree(def, None, None);
    let frames = tree.chain(def.target, def.source).unwrap();
    frames
        .windows(2)
        .filter_map(|w| {
            def.edges.iter().position(|e| {
                (e.parent == w[0].as_str() && e.child == w[1].as_str())
                    || (e.parent == w[1].as_str() && e.child == w[0].as_str())
            })
        })
        .collect()
}

fn applies(def: &TreeDef, edge_index: usize, injection: Injection) -> bool {
    let e = &def.edges[edge_index];
    match injection {
        Injection::StaleSample | Injection::StalePastData => e.motion.is_some(),
        // Provenance (the written rpy numbers, the two factors) is per edge, not per sample.
        Injection::Plain(Mistake::DegreesAsRadians | Mistake::WrongMultiplicationOrder) => {
            e.motion.is_none()
        }
        _ => true,
    }
}

fn query() -> Stamp {
    Stamp::from_secs_f64(QUERY_S).unwrap()
}

fn apply(t: &Transform, p: [f64; 3]) -> [f64; 3] {
    t.apply_point(p)
}

/// Small deterministic noise, each component in [-NOISE_M, NOISE_M].
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * NOISE_M
    }

    fn add(&mut self, p: [f64; 3]) -> [f64; 3] {
        [p[0] + self.next(), p[1] + self.next(), p[2] + self.next()]
    }
}

/// The known point for a case: the truth from the correct tree, and, when the stored
/// tree is correct but the program was not, where the program put it.
fn known_point(
    def: &TreeDef,
    edge_index: usize,
    injection: Injection,
    noise: Option<&mut Noise>,
) -> KnownPoint {
    let truth_tree = build_tree(def, None, None);
    let p = def.point;
    let expected = apply(
        &truth_tree.lookup(def.target, def.source, query()).unwrap(),
        p,
    );
    let observed = (injection == Injection::StaleSample).then(|| {
        // The program evaluated this edge at an older sample: three lookups through its
        // two frames, the edge itself at the stale stamp.
        let e = &def.edges[edge_index];
        let frames = truth_tree.chain(def.target, def.source).unwrap();
        let (first, second) = if frames.iter().position(|f| f.as_str() == e.parent)
            < frames.iter().position(|f| f.as_str() == e.child)
        {
            (e.parent.as_str(), e.child.as_str())
        } else {
            (e.child.as_str(), e.parent.as_str())
        };
        let stale = Stamp::from_secs_f64(
            ((QUERY_S - STALE_BY_S) / SAMPLE_PERIOD_S).round() * SAMPLE_PERIOD_S,
        )
        .unwrap();
        let to_first = truth_tree.lookup(first, def.source, query()).unwrap();
        let across = truth_tree.lookup(second, first, stale).unwrap();
        let to_target = truth_tree.lookup(def.target, second, query()).unwrap();
        apply(&to_target, apply(&across, apply(&to_first, p)))
    });
    match noise {
        None => KnownPoint {
            source_m: p,
            expected_m: expected,
            observed_m: observed,
        },
        Some(n) => KnownPoint {
            source_m: p,
            expected_m: n.add(expected),
            observed_m: observed.map(|o| n.add(o)),
        },
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Outcome {
    Hit,
    Tie(String),
    Invisible(f64),
    Miss(String),
}

fn matches_truth(
    h: &diagnose::Hypothesis,
    def: &TreeDef,
    edge_index: usize,
    injection: Injection,
) -> bool {
    let e = &def.edges[edge_index];
    h.parameters.together_with.is_none()
        && h.parent.as_str() == e.parent
        && h.child.as_str() == e.child
        && h.mistake == injection.mistake()
        && match injection {
            Injection::Flip(axis) => h.parameters.axis == Some(axis),
            _ => true,
        }
}

fn classify(d: &Diagnosis, def: &TreeDef, edge_index: usize, injection: Injection) -> Outcome {
    if d.chain_is_correct() {
        return Outcome::Invisible(d.residual_before_m);
    }
    let Some(top) = d.hypotheses.first() else {
        return Outcome::Miss("no hypothesis at all".into());
    };
    if d.explained && matches_truth(top, def, edge_index, injection) {
        return Outcome::Hit;
    }
    let truth = d
        .hypotheses
        .iter()
        .position(|h| matches_truth(h, def, edge_index, injection));
    if let Some(rank) = truth {
        let h = &d.hypotheses[rank];
        let same_place = h
            .corrected_m
            .iter()
            .zip(&top.corrected_m)
            .chain(h.with_mistake_m.iter().zip(&top.with_mistake_m))
            .all(|(a, b)| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-6));
        let tied = (h.residual_after_m - top.residual_after_m).abs() < 1e-9;
        if d.explained && same_place && tied {
            return Outcome::Tie(format!("{} (confidence 0)", top.headline()));
        }
        return Outcome::Miss(format!(
            "truth ranks {} ({:.4} m) behind {} ({:.4} m), explained {}",
            rank + 1,
            h.residual_after_m,
            top.headline(),
            top.residual_after_m,
            d.explained
        ));
    }
    Outcome::Miss(format!(
        "truth not in the top {}; top {} ({:.4} m of {:.4} m), explained {}",
        d.hypotheses.len(),
        top.headline(),
        top.residual_after_m,
        top.residual_before_m,
        d.explained
    ))
}

#[derive(Default)]
struct Tally {
    cases: usize,
    hits: usize,
    /// The trees on which the mistake was named first at least once.
    hit_trees: std::collections::BTreeSet<&'static str>,
    ties: Vec<String>,
    invisible: Vec<String>,
    misses: Vec<String>,
}

fn run_zoo(noisy: bool) -> BTreeMap<String, Tally> {
    let mut tallies: BTreeMap<String, Tally> = BTreeMap::new();
    let mut noise = Noise(0x5eed);
    for def in trees() {
        for edge_index in path_edges(&def) {
            for injection in all_injections() {
                if !applies(&def, edge_index, injection) {
                    continue;
                }
                let tree = build_tree(&def, Some(edge_index), Some(injection));
                let point = known_point(&def, edge_index, injection, noisy.then_some(&mut noise));
                let q = Query::new(def.target, def.source, query()).unwrap();
                let d = diagnose::diagnose(
                    &tree,
                    &q,
                    &[point],
                    &provenance(&def, Some(edge_index), Some(injection)),
                    &Options::default(),
                )
                .unwrap();
                let e = &def.edges[edge_index];
                let case = format!("{}: {} -> {}", def.name, e.parent, e.child);
                let tally = tallies.entry(injection.label()).or_default();
                tally.cases += 1;
                match classify(&d, &def, edge_index, injection) {
                    Outcome::Hit => {
                        tally.hits += 1;
                        tally.hit_trees.insert(def.name);
                    }
                    Outcome::Tie(with) => tally.ties.push(format!("{case}: tied with {with}")),
                    Outcome::Invisible(moved) => tally
                        .invisible
                        .push(format!("{case}: moves the point {moved:.2e} m")),
                    Outcome::Miss(why) => tally.misses.push(format!("{case}: {why}\n{d}")),
                }
            }
        }
    }
    tallies
}

fn report(title: &str, tallies: &BTreeMap<String, Tally>) -> (usize, usize) {
    println!("\n{title}");
    println!(
        "{:<34} {:>5} {:>4} {:>4} {:>9} {:>5} {:>9}",
        "mistake", "cases", "hit", "tie", "invisible", "miss", "top-1"
    );
    let (mut hits, mut visible) = (0, 0);
    for (name, t) in tallies {
        let seen = t.cases - t.invisible.len();
        hits += t.hits;
        visible += seen;
        println!(
            "{:<34} {:>5} {:>4} {:>4} {:>9} {:>5} {:>8.1}%",
            name,
            t.cases,
            t.hits,
            t.ties.len(),
            t.invisible.len(),
            t.misses.len(),
            100.0 * t.hits as f64 / seen.max(1) as f64
        );
    }
    println!(
        "overall top-1 over visible cases: {hits}/{visible} = {:.1}%",
        100.0 * hits as f64 / visible.max(1) as f64
    );
    for (name, t) in tallies {
        for tie in &t.ties {
            println!("  tie       {name}: {tie}");
        }
        for inv in &t.invisible {
            println!("  invisible {name}: {inv}");
        }
        for miss in &t.misses {
            println!("  MISS      {name}: {miss}");
        }
    }
    (hits, visible)
}

#[test]
fn every_mistake_on_five_trees_is_named_from_one_exact_point() {
    let tallies = run_zoo(false);
    report("zoo, exact points", &tallies);
    for (name, t) in &tallies {
        assert!(
            t.misses.is_empty(),
            "{name}: {} misses:\n{}",
            t.misses.len(),
            t.misses.join("\n")
        );
        assert_eq!(
            t.hit_trees.len(),
            5,
            "{name}: named first on {:?} only",
            t.hit_trees
        );
    }
    assert_eq!(tallies.len(), all_injections().len());
}

#[test]
fn points_measured_to_three_millimetres_still_rank_the_right_answer_first() {
    let tallies = run_zoo(true);
    let (hits, visible) = report("zoo, points with +-3 mm noise per axis", &tallies);
    for (name, t) in &tallies {
        assert!(
            t.misses.is_empty(),
            "{name}: {} misses:\n{}",
            t.misses.len(),
            t.misses.join("\n")
        );
    }
    assert!(hits * 100 >= visible * 95, "{hits}/{visible}");
}

/// Two mistakes on two edges of the path, from one exact point: the diagnosis finds the
/// pair, or says it cannot explain the point; it never names one wrong mistake with
/// confidence.
#[test]
fn two_mistakes_are_found_as_a_pair_or_left_unexplained() {
    let mistakes = [
        Mistake::InvertedEdge,
        Mistake::TranslationMmAsM,
        Mistake::RotationTransposed,
        Mistake::QuaternionWxyzAsXyzw,
        Mistake::TranslationCmAsM,
        Mistake::TranslationInChildFrame,
    ];
    let (mut pairs_found, mut unexplained, mut low_confidence, mut cancelled, mut cases) =
        (0, 0, 0, 0, 0);
    let mut wrong_pairs = Vec::new();
    let mut effectively_single = 0;
    for def in trees() {
        let path = path_edges(&def);
        let mut combos = Vec::new();
        for (a, &j) in path.iter().enumerate() {
            for &k in &path[a + 1..] {
                combos.push((j, k));
            }
        }
        for (n, &(j, k)) in combos.iter().take(12).enumerate() {
            let first = Injection::Plain(mistakes[n % mistakes.len()]);
            let second = Injection::Plain(mistakes[(n / 2 + 3) % mistakes.len()]);
            let injections = [(j, first), (k, second)];
            let tree = build_tree_with(&def, &injections);
            let truth_tree = build_tree(&def, None, None);
            let expected = apply(
                &truth_tree.lookup(def.target, def.source, query()).unwrap(),
                def.point,
            );
            let q = Query::new(def.target, def.source, query()).unwrap();
            let d = diagnose::diagnose(
                &tree,
                &q,
                &[KnownPoint::new(def.point, expected)],
                &provenance(&def, None, None),
                &Options::default(),
            )
            .unwrap();
            // A mistake that by itself does not move the point (a unit mistake on a zero
            // translation) is no second mistake: such a case is a single one.
            let moves = |inj: (usize, Injection)| {
                let alone = build_tree_with(&def, &[inj]);
                let landed = apply(
                    &alone.lookup(def.target, def.source, query()).unwrap(),
                    def.point,
                );
                (0..3)
                    .map(|i| (landed[i] - expected[i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
                    > 0.02
            };
            if !(moves(injections[0]) && moves(injections[1])) {
                effectively_single += 1;
                continue;
            }
            cases += 1;
            let case = format!(
                "{}: {} on {} -> {} and {} on {} -> {}",
                def.name,
                first.label(),
                def.edges[j].parent,
                def.edges[j].child,
                second.label(),
                def.edges[k].parent,
                def.edges[k].child
            );
            if d.chain_is_correct() {
                cancelled += 1;
                continue;
            }
            let Some(top) = d.hypotheses.first().filter(|_| d.explained) else {
                unexplained += 1;
                continue;
            };
            match &top.parameters.together_with {
                Some(other) => {
                    let named = [
                        (top.parent.as_str(), top.child.as_str(), top.mistake),
                        (other.parent.as_str(), other.child.as_str(), other.mistake),
                    ];
                    let truth = injections.map(|(i, inj)| {
                        (
                            def.edges[i].parent.as_str(),
                            def.edges[i].child.as_str(),
                            inj.mistake(),
                        )
                    });
                    if truth.iter().all(|t| named.contains(t)) {
                        pairs_found += 1;
                    } else if top.confidence < 0.5 {
                        low_confidence += 1;
                    } else {
                        wrong_pairs.push(format!(
                            "{case}: named {} (confidence {:.2})",
                            top.headline(),
                            top.confidence
                        ));
                    }
                }
                None => {
                    assert!(
                        top.confidence < 0.5,
                        "{case}: a confident single answer for two mistakes:\n{d}"
                    );
                    low_confidence += 1;
                }
            }
        }
    }
    println!(
        "two mistakes, {cases} cases: {pairs_found} found as the pair, {unexplained} unexplained, \
         {low_confidence} explained with confidence < 0.5, {cancelled} cancel out on this point, \
         {} confident wrong pairs ({effectively_single} more cases left out: one of the \
         two mistakes alone does not move the point)",
        wrong_pairs.len()
    );
    for w in &wrong_pairs {
        println!("  confident wrong pair: {w}");
    }
    assert!(
        pairs_found * 2 >= cases,
        "only {pairs_found} of {cases} pairs found"
    );
}
