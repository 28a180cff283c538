//! The two worked fragments of the frame-debugging checklist, with frame-audit's typed
//! transforms:
//!
//! 1. a rotation of +90 degrees about z with translation (0.5, 0, 1), applied to a point
//!    and back: the determinant and the round-trip residual;
//! 2. the REP 103 optical-to-body rotation applied to the camera's "straight ahead".
//!
//! Run with `cargo run --example worked_fragments`.

use frame_audit::{LengthUnit, Transform, check, convention};

/// What fragment 1 measures.
pub struct RoundTrip {
    /// `det(R)` of `world_from_local`.
    pub determinant: f64,
    /// Distance between the point and the point mapped to world and back, metres.
    pub residual_m: f64,
    /// Findings of every single-transform check (expected: none).
    pub findings: Vec<frame_audit::check::Finding>,
}

/// Fragment 1: determinant and round-trip residual of a +90 degree yaw with translation.
pub fn round_trip() -> anyhow::Result<RoundTrip> {
    let world_from_local = Transform::builder("world", "local")
        .matrix3_row_major([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        .translation([0.5, 0.0, 1.0], LengthUnit::Meter)
        .build()?;
    let p_local = [0.2, 0.1, 0.0];
    let p_world = world_from_local.apply_point(p_local);
    let local_from_world = world_from_local.inverse()?;
    let p_recovered = local_from_world.apply_point(p_world);
    let residual_m = p_local
        .iter()
        .zip(p_recovered)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    Ok(RoundTrip {
        determinant: world_from_local.linear().determinant(),
        residual_m,
        findings: check::audit_transform(&world_from_local, &check::Tolerances::default()),
    })
}

/// What fragment 2 measures.
pub struct OpticalToBody {
    /// The optical "straight ahead" (0, 0, 1) in the body frame.
    pub forward_body: [f64; 3],
    /// `det` of `body_from_optical`.
    pub determinant: f64,
    /// Findings of the single-transform checks, the optical convention among them.
    pub findings: Vec<frame_audit::check::Finding>,
}

/// Fragment 2: the optical frame's forward axis in the REP 103 body frame.
pub fn optical_to_body() -> anyhow::Result<OpticalToBody> {
    let body_from_optical =
        convention::body_from_optical_transform("camera_link", "camera_optical_frame")?;
    Ok(OpticalToBody {
        forward_body: body_from_optical.apply_vector([0.0, 0.0, 1.0]),
        determinant: body_from_optical.linear().determinant(),
        findings: check::audit_transform(&body_from_optical, &check::Tolerances::default()),
    })
}

/// Rounds like Python's `round(x, digits)` for printing, and turns -0.0 into 0.0.
pub fn rounded(x: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits);
    (x * scale).round() / scale + 0.0
}

/// The lines the example prints.
pub fn report() -> anyhow::Result<Vec<String>> {
    let one = round_trip()?;
    let two = optical_to_body()?;
    let forward = two.forward_body.map(|v| rounded(v, 3));
    Ok(vec![
        format!("determinant: {:?}", rounded(one.determinant, 6)),
        format!("round-trip residual: {:?}", rounded(one.residual_m, 12)),
        format!(
            "checks on world_from_local: {} findings",
            one.findings.len()
        ),
        format!(
            "forward in body frame: [{:?}, {:?}, {:?}]",
            forward[0], forward[1], forward[2]
        ),
        format!("valid rotation? det = {:?}", rounded(two.determinant, 6)),
        format!(
            "checks on camera_link_from_camera_optical_frame: {} findings",
            two.findings.len()
        ),
    ])
}

#[allow(dead_code)] // the tests include this file as a module and call `report` instead
fn main() -> anyhow::Result<()> {
    for line in report()? {
        println!("{line}");
    }
    Ok(())
}
