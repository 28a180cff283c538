//! The worked fragments example prints the values the source document prints.

#[path = "../examples/worked_fragments.rs"]
mod worked_fragments;

#[test]
fn fragment_1_determinant_and_round_trip_residual() {
    let one = worked_fragments::round_trip().unwrap();
    assert_eq!(one.determinant, 1.0);
    assert!(one.residual_m < 1e-12, "residual {}", one.residual_m);
    assert!(one.findings.is_empty(), "{:?}", one.findings);
}

#[test]
fn fragment_2_optical_forward_is_body_forward() {
    let two = worked_fragments::optical_to_body().unwrap();
    assert_eq!(two.forward_body, [1.0, 0.0, 0.0]);
    assert_eq!(two.determinant, 1.0);
    assert!(two.findings.is_empty(), "{:?}", two.findings);
}

#[test]
fn the_example_prints_the_documented_lines() {
    let lines = worked_fragments::report().unwrap();
    for expected in [
        "determinant: 1.0",
        "round-trip residual: 0.0",
        "forward in body frame: [1.0, 0.0, 0.0]",
        "valid rotation? det = 1.0",
    ] {
        assert!(
            lines.iter().any(|l| l == expected),
            "missing {expected:?} in {lines:#?}"
        );
    }
}
