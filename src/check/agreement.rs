//! Agreement between implementations: the same chain by a hand-built 4x4 product, by
//! nalgebra and by glam. A test oracle, and a check a user can call on a suspicious chain
//! (it is not run on every lookup).

use serde::Serialize;

use super::{CheckKind, Finding, Severity, Tolerances, compose_chain};
use crate::transform::{Transform, TransformError};

/// The three results and how far apart they are.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgreementReport {
    /// The hand-built product, row-major, translation in metres.
    pub hand_built: [[f64; 4]; 4],
    /// The nalgebra `Matrix4` product, row-major.
    pub nalgebra: [[f64; 4]; 4],
    /// The glam `DAffine3` product, row-major.
    pub glam: [[f64; 4]; 4],
    /// The largest element-wise difference between any two of them.
    pub max_difference: f64,
    /// A finding when `max_difference` exceeds the tolerance.
    pub findings: Vec<Finding>,
}

// What the observation spine reports of this check: its findings.
impl AsRef<[Finding]> for AgreementReport {
    fn as_ref(&self) -> &[Finding] {
        &self.findings
    }
}

fn hand_built_product(chain: &[Transform]) -> [[f64; 4]; 4] {
    let mut acc = [[0.0; 4]; 4];
    for (i, row) in acc.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for edge in chain {
        let m = edge.to_rows4();
        let mut next = [[0.0; 4]; 4];
        for (r, next_row) in next.iter_mut().enumerate() {
            for (c, cell) in next_row.iter_mut().enumerate() {
                *cell = (0..4).map(|k| acc[r][k] * m[k][c]).sum();
            }
        }
        acc = next;
    }
    acc
}

fn rows_of_daffine3(a: &glam::DAffine3) -> [[f64; 4]; 4] {
    let cols = glam::DMat4::from(*a).to_cols_array_2d();
    std::array::from_fn(|r| std::array::from_fn(|c| cols[c][r]))
}

/// Composes `chain` (composition order) three ways and reports the largest difference.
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
/// use frame_audit::{check, Transform};
/// let base_from_arm = Transform::builder("base", "arm").rpy(0.1, 0.2, 0.3).build()?;
/// let arm_from_tool = Transform::builder("arm", "tool").translation_m([0.0, 0.0, 0.4]).build()?;
/// let report = check::agreement(&[base_from_arm, arm_from_tool], &check::Tolerances::default())?;
/// assert!(report.max_difference < 1e-12 && report.findings.is_empty());
/// assert!(check::agreement(&[], &check::Tolerances::default()).is_err());
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn agreement(chain: &[Transform], tol: &Tolerances) -> Result<AgreementReport, TransformError> {
    crate::observe::check("agreement", &[chain], || {
        let composed = compose_chain(chain)?;
        let hand_built = hand_built_product(chain);
        let nalgebra_product = chain
            .iter()
            .fold(nalgebra::Matrix4::identity(), |acc, edge| {
                acc * edge.to_matrix4()
            });
        let nalgebra: [[f64; 4]; 4] =
            std::array::from_fn(|r| std::array::from_fn(|c| nalgebra_product[(r, c)]));
        let glam_product = chain.iter().fold(glam::DAffine3::IDENTITY, |acc, edge| {
            acc * edge.to_daffine3()
        });
        let glam = rows_of_daffine3(&glam_product);
        let mut max_difference = 0.0f64;
        for r in 0..4 {
            for c in 0..4 {
                let values = [hand_built[r][c], nalgebra[r][c], glam[r][c]];
                let spread = values.iter().cloned().fold(f64::MIN, f64::max)
                    - values.iter().cloned().fold(f64::MAX, f64::min);
                max_difference = max_difference.max(spread);
            }
        }
        let mut findings = Vec::new();
        if max_difference.is_nan() || max_difference > tol.agreement {
            findings.push(Finding::new(
                CheckKind::Agreement,
                Severity::Error,
                &composed,
                max_difference,
                tol.agreement,
                format!(
                    "{} differs by up to {max_difference:.3e} between the hand-built 4x4 product, \
                     nalgebra and glam (> {:.0e}); the chain is numerically ill-conditioned or \
                     holds extreme values",
                    composed.label().name(),
                    tol.agreement
                ),
            ));
        }
        Ok(AgreementReport {
            hand_built,
            nalgebra,
            glam,
            max_difference,
            findings,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_implementations_agree_with_the_composition() {
        let chain = vec![
            Transform::builder("a", "b")
                .rpy(0.4, -0.2, 1.0)
                .translation_m([1.0, 2.0, 3.0])
                .build()
                .unwrap(),
            Transform::builder("b", "c")
                .quat_xyzw([0.1, 0.2, 0.3, 0.9])
                .translation([50.0, 0.0, -20.0], crate::LengthUnit::Millimeter)
                .build()
                .unwrap(),
        ];
        let report = agreement(&chain, &Tolerances::default()).unwrap();
        assert!(report.findings.is_empty());
        assert!(report.max_difference < 1e-14);
        let composed = compose_chain(&chain).unwrap().to_rows4();
        let largest = composed
            .iter()
            .flatten()
            .zip(report.glam.iter().flatten())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(largest < 1e-14);
    }
}
