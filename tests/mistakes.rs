//! The table of frame mistakes: each is injected into an otherwise correct robot, and the
//! check that can catch it fires on the right edge. The correct robot yields no finding at
//! all. The table of mistakes in `docs/checks.md` is this table.
//!
//! The robot: `odom -> base_link` (odometry, dynamic), `base_link -> camera_link` (the
//! camera mount, static, 0.12075 m forward and 0.31 m up, pitched down 0.2 rad and yawed
//! 0.1 rad), `camera_link -> camera_optical_frame` (the REP 103 rotation). The chain under
//! audit is `odom_from_camera_optical_frame`; the known point is 1.5 m straight ahead of
//! the camera.

use frame_audit::check::{self, CheckKind, Finding, Tolerances};
use frame_audit::{LengthUnit, Stamp, Transform, convention};

const QUERY_NS: i64 = 10_000_000_000;
const MOUNT_RPY: [f64; 3] = [0.0, 0.2, 0.1];
const MOUNT_M: [f64; 3] = [0.12075, 0.0, 0.31];
const MOUNT_HOP: usize = 1;

fn odom_from_base(stamp_ns: i64) -> Transform {
    Transform::builder("odom", "base_link")
        .rpy(0.0, 0.0, 0.7)
        .translation_m([12.0, -3.5, 0.0])
        .stamp(Stamp::from_nanos(stamp_ns))
        .authority("wheel_odometry")
        .build()
        .unwrap()
}

fn mount() -> frame_audit::TransformBuilder {
    Transform::builder("base_link", "camera_link")
        .static_edge()
        .authority("robot.urdf")
}

fn correct_mount() -> Transform {
    let [r, p, y] = MOUNT_RPY;
    mount().rpy(r, p, y).translation_m(MOUNT_M).build().unwrap()
}

fn optical() -> Transform {
    convention::body_from_optical_transform("camera_link", "camera_optical_frame").unwrap()
}

fn correct_chain() -> Vec<Transform> {
    vec![odom_from_base(QUERY_NS), correct_mount(), optical()]
}

fn rows(m: &nalgebra::Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// Everything a debugger would run on this chain with the inputs it has: every check on
/// every edge, the chain checks at the query time, the static edges against their nominal
/// values (odometry has none), and the known point with the nominal chain as reference.
fn audit(chain: &[Transform]) -> Vec<Finding> {
    let tol = Tolerances::default();
    let nominal = correct_chain();
    let mut findings = check::audit_chain(chain, Some(Stamp::from_nanos(QUERY_NS)), &tol).unwrap();
    let nominal_values = [None, Some(nominal[1].clone()), Some(nominal[2].clone())];
    findings.extend(check::nominal_chain(chain, &nominal_values, &tol).unwrap());
    let straight_ahead = [0.0, 0.0, 1.5];
    let expected = check::compose_chain(&nominal)
        .unwrap()
        .apply_point(straight_ahead);
    let report = check::known_point(chain, straight_ahead, expected, Some(&nominal), &tol).unwrap();
    findings.extend(report.findings);
    findings
}

struct Mistake {
    name: &'static str,
    chain: Vec<Transform>,
    /// The check that must fire, on which edge of the chain.
    fires: CheckKind,
    hop: usize,
    /// What that check needs beyond the transforms.
    needs: &'static str,
}

fn mistakes() -> Vec<Mistake> {
    let [r, p, y] = MOUNT_RPY;
    let mount_r = *correct_mount().linear();
    let with_mount = |m: Transform| vec![odom_from_base(QUERY_NS), m, optical()];
    // The mount's numbers typed in another unit, declared as metres.
    let unit_mistake = |name, unit: LengthUnit| Mistake {
        name,
        chain: with_mount(
            mount()
                .rpy(r, p, y)
                .translation(MOUNT_M.map(|v| unit.from_meters(v)), LengthUnit::Meter)
                .build()
                .unwrap(),
        ),
        fires: CheckKind::UnitPlausibility,
        hop: MOUNT_HOP,
        needs: "the robot's extent (default 2 m)",
    };
    let reflect_y = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, -1.0, 1.0));
    let q = correct_mount().quat_wxyz().unwrap();
    vec![
        unit_mistake("millimetres labelled as metres", LengthUnit::Millimeter),
        unit_mistake("centimetres labelled as metres", LengthUnit::Centimeter),
        unit_mistake("inches labelled as metres", LengthUnit::Inch),
        Mistake {
            name: "a reflected axis",
            chain: with_mount(
                mount()
                    .matrix3_row_major(rows(&(mount_r * reflect_y)))
                    .translation_m(MOUNT_M)
                    .build()
                    .unwrap(),
            ),
            fires: CheckKind::Determinant,
            hop: MOUNT_HOP,
            needs: "nothing",
        },
        Mistake {
            name: "a transposed rotation",
            chain: with_mount(
                mount()
                    .matrix3_row_major(rows(&mount_r.transpose()))
                    .translation_m(MOUNT_M)
                    .build()
                    .unwrap(),
            ),
            fires: CheckKind::Nominal,
            hop: MOUNT_HOP,
            needs: "the nominal value (URDF/CAD); the known point names the same edge",
        },
        Mistake {
            name: "a swapped direction (camera_from_base stored as base_from_camera)",
            chain: with_mount({
                let inverse = correct_mount().inverse().unwrap();
                mount()
                    .matrix3_row_major(rows(inverse.linear()))
                    .translation_m(inverse.translation_given())
                    .build()
                    .unwrap()
            }),
            fires: CheckKind::KnownPoint,
            hop: MOUNT_HOP,
            needs: "one known point and a reference chain (or the nominal value)",
        },
        Mistake {
            name: "a stale stamp",
            chain: vec![
                odom_from_base(QUERY_NS - 2_000_000_000),
                correct_mount(),
                optical(),
            ],
            fires: CheckKind::StampAge,
            hop: 0,
            needs: "the query time",
        },
        Mistake {
            name: "an optical frame read as a body frame",
            chain: vec![
                odom_from_base(QUERY_NS),
                correct_mount(),
                Transform::builder("camera_link", "camera_optical_frame")
                    .static_edge()
                    .build()
                    .unwrap(),
            ],
            fires: CheckKind::OpticalConvention,
            hop: 2,
            needs: "the frame names (*_optical_frame under its body frame)",
        },
        Mistake {
            name: "a quaternion given wxyz read as xyzw",
            chain: with_mount(mount().quat_xyzw(q).translation_m(MOUNT_M).build().unwrap()),
            fires: CheckKind::Nominal,
            hop: MOUNT_HOP,
            needs: "the nominal value (URDF/CAD); the known point names the same edge",
        },
    ]
}

#[test]
fn the_correct_robot_yields_no_finding() {
    let findings = audit(&correct_chain());
    assert!(findings.is_empty(), "{findings:#?}");
}

#[test]
fn each_mistake_is_caught_on_the_right_edge() {
    let mut table = String::from("| mistake | fires | edge | needs |\n|---|---|---|---|\n");
    for mistake in mistakes() {
        let findings = audit(&mistake.chain);
        let edge = mistake.chain[mistake.hop].label().name();
        let hit = findings
            .iter()
            .find(|f| f.check == mistake.fires && f.hop == Some(mistake.hop));
        assert!(
            hit.is_some(),
            "{}: expected {} on {edge}, got {findings:#?}",
            mistake.name,
            mistake.fires
        );
        let hit = hit.unwrap();
        assert!(hit.is_problem(), "{}: {hit}", mistake.name);
        assert_eq!(hit.subject.from, mistake.chain[mistake.hop].from_frame());
        // No check blames an edge that is still correct.
        for f in findings.iter().filter(|f| f.is_problem()) {
            if let Some(hop) = f.hop {
                assert_eq!(
                    hop, mistake.hop,
                    "{}: blamed the wrong edge: {f}",
                    mistake.name
                );
            }
        }
        table.push_str(&format!(
            "| {} | {} | {edge} | {} |\n",
            mistake.name, mistake.fires, mistake.needs
        ));
    }
    println!("{table}");
}

#[test]
fn the_known_point_localises_every_mistake_that_moves_it() {
    let tol = Tolerances::default();
    let nominal = correct_chain();
    let straight_ahead = [0.0, 0.0, 1.5];
    let expected = check::compose_chain(&nominal)
        .unwrap()
        .apply_point(straight_ahead);
    for mistake in mistakes() {
        let report = check::known_point(
            &mistake.chain,
            straight_ahead,
            expected,
            Some(&nominal),
            &tol,
        )
        .unwrap();
        if report.residual_m > tol.known_point_m {
            assert_eq!(
                report.first_divergent_hop,
                Some(mistake.hop),
                "{}",
                mistake.name
            );
        }
    }
}
