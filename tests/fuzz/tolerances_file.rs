//! Any bytes as a tolerances file (`--tolerances FILE` on check, bag, lookup, trace,
//! diagnose and replay): a typed error or tolerances, never a panic; tolerances that read
//! hold no negative or non-finite number and a positive robot extent, and the same text
//! reads the same twice.

use frame_audit::check::{Tolerances, tolerances_from_str};

pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let base = Tolerances::default();
    let Ok(read) = tolerances_from_str("fuzz.yaml", text, &base) else {
        return;
    };
    let lengths = [
        read.identity_m,
        read.identity_rad,
        read.nominal_m,
        read.nominal_rad,
        read.determinant,
        read.orthonormality,
        read.inverse_round_trip,
        read.distance_relative,
        read.quaternion_norm,
        read.typical_offset_m,
        read.known_point_m,
        read.convention_rad,
        read.agreement,
    ];
    assert!(
        lengths.iter().all(|v| v.is_finite() && *v >= 0.0),
        "{read:?}"
    );
    assert!(
        read.robot_extent_m.is_finite() && read.robot_extent_m > 0.0,
        "{read:?}"
    );
    assert!(
        read.max_age_ns >= 0
            && read.max_future_ns >= 0
            && read.max_skew_ns >= 0
            && read.clock_domain_gap_ns >= 0,
        "{read:?}"
    );
    assert_eq!(
        tolerances_from_str("fuzz.yaml", text, &base).ok(),
        Some(read)
    );
}
