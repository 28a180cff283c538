//! The catalogue of mistake hypotheses: what can be wrong with one edge, by name.
//!
//! The names are the ones used in JSON, in the text output and in recordings; they are
//! fixed by the project's issue 10 and must not change.

use std::fmt;

use serde::Serialize;

/// One kind of mistake an edge can hold (or a program can make when it uses the edge).
///
/// Each mistake is stated as what happened to the true `parent_from_child`; the
/// diagnosis undoes it (when the stored data holds the mistake) or redoes it (when the
/// stored data is right and the program misused it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Mistake {
    /// The edge holds `child_from_parent` (or its parent and child names are swapped).
    InvertedEdge,
    /// The rotation is the transpose (inverse) of the true one; the translation is right.
    RotationTransposed,
    /// Millimetre numbers declared as metres (1000 times too long).
    TranslationMmAsM,
    /// Centimetre numbers declared as metres (100 times too long).
    TranslationCmAsM,
    /// Inch numbers declared as metres (39.37 times too long).
    TranslationInchesAsM,
    /// Metre numbers declared as millimetres (1000 times too short).
    TranslationMAsMm,
    /// Metre numbers declared as centimetres (100 times too short).
    TranslationMAsCm,
    /// Metre numbers declared as inches (39.37 times too short).
    TranslationMAsInches,
    /// A camera optical frame treated as a body frame: the REP 103 rotation is missing.
    OpticalAsBody,
    /// A body frame treated as an optical frame: the REP 103 rotation is applied twice.
    BodyAsOptical,
    /// One axis negated (data from a left-handed tool read as right-handed); the axis is
    /// a parameter.
    LeftHandedFlip,
    /// A quaternion written `[w, x, y, z]` read as `[x, y, z, w]`.
    QuaternionWxyzAsXyzw,
    /// A quaternion written `[x, y, z, w]` read as `[w, x, y, z]`.
    QuaternionXyzwAsWxyz,
    /// The edge's provenance says it was composed as `A * B`; it holds `B * A`.
    WrongMultiplicationOrder,
    /// The translation is expressed in the child frame instead of the parent frame.
    TranslationInChildFrame,
    /// Roll-pitch-yaw numbers in degrees read as radians.
    DegreesAsRadians,
    /// The edge evaluated at another stamp of its buffer (in particular its newest
    /// sample, when the query time is past the edge's data).
    StaleTimestamp,
}

impl Mistake {
    /// The whole catalogue, in the order ties are broken (simpler explanations first).
    pub const ALL: [Mistake; 17] = [
        Mistake::InvertedEdge,
        Mistake::RotationTransposed,
        Mistake::TranslationMmAsM,
        Mistake::TranslationCmAsM,
        Mistake::TranslationInchesAsM,
        Mistake::TranslationMAsMm,
        Mistake::TranslationMAsCm,
        Mistake::TranslationMAsInches,
        Mistake::OpticalAsBody,
        Mistake::BodyAsOptical,
        Mistake::LeftHandedFlip,
        Mistake::QuaternionWxyzAsXyzw,
        Mistake::QuaternionXyzwAsWxyz,
        Mistake::WrongMultiplicationOrder,
        Mistake::TranslationInChildFrame,
        Mistake::DegreesAsRadians,
        Mistake::StaleTimestamp,
    ];

    /// The mistake's name as it appears in JSON and recordings, e.g. `"inverted_edge"`.
    pub const fn name(self) -> &'static str {
        match self {
            Mistake::InvertedEdge => "inverted_edge",
            Mistake::RotationTransposed => "rotation_transposed",
            Mistake::TranslationMmAsM => "translation_mm_as_m",
            Mistake::TranslationCmAsM => "translation_cm_as_m",
            Mistake::TranslationInchesAsM => "translation_inches_as_m",
            Mistake::TranslationMAsMm => "translation_m_as_mm",
            Mistake::TranslationMAsCm => "translation_m_as_cm",
            Mistake::TranslationMAsInches => "translation_m_as_inches",
            Mistake::OpticalAsBody => "optical_as_body",
            Mistake::BodyAsOptical => "body_as_optical",
            Mistake::LeftHandedFlip => "left_handed_flip",
            Mistake::QuaternionWxyzAsXyzw => "quaternion_wxyz_as_xyzw",
            Mistake::QuaternionXyzwAsWxyz => "quaternion_xyzw_as_wxyz",
            Mistake::WrongMultiplicationOrder => "wrong_multiplication_order",
            Mistake::TranslationInChildFrame => "translation_in_child_frame",
            Mistake::DegreesAsRadians => "degrees_as_radians",
            Mistake::StaleTimestamp => "stale_timestamp",
        }
    }

    /// The mistake with this name, if it is one.
    pub fn from_name(name: &str) -> Option<Mistake> {
        Mistake::ALL.into_iter().find(|m| m.name() == name)
    }

    /// For the unit mistakes: how many times too long the stored translation is
    /// (`1000` for millimetres read as metres, `0.001` for the reverse).
    pub fn translation_scale(self) -> Option<f64> {
        const INCHES_PER_M: f64 = 1.0 / 0.0254;
        match self {
            Mistake::TranslationMmAsM => Some(1000.0),
            Mistake::TranslationCmAsM => Some(100.0),
            Mistake::TranslationInchesAsM => Some(INCHES_PER_M),
            Mistake::TranslationMAsMm => Some(0.001),
            Mistake::TranslationMAsCm => Some(0.01),
            Mistake::TranslationMAsInches => Some(0.0254),
            _ => None,
        }
    }
}

impl Mistake {
    /// For the unit mistakes: the unit the numbers were written in and the one they were
    /// declared in, as people write them (`("in", "m")` for inch numbers declared as
    /// metres).
    pub fn unit_reading(self) -> Option<(&'static str, &'static str)> {
        match self {
            Mistake::TranslationMmAsM => Some(("mm", "m")),
            Mistake::TranslationCmAsM => Some(("cm", "m")),
            Mistake::TranslationInchesAsM => Some(("in", "m")),
            Mistake::TranslationMAsMm => Some(("m", "mm")),
            Mistake::TranslationMAsCm => Some(("m", "cm")),
            Mistake::TranslationMAsInches => Some(("m", "in")),
            _ => None,
        }
    }
}

impl fmt::Display for Mistake {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A coordinate axis (for [`Mistake::LeftHandedFlip`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// The three axes.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// Index into `[x, y, z]`.
    pub const fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        })
    }
}

/// Which end of an edge the optical frame is at (for [`Mistake::OpticalAsBody`] and
/// [`Mistake::BodyAsOptical`]): the REP 103 rotation belongs on that side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum EdgeSide {
    /// The child frame is the camera frame (`camera_link -> camera_optical_frame`).
    Child,
    /// The parent frame is the camera frame (`camera_optical_frame -> marker`).
    Parent,
}

impl fmt::Display for EdgeSide {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            EdgeSide::Child => "child",
            EdgeSide::Parent => "parent",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_match_serde() {
        for mistake in Mistake::ALL {
            assert_eq!(Mistake::from_name(mistake.name()), Some(mistake));
            let json = serde_json::to_string(&mistake).unwrap();
            assert_eq!(json, format!("\"{}\"", mistake.name()));
        }
        assert_eq!(Mistake::from_name("inverted"), None);
    }

    #[test]
    fn unit_scales_come_in_reciprocal_pairs() {
        let pairs = [
            (Mistake::TranslationMmAsM, Mistake::TranslationMAsMm),
            (Mistake::TranslationCmAsM, Mistake::TranslationMAsCm),
            (Mistake::TranslationInchesAsM, Mistake::TranslationMAsInches),
        ];
        for (a, b) in pairs {
            let product = a.translation_scale().unwrap() * b.translation_scale().unwrap();
            assert!((product - 1.0).abs() < 1e-12, "{a} * {b} = {product}");
        }
    }
}
