//! The model error of a robustness campaign (docs/scenarios.md, `[plant]`): the controller
//! is given `[vehicle]`, the plant flies it scaled by `plant.mass_factor` and
//! `plant.inertia_factor`. A spread of `vehicle.mass` alone changes the vehicle *and* what
//! the controller knows of it, and before any disturbance force acts the exact inversion of
//! eq. (4) by eqs. (8) and the thrust map cancels the mass: such a spread tests nothing.

use logger::report::{Outcome, Report};
use scenario::Scenario;
use sim::evaluate;
use sim::scenarios::built_in;

/// Exp. 1's first 10 s: take-off and the path, before its vibrating forces start at 12 s.
fn exp1_before_the_vibration() -> Scenario {
    let mut s = built_in("exp1").unwrap().unwrap();
    s.duration = 10.0;
    s
}

fn flown(s: &Scenario) -> Report {
    let r = evaluate(s);
    assert_eq!(r.outcome, Outcome::Completed, "{:?}", r.outcome_reason);
    r
}

fn rms(r: &Report) -> [f64; 3] {
    let e = &r.metrics.rms_error;
    [e.x, e.y, e.z]
}

fn relative_difference(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3)
        .map(|i| (a[i] - b[i]).abs() / a[i].abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_controller_told_the_mass_flies_every_mass_alike() {
    let nominal = flown(&exp1_before_the_vibration());
    for mass in [0.9, 1.1] {
        let mut s = exp1_before_the_vibration();
        s.vehicle.mass = mass;
        let d = relative_difference(rms(&nominal), rms(&flown(&s)));
        assert!(d < 1e-6, "vehicle.mass = {mass}: RMS errors {d:e} apart");
    }
}

#[test]
fn plant_factors_are_a_model_error_the_controller_is_not_told() {
    let nominal = exp1_before_the_vibration();
    // the same vehicle flown: 1.078 kg, once known to the controller, once not
    let mut told = nominal.clone();
    told.vehicle.mass = 0.98 * 1.1;
    let mut not_told = nominal.clone();
    not_told.plant.mass_factor = 1.1;
    assert_eq!(not_told.plant_vehicle().mass, told.plant_vehicle().mass);
    let (told, not_told) = (flown(&told), flown(&not_told));
    let d = relative_difference(rms(&told), rms(&not_told));
    assert!(
        d > 0.01,
        "a 10 % model error changed the RMS errors by {d:e} only"
    );
    // and the inertia alike, axis by axis
    let mut inertia = nominal.clone();
    inertia.plant.inertia_factor = [0.8, 1.0, 1.0];
    let r = flown(&inertia);
    assert_ne!(
        r.metrics.rms_error.phi.to_bits(),
        flown(&nominal).metrics.rms_error.phi.to_bits()
    );
}

#[test]
fn plant_factors_travel_with_the_scenario_file_and_default_to_one() {
    let nominal = exp1_before_the_vibration();
    assert_eq!(nominal.plant_vehicle(), nominal.vehicle);
    let written = nominal.to_toml();
    assert!(
        written.contains("mass_factor = 1.0\n") && written.contains("inertia_factor = ["),
        "a run's scenario.toml says the plant flew the model: {written}"
    );
    let mut s = nominal;
    s.plant.mass_factor = 1.05;
    s.plant.inertia_factor = [0.9, 0.95, 1.1];
    let again = Scenario::parse(&s.to_toml(), "scenario.toml").unwrap();
    assert_eq!(again.plant_vehicle(), s.plant_vehicle());
    assert!((again.plant_vehicle().inertia[2] - 0.024752 * 1.1).abs() < 1e-15);
}
