//! Sensor and actuator faults, and the guards against bad input, through the in-process
//! closed loop (`quadloop sim`'s libs): the plant applies the faults, the controller is not
//! told and holds what it cannot trust.

use bus::topics::{COMMAND_FLAG_REFERENCE_HELD, COMMAND_FLAG_SENSOR_HELD, TRUTH_FLAG_REJECTED};
use logger::report::Outcome;
use scenario::faults::Fault;
use scenario::{Fidelity, GainsMode, Scenario};
use sim::closed_loop::{ClosedLoop, Tick, TickObserver};
use sim::evaluate;
use sim::scenarios::{built_in, BUILT_IN};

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
/// or a reference. (Otherwise they would change the paper's results.) In both fidelities,
/// but for Exp. 4 through rotors, whose gusts exceed what four rotors can give
/// (tests/tests/mixer.rs).
#[test]
fn no_guard_acts_on_a_fault_free_run() {
    for (name, _) in BUILT_IN {
        for (mode, fidelity) in [
            (GainsMode::Fixed, Fidelity::Ideal),
            (GainsMode::Adaptive, Fidelity::Ideal),
            (GainsMode::Adaptive, Fidelity::Rotors),
        ] {
            if name.starts_with("exp4") && fidelity == Fidelity::Rotors {
                continue;
            }
            let mut s = scenario(name);
            s.gains = mode;
            s.fidelity = fidelity;
            let (g, _) = guarded(&s);
            let what = format!(
                "{name}, {} gains, {} fidelity",
                mode.name(),
                fidelity.name()
            );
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
/// exactly those ticks; the run completes and the vehicle stays up and upright. (Exp. 1's
/// vibration lifts it 11 cm meanwhile; when the channel returns, the height loop cuts the
/// thrust for 70 ms and the lateral loops, with no thrust to tilt with, ask for the tilt
/// limit: measured 0.59 rad fixed, 0.61 adaptive, at 12.6 s.)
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
    assert!(g.max_tilt < 0.7, "tilt {}", g.max_tilt);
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

/// A rotor at 70 % efficiency from mid-flight (rotors fidelity): the compensators' integral
/// action takes the lost thrust and torque up, and the vehicle flies the mission on.
#[test]
fn the_controller_flies_through_a_weak_rotor() {
    let mut clean = scenario("exp1");
    clean.fidelity = Fidelity::Rotors;
    let s = with_faults(
        clean.clone(),
        "[[faults]]\nkind = \"rotor-efficiency\"\nrotor = 2\nat = 15.0\nefficiency = 0.7\n",
    );
    let (g, outcome) = guarded(&s);
    assert_eq!(outcome, Outcome::Completed);
    assert!(g.max_tilt < 0.8, "tilt {}", g.max_tilt);
    assert!(g.rejected.is_empty());
    let faulty = evaluate(&s);
    let healthy = evaluate(&clean);
    assert!(
        faulty.metrics.max_error.z < 0.5,
        "z error {}",
        faulty.metrics.max_error.z
    );
    assert_ne!(
        faulty.metrics.itae.z.to_bits(),
        healthy.metrics.itae.z.to_bits(),
        "the fault must show"
    );
}

/// A rotor stuck at zero speed cannot be flown around: the vehicle comes down (on the
/// ground or tipped over), the run ends without a panic, and the fault's entry in the report
/// says it never recovered.
#[test]
fn a_rotor_stuck_at_zero_ends_the_flight_cleanly() {
    let mut s = scenario("exp1");
    s.fidelity = Fidelity::Rotors;
    let s = with_faults(
        s,
        "[[faults]]\nkind = \"rotor-stuck\"\nrotor = 1\nat = 15.0\nspeed = 0.0\n",
    );
    let r = evaluate(&s);
    assert!(
        r.outcome == Outcome::Diverged || r.metrics.max_error.z > 0.5,
        "a quadrotor without a rotor cannot hold its height: {:?}, z error {}",
        r.outcome,
        r.metrics.max_error.z
    );
    assert_eq!(r.faults.len(), 1);
    assert_eq!(r.faults[0].recovered_s, None, "{:?}", r.faults[0]);
}
