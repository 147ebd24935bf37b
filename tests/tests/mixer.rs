//! The controller's mixer inverts the plant's eq. (1) inside the rotor limits.

use bus::kinematics::euler_rate_matrix;
use bus::RotorParams;
use nalgebra::Vector3;

#[test]
fn mixer_then_eq_1_is_the_identity_inside_the_limits() {
    let rotors = RotorParams::default();
    let arm = 0.25;
    let mut checked = 0;
    // a deterministic sweep over thrust, torques and attitude
    for (i, &u) in [7.0, 9.6, 13.0].iter().enumerate() {
        for &tphi in &[-0.1, 0.0, 0.08] {
            for &ttheta in &[-0.09, 0.0, 0.1] {
                for &tpsi in &[-0.01, 0.0, 0.012] {
                    let (roll, pitch) = (0.1 * i as f64 - 0.1, 0.2 - 0.15 * i as f64);
                    let torque = [tphi, ttheta, tpsi];
                    let (speed, saturated) =
                        controller::mixer::rotor_speeds(u, &torque, roll, pitch, &rotors, arm);
                    assert!(!saturated, "u {u} τ {torque:?} saturated: {speed:?}");
                    let (thrust, body) = plant::actuators::thrust_and_torques(&speed, &rotors, arm);
                    let (sp, cp) = f64::sin_cos(roll);
                    let (st, ct) = f64::sin_cos(pitch);
                    let generalised = euler_rate_matrix(sp, cp, st, ct).transpose() * body;
                    assert!((thrust - u).abs() < 1e-9, "u {u} → {thrust}");
                    let err = (generalised - Vector3::from(torque)).abs().max();
                    assert!(err < 1e-9, "τ {torque:?} → {generalised}");
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 81);
}

#[test]
fn mixer_reports_saturation_beyond_the_limits() {
    let rotors = RotorParams::default();
    let (speed, saturated) =
        controller::mixer::rotor_speeds(30.0, &[0.0; 3], 0.0, 0.0, &rotors, 0.25);
    assert!(saturated);
    assert!(speed.iter().all(|w| *w == rotors.omega_max));
    let (_, saturated) =
        controller::mixer::rotor_speeds(9.6, &[0.0, 0.0, 2.0], 0.0, 0.0, &rotors, 0.25);
    assert!(saturated, "Exp. 4's 2 N m of yaw is beyond four rotors");
}
