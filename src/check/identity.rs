//! Expected identities: a loop closure, a published pair `a_from_b` and `b_from_a`, two
//! paths between the same frames, and a transform against its nominal value.

use super::{CheckKind, Finding, Severity, Tolerances, compose_chain, rotation_angle_rad};
use crate::transform::{Transform, TransformError};

/// Translation (metres) and rotation (radians) residuals of a transform against the
/// identity.
fn residuals(t: &Transform) -> (f64, f64) {
    (t.translation_m().norm(), rotation_angle_rad(t.linear()))
}

fn identity_findings(
    check: CheckKind,
    subject: &Transform,
    residual: &Transform,
    tol_m: f64,
    tol_rad: f64,
    what: &str,
) -> Vec<Finding> {
    let (residual_m, residual_rad) = residuals(residual);
    let mut findings = Vec::new();
    if residual_m > tol_m {
        findings.push(Finding::new(
            check,
            Severity::Warn,
            subject,
            residual_m,
            tol_m,
            format!("{what}: translation residual {residual_m:.6} m > {tol_m:.0e} m"),
        ));
    }
    if residual_rad > tol_rad {
        findings.push(Finding::new(
            check,
            Severity::Warn,
            subject,
            residual_rad,
            tol_rad,
            format!(
                "{what}: rotation residual {residual_rad:.6} rad ({:.3} deg) > {tol_rad:.0e} rad",
                residual_rad.to_degrees()
            ),
        ));
    }
    findings
}

/// A transform expected to be the identity (a loop closure `a_from_a`, or any composite
/// that should cancel out), residual in metres and radians.
pub fn identity(t: &Transform, tol: &Tolerances) -> Vec<Finding> {
    crate::observe::check("identity", &[std::slice::from_ref(t)], || {
        identity_findings(
            CheckKind::Identity,
            t,
            t,
            tol.identity_m,
            tol.identity_rad,
            &format!("{} should be the identity", t.label().name()),
        )
    })
}

/// A published pair `a_from_b` and `b_from_a`: their product must be the identity. If it
/// is not, one of them was inverted twice or not at all. Fails to compute when the frames
/// are not a pair.
///
/// # Errors
///
/// [`TransformError::FrameMismatch`] when `b_from_a` does not map into the frame
/// `a_from_b` maps from (the two are not a pair); [`TransformError::Overflow`] when their
/// product leaves f64.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, Transform};
/// let a_from_b = Transform::builder("a", "b").translation_m([1.0, 0.0, 0.0]).build()?;
/// let b_from_a = a_from_b.inverse()?;
/// let tol = check::Tolerances::default();
/// assert!(check::published_pair(&a_from_b, &b_from_a, &tol)?.is_empty());
/// // Published twice the same way round: not inverses, and found.
/// let wrong = Transform::builder("b", "a").translation_m([1.0, 0.0, 0.0]).build()?;
/// assert!(!check::published_pair(&a_from_b, &wrong, &tol)?.is_empty());
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn published_pair(
    a_from_b: &Transform,
    b_from_a: &Transform,
    tol: &Tolerances,
) -> Result<Vec<Finding>, TransformError> {
    crate::observe::check(
        "published_pair",
        &[
            std::slice::from_ref(a_from_b),
            std::slice::from_ref(b_from_a),
        ],
        || {
            if a_from_b.into_frame() != b_from_a.from_frame() {
                return Err(TransformError::FrameMismatch {
                    left_into: a_from_b.into_frame(),
                    left_from: a_from_b.from_frame(),
                    right_into: b_from_a.into_frame(),
                    right_from: b_from_a.from_frame(),
                });
            }
            let a_from_a = a_from_b.compose(b_from_a)?;
            Ok(identity_findings(
                CheckKind::Identity,
                a_from_b,
                &a_from_a,
                tol.identity_m,
                tol.identity_rad,
                &format!(
                    "{} and {} are published as a pair but are not inverses (one of them is \
                 probably inverted twice, or not at all)",
                    a_from_b.label().name(),
                    b_from_a.label().name()
                ),
            ))
        },
    )
}

/// Two paths between the same frames (each in composition order) must agree.
///
/// # Errors
///
/// [`TransformError::EmptyChain`] or [`TransformError::FrameMismatch`] when a path does
/// not compose (see [`compose_chain`]), [`TransformError::FrameMismatch`] as well when the
/// two paths join different frames, [`TransformError::Singular`] or
/// [`TransformError::Overflow`] when the first path cannot be inverted.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, Transform};
/// let map_from_odom = Transform::builder("map", "odom").translation_m([1.0, 0.0, 0.0]).build()?;
/// let odom_from_base = Transform::builder("odom", "base").translation_m([0.0, 2.0, 0.0]).build()?;
/// let map_from_base = Transform::builder("map", "base").translation_m([1.0, 2.0, 0.0]).build()?;
/// let findings = check::two_paths(
///     &[map_from_odom, odom_from_base],
///     &[map_from_base],
///     &check::Tolerances::default(),
/// )?;
/// assert!(findings.is_empty());
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn two_paths(
    path_1: &[Transform],
    path_2: &[Transform],
    tol: &Tolerances,
) -> Result<Vec<Finding>, TransformError> {
    crate::observe::check("two_paths", &[path_1, path_2], || {
        let first = compose_chain(path_1)?;
        let second = compose_chain(path_2)?;
        if first.into_frame() != second.into_frame() || first.from_frame() != second.from_frame() {
            return Err(TransformError::FrameMismatch {
                left_into: first.into_frame(),
                left_from: first.from_frame(),
                right_into: second.into_frame(),
                right_from: second.from_frame(),
            });
        }
        let residual = first.inverse()?.compose(&second)?;
        let describe = |path: &[Transform]| {
            let mut names: Vec<&str> = path.iter().map(|t| t.into_frame().as_str()).collect();
            names.push(first.from_frame().as_str());
            names.join(" <- ")
        };
        Ok(identity_findings(
            CheckKind::Identity,
            &first,
            &residual,
            tol.identity_m,
            tol.identity_rad,
            &format!(
                "two paths for {} disagree ({} vs {})",
                first.label().name(),
                describe(path_1),
                describe(path_2)
            ),
        ))
    })
}

/// A transform against its nominal value (URDF, CAD, last calibration): the difference
/// `nominal^-1 * measured` must be the identity within the nominal tolerances. This is
/// what exposes a perfectly valid rotation that is simply the wrong one (transposed,
/// inverted, a quaternion read in the wrong order).
///
/// # Errors
///
/// [`TransformError::FrameMismatch`] when the two do not relate the same frames;
/// [`TransformError::Singular`] or [`TransformError::Overflow`] when `nominal` cannot be
/// inverted or the difference leaves f64.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, Transform};
/// let nominal = Transform::builder("base", "camera").rpy(0.0, 0.0, 0.5).build()?;
/// // The right rotation, transposed: a valid rotation, and the wrong one.
/// let measured = Transform::builder("base", "camera").rpy(0.0, 0.0, -0.5).build()?;
/// let findings = check::nominal(&measured, &nominal, &check::Tolerances::default())?;
/// assert_eq!(findings[0].check, check::CheckKind::Nominal);
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn nominal(
    measured: &Transform,
    nominal: &Transform,
    tol: &Tolerances,
) -> Result<Vec<Finding>, TransformError> {
    crate::observe::check(
        "nominal",
        &[
            std::slice::from_ref(measured),
            std::slice::from_ref(nominal),
        ],
        || {
            if measured.into_frame() != nominal.into_frame()
                || measured.from_frame() != nominal.from_frame()
            {
                return Err(TransformError::FrameMismatch {
                    left_into: measured.into_frame(),
                    left_from: measured.from_frame(),
                    right_into: nominal.into_frame(),
                    right_from: nominal.from_frame(),
                });
            }
            let difference = nominal.inverse()?.compose(measured)?;
            Ok(identity_findings(
                CheckKind::Nominal,
                measured,
                &difference,
                tol.nominal_m,
                tol.nominal_rad,
                &format!("{} differs from its nominal value", measured.label().name()),
            ))
        },
    )
}

/// [`nominal`] edge by edge: `measured[i]` against `nominal[i]`, findings tagged with the
/// edge's index. Edges with no nominal value (odometry, say) are `None` in `nominal`.
///
/// # Errors
///
/// The first error [`nominal`] returns for an edge: [`TransformError::FrameMismatch`]
/// when `measured[i]` and `nominal_values[i]` relate different frames,
/// [`TransformError::Singular`] or [`TransformError::Overflow`] when a nominal value
/// cannot be inverted.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, Transform};
/// let odom_from_base = Transform::builder("odom", "base").translation_m([3.0, 0.0, 0.0]).build()?;
/// let base_from_camera = Transform::builder("base", "camera").rpy(0.0, 0.0, -0.5).build()?;
/// let nominal_camera = Transform::builder("base", "camera").rpy(0.0, 0.0, 0.5).build()?;
/// let findings = check::nominal_chain(
///     &[odom_from_base, base_from_camera],
///     &[None, Some(nominal_camera)],
///     &check::Tolerances::default(),
/// )?;
/// assert_eq!(findings[0].hop, Some(1));
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn nominal_chain(
    measured: &[Transform],
    nominal_values: &[Option<Transform>],
    tol: &Tolerances,
) -> Result<Vec<Finding>, TransformError> {
    crate::observe::check("nominal_chain", &[measured], || {
        let mut findings = Vec::new();
        for (hop, (edge, expected)) in measured.iter().zip(nominal_values).enumerate() {
            if let Some(expected) = expected {
                findings.extend(
                    nominal(edge, expected, tol)?
                        .into_iter()
                        .map(|f| f.at_hop(hop)),
                );
            }
        }
        Ok(findings)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mount() -> Transform {
        Transform::builder("base_link", "camera_link")
            .rpy(0.1, 0.2, 0.3)
            .translation_m([0.1, 0.0, 0.3])
            .build()
            .unwrap()
    }

    #[test]
    fn a_correct_pair_is_silent_and_a_doubly_inverted_one_is_not() {
        let tol = Tolerances::default();
        let good = mount().inverse().unwrap();
        assert!(published_pair(&mount(), &good, &tol).unwrap().is_empty());
        // b_from_a that actually holds a_from_b's numbers.
        let bad = Transform::builder("camera_link", "base_link")
            .rpy(0.1, 0.2, 0.3)
            .translation_m([0.1, 0.0, 0.3])
            .build()
            .unwrap();
        let findings = published_pair(&mount(), &bad, &tol).unwrap();
        assert_eq!(findings.len(), 2);
        assert!(findings[0].measured > 0.1);
    }

    #[test]
    fn two_paths_must_agree() {
        let tol = Tolerances::default();
        let a_from_b = Transform::builder("a", "b")
            .translation_m([1.0, 0.0, 0.0])
            .build()
            .unwrap();
        let b_from_c = Transform::builder("b", "c")
            .rpy(0.0, 0.0, 1.0)
            .build()
            .unwrap();
        let direct = a_from_b.compose(&b_from_c).unwrap();
        assert!(
            two_paths(&[a_from_b.clone(), b_from_c.clone()], &[direct], &tol)
                .unwrap()
                .is_empty()
        );
        let off = Transform::builder("a", "c")
            .rpy(0.0, 0.0, 1.0)
            .build()
            .unwrap();
        let findings = two_paths(&[a_from_b, b_from_c], &[off], &tol).unwrap();
        assert_eq!(findings.len(), 1);
        assert!((findings[0].measured - 1.0).abs() < 1e-12);
    }

    #[test]
    fn nominal_catches_a_valid_but_wrong_rotation() {
        let tol = Tolerances::default();
        let transposed = Transform::builder("base_link", "camera_link")
            .matrix3_row_major({
                let m = mount().linear().transpose();
                std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
            })
            .translation_m([0.1, 0.0, 0.3])
            .build()
            .unwrap();
        assert!(nominal(&mount(), &mount(), &tol).unwrap().is_empty());
        let findings = nominal(&transposed, &mount(), &tol).unwrap();
        assert_eq!(findings.len(), 1);
        assert_eq!(findings[0].check, CheckKind::Nominal);
    }

    #[test]
    fn identity_reports_residuals() {
        let loop_closure = Transform::builder("a", "b")
            .translation_m([0.0, 0.002, 0.0])
            .build()
            .unwrap();
        let findings = identity(&loop_closure, &Tolerances::default());
        assert_eq!(findings.len(), 1);
        assert!((findings[0].measured - 0.002).abs() < 1e-15);
    }
}
