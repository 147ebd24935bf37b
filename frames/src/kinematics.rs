//! The Euler-rate maps shared by plant and controller (docs/paper-notes.md 2 and 9,
//! docs/frames.md): body angular velocity ω = W(η) η̇ under each plant model.

use nalgebra::Matrix3;
use scenario::PlantModel;

/// sin and cos of roll φ and pitch θ, on which every W(η) depends (yaw does not enter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltTrig {
    pub sphi: f64,
    pub cphi: f64,
    pub stheta: f64,
    pub ctheta: f64,
}

impl TiltTrig {
    #[inline]
    pub fn of(phi: f64, theta: f64) -> Self {
        let (sphi, cphi) = phi.sin_cos();
        let (stheta, ctheta) = theta.sin_cos();
        Self {
            sphi,
            cphi,
            stheta,
            ctheta,
        }
    }

    /// The trig of (φ, θ) = (φ₀ + Δφ, θ₀ + Δθ), from `self` at (φ₀, θ₀): see
    /// [`sin_cos_near`].
    #[inline]
    pub fn near(&self, phi: f64, theta: f64, d_phi: f64, d_theta: f64) -> Self {
        let (sphi, cphi) = sin_cos_near(phi, (self.sphi, self.cphi), d_phi);
        let (stheta, ctheta) = sin_cos_near(theta, (self.stheta, self.ctheta), d_theta);
        Self {
            sphi,
            cphi,
            stheta,
            ctheta,
        }
    }

    /// W(η) of `model`: [`euler_rate_matrix`] for `paper`, [`rigid_body_rate_matrix`] for
    /// `rigid-body`.
    #[inline]
    pub fn rate_matrix(&self, model: PlantModel) -> Matrix3<f64> {
        let t = self;
        match model {
            PlantModel::Paper => euler_rate_matrix(t.sphi, t.cphi, t.stheta, t.ctheta),
            PlantModel::RigidBody => rigid_body_rate_matrix(t.sphi, t.cphi, t.stheta, t.ctheta),
        }
    }

    /// W(η)⁻¹ of `model` (cos θ ≠ 0 for `paper`, cos φ ≠ 0 for `rigid-body`).
    #[inline]
    pub fn rate_matrix_inverse(&self, model: PlantModel) -> Matrix3<f64> {
        let t = self;
        match model {
            PlantModel::Paper => euler_rate_matrix_inverse(t.sphi, t.cphi, t.stheta, t.ctheta),
            PlantModel::RigidBody => {
                rigid_body_rate_matrix_inverse(t.sphi, t.cphi, t.stheta, t.ctheta)
            }
        }
    }
}

/// The largest step [rad] that [`sin_cos_near`] takes by angle addition: there the series'
/// first dropped terms, δ⁶/720 and δ⁷/5040, stay below 10⁻¹⁹.
pub const NEAR_ANGLE_STEP: f64 = 1.0 / 512.0;

/// (sin α, cos α) for α = α₀ + δ, given (sin α₀, cos α₀) = `base`: by angle addition with
/// cos δ − 1 and sin δ from their Taylor series when |δ| ≤ [`NEAR_ANGLE_STEP`], else
/// `alpha.sin_cos()`. Within 4 ε of the library's value (the bound its test holds), at about a
/// fifth of its instructions: the RK4 stages of the plant turn the tick's attitude by
/// h φ̇ ≈ 10⁻³ rad.
#[inline]
pub fn sin_cos_near(alpha: f64, base: (f64, f64), delta: f64) -> (f64, f64) {
    if delta.abs() > NEAR_ANGLE_STEP || !delta.is_finite() {
        return alpha.sin_cos();
    }
    let (s0, c0) = base;
    let d2 = delta * delta;
    let cos_minus_one = -0.5 * d2 * (1.0 - d2 * (1.0 / 12.0));
    let sin_delta = delta * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * 0.05));
    (
        s0 + (s0 * cos_minus_one + c0 * sin_delta),
        c0 + (c0 * cos_minus_one - s0 * sin_delta),
    )
}

/// The horizontal vector (x, y) turned by yaw ψ about the world z axis, given as
/// (sin ψ, cos ψ): Rz(ψ) (x, y). The `rigid-body` plant turns eq. (4)'s thrust with it
/// (R(η) = Rz(ψ) Rx(−φ) Ry(−θ)); the controller takes eq. (8)'s virtual controls into the
/// yaw frame with (−sin ψ, cos ψ). At ψ = 0 it returns (x, y) to the bit.
#[inline]
pub fn turn_by_yaw(x: f64, y: f64, spsi: f64, cpsi: f64) -> (f64, f64) {
    if spsi == 0.0 && cpsi == 1.0 {
        return (x, y);
    }
    (cpsi * x - spsi * y, spsi * x + cpsi * y)
}

/// W(η) of the `rigid-body` model: the body rates (FLU) of R(η) = Rz(ψ) Rx(−φ) Ry(−θ)
/// (docs/frames.md), taken through the sequence of rotations:
///
/// W = [[−cθ, 0, sθ cφ], [0, −1, −sφ], [sθ, 0, cθ cφ]]; det W = cφ.
#[inline]
pub fn rigid_body_rate_matrix(sphi: f64, cphi: f64, stheta: f64, ctheta: f64) -> Matrix3<f64> {
    Matrix3::new(
        -ctheta,
        0.0,
        stheta * cphi,
        0.0,
        -1.0,
        -sphi,
        stheta,
        0.0,
        ctheta * cphi,
    )
}

/// The inverse of [`rigid_body_rate_matrix`], defined for cos φ ≠ 0:
///
/// W⁻¹ = [[−cθ, 0, sθ], [−tφ sθ, −1, −tφ cθ], [sθ/cφ, 0, cθ/cφ]].
#[inline]
pub fn rigid_body_rate_matrix_inverse(
    sphi: f64,
    cphi: f64,
    stheta: f64,
    ctheta: f64,
) -> Matrix3<f64> {
    // one division, not three: a division costs several multiplications
    let sec_phi = 1.0 / cphi;
    let tan_phi = sphi * sec_phi;
    Matrix3::new(
        -ctheta,
        0.0,
        stheta,
        -tan_phi * stheta,
        -1.0,
        -tan_phi * ctheta,
        stheta * sec_phi,
        0.0,
        ctheta * sec_phi,
    )
}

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
    // one division, not three: a division costs several multiplications
    let sec_theta = 1.0 / ctheta;
    let tan_theta = stheta * sec_theta;
    Matrix3::new(
        1.0,
        sphi * tan_theta,
        cphi * tan_theta,
        0.0,
        cphi,
        -sphi,
        0.0,
        sphi * sec_theta,
        cphi * sec_theta,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Angle addition agrees with the library to a few ulp over the steps it takes, and
    /// falls back to the library beyond them.
    #[test]
    fn sin_cos_near_agrees_with_sin_cos() {
        let mut worst: f64 = 0.0;
        for i in 0..2000 {
            let base = -3.0 + 6.0 * f64::from(i) / 2000.0;
            for j in -16..=16 {
                let delta = NEAR_ANGLE_STEP * f64::from(j) / 16.0 * 1.01;
                let alpha = base + delta;
                let (s, c) = sin_cos_near(alpha, base.sin_cos(), delta);
                let (s_lib, c_lib) = alpha.sin_cos();
                if delta.abs() > NEAR_ANGLE_STEP {
                    assert_eq!(
                        (s, c),
                        (s_lib, c_lib),
                        "beyond the step the library answers"
                    );
                    continue;
                }
                worst = worst.max((s - s_lib).abs()).max((c - c_lib).abs());
            }
        }
        // sin and cos are at most 1, so 4 ulp of 1 bounds a few ulp of each
        assert!(worst <= 4.0 * f64::EPSILON, "largest difference {worst:e}");
        assert_eq!(
            sin_cos_near(0.5, 0.5f64.sin_cos(), f64::NAN),
            0.5f64.sin_cos()
        );
    }

    #[test]
    fn inverse_is_inverse() {
        for &(phi, theta) in &[(0.0, 0.0), (0.3, -0.2), (-1.0, 1.2), (0.01, -1.4)] {
            let (sp, cp) = f64::sin_cos(phi);
            let (st, ct) = f64::sin_cos(theta);
            let w = euler_rate_matrix(sp, cp, st, ct);
            let wi = euler_rate_matrix_inverse(sp, cp, st, ct);
            let err = (w * wi - Matrix3::identity()).abs().max();
            assert!(err < 1e-12, "phi {phi} theta {theta}: |W W⁻¹ − I| = {err}");
            let t = TiltTrig::of(phi, theta);
            for model in [PlantModel::Paper, PlantModel::RigidBody] {
                let err = (t.rate_matrix(model) * t.rate_matrix_inverse(model)
                    - Matrix3::identity())
                .abs()
                .max();
                assert!(err < 1e-12, "{model:?} phi {phi} theta {theta}: {err}");
            }
        }
    }
}
