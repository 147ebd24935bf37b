//! The rigid body of Section 2 under each plant model (docs/frames.md):
//!
//! - `paper`: translation eq. (4), rotation eq. (5) with J(η) and C(η, η̇) of eq. (6) as
//!   corrected by docs/paper-notes.md 2–3, W(η) the Z-Y-X rate map;
//! - `rigid-body`: the thrust along the body z axis of R(η) = Rz(ψ) Rx(−φ) Ry(−θ), which
//!   is eq. (4)'s direction turned by yaw, and eq. (5) with the rate map W(η) of that same
//!   R: Euler's equations of one rigid body, written in the paper's angles.
//!
//! The torque input τ_η is in generalised (Euler-angle) coordinates, as eq. (5) is written
//! (docs/paper-notes.md 9); body-frame torques τ_b from eq. (1) enter as τ_η = W(η)ᵀ τ_b.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, Section 2.

use bus::GRAVITY;
use frames::kinematics::{self, TiltTrig};
use nalgebra::{Matrix3, Vector3};
use scenario::PlantModel;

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

/// Eq. (4)'s thrust force u (−sθ, cθ sφ, cθ cφ) [N]: the body z axis of Rx(−φ) Ry(−θ).
#[inline]
fn level_thrust(sphi: f64, cphi: f64, stheta: f64, ctheta: f64, u: f64) -> Vector3<f64> {
    Vector3::new(-u * stheta, u * ctheta * sphi, u * ctheta * cphi)
}

/// λ̈ = (thrust + ζ) / m − g e_z for a world-frame thrust force.
#[inline]
fn acceleration_of(thrust: Vector3<f64>, input: &BodyInput) -> Vector3<f64> {
    // one division, not three: a division costs several multiplications
    let per_kg = 1.0 / input.mass;
    Vector3::new(
        (thrust.x + input.force_disturbance.x) * per_kg,
        (thrust.y + input.force_disturbance.y) * per_kg,
        (thrust.z + input.force_disturbance.z) * per_kg - GRAVITY,
    )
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
    acceleration_of(
        level_thrust(sphi, cphi, stheta, ctheta, input.thrust),
        input,
    )
}

/// The `rigid-body` translation: m λ̈ = u R(η) e_z + ζ − m g e_z, eq. (4)'s thrust turned
/// by yaw ψ, given as (sin ψ, cos ψ) ([`kinematics::turn_by_yaw`]).
#[inline]
pub fn rigid_body_translational_acceleration(
    trig: &TiltTrig,
    spsi: f64,
    cpsi: f64,
    input: &BodyInput,
) -> Vector3<f64> {
    let level = level_thrust(trig.sphi, trig.cphi, trig.stheta, trig.ctheta, input.thrust);
    let (x, y) = kinematics::turn_by_yaw(level.x, level.y, spsi, cpsi);
    acceleration_of(Vector3::new(x, y, level.z), input)
}

/// W(η) of a model with its partial derivatives W_φ = ∂W/∂φ and W_θ = ∂W/∂θ (W does not
/// depend on ψ in either model) and its inverse: what eq. (5) needs of the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateMap {
    pub w: Matrix3<f64>,
    pub w_phi: Matrix3<f64>,
    pub w_theta: Matrix3<f64>,
    pub w_inv: Matrix3<f64>,
}

impl RateMap {
    /// The map of `model` at the attitude of `trig`.
    #[inline]
    pub fn of(model: PlantModel, trig: &TiltTrig) -> Self {
        let TiltTrig {
            sphi,
            cphi,
            stheta,
            ctheta,
        } = *trig;
        let (w_phi, w_theta) = match model {
            // W = [[1, 0, −sθ], [0, cφ, sφ cθ], [0, −sφ, cφ cθ]]
            PlantModel::Paper => (
                Matrix3::new(
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    -sphi,
                    cphi * ctheta,
                    0.0,
                    -cphi,
                    -sphi * ctheta,
                ),
                Matrix3::new(
                    0.0,
                    0.0,
                    -ctheta,
                    0.0,
                    0.0,
                    -sphi * stheta,
                    0.0,
                    0.0,
                    -cphi * stheta,
                ),
            ),
            // W = [[−cθ, 0, sθ cφ], [0, −1, −sφ], [sθ, 0, cθ cφ]]
            PlantModel::RigidBody => (
                Matrix3::new(
                    0.0,
                    0.0,
                    -stheta * sphi,
                    0.0,
                    0.0,
                    -cphi,
                    0.0,
                    0.0,
                    -ctheta * sphi,
                ),
                Matrix3::new(
                    stheta,
                    0.0,
                    ctheta * cphi,
                    0.0,
                    0.0,
                    0.0,
                    ctheta,
                    0.0,
                    -stheta * cphi,
                ),
            ),
        };
        Self {
            w: trig.rate_matrix(model),
            w_phi,
            w_theta,
            w_inv: trig.rate_matrix_inverse(model),
        }
    }
}

/// Eq. (6), corrected (docs/paper-notes.md 2): J(η) = W(η)ᵀ I W(η), I = diag(I_x, I_y, I_z).
pub fn inertia_matrix(
    model: PlantModel,
    eta: &Vector3<f64>,
    inertia: &Vector3<f64>,
) -> Matrix3<f64> {
    let w = TiltTrig::of(eta.x, eta.y).rate_matrix(model);
    w.transpose() * Matrix3::from_diagonal(inertia) * w
}

/// Rotational kinetic energy ½ η̇ᵀ J(η) η̇ = ½ ωᵀ I ω, ω = W η̇ [J].
pub fn rotational_energy(
    model: PlantModel,
    eta: &Vector3<f64>,
    eta_dot: &Vector3<f64>,
    inertia: &Vector3<f64>,
) -> f64 {
    let omega = TiltTrig::of(eta.x, eta.y).rate_matrix(model) * eta_dot;
    0.5 * omega.dot(&inertia.component_mul(&omega))
}

/// The principal moments of inertia I = diag(I_xx, I_yy, I_zz) [kg m²] and their
/// reciprocals, taken once: eq. (5)'s J⁻¹ divides by them every stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    pub moments: Vector3<f64>,
    pub reciprocals: Vector3<f64>,
}

impl Inertia {
    pub fn new(moments: Vector3<f64>) -> Self {
        Self {
            moments,
            reciprocals: moments.map(|i| 1.0 / i),
        }
    }
}

/// Eq. (5), J(η) η̈ + C(η, η̇) η̇ = τ_η + ξ_η, solved for η̈, with J = Wᵀ I W and the
/// Coriolis/centrifugal term derived from J itself (docs/paper-notes.md 3):
/// C η̇ = J̇ η̇ − ½ ∇_η(η̇ᵀ J η̇), so J̇ − 2C is skew.
///
/// Both models' W is the rate map of a rotation sequence (ω = W η̇ is the body's angular
/// velocity), and for such a W eq. (5) is Euler's equation I ω̇ + ω × I ω = W⁻ᵀ (τ_η + ξ_η)
/// with ω̇ = W η̈ + Ẇ η̇, term for term: J η̈ + C η̇ = Wᵀ (I ω̇ + ω × I ω). So
///
/// η̈ = W⁻¹ (I⁻¹ (W⁻ᵀ (τ_η + ξ_η) − ω × I ω) − Ẇ η̇), Ẇ = W_φ φ̇ + W_θ θ̇
///
/// (W does not depend on ψ): five products with a 3 × 3 matrix where J and C take nine.
/// The tests hold it to C from finite differences of J.
#[inline]
pub fn angular_acceleration(
    map: &RateMap,
    eta_dot: &Vector3<f64>,
    inertia: &Inertia,
    input: &BodyInput,
) -> Vector3<f64> {
    let RateMap {
        w,
        w_phi,
        w_theta,
        w_inv,
    } = map;
    let omega = w * eta_dot;
    let i_omega = inertia.moments.component_mul(&omega);
    let w_dot_eta_dot = w_phi * (eta_dot * eta_dot.x) + w_theta * (eta_dot * eta_dot.y);
    let body_torque = w_inv.transpose() * (input.torque + input.torque_disturbance);
    let omega_dot = (body_torque - omega.cross(&i_omega)).component_mul(&inertia.reciprocals);
    w_inv * (omega_dot - w_dot_eta_dot)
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
    /// from the Christoffel symbols of J taken by finite differences, under both models.
    #[test]
    fn coriolis_matches_christoffel_symbols_of_j() {
        for model in [PlantModel::Paper, PlantModel::RigidBody] {
            coriolis_matches_christoffel_symbols_of_j_under(model);
        }
    }

    fn coriolis_matches_christoffel_symbols_of_j_under(model: PlantModel) {
        let inertia = Vector3::new(0.01245, 0.01245, 0.024752);
        let eta = Vector3::new(0.3, -0.4, 1.1);
        let eta_dot = Vector3::new(0.7, -1.3, 2.1);
        let h = 1e-6;
        let dj = |i: usize| {
            let mut p = eta;
            let mut m = eta;
            p[i] += h;
            m[i] -= h;
            (inertia_matrix(model, &p, &inertia) - inertia_matrix(model, &m, &inertia)) / (2.0 * h)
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
        let map = RateMap::of(model, &TiltTrig::of(eta.x, eta.y));
        let acc = angular_acceleration(&map, &eta_dot, &Inertia::new(inertia), &free(1.0));
        let lhs = inertia_matrix(model, &eta, &inertia) * acc;
        let err = (lhs + c_eta_dot).abs().max();
        assert!(
            err < 1e-7,
            "{model:?}: J η̈ + C η̇ = {} (should vanish)",
            lhs + c_eta_dot
        );
    }

    /// The partials of each RateMap are those of its W, by central differences.
    #[test]
    fn rate_map_partials_are_the_derivatives_of_w() {
        let (phi, theta, h) = (0.4, -0.7, 1e-6);
        for model in [PlantModel::Paper, PlantModel::RigidBody] {
            let map = RateMap::of(model, &TiltTrig::of(phi, theta));
            let w = |p: f64, t: f64| TiltTrig::of(p, t).rate_matrix(model);
            let d_phi = (w(phi + h, theta) - w(phi - h, theta)) / (2.0 * h);
            let d_theta = (w(phi, theta + h) - w(phi, theta - h)) / (2.0 * h);
            assert!((d_phi - map.w_phi).abs().max() < 1e-8, "{model:?} W_φ");
            assert!((d_theta - map.w_theta).abs().max() < 1e-8, "{model:?} W_θ");
            assert!((map.w * map.w_inv - Matrix3::identity()).abs().max() < 1e-12);
        }
    }

    /// Under the rigid body eq. (5) is Euler's equation I ω̇ + ω × I ω = τ_b for
    /// τ_η = Wᵀ τ_b: ω̇ from η̈ by differentiating ω = W η̇.
    #[test]
    fn rigid_body_rotation_is_eulers_equation() {
        let inertia = Vector3::new(0.01245, 0.013, 0.024752);
        let (eta, eta_dot) = (Vector3::new(0.3, -0.4, 1.1), Vector3::new(0.7, -1.3, 2.1));
        let tau_b = Vector3::new(0.02, -0.01, 0.005);
        let map = RateMap::of(PlantModel::RigidBody, &TiltTrig::of(eta.x, eta.y));
        let mut input = free(1.0);
        input.torque = map.w.transpose() * tau_b;
        let eta_ddot = angular_acceleration(&map, &eta_dot, &Inertia::new(inertia), &input);
        let omega = map.w * eta_dot;
        let omega_dot =
            (map.w_phi * eta_dot.x + map.w_theta * eta_dot.y) * eta_dot + map.w * eta_ddot;
        let euler = inertia.component_mul(&omega_dot) + omega.cross(&inertia.component_mul(&omega));
        assert!(
            (euler - tau_b).abs().max() < 1e-12,
            "I ω̇ + ω × I ω = {euler}, τ_b = {tau_b}"
        );
    }

    #[test]
    fn rigid_body_translation_is_eq_4_at_zero_yaw_and_turns_with_yaw() {
        let trig = TiltTrig::of(0.3, -0.2);
        let mut input = free(0.98);
        input.thrust = 12.0;
        let paper =
            translational_acceleration(trig.sphi, trig.cphi, trig.stheta, trig.ctheta, &input);
        let level = rigid_body_translational_acceleration(&trig, 0.0, 1.0, &input);
        assert_eq!(paper, level);
        let (s, c) = 1.2f64.sin_cos();
        let turned = rigid_body_translational_acceleration(&trig, s, c, &input);
        let expected = Vector3::new(
            c * paper.x - s * paper.y,
            s * paper.x + c * paper.y,
            paper.z,
        );
        assert!(
            (turned - expected).abs().max() < 1e-12,
            "{turned} vs {expected}"
        );
    }
}
