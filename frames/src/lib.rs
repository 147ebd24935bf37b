//! Frames and attitude conventions, written once (docs/frames.md).
//!
//! **World frame**: x, y horizontal, z up (gravity along −z, eq. 4), right-handed: ENU as
//! ROS REP 103 names it. **Body frame**: FLU, x forward (rotor 1, eq. 1), y left (rotor 2),
//! z up along the thrust.
//!
//! Three descriptions of one attitude:
//! - the paper's Euler angles η = (φ, θ, ψ): R(η) = Rz(ψ) Rx(−φ) Ry(−θ), so the body z
//!   axis R e_z = Rz(ψ) (−sθ, cθ sφ, cθ cφ) is eq. (4)'s thrust direction turned by yaw;
//!   φ and θ are minus the roll and pitch of a Z-X-Y sequence, ψ its yaw;
//! - the standard aerospace Z-Y-X angles (roll, pitch, yaw): R = Rz(yaw) Ry(pitch) Rx(roll);
//! - the unit quaternion (w, x, y, z) of R: Hamilton product, w ≥ 0, active body-to-world
//!   (v_world = q v_body q*), the convention of ROS `geometry_msgs/Quaternion` and Eigen.
//!
//! Every function here is exact up to rounding; each conversion has its inverse and a
//! round-trip test. The hand-written Python module `bindings/python/quadloop_frames.py`
//! carries the same functions, checked against these (`tests/tests/python_frames.rs`).

pub mod kinematics;

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use scenario::PlantModel;

/// Unit quaternion (w, x, y, z) as the `state` topic carries it.
pub type Wxyz = [f64; 4];

/// R(η) = Rz(ψ) Rx(−φ) Ry(−θ) of the paper's angles η = (φ, θ, ψ): body to world.
pub fn matrix_from_euler(eta: [f64; 3]) -> Matrix3<f64> {
    let [phi, theta, psi] = eta;
    (Rotation3::from_axis_angle(&Vector3::z_axis(), psi)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), -phi)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), -theta))
    .into_inner()
}

/// The paper's angles of R, the inverse of [`matrix_from_euler`]: φ ∈ [−π/2, π/2],
/// θ, ψ ∈ (−π, π]. With Rx(−φ) Ry(−θ) the third row of R is (cφ sθ, −sφ, cφ cθ) and its
/// middle column (−sψ cφ, cψ cφ, −sφ).
pub fn euler_from_matrix(r: &Matrix3<f64>) -> [f64; 3] {
    let phi = -r[(2, 1)].clamp(-1.0, 1.0).asin();
    let theta = r[(2, 0)].atan2(r[(2, 2)]);
    let psi = (-r[(0, 1)]).atan2(r[(1, 1)]);
    [phi, theta, psi]
}

/// The quaternion (w, x, y, z) of R(η), w ≥ 0.
pub fn quaternion_from_euler(eta: [f64; 3]) -> Wxyz {
    let [phi, theta, psi] = eta;
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -phi)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -theta);
    wxyz(q)
}

/// The paper's angles of a unit quaternion (w, x, y, z); it need not be normalised.
pub fn euler_from_quaternion(q: Wxyz) -> [f64; 3] {
    euler_from_matrix(&matrix_from_quaternion(q))
}

/// The rotation matrix (body to world) of a quaternion (w, x, y, z), normalised first.
pub fn matrix_from_quaternion(q: Wxyz) -> Matrix3<f64> {
    unit(q).to_rotation_matrix().into_inner()
}

/// The standard Z-Y-X angles (roll, pitch, yaw) of the attitude the paper's η describe.
pub fn zyx_from_euler(eta: [f64; 3]) -> [f64; 3] {
    zyx_from_matrix(&matrix_from_euler(eta))
}

/// The paper's η of the attitude given by Z-Y-X angles (roll, pitch, yaw).
pub fn euler_from_zyx(rpy: [f64; 3]) -> [f64; 3] {
    euler_from_matrix(&matrix_from_zyx(rpy))
}

/// R = Rz(yaw) Ry(pitch) Rx(roll).
pub fn matrix_from_zyx(rpy: [f64; 3]) -> Matrix3<f64> {
    let [roll, pitch, yaw] = rpy;
    Rotation3::from_euler_angles(roll, pitch, yaw).into_inner()
}

/// The Z-Y-X angles (roll, pitch, yaw) of R: pitch ∈ [−π/2, π/2], roll, yaw ∈ (−π, π].
pub fn zyx_from_matrix(r: &Matrix3<f64>) -> [f64; 3] {
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let pitch = -r[(2, 0)].clamp(-1.0, 1.0).asin();
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    [roll, pitch, yaw]
}

/// The quaternion (w, x, y, z) of Z-Y-X angles, w ≥ 0.
pub fn quaternion_from_zyx(rpy: [f64; 3]) -> Wxyz {
    let [roll, pitch, yaw] = rpy;
    wxyz(UnitQuaternion::from_euler_angles(roll, pitch, yaw))
}

/// The Z-Y-X angles (roll, pitch, yaw) of a quaternion (w, x, y, z).
pub fn zyx_from_quaternion(q: Wxyz) -> [f64; 3] {
    zyx_from_matrix(&matrix_from_quaternion(q))
}

/// [rad/s] Body rates ω (FLU) of the attitude R(η) moving at η̇: the rate map of R,
/// [`kinematics::rigid_body_rate_matrix`], whatever the plant model (so that the `state`
/// topic's quaternion and rates always agree: q̇ = ½ q ⊗ (0, ω)).
pub fn body_rates(eta: [f64; 3], eta_dot: [f64; 3]) -> [f64; 3] {
    let t = kinematics::TiltTrig::of(eta[0], eta[1]);
    (t.rate_matrix(PlantModel::RigidBody) * Vector3::from(eta_dot)).into()
}

/// [rad/s] η̇ for body rates ω: the inverse of [`body_rates`] (cos φ ≠ 0).
pub fn euler_rates(eta: [f64; 3], omega: [f64; 3]) -> [f64; 3] {
    let t = kinematics::TiltTrig::of(eta[0], eta[1]);
    (t.rate_matrix_inverse(PlantModel::RigidBody) * Vector3::from(omega)).into()
}

/// [N m] The generalised torques τ_η = W(η)ᵀ τ_b of eq. (5) that body torques τ_b (FLU)
/// make under `model`: what a controller that computes τ_b sends in the `ideal` fidelity.
pub fn generalised_torque(model: PlantModel, eta: [f64; 3], body: [f64; 3]) -> [f64; 3] {
    let t = kinematics::TiltTrig::of(eta[0], eta[1]);
    (t.rate_matrix(model).transpose() * Vector3::from(body)).into()
}

/// [N m] The body torques τ_b = W(η)⁻ᵀ τ_η behind generalised torques τ_η under `model`.
pub fn body_torque(model: PlantModel, eta: [f64; 3], generalised: [f64; 3]) -> [f64; 3] {
    let t = kinematics::TiltTrig::of(eta[0], eta[1]);
    (t.rate_matrix_inverse(model).transpose() * Vector3::from(generalised)).into()
}

fn unit(q: Wxyz) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// (w, x, y, z) with w ≥ 0 (q and −q are the same attitude).
fn wxyz(q: UnitQuaternion<f64>) -> Wxyz {
    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
    [sign * q.w, sign * q.i, sign * q.j, sign * q.k]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Attitudes away from the singularities: |φ| < π/2 for the paper's angles, |pitch| <
    /// π/2 for Z-Y-X.
    const ATTITUDES: [[f64; 3]; 7] = [
        [0.0, 0.0, 0.0],
        [0.3, -0.2, 1.1],
        [-0.7, 1.2, -2.9],
        [1.3, -2.5, 3.0],
        [0.01, 0.02, -0.03],
        [-1.4, 0.4, 0.7],
        [0.5, 3.0, -1.5],
    ];

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < tol)
    }

    fn close_matrix(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
        (a - b).abs().max() < 1e-12
    }

    #[test]
    fn body_z_is_the_thrust_direction_of_eq_4_turned_by_yaw() {
        for eta in ATTITUDES {
            let [phi, theta, psi] = eta;
            let r = matrix_from_euler(eta);
            let paper = Vector3::new(
                -theta.sin(),
                theta.cos() * phi.sin(),
                theta.cos() * phi.cos(),
            );
            let turned = Rotation3::from_axis_angle(&Vector3::z_axis(), psi) * paper;
            assert!((r.column(2) - turned).norm() < 1e-12, "η {eta:?}");
        }
    }

    #[test]
    fn paper_angles_round_trip_through_matrix_quaternion_and_zyx() {
        for eta in ATTITUDES {
            assert!(
                close(euler_from_matrix(&matrix_from_euler(eta)), eta, 1e-12),
                "{eta:?}"
            );
            let q = quaternion_from_euler(eta);
            assert!(q[0] >= 0.0);
            assert!(
                close(euler_from_quaternion(q), eta, 1e-12),
                "{eta:?} via {q:?}"
            );
            assert!(close_matrix(
                &matrix_from_quaternion(q),
                &matrix_from_euler(eta)
            ));
            let rpy = zyx_from_euler(eta);
            assert!(
                close(euler_from_zyx(rpy), eta, 1e-12),
                "{eta:?} via {rpy:?}"
            );
            assert!(close_matrix(&matrix_from_zyx(rpy), &matrix_from_euler(eta)));
        }
    }

    #[test]
    fn zyx_angles_round_trip_through_matrix_and_quaternion() {
        for rpy in ATTITUDES.map(|[a, b, c]| [c, 0.5 * b, a]) {
            assert!(
                close(zyx_from_matrix(&matrix_from_zyx(rpy)), rpy, 1e-12),
                "{rpy:?}"
            );
            let q = quaternion_from_zyx(rpy);
            assert!(close(zyx_from_quaternion(q), rpy, 1e-12), "{rpy:?}");
        }
    }

    /// docs/frames.md's worked example: pitched nose-down to fly +x, then yawed 90° to the
    /// left, the vehicle accelerates along +y.
    #[test]
    fn worked_example_of_the_docs() {
        let pitch = 0.2;
        let eta = [0.0, -pitch, std::f64::consts::FRAC_PI_2];
        let thrust = matrix_from_euler(eta).column(2).into_owned();
        assert!(
            close(thrust.into(), [0.0, pitch.sin(), pitch.cos()], 1e-12),
            "{thrust}"
        );
        let rpy = zyx_from_euler(eta);
        assert!(
            close(rpy, [0.0, pitch, std::f64::consts::FRAC_PI_2], 1e-12),
            "{rpy:?}"
        );
        let q = quaternion_from_euler(eta);
        // qz(90°) ⊗ qy(pitch)
        let (sh, ch) = std::f64::consts::FRAC_PI_4.sin_cos();
        let (s, c) = (0.5 * pitch).sin_cos();
        let expected = [ch * c, -sh * s, ch * s, sh * c];
        assert!(
            q.iter().zip(&expected).all(|(a, b)| (a - b).abs() < 1e-12),
            "{q:?} vs {expected:?}"
        );
    }

    /// ω = W η̇ must be the body rate of R(η(t)): [ω]× = Rᵀ Ṙ, by central differences.
    #[test]
    fn body_rates_are_those_of_the_attitude_matrix() {
        let h = 1e-6;
        for eta in ATTITUDES {
            let eta_dot = [0.7, -1.3, 2.1];
            let at = |s: f64| matrix_from_euler([0, 1, 2].map(|i| eta[i] + s * eta_dot[i]));
            let r_dot = (at(h) - at(-h)) / (2.0 * h);
            let skew = matrix_from_euler(eta).transpose() * r_dot;
            let omega = [skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]];
            assert!(
                close(body_rates(eta, eta_dot), omega, 1e-7),
                "{eta:?}: {omega:?}"
            );
            assert!(close(
                euler_rates(eta, body_rates(eta, eta_dot)),
                eta_dot,
                1e-9
            ));
        }
    }

    #[test]
    fn torques_round_trip_under_both_models() {
        for model in [PlantModel::Paper, PlantModel::RigidBody] {
            for eta in ATTITUDES {
                let body = [0.1, -0.2, 0.05];
                let back = body_torque(model, eta, generalised_torque(model, eta, body));
                assert!(close(back, body, 1e-12), "{model:?} {eta:?}: {back:?}");
            }
        }
    }

    /// Power is frame-free: τ_ηᵀ η̇ = τ_bᵀ ω under the rigid body.
    #[test]
    fn generalised_torque_does_the_work_of_the_body_torque() {
        for eta in ATTITUDES {
            let (body, eta_dot) = ([0.1, -0.2, 0.05], [0.7, -1.3, 2.1]);
            let tau_eta = Vector3::from(generalised_torque(PlantModel::RigidBody, eta, body));
            let omega = Vector3::from(body_rates(eta, eta_dot));
            let work = tau_eta.dot(&Vector3::from(eta_dot)) - Vector3::from(body).dot(&omega);
            assert!(work.abs() < 1e-12, "{eta:?}: {work}");
        }
    }
}
