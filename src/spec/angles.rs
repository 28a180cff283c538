//! Angles written in degrees where the file says radians: `rpy: [0, 15, 0]` is a 15 rad
//! pitch (two turns and a bit), almost certainly 15 degrees.
//!
//! Two signs, each rare in correct files: an angle beyond a full turn (no rotation needs
//! one), and a roll-pitch-yaw whose every value is a whole number, one of them at least 2
//! (`[0, 5, 0]`, `[0, 0, 3]`: round numbers of degrees). Correct radians are fractions
//! (`1.5708`, `3.14159`, `0.35`); `0` and `1` alone prove nothing, so `[0, 0, 0]` and
//! `[0, 0, 1]` are not flagged. Neither sign fires on the 67 URDFs of Pinocchio's
//! example-robot-data that read (UR, Panda, ANYmal, Talos, TIAGo, PR2 and the rest; two
//! of its 69 are refused as malformed).
//!
//! A URDF joint's value is judged where it is given (`--joint`, `--joints`), not here.

use super::conventions::FileFinding;
use super::format::{EdgeEntry, PoseEntry, Rotation, TreeFile};
use crate::check::Severity;

const FULL_TURN_RAD: f64 = std::f64::consts::TAU;
/// A full turn written rounded (`6.2832`) is still a full turn.
const ROUNDING_RAD: f64 = 0.01;

/// The smallest whole number that, with every other value whole, reads as degrees.
const ROUND_DEGREES: f64 = 2.0;

/// Why the angles of one pose look like degrees, if they do, and the threshold that sign
/// crossed (the finding's `threshold`, so that `measured` is past it).
fn degrees_sign(angles_rad: &[f64]) -> Option<(String, f64)> {
    if let Some(big) = angles_rad
        .iter()
        .find(|a| a.abs() > FULL_TURN_RAD + ROUNDING_RAD)
    {
        return Some((
            format!("{big} rad is more than a full turn ({FULL_TURN_RAD:.6} rad)"),
            FULL_TURN_RAD,
        ));
    }
    let whole = angles_rad.iter().all(|a| a.fract() == 0.0);
    let round = angles_rad.iter().any(|a| a.abs() >= ROUND_DEGREES);
    (angles_rad.len() == 3 && whole && round).then(|| {
        (
            "every value is a whole number, as degrees are written".to_owned(),
            ROUND_DEGREES,
        )
    })
}

fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
    format!("[{}]", items.join(", "))
}

/// The angles of a pose written in radians, with the field that holds them and the
/// field that takes degrees instead.
fn radian_angles(pose: &PoseEntry) -> Option<(Vec<f64>, &'static str, &'static str)> {
    match &pose.rotation {
        Rotation::Rpy(rpy) => Some((rpy.to_vec(), "rpy", "rpy_deg")),
        Rotation::AxisAngle { angle, .. } => Some((vec![*angle], "axis_angle angle", "")),
        _ => None,
    }
}

fn finding(file: &str, edge: &EdgeEntry, pose: &PoseEntry, what: &str) -> Option<FileFinding> {
    let (angles, field, instead) = radian_angles(pose)?;
    let (why, threshold) = degrees_sign(&angles)?;
    let as_radians: Vec<f64> = angles.iter().map(|a| a.to_radians()).collect();
    let items: Vec<String> = as_radians.iter().map(|v| format!("{v:.6}")).collect();
    let worst = angles.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    let fix = if instead.is_empty() {
        "write the angle in radians".to_owned()
    } else {
        format!("write {instead}: {}", list(&angles))
    };
    Some(FileFinding {
        check: "degrees_as_radians",
        severity: Severity::Warn,
        parent: Some(edge.parent.clone()),
        child: Some(edge.child.clone()),
        measured: worst,
        threshold,
        message: format!(
            "{file}: edge {} -> {}: {what}{field} {} reads as degrees ({why}); in radians \
             those degrees are [{}]. If they are degrees, {fix}",
            edge.parent,
            edge.child,
            list(&angles),
            items.join(", "),
        ),
    })
}

/// The `degrees_as_radians` findings of a file (`file` names it in the messages): one per
/// edge at most, on its first sample that looks like degrees, or on the origin it was
/// composed from (a URDF joint's `<origin rpy>`).
///
/// ```
/// use frame_audit::spec::{self, FileFormat};
/// let text = "schema_version: 1\nedges:\n  - {parent: base_link, child: camera, static: true, rpy: [0, 15, 0], translation: [0.1, 0, 0.3]}\n  - {parent: base_link, child: laser, static: true, rpy: [0, 0, 3.14159], translation: [0.2, 0, 0.1]}\n";
/// let file = spec::read_str("robot.yaml", text, FileFormat::Yaml)?;
/// let findings = spec::degrees_as_radians_findings(&file, "robot.yaml");
/// assert_eq!(findings.len(), 1);
/// assert_eq!(findings[0].child.as_deref(), Some("camera"));
/// assert!(findings[0].message.contains("[0, 15, 0]"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn degrees_as_radians_findings(file: &TreeFile, name: &str) -> Vec<FileFinding> {
    file.edges
        .iter()
        .filter_map(|edge| {
            let sampled = edge
                .samples
                .iter()
                .find_map(|s| finding(name, edge, &s.pose, ""));
            // Only the origin of a composition: its second factor is a joint's motion,
            // whose value the user gave and which is judged where it was given.
            sampled.or_else(|| {
                let [origin, _] = edge.composed_from.as_ref()?;
                match origin.rotation {
                    Rotation::Rpy(_) => finding(name, edge, origin, "composed_from origin "),
                    _ => None,
                }
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::degrees_sign;

    #[test]
    // The rounded constants are the point: files hold 1.5708 and 3.14159, not PI.
    #[allow(clippy::approx_constant)]
    fn degrees_are_told_from_common_radians() {
        for radians in [
            [0.0, 0.0, 0.0],
            [1.5708, 0.0, 0.0],
            [0.0, 0.0, 3.14159],
            [0.0, 0.0, 1.0],
            [-1.0, 1.0, 0.0],
            [0.0, 0.35, 0.05],
            [std::f64::consts::PI, 0.0, -std::f64::consts::FRAC_PI_2],
        ] {
            assert_eq!(degrees_sign(&radians), None, "{radians:?}");
        }
        for degrees in [
            [0.0, 15.0, 0.0],
            [0.0, 0.0, 3.0],
            [90.0, 0.0, 90.0],
            [0.0, -5.0, 0.0],
        ] {
            assert!(degrees_sign(&degrees).is_some(), "{degrees:?}");
        }
        // One angle past a full turn is enough, fraction or not.
        assert!(degrees_sign(&[0.0, 0.0, 7.5]).is_some());
        assert_eq!(degrees_sign(&[6.28]), None);
        assert_eq!(degrees_sign(&[0.0, 0.0, 6.2832]), None);
    }
}
