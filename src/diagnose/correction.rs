//! Applying and undoing one mistake on one edge's value `parent_from_child`.
//!
//! `undo` answers "if the stored value holds this mistake, what is the true value?";
//! `apply` answers "if this is the true value, what did a program that made the mistake
//! use?". For a self-inverse mistake (an inversion, a transpose, a flip) the two agree.

use nalgebra::UnitQuaternion;
use serde::Serialize;

use super::mistake::{Axis, EdgeSide, Mistake};
use super::provenance::{AngleUnit, EdgeProvenance, RotationForm};
use crate::convention;
use crate::tree::Pose;

/// One mistake on one edge, with the parameter that picks its variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct Candidate {
    /// The mistake.
    pub mistake: Mistake,
    /// The negated axis, for [`Mistake::LeftHandedFlip`].
    pub axis: Option<Axis>,
    /// The optical end of the edge, for [`Mistake::OpticalAsBody`] and
    /// [`Mistake::BodyAsOptical`].
    pub side: Option<EdgeSide>,
}

impl Candidate {
    /// A mistake without a variant parameter.
    pub const fn plain(mistake: Mistake) -> Candidate {
        Candidate {
            mistake,
            axis: None,
            side: None,
        }
    }
}

/// The closed-form candidates for the edge `parent -> child` (every mistake but
/// [`Mistake::StaleTimestamp`], which is a search over the edge's samples).
pub(crate) fn closed_form_candidates(
    parent: &str,
    child: &str,
    provenance: Option<&EdgeProvenance>,
) -> Vec<Candidate> {
    let mut out = Vec::with_capacity(20);
    let rotation = provenance.and_then(|p| p.rotation.as_ref());
    // The optical rotation belongs at the optical end; with no optical name at the
    // parent, the child end (where a camera driver publishes it).
    let side = if convention::optical_stem(parent).is_some()
        && convention::optical_stem(child).is_none()
    {
        EdgeSide::Parent
    } else {
        EdgeSide::Child
    };
    for mistake in Mistake::ALL {
        match mistake {
            Mistake::StaleTimestamp => {}
            Mistake::LeftHandedFlip => out.extend(Axis::ALL.map(|axis| Candidate {
                mistake,
                axis: Some(axis),
                side: None,
            })),
            Mistake::OpticalAsBody | Mistake::BodyAsOptical => out.push(Candidate {
                mistake,
                axis: None,
                side: Some(side),
            }),
            Mistake::QuaternionWxyzAsXyzw | Mistake::QuaternionXyzwAsWxyz => {
                if matches!(rotation, None | Some(RotationForm::Quaternion { .. })) {
                    out.push(Candidate::plain(mistake));
                }
            }
            Mistake::DegreesAsRadians => {
                if matches!(rotation, Some(RotationForm::Rpy { .. })) {
                    out.push(Candidate::plain(mistake));
                }
            }
            Mistake::WrongMultiplicationOrder => {
                if provenance.is_some_and(|p| p.composed_from.is_some()) {
                    out.push(Candidate::plain(mistake));
                }
            }
            _ => out.push(Candidate::plain(mistake)),
        }
    }
    out
}

fn rotation_only(rotation_xyzw: [f64; 4]) -> Pose {
    Pose {
        rotation_xyzw,
        translation_m: [0.0; 3],
    }
}

fn quaternion_of(q: UnitQuaternion<f64>) -> [f64; 4] {
    [q.i, q.j, q.k, q.w]
}

/// `body_from_optical` (REP 103) as a quaternion `[x, y, z, w]`: the rotation
/// `rpy(-pi/2, 0, -pi/2)` that camera drivers publish (checked against
/// [`convention::body_from_optical`] in the tests).
pub(crate) const fn body_from_optical_xyzw() -> [f64; 4] {
    [-0.5, 0.5, -0.5, 0.5]
}

fn conjugate(q: [f64; 4]) -> [f64; 4] {
    [-q[0], -q[1], -q[2], q[3]]
}

fn rpy_xyzw(rpy_rad: [f64; 3]) -> [f64; 4] {
    quaternion_of(UnitQuaternion::from_euler_angles(
        rpy_rad[0], rpy_rad[1], rpy_rad[2],
    ))
}

fn scaled_translation(pose: &Pose, scale: f64) -> Pose {
    Pose {
        rotation_xyzw: pose.rotation_xyzw,
        translation_m: pose.translation_m.map(|v| v * scale),
    }
}

fn flipped(pose: &Pose, axis: Axis) -> Pose {
    // Mirroring both frames in the plane normal to `axis` keeps the rotation proper: the
    // rotation axis is mirrored and the angle reversed, so the quaternion keeps its
    // `axis` component and negates the other two.
    let a = axis.index();
    let mut q = pose.rotation_xyzw;
    let mut t = pose.translation_m;
    for (i, v) in q.iter_mut().take(3).enumerate() {
        if i != a {
            *v = -*v;
        }
    }
    t[a] = -t[a];
    Pose {
        rotation_xyzw: q,
        translation_m: t,
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Way {
    Undo,
    Apply,
}

/// The true value of an edge whose stored value `stored` holds `candidate`, or `None`
/// when the candidate does not apply (a search, or missing provenance).
pub fn undo(
    candidate: &Candidate,
    stored: &Pose,
    provenance: Option<&EdgeProvenance>,
) -> Option<Pose> {
    transform(candidate, stored, provenance, Way::Undo)
}

/// What a program that makes `candidate` uses for an edge whose true value is
/// `true_value`, or `None` when the candidate does not apply.
pub fn apply(
    candidate: &Candidate,
    true_value: &Pose,
    provenance: Option<&EdgeProvenance>,
) -> Option<Pose> {
    transform(candidate, true_value, provenance, Way::Apply)
}

fn transform(
    candidate: &Candidate,
    value: &Pose,
    provenance: Option<&EdgeProvenance>,
    way: Way,
) -> Option<Pose> {
    let q = value.rotation_xyzw;
    let undoing = way == Way::Undo;
    Some(match candidate.mistake {
        Mistake::InvertedEdge => value.inverse(),
        Mistake::RotationTransposed => Pose {
            rotation_xyzw: conjugate(q),
            translation_m: value.translation_m,
        },
        Mistake::TranslationMmAsM
        | Mistake::TranslationCmAsM
        | Mistake::TranslationInchesAsM
        | Mistake::TranslationMAsMm
        | Mistake::TranslationMAsCm
        | Mistake::TranslationMAsInches => {
            let scale = candidate.mistake.translation_scale()?;
            scaled_translation(value, if undoing { 1.0 / scale } else { scale })
        }
        Mistake::OpticalAsBody | Mistake::BodyAsOptical => {
            let body_from_optical = body_from_optical_xyzw();
            // optical_as_body lost body_from_optical; body_as_optical gained it.
            let missing = candidate.mistake == Mistake::OpticalAsBody;
            let fix = if missing == undoing {
                body_from_optical
            } else {
                conjugate(body_from_optical)
            };
            match candidate.side? {
                // stored = true * optical_from_body (missing) at the child end.
                EdgeSide::Child => value.compose(&rotation_only(fix)),
                // stored = body_from_optical * true (missing) at the parent end.
                EdgeSide::Parent => rotation_only(conjugate(fix)).compose(value),
            }
        }
        Mistake::LeftHandedFlip => flipped(value, candidate.axis?),
        Mistake::QuaternionWxyzAsXyzw => {
            // Written [w, x, y, z], read as [x, y, z, w]: stored = (w, x, y, z).
            let [a, b, c, d] = q;
            Pose {
                rotation_xyzw: if undoing { [b, c, d, a] } else { [d, a, b, c] },
                translation_m: value.translation_m,
            }
        }
        Mistake::QuaternionXyzwAsWxyz => {
            // Written [x, y, z, w], read as [w, x, y, z]: stored = (y, z, w, x).
            let [a, b, c, d] = q;
            Pose {
                rotation_xyzw: if undoing { [d, a, b, c] } else { [b, c, d, a] },
                translation_m: value.translation_m,
            }
        }
        Mistake::WrongMultiplicationOrder => {
            let parts = provenance?.composed_from?;
            if undoing {
                parts.first.compose(&parts.second)
            } else {
                parts.second.compose(&parts.first)
            }
        }
        Mistake::TranslationInChildFrame => {
            let t = value.translation_m;
            let translation_m = if undoing {
                value.rotate(t)
            } else {
                rotation_only(conjugate(q)).rotate(t)
            };
            Pose {
                rotation_xyzw: q,
                translation_m,
            }
        }
        Mistake::DegreesAsRadians => {
            let Some(RotationForm::Rpy { values, unit }) = provenance?.rotation else {
                return None;
            };
            // Undo needs numbers declared as radians (they were degrees); apply needs
            // numbers declared as degrees (a program read them as radians).
            let rpy_rad = match (way, unit) {
                (Way::Undo, AngleUnit::Rad) => values.map(f64::to_radians),
                (Way::Apply, AngleUnit::Deg) => values,
                _ => return None,
            };
            Pose {
                rotation_xyzw: rpy_xyzw(rpy_rad),
                translation_m: value.translation_m,
            }
        }
        Mistake::StaleTimestamp => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Transform;

    fn pose(rpy: [f64; 3], t: [f64; 3]) -> Pose {
        Pose {
            rotation_xyzw: rpy_xyzw(rpy),
            translation_m: t,
        }
    }

    fn same_map(a: &Pose, b: &Pose) -> bool {
        [[0.3, -0.2, 1.1], [0.0; 3], [-2.0, 0.5, 0.1]]
            .iter()
            .all(|&p| {
                let (x, y) = (a.apply_point(p), b.apply_point(p));
                (0..3).all(|i| (x[i] - y[i]).abs() < 1e-12)
            })
    }

    #[test]
    fn undo_inverts_apply_for_every_candidate() {
        let value = pose([0.3, -0.4, 1.2], [0.2, -0.1, 0.7]);
        let provenance = EdgeProvenance {
            rotation: None,
            composed_from: None,
        };
        for parent in ["base_link", "camera_optical_frame"] {
            for c in closed_form_candidates(parent, "child", Some(&provenance)) {
                let Some(applied) = apply(&c, &value, Some(&provenance)) else {
                    continue;
                };
                let back = undo(&c, &applied, Some(&provenance)).unwrap();
                assert!(same_map(&back, &value), "{c:?}");
            }
        }
    }

    #[test]
    fn rpy_matches_the_transform_builder() {
        let (r, p, y) = (0.3, -0.4, 1.2);
        let built = Transform::builder("a", "b").rpy(r, p, y).build().unwrap();
        let ours = pose([r, p, y], [0.0; 3]);
        let v = [0.3, -0.7, 0.2];
        let (a, b) = (built.apply_vector(v), ours.rotate(v));
        assert!((0..3).all(|i| (a[i] - b[i]).abs() < 1e-12));
    }

    #[test]
    fn the_optical_quaternion_is_rep_103() {
        let rows = convention::body_from_optical();
        let q = rotation_only(body_from_optical_xyzw());
        for (c, axis) in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
            .iter()
            .enumerate()
        {
            let image = q.rotate(*axis);
            assert!(
                (0..3).all(|r| (image[r] - rows[r][c]).abs() < 1e-15),
                "column {c}"
            );
        }
        let forward = q.rotate([0.0, 0.0, 1.0]);
        let right = q.rotate([1.0, 0.0, 0.0]);
        assert!((forward[0] - 1.0).abs() < 1e-12 && (right[1] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_missing_optical_rotation_is_restored_at_the_child_end() {
        let stored = Pose::IDENTITY; // camera_link -> camera_optical_frame with nothing
        let c = Candidate {
            mistake: Mistake::OpticalAsBody,
            axis: None,
            side: Some(EdgeSide::Child),
        };
        let fixed = undo(&c, &stored, None).unwrap();
        assert_eq!(fixed.rotation_xyzw, body_from_optical_xyzw());
    }

    #[test]
    fn quaternion_misreads_match_the_builder_orders() {
        let truth = Transform::builder("a", "b")
            .rpy(0.3, -0.4, 1.2)
            .build()
            .unwrap();
        let [x, y, z, w] = truth.rotation().unwrap().coords.into();
        // A file that wrote wxyz, read as xyzw.
        let misread = Transform::builder("a", "b")
            .quat_xyzw([w, x, y, z])
            .build()
            .unwrap();
        let stored = Pose {
            rotation_xyzw: misread.rotation().unwrap().coords.into(),
            translation_m: [0.0; 3],
        };
        let fixed = undo(
            &Candidate::plain(Mistake::QuaternionWxyzAsXyzw),
            &stored,
            None,
        )
        .unwrap();
        let v = [0.1, 0.9, -0.3];
        let (a, b) = (fixed.rotate(v), truth.apply_vector(v));
        assert!((0..3).all(|i| (a[i] - b[i]).abs() < 1e-12));
    }
}
