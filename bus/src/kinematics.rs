//! The Euler-rate map shared by plant and controller (docs/paper-notes.md 2 and 9).

use nalgebra::Matrix3;

/// W(η) of docs/paper-notes.md 2: body angular velocity ω = W(η) η̇ for roll φ, pitch θ
/// (yaw does not enter). `sin_cos` are (sin φ, cos φ, sin θ, cos θ).
///
/// W = [[1, 0, −sθ], [0, cφ, sφ cθ], [0, −sφ, cφ cθ]].
#[inline]
pub fn euler_rate_matrix(sphi: f64, cphi: f64, stheta: f64, ctheta: f64) -> Matrix3<f64> {
    Matrix3::new(
        1.0,
        0.0,
        -stheta,
        0.0,
        cphi,
        sphi * ctheta,
        0.0,
        -sphi,
        cphi * ctheta,
    )
}

/// W(η)⁻¹ in closed form, defined for cos θ ≠ 0: η̇ = W⁻¹ ω.
///
/// W⁻¹ = [[1, sφ tθ, cφ tθ], [0, cφ, −sφ], [0, sφ/cθ, cφ/cθ]].
#[inline]
pub fn euler_rate_matrix_inverse(sphi: f64, cphi: f64, stheta: f64, ctheta: f64) -> Matrix3<f64> {
    let tan_theta = stheta / ctheta;
    Matrix3::new(
        1.0,
        sphi * tan_theta,
        cphi * tan_theta,
        0.0,
        cphi,
        -sphi,
        0.0,
        sphi / ctheta,
        cphi / ctheta,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_is_inverse() {
        for &(phi, theta) in &[(0.0, 0.0), (0.3, -0.2), (-1.0, 1.2), (0.01, -1.4)] {
            let (sp, cp) = f64::sin_cos(phi);
            let (st, ct) = f64::sin_cos(theta);
            let w = euler_rate_matrix(sp, cp, st, ct);
            let wi = euler_rate_matrix_inverse(sp, cp, st, ct);
            let err = (w * wi - Matrix3::identity()).abs().max();
            assert!(err < 1e-12, "phi {phi} theta {theta}: |W W⁻¹ − I| = {err}");
        }
    }
}
