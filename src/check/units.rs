//! Units: a translation that fits another unit far better than the declared one, and
//! chains that mix declared units.

use super::{CheckKind, Finding, Hint, Severity, Tolerances, compose_chain};
use crate::frame::LengthUnit;
use crate::transform::{Transform, TransformError};

/// Unit plausibility: an edge between two frames of the robot itself (neither is a world
/// frame) whose translation is longer than the robot is. The candidate units are those in
/// which the same numbers would fit on the robot, best first (closest to a typical mount
/// offset): 120.75 "m" on a camera mount is named as probably millimetres.
///
/// Only oversize values are flagged: a tiny offset is a plausible real mount (sensors can
/// sit almost on top of each other), so metres declared as millimetres cannot be told from
/// a real small offset without a nominal value (see [`super::nominal`]).
pub fn unit_plausibility(t: &Transform, tol: &Tolerances) -> Vec<Finding> {
    crate::observe::check("unit_plausibility", &[std::slice::from_ref(t)], || {
        if tol.is_world_frame(t.into_frame().as_str())
            || tol.is_world_frame(t.from_frame().as_str())
        {
            return Vec::new();
        }
        let length_m = t.translation_m().norm();
        if length_m <= tol.robot_extent_m {
            return Vec::new();
        }
        let given = nalgebra::Vector3::from(t.translation_given()).norm();
        let mut candidates: Vec<(LengthUnit, f64)> = LengthUnit::ALL
            .into_iter()
            .filter(|u| u.meters_per_unit() < t.unit().meters_per_unit())
            .map(|u| (u, given * u.meters_per_unit()))
            .filter(|&(_, reinterpreted_m)| reinterpreted_m <= tol.robot_extent_m)
            .collect();
        let typical = tol.typical_offset_m.max(1e-6);
        candidates.sort_by(|a, b| {
            let distance = |m: f64| (m / typical).ln().abs();
            distance(a.1).total_cmp(&distance(b.1))
        });
        let name = t.label().name();
        let message = if candidates.is_empty() {
            format!(
                "{name} is {length_m:.4} m long, more than the robot's extent of {} m, and no \
                 smaller unit makes it fit. If this edge leaves the robot, add its parent to the \
                 world frames; otherwise check the value",
                tol.robot_extent_m
            )
        } else {
            let options: Vec<String> = candidates
                .iter()
                .map(|(u, m)| format!("{u} ({given:.4} {u} = {m:.5} m)"))
                .collect();
            format!(
                "{name} is {length_m:.4} m long, declared in {}, but the robot is at most {} m \
                 across. The numbers fit {}; the unit is probably wrong",
                t.unit(),
                tol.robot_extent_m,
                options.join(" or ")
            )
        };
        let mut finding = Finding::new(
            CheckKind::UnitPlausibility,
            Severity::Warn,
            t,
            length_m,
            tol.robot_extent_m,
            message,
        );
        finding.hint = Some(Hint::CandidateUnits(
            candidates.into_iter().map(|(u, _)| u).collect(),
        ));
        vec![finding]
    })
}

/// A chain whose edges were declared in different units. Correct (every translation is
/// converted to metres with the exact factor) but worth knowing, so info level only.
///
/// # Errors
///
/// Whatever [`compose_chain`] refuses: [`TransformError::EmptyChain`] for an empty chain,
/// [`TransformError::FrameMismatch`] when two neighbours' inner frames differ,
/// [`TransformError::Overflow`] when the product leaves f64.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, LengthUnit, Transform};
/// let base_from_arm = Transform::builder("base", "arm").translation_m([0.0, 0.0, 0.3]).build()?;
/// let arm_from_tool = Transform::builder("arm", "tool")
///     .translation([0.0, 0.0, 150.0], LengthUnit::Millimeter)
///     .build()?;
/// let findings = check::mixed_units(&[base_from_arm, arm_from_tool])?;
/// assert_eq!(findings[0].severity, check::Severity::Info);
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn mixed_units(chain: &[Transform]) -> Result<Vec<Finding>, TransformError> {
    crate::observe::check("mixed_units", &[chain], || {
        let composed = compose_chain(chain)?;
        let mut units: Vec<LengthUnit> = Vec::new();
        for edge in chain {
            if !units.contains(&edge.unit()) {
                units.push(edge.unit());
            }
        }
        if units.len() < 2 {
            return Ok(Vec::new());
        }
        let per_edge: Vec<String> = chain
            .iter()
            .map(|e| format!("{} in {}", e.label().name(), e.unit()))
            .collect();
        Ok(vec![Finding::new(
            CheckKind::MixedUnits,
            Severity::Info,
            &composed,
            units.len() as f64,
            1.0,
            format!(
                "the chain {} mixes {} declared units ({}); each was converted to metres exactly",
                composed.label().name(),
                units.len(),
                per_edge.join(", ")
            ),
        )])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mount(value: f64, unit: LengthUnit) -> Transform {
        Transform::builder("base_link", "camera_link")
            .translation([value, 0.0, 0.0], unit)
            .build()
            .unwrap()
    }

    #[test]
    fn millimetres_labelled_as_metres_name_millimetres_first() {
        let findings = unit_plausibility(&mount(120.75, LengthUnit::Meter), &Tolerances::default());
        assert_eq!(findings.len(), 1);
        let Some(Hint::CandidateUnits(units)) = &findings[0].hint else {
            panic!("no candidates");
        };
        assert_eq!(units[0], LengthUnit::Millimeter);
        assert!(
            findings[0].message.contains("0.12075 m"),
            "{}",
            findings[0].message
        );
    }

    #[test]
    fn a_namespaced_world_frame_is_a_world_frame() {
        // A fleet bag: robot r3 has driven 3 m from where its odometry started.
        let tol = Tolerances::default();
        let odom = Transform::builder("r3/odom", "r3/base_link")
            .translation([3.0, 0.0, 0.0], LengthUnit::Meter)
            .build()
            .unwrap();
        assert!(unit_plausibility(&odom, &tol).is_empty());
        // A 3 m mount between two of the robot's own frames is still one.
        let mount = Transform::builder("r3/base_link", "r3/camera_link")
            .translation([3.0, 0.0, 0.0], LengthUnit::Meter)
            .build()
            .unwrap();
        assert_eq!(unit_plausibility(&mount, &tol).len(), 1);
    }

    #[test]
    fn plausible_values_and_world_edges_are_silent() {
        let tol = Tolerances::default();
        assert!(unit_plausibility(&mount(0.12075, LengthUnit::Meter), &tol).is_empty());
        assert!(unit_plausibility(&mount(120.75, LengthUnit::Millimeter), &tol).is_empty());
        let odom = Transform::builder("odom", "base_link")
            .translation_m([120.75, 3.0, 0.0])
            .build()
            .unwrap();
        assert!(unit_plausibility(&odom, &tol).is_empty());
    }

    #[test]
    fn mixed_units_is_info_only() {
        let a = mount(120.0, LengthUnit::Millimeter);
        let b = Transform::builder("camera_link", "camera_optical_frame")
            .build()
            .unwrap();
        let findings = mixed_units(&[a.clone(), b]).unwrap();
        assert_eq!(findings.len(), 1);
        assert_eq!(findings[0].severity, Severity::Info);
        assert!(mixed_units(&[a]).unwrap().is_empty());
    }
}
