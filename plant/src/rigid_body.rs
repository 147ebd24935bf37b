//! The rigid body of Section 2: translation eq. (4), rotation eq. (5) with J(η) and
//! C(η, η̇) of eq. (6) as corrected by docs/paper-notes.md 2–3.
//!
//! The torque input τ_η is in generalised (Euler-angle) coordinates, as eq. (5) is written
//! (docs/paper-notes.md 9); body-frame torques τ_b from eq. (1) enter as τ_η = W(η)ᵀ τ_b.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, Section 2.

use bus::kinematics::{euler_rate_matrix, euler_rate_matrix_inverse};
use bus::GRAVITY;
use nalgebra::{Matrix3, Vector3};

/// Generalised forces on the body over one integration stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyInput {
    /// [N] thrust u along the body z axis.
    pub thrust: f64,
    /// [N m] generalised control torques τ_η.
    pub torque: Vector3<f64>,
    /// [N] world-frame disturbance forces ζ of eq. (4).
    pub force_disturbance: Vector3<f64>,
    /// [N m] generalised disturbance torques ξ_η of eq. (5).
    pub torque_disturbance: Vector3<f64>,
    /// [kg] true mass m(t).
    pub mass: f64,
}

/// Eq. (4): world-frame acceleration λ̈ for thrust u at roll φ and pitch θ. Thrust direction
/// (−sθ, cθ sφ, cθ cφ), yaw does not enter (Castillo et al.'s model, docs/paper-notes.md).
#[inline]
pub fn translational_acceleration(
    sphi: f64,
    cphi: f64,
    stheta: f64,
    ctheta: f64,
    input: &BodyInput,
) -> Vector3<f64> {
    let m = input.mass;
    let u = input.thrust;
    Vector3::new(
        (-u * stheta + input.force_disturbance.x) / m,
        (u * ctheta * sphi + input.force_disturbance.y) / m,
        (u * ctheta * cphi + input.force_disturbance.z) / m - GRAVITY,
    )
}

/// Eq. (6), corrected (docs/paper-notes.md 2): J(η) = W(η)ᵀ I W(η), I = diag(I_x, I_y, I_z).
pub fn inertia_matrix(eta: &Vector3<f64>, inertia: &Vector3<f64>) -> Matrix3<f64> {
    let (sphi, cphi) = eta.x.sin_cos();
    let (stheta, ctheta) = eta.y.sin_cos();
    let w = euler_rate_matrix(sphi, cphi, stheta, ctheta);
    w.transpose() * Matrix3::from_diagonal(inertia) * w
}

/// Rotational kinetic energy ½ η̇ᵀ J(η) η̇ = ½ ωᵀ I ω, ω = W η̇ [J].
pub fn rotational_energy(
    eta: &Vector3<f64>,
    eta_dot: &Vector3<f64>,
    inertia: &Vector3<f64>,
) -> f64 {
    let (sphi, cphi) = eta.x.sin_cos();
    let (stheta, ctheta) = eta.y.sin_cos();
    let omega = euler_rate_matrix(sphi, cphi, stheta, ctheta) * eta_dot;
    0.5 * omega.dot(&inertia.component_mul(&omega))
}

/// Eq. (5): η̈ = J⁻¹ (τ_η − C(η, η̇) η̇ + ξ_η), with the Coriolis/centrifugal term derived
/// from J itself (docs/paper-notes.md 3): C η̇ = J̇ η̇ − ½ ∇_η(η̇ᵀ J η̇), so J̇ − 2C is skew.
///
/// With ω = W η̇ and W_φ = ∂W/∂φ, W_θ = ∂W/∂θ (W does not depend on ψ):
/// J̇ η̇ = Ẇᵀ I ω + Wᵀ I Ẇ η̇ and ½ ∂(η̇ᵀ J η̇)/∂η_i = (W_i η̇)ᵀ I ω.
/// J⁻¹ = W⁻¹ I⁻¹ W⁻ᵀ in closed form (defined for cos θ ≠ 0).
#[inline]
pub fn angular_acceleration(
    sphi: f64,
    cphi: f64,
    stheta: f64,
    ctheta: f64,
    eta_dot: &Vector3<f64>,
    inertia: &Vector3<f64>,
    input: &BodyInput,
) -> Vector3<f64> {
    let w = euler_rate_matrix(sphi, cphi, stheta, ctheta);
    let w_phi = Matrix3::new(
        0.0,
        0.0,
        0.0,
        0.0,
        -sphi,
        cphi * ctheta,
        0.0,
        -cphi,
        -sphi * ctheta,
    );
    let w_theta = Matrix3::new(
        0.0,
        0.0,
        -ctheta,
        0.0,
        0.0,
        -sphi * stheta,
        0.0,
        0.0,
        -cphi * stheta,
    );
    let omega = w * eta_dot;
    let i_omega = inertia.component_mul(&omega);
    let w_dot = w_phi * eta_dot.x + w_theta * eta_dot.y;
    let w_dot_eta_dot = w_dot * eta_dot;
    let j_dot_eta_dot =
        w_dot.transpose() * i_omega + w.transpose() * inertia.component_mul(&w_dot_eta_dot);
    let half_gradient = Vector3::new(
        (w_phi * eta_dot).dot(&i_omega),
        (w_theta * eta_dot).dot(&i_omega),
        0.0,
    );
    let coriolis = j_dot_eta_dot - half_gradient;
    let rhs = input.torque - coriolis + input.torque_disturbance;
    let w_inv = euler_rate_matrix_inverse(sphi, cphi, stheta, ctheta);
    w_inv * (w_inv.transpose() * rhs).component_div(inertia)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn free(mass: f64) -> BodyInput {
        BodyInput {
            thrust: 0.0,
            torque: Vector3::zeros(),
            force_disturbance: Vector3::zeros(),
            torque_disturbance: Vector3::zeros(),
            mass,
        }
    }

    #[test]
    fn hover_thrust_balances_gravity() {
        let mut input = free(0.98);
        input.thrust = 0.98 * GRAVITY;
        let a = translational_acceleration(0.0, 1.0, 0.0, 1.0, &input);
        assert!(a.norm() < 1e-15, "{a}");
    }

    /// J η̈ must equal τ − C η̇ for a generic state: check against J built by eq. (6) and C
    /// from the Christoffel symbols of J taken by finite differences.
    #[test]
    fn coriolis_matches_christoffel_symbols_of_j() {
        let inertia = Vector3::new(0.01245, 0.01245, 0.024752);
        let eta = Vector3::new(0.3, -0.4, 1.1);
        let eta_dot = Vector3::new(0.7, -1.3, 2.1);
        let h = 1e-6;
        let dj = |i: usize| {
            let mut p = eta;
            let mut m = eta;
            p[i] += h;
            m[i] -= h;
            (inertia_matrix(&p, &inertia) - inertia_matrix(&m, &inertia)) / (2.0 * h)
        };
        let partials = [dj(0), dj(1), dj(2)];
        // (C η̇)_k = Σ_ij (∂J_ki/∂η_j − ½ ∂J_ij/∂η_k) η̇_i η̇_j
        let mut c_eta_dot = Vector3::zeros();
        for k in 0..3 {
            for i in 0..3 {
                for j in 0..3 {
                    c_eta_dot[k] +=
                        (partials[j][(k, i)] - 0.5 * partials[k][(i, j)]) * eta_dot[i] * eta_dot[j];
                }
            }
        }
        let (sp, cp) = eta.x.sin_cos();
        let (st, ct) = eta.y.sin_cos();
        let acc = angular_acceleration(sp, cp, st, ct, &eta_dot, &inertia, &free(1.0));
        let lhs = inertia_matrix(&eta, &inertia) * acc;
        let err = (lhs + c_eta_dot).abs().max();
        assert!(
            err < 1e-7,
            "J η̈ + C η̇ = {} (should vanish)",
            lhs + c_eta_dot
        );
    }
}
