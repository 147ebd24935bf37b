//! The controller's mixer inverts the plant's eq. (1) inside the rotor limits, keeps the
//! attitude torques beyond them, and the `rotors` fidelity flies the built-in scenarios.

use bus::RotorParams;
use frames::kinematics::euler_rate_matrix;
use logger::report::{Outcome, Report};
use nalgebra::Vector3;
use scenario::{Fidelity, GainsMode, PlantModel, Scenario};
use sim::scenarios::{built_in, BUILT_IN};

/// u [N] and generalised torques τ_η [N m] that eq. (1) and τ_η = Wᵀ τ_b make of `speed`.
fn realised(speed: &[f64; 4], roll: f64, pitch: f64, rotors: &RotorParams) -> (f64, Vector3<f64>) {
    let (thrust, body) = plant::actuators::thrust_and_torques(speed, rotors, 0.25);
    let (sp, cp) = f64::sin_cos(roll);
    let (st, ct) = f64::sin_cos(pitch);
    (thrust, euler_rate_matrix(sp, cp, st, ct).transpose() * body)
}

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
                    let (speed, saturated) = controller::mixer::rotor_speeds(
                        u,
                        &torque,
                        PlantModel::Paper,
                        roll,
                        pitch,
                        &rotors,
                        arm,
                    );
                    assert!(!saturated, "u {u} τ {torque:?} saturated: {speed:?}");
                    let (thrust, generalised) = realised(&speed, roll, pitch, &rotors);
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
    let total = 4.0 * rotors.max_rotor_thrust();
    let (speed, saturated) = controller::mixer::rotor_speeds(
        total + 8.0,
        &[0.0; 3],
        PlantModel::Paper,
        0.0,
        0.0,
        &rotors,
        0.25,
    );
    assert!(saturated);
    assert!(speed.iter().all(|w| *w == rotors.omega_max));
    let (_, saturated) = controller::mixer::rotor_speeds(
        9.6,
        &[0.0, 0.0, 2.0],
        PlantModel::Paper,
        0.0,
        0.0,
        &rotors,
        0.25,
    );
    assert!(saturated, "Exp. 4's 2 N m of yaw is beyond four rotors");
}

/// The bug behind the `rotors` divergences: the mixer clipped each rotor alone, so a
/// take-off demand above the rotors' total thrust put all four at ω_max with no torque
/// left (Exp. 1 asked u = 24–26 N of 19.2 N with τ_θ ≈ −0.8 N m and got τ = 0), and a yaw
/// demand drove them to [ω_max, 0, ω_max, 0]. Now roll and pitch come first and the
/// thrust gives way; the rotors realise exactly the reduced demand.
#[test]
fn beyond_full_thrust_the_roll_and_pitch_torques_are_kept() {
    let rotors = RotorParams::default();
    let total = 4.0 * rotors.max_rotor_thrust();
    for &(roll, pitch) in &[(0.0, 0.0), (0.1, -0.05)] {
        let torque = [0.3, -0.8, 0.05];
        let (speed, saturated) = controller::mixer::rotor_speeds(
            1.3 * total,
            &torque,
            PlantModel::Paper,
            roll,
            pitch,
            &rotors,
            0.25,
        );
        assert!(saturated);
        let (thrust, tau) = realised(&speed, roll, pitch, &rotors);
        // the body torques are what the attitude loop asked; yaw gives way first
        let (sp, cp) = f64::sin_cos(roll);
        let (st, ct) = f64::sin_cos(pitch);
        let w = euler_rate_matrix(sp, cp, st, ct);
        let asked = w.try_inverse().unwrap().transpose() * Vector3::from(torque);
        let body = w.try_inverse().unwrap().transpose() * tau;
        assert!(
            (body.x - asked.x).abs() < 1e-9,
            "τ_φ {} of {}",
            body.x,
            asked.x
        );
        assert!(
            (body.y - asked.y).abs() < 1e-9,
            "τ_θ {} of {}",
            body.y,
            asked.y
        );
        assert!(body.z.abs() <= asked.z.abs() + 1e-12 && body.z * asked.z >= 0.0);
        let margin = 2.0 * asked.x.abs().max(asked.y.abs()) / 0.25;
        assert!(
            thrust < total && thrust > total - margin - 1e-9,
            "u {thrust}"
        );
    }
}

/// The scenarios `rotors` cannot fly, and why.
const NOT_THROUGH_ROTORS: [(&str, &str); 2] = [
    (
        "exp4",
        "its gust torques (eq. 46, Table 5: 1.6 N m roll, 1.5 N m pitch, 2.2 N m mean yaw) \
         exceed what four rotors give at hover, (u/2) l = 1.2 N m and \
         (k_drag/k_thrust) u = 0.15 N m, whatever the rotor constants (bus::RotorParams)",
    ),
    ("exp4-ground", "the same gusts as exp4"),
];

fn run(name: &str, gains: GainsMode, fidelity: Fidelity) -> (Scenario, Report) {
    let mut s = built_in(name).unwrap().unwrap();
    s.gains = gains;
    s.fidelity = fidelity;
    let report = sim::evaluate(&s);
    (s, report)
}

/// Every built-in scenario but those of [`NOT_THROUGH_ROTORS`] flies through the rotors
/// (mixer, speed limits, motor lag) in fixed and adaptive gains: it completes, never
/// tilts 1 rad, and tracks about as well as the ideal actuators (ITAE within 1.5× + 0.1).
#[test]
fn rotors_fidelity_flies_the_built_in_scenarios() {
    let mut flown = 0;
    for (name, _) in BUILT_IN {
        if NOT_THROUGH_ROTORS.iter().any(|(n, _)| n == name) {
            continue;
        }
        for gains in [GainsMode::Fixed, GainsMode::Adaptive] {
            let (_, ideal) = run(name, gains, Fidelity::Ideal);
            let (s, rotors) = run(name, gains, Fidelity::Rotors);
            let what = format!("{name}, {} gains, rotors", gains.name());
            assert_eq!(
                rotors.outcome,
                Outcome::Completed,
                "{what}: {}",
                rotors.outcome_reason
            );
            assert!((rotors.duration_s - s.duration).abs() < 1e-9, "{what}");
            let m = &rotors.metrics;
            assert!(m.max_tilt < 1.0, "{what}: max tilt {} rad", m.max_tilt);
            let (r, i) = (&m.itae, &ideal.metrics.itae);
            for (axis, r, i) in [("x", r.x, i.x), ("y", r.y, i.y), ("z", r.z, i.z)] {
                assert!(
                    r <= 1.5 * i + 0.1,
                    "{what}: ITAE {axis} {r:.3} against {i:.3} ideal"
                );
            }
            flown += 1;
        }
    }
    assert_eq!(flown, 2 * (BUILT_IN.len() - NOT_THROUGH_ROTORS.len()));
}

/// The exceptions are still exceptions, and say so: a run of one that stops failing here
/// belongs in [`rotors_fidelity_flies_the_built_in_scenarios`] (drop it from the list).
#[test]
fn the_scenarios_rotors_cannot_fly_still_fail_and_report_saturation() {
    for (name, why) in NOT_THROUGH_ROTORS {
        assert!(
            BUILT_IN.iter().any(|(n, _)| *n == name),
            "{name} is built in"
        );
        let mut fails = false;
        for gains in [GainsMode::Fixed, GainsMode::Adaptive] {
            let (_, r) = run(name, gains, Fidelity::Rotors);
            assert!(
                r.counters.rotor_saturated_ticks > 0,
                "{name}, {} gains: saturation not reported",
                gains.name()
            );
            // the plant checks only the rotor speeds in this fidelity, so a command whose
            // torques are beyond the rotors is flown saturated, not rejected: such a
            // vehicle spins in yaw and leaves the path rather than falling
            let m = &r.metrics.max_error;
            fails |= r.outcome != Outcome::Completed
                || r.metrics.max_tilt >= 1.0
                || [m.x, m.y, m.z, m.psi].iter().any(|e| *e > 1.0);
        }
        assert!(
            fails,
            "{name} flies through the rotors now ({why}): move it to the test above"
        );
    }
}
