//! The few 3x3 operations the closed form and the Monte Carlo run need, on plain row-major
//! arrays (`m[row][column]`), so a chain of ten edges stays in registers and on the stack.

use nalgebra::{Matrix3, SymmetricEigen};

/// A row-major 3x3 matrix.
pub(crate) type Mat3 = [[f64; 3]; 3];

pub(crate) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
pub(crate) const ZERO: Mat3 = [[0.0; 3]; 3];

/// The rotation matrix of a unit quaternion `[x, y, z, w]`.
pub(crate) fn from_quat_xyzw(q: [f64; 4]) -> Mat3 {
    let [x, y, z, w] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

#[inline(always)]
pub(crate) fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = ZERO;
    for (i, row) in out.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}

#[inline(always)]
pub(crate) fn transpose(a: &Mat3) -> Mat3 {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}

#[inline(always)]
pub(crate) fn apply(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

pub(crate) fn scale(a: &Mat3, s: f64) -> Mat3 {
    a.map(|row| row.map(|x| x * s))
}

pub(crate) fn add(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = *a;
    for (i, row) in out.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell += b[i][j];
        }
    }
    out
}

/// `[v]x`, the matrix with `[v]x w = v x w`.
pub(crate) fn skew(v: [f64; 3]) -> Mat3 {
    [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]]
}

/// `a aᵀ`.
pub(crate) fn outer_self(a: &Mat3) -> Mat3 {
    mul(a, &transpose(a))
}

#[cfg(test)]
pub(crate) fn trace(a: &Mat3) -> f64 {
    a[0][0] + a[1][1] + a[2][2]
}

fn to_nalgebra(a: &Mat3) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| a[i][j])
}

/// The eigenvalues of a symmetric matrix, largest first, with their unit eigenvectors as
/// the columns of a proper rotation (determinant +1).
pub(crate) fn symmetric_eigen(a: &Mat3) -> ([f64; 3], Mat3) {
    let eigen = SymmetricEigen::new(to_nalgebra(a));
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eigen.eigenvalues[j].total_cmp(&eigen.eigenvalues[i]));
    let values = order.map(|i| eigen.eigenvalues[i]);
    let mut axes = ZERO;
    for (column, &i) in order.iter().enumerate() {
        for (row, line) in axes.iter_mut().enumerate() {
            line[column] = eigen.eigenvectors[(row, i)];
        }
    }
    if to_nalgebra(&axes).determinant() < 0.0 {
        for line in &mut axes {
            line[2] = -line[2];
        }
    }
    (values, axes)
}

/// The spectral norm (largest singular value).
pub(crate) fn spectral_norm(a: &Mat3) -> f64 {
    let (values, _) = symmetric_eigen(&mul(&transpose(a), a));
    values[0].max(0.0).sqrt()
}

/// The rotation matrix `Exp(theta)`: about `theta` by `|theta|` radians (Rodrigues,
/// `I cos a + [theta]x sin(a)/a + theta thetaᵀ (1 - cos a)/a²`), with the series near zero
/// where `1 - cos` would cancel.
#[inline(always)]
pub(crate) fn exp(theta: [f64; 3]) -> Mat3 {
    let angle2 = theta[0] * theta[0] + theta[1] * theta[1] + theta[2] * theta[2];
    let (c, s_over_a, one_minus_c_over_a2) = if angle2 < 1e-12 {
        (1.0 - angle2 / 2.0, 1.0 - angle2 / 6.0, 0.5 - angle2 / 24.0)
    } else {
        let angle = angle2.sqrt();
        let (s, c) = angle.sin_cos();
        (c, s / angle, (1.0 - c) / angle2)
    };
    let [x, y, z] = theta;
    let k = one_minus_c_over_a2;
    [
        [
            c + k * x * x,
            k * x * y - s_over_a * z,
            k * x * z + s_over_a * y,
        ],
        [
            k * x * y + s_over_a * z,
            c + k * y * y,
            k * y * z - s_over_a * x,
        ],
        [
            k * x * z - s_over_a * y,
            k * y * z + s_over_a * x,
            c + k * z * z,
        ],
    ]
}
