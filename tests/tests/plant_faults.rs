//! Sensor and actuator faults, and the guards against bad input, through the in-process
//! closed loop (`quadloop sim`'s libs): the plant applies the faults, the controller is not
//! told and holds what it cannot trust.

use bus::faults::Fault;
use bus::scenario::{Fidelity, GainsMode, Scenario};
use bus::topics::{COMMAND_FLAG_REFERENCE_HELD, COMMAND_FLAG_SENSOR_HELD, TRUTH_FLAG_REJECTED};
use launch::closed_loop::{ClosedLoop, Tick, TickObserver};
use launch::scenarios::{built_in, BUILT_IN};
use launch::sim::evaluate;
use logger::report::Outcome;

fn scenario(name: &str) -> Scenario {
    built_in(name).unwrap().unwrap()
}

fn with_faults(mut s: Scenario, plan: &str) -> Scenario {
    #[derive(serde::Deserialize)]
    struct Plan {
        faults: Vec<Fault>,
    }
    s.faults = toml::from_str::<Plan>(plan).unwrap().faults;
    s.validate().unwrap();
    s
}

/// Ticks on which the guards acted.
#[derive(Default)]
struct Guarded {
    rejected: Vec<u64>,
    sensor_held: Vec<u64>,
    reference_held: u64,
    max_tilt: f64,
    heights: Vec<f64>,
}

impl TickObserver for Guarded {
    fn record(&mut self, t: &Tick<'_>) -> bool {
        if t.truth.flags & TRUTH_FLAG_REJECTED != 0 {
            self.rejected.push(t.k);
        }
        if t.command.flags & COMMAND_FLAG_SENSOR_HELD != 0 {
            self.sensor_held.push(t.k);
        }
        if t.command.flags & COMMAND_FLAG_REFERENCE_HELD != 0 {
            self.reference_held += 1;
        }
        let (phi, theta) = (t.truth.position[3], t.truth.position[4]);
        self.max_tilt = self.max_tilt.max((phi.cos() * theta.cos()).acos());
        self.heights.push(t.truth.position[2]);
        true
    }
}

fn guarded(s: &Scenario) -> (Guarded, Outcome) {
    let mut g = Guarded::default();
    let result = ClosedLoop::new(s, s.gains).run(&mut g);
    (g, result.outcome)
}

/// The guards never act on a healthy run: every command of every built-in scenario, in
/// every gain mode, passes the plant's checks, and the controller never holds a measurement
/// or a reference. (Otherwise they would change the paper's results.) Ideal fidelity only
/// while the rotors fidelity does not fly the built-in scenarios (see the issue-4 note).
#[test]
fn no_guard_acts_on_a_fault_free_run() {
    for (name, _) in BUILT_IN {
        for mode in [GainsMode::Fixed, GainsMode::Adaptive] {
            let mut s = scenario(name);
            s.gains = mode;
            s.fidelity = Fidelity::Ideal;
            let (g, _) = guarded(&s);
            let what = format!("{name}, {} gains", mode.name());
            let first = |v: &[u64]| v[..v.len().min(5)].to_vec();
            assert!(
                g.rejected.is_empty(),
                "{what}: rejected {:?}",
                first(&g.rejected)
            );
            assert!(
                g.sensor_held.is_empty(),
                "{what}: sensor held at {:?}",
                first(&g.sensor_held)
            );
            assert_eq!(g.reference_held, 0, "{what}");
        }
    }
}

/// A height channel that reads NaN for half a second in hover is held by the controller for
/// exactly those ticks; the run completes, the vehicle stays up and level.
#[test]
fn a_sensor_dropout_is_held_for_exactly_its_window() {
    let s = with_faults(
        scenario("exp1"),
        "[[faults]]\nkind = \"sensor-dropout\"\nchannel = \"z\"\nat = 12.0\nduration = 0.5\n",
    );
    let (g, outcome) = guarded(&s);
    assert_eq!(outcome, Outcome::Completed);
    assert_eq!(g.sensor_held, (12_000..12_500).collect::<Vec<u64>>());
    let fault_free = guarded(&scenario("exp1")).0;
    let worst_height_change = g
        .heights
        .iter()
        .zip(&fault_free.heights)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        worst_height_change < 0.2,
        "height moved {worst_height_change} m off the fault-free run"
    );
    assert!(g.max_tilt < 0.6, "tilt {}", g.max_tilt);
}

/// A NaN sensor channel that the guard holds leaves the compensators finite: the run after
/// the fault is the same flight, not one poisoned by a NaN in an integrator.
#[test]
fn corrupt_values_never_reach_the_compensators() {
    let s = with_faults(
        scenario("exp1"),
        "[[faults]]\nkind = \"sensor-dropout\"\nchannel = \"theta\"\nat = 20.0\nduration = 0.002\n",
    );
    let r = evaluate(&s);
    assert_eq!(r.outcome, Outcome::Completed, "{}", r.outcome_reason);
    assert!(r.metrics.itae.x.is_finite() && r.metrics.isci.u.is_finite());
    let clean = evaluate(&scenario("exp1"));
    assert!((r.metrics.itae.x - clean.metrics.itae.x).abs() < 0.05 * clean.metrics.itae.x);
}

/// Sensor noise comes from the scenario seed: the same seed flies the same trajectory, a
/// different one another; and the controller flies through σ = 5 mm on x.
#[test]
fn sensor_noise_is_reproducible_from_the_seed() {
    let plan = "[[faults]]\nkind = \"sensor-noise\"\nchannel = \"x\"\nat = 5.0\nsigma = 0.005\n";
    let mut s = with_faults(scenario("exp1"), plan);
    s.duration = 15.0;
    let a = evaluate(&s);
    let b = evaluate(&s);
    assert_eq!(a.metrics.itae.x.to_bits(), b.metrics.itae.x.to_bits());
    s.seed += 1;
    let c = evaluate(&s);
    assert_ne!(a.metrics.itae.x.to_bits(), c.metrics.itae.x.to_bits());
    assert_eq!(c.outcome, Outcome::Completed);
    let mut clean = scenario("exp1");
    clean.duration = 15.0;
    let clean = evaluate(&clean);
    assert_ne!(a.metrics.itae.x.to_bits(), clean.metrics.itae.x.to_bits());
    assert!(a.metrics.max_error.x < clean.metrics.max_error.x + 0.05);
}
