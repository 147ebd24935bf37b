//! The built-in controller's u and τ stay finite, inside the rotors where there are rotors
//! (issue 28): under `rotors` the command carries what its rotor speeds give by eq. (1),
//! never more, and a saturated height loop does not wind up; under `ideal` the paper's
//! experiments, which ask for more than rotors could give (Exp. 4's gusts), get commands
//! the plant's checks accept, every tick.

use controller::mixer::TorqueFrame;
use frames::kinematics::TiltTrig;
use logger::report::Outcome;
use plant::failsafe::{check_command, CommandLimits};
use scenario::{Fidelity, GainsMode, Scenario};
use sim::closed_loop::{ClosedLoop, Tick, TickObserver};
use sim::scenarios::{built_in, BUILT_IN};

/// Scenarios whose gusts no four rotors can fly (`tests/tests/mixer.rs`, NOT_THROUGH_ROTORS).
const NOT_THROUGH_ROTORS: [&str; 2] = ["exp4", "exp4-ground"];

/// Under `rotors`: every tick's u and τ_η are what eq. (1) makes of its rotor speed
/// commands at the measured attitude (the mixer's frame), so inside the rotors' range.
struct InsideTheRotors {
    scenario: Scenario,
    saturated_ticks: u64,
    failure: Option<String>,
}

impl TickObserver for InsideTheRotors {
    fn record(&mut self, t: &Tick<'_>) -> bool {
        let s = &self.scenario;
        let c = t.command;
        let (thrust, body) =
            plant::actuators::thrust_and_torques(&c.rotor_speed, &s.rotors, s.vehicle.arm);
        let m = &t.sensor.measured;
        let frame = TorqueFrame::new(s.plant.model, TiltTrig::of(m[3], m[4]));
        let torque = frame.generalised(&body);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + b.abs());
        let full = 4.0 * s.rotors.max_rotor_thrust();
        let ok = c.thrust >= 0.0
            && c.thrust <= full * (1.0 + 1e-12)
            && close(c.thrust, thrust)
            && (0..3).all(|j| close(c.torque[j], torque[j]));
        if c.flags & bus::topics::COMMAND_FLAG_ROTOR_SATURATED != 0 {
            self.saturated_ticks += 1;
        }
        if !ok && self.failure.is_none() {
            self.failure = Some(format!(
                "t = {:.3} s: u {} τ {:?}, its rotors give u {thrust} τ {torque:?} (full {full} N)",
                bus::tick_time(t.k),
                c.thrust,
                c.torque
            ));
        }
        self.failure.is_none()
    }
}

fn fly_through_rotors(s: &Scenario) -> (Outcome, u64, Option<String>) {
    let mut watch = InsideTheRotors {
        scenario: s.clone(),
        saturated_ticks: 0,
        failure: None,
    };
    let result = ClosedLoop::new(s, s.gains).run(&mut watch);
    (result.outcome, watch.saturated_ticks, watch.failure)
}

#[test]
fn under_rotors_u_and_tau_never_ask_for_more_than_the_rotors_give() {
    let mut saturated = 0;
    for (name, _) in BUILT_IN
        .iter()
        .filter(|(n, _)| !NOT_THROUGH_ROTORS.contains(n))
    {
        for mode in [GainsMode::Fixed, GainsMode::Adaptive] {
            let mut s = built_in(name).unwrap().unwrap();
            s.fidelity = Fidelity::Rotors;
            s.gains = mode;
            let (outcome, ticks, failure) = fly_through_rotors(&s);
            let what = format!("{name}, {} gains", mode.name());
            assert_eq!(failure, None, "{what}");
            assert_eq!(outcome, Outcome::Completed, "{what}");
            saturated += ticks;
        }
    }
    // the take-offs and Exp. 3's step saturate: the check saw the rotors' limits
    assert!(saturated > 1000, "{saturated} saturated ticks");
}

/// A climb of `height` m from a hover at 1 m, asked as a step at t = 1 s, through the
/// rotors (32 N of thrust for a 0.98 kg vehicle).
fn climb(height: f64) -> Scenario {
    let text = format!(
        r#"
        name = "climb"
        description = "a step the rotors cannot follow"
        duration = 15.0
        fidelity = "rotors"
        gains = "adaptive"
        [start]
        z = 1.0
        [plant]
        ground = false
        [reference]
        xy = {{ kind = "hold", x = 0.0, y = 0.0 }}
        z = {{ kind = "step", from = 1.0, to = {to}, at = 1.0 }}
        "#,
        to = 1.0 + height
    );
    Scenario::parse(&text, "climb.toml").unwrap()
}

/// What a climb shows of the height loop: the last saturated tick, when |e_z| came under
/// 5 cm for good, how far above the target it went and the largest |ê_z|.
#[derive(Debug, Default)]
struct Climb {
    last_saturated: f64,
    settled: f64,
    settled_now: bool,
    overshoot: f64,
    peak_rate: f64,
}

impl TickObserver for Climb {
    fn record(&mut self, t: &Tick<'_>) -> bool {
        let time = bus::tick_time(t.k);
        let e = t.command.error[2].abs();
        if t.command.flags & bus::topics::COMMAND_FLAG_ROTOR_SATURATED != 0 {
            self.last_saturated = time;
        }
        // e = z − z*: above the target is positive
        self.overshoot = self.overshoot.max(t.command.error[2]);
        if e >= 0.05 {
            self.settled_now = false;
        } else if !self.settled_now {
            self.settled_now = true;
            self.settled = time;
        }
        self.peak_rate = self.peak_rate.max(t.command.reconstructed_rate[2].abs());
        true
    }
}

/// Anti-windup: while the rotors cannot give what the height loop asks, its reconstructor
/// integrates what they give and its integrators hold. So a climb three times as long
/// saturates seven times as long but recovers as fast once the rotors have authority
/// again, and ê stays at the speeds the vehicle really flies. (The overshoot is large in
/// both: the rotors lift at 2.3 g but brake at 1 g, which a linear law does not know.)
#[test]
fn a_saturated_height_loop_does_not_wind_up() {
    let mut seen = Vec::new();
    for height in [2.0, 6.0] {
        let s = climb(height);
        let (outcome, saturated, failure) = fly_through_rotors(&s);
        assert_eq!((outcome, failure), (Outcome::Completed, None), "{height} m");
        assert!(saturated > 50, "{height} m: {saturated} saturated ticks");
        let mut c = Climb::default();
        ClosedLoop::new(&s, s.gains).run(&mut c);
        eprintln!("climb of {height} m: {saturated} saturated ticks, {c:?}");
        assert!(c.settled_now, "{height} m: never settled: {c:?}");
        seen.push(c);
    }
    for (height, c) in [2.0, 6.0].iter().zip(&seen) {
        let recovery = c.settled - c.last_saturated;
        assert!(recovery < 3.0, "{height} m: {recovery} s to settle: {c:?}");
        assert!(
            c.peak_rate < 20.0,
            "{height} m: |ê_z| up to {}",
            c.peak_rate
        );
    }
    // windup would make the recovery grow with the time spent saturated
    let recovery = |c: &Climb| c.settled - c.last_saturated;
    assert!(
        recovery(&seen[1]) <= recovery(&seen[0]) + 0.5,
        "the longer saturation takes longer to recover from: {seen:?}"
    );
}

/// Under `ideal` the paper's experiments get commands that are finite and that the plant
/// accepts, every tick, in both gain modes.
#[test]
fn under_ideal_the_papers_experiments_get_commands_the_plant_accepts() {
    struct Accepted(CommandLimits, Option<String>);
    impl TickObserver for Accepted {
        fn record(&mut self, t: &Tick<'_>) -> bool {
            // NotFinite or OutOfRange where u or τ is not finite or beyond the limits
            if let (None, Err(why)) = (&self.1, check_command(t.command, t.k, &self.0)) {
                self.1 = Some(format!("t = {:.3} s: {}", bus::tick_time(t.k), why.name()));
            }
            self.1.is_none()
        }
    }
    for name in ["exp1", "exp2", "exp2-case1", "exp3", "exp4", "exp5"] {
        for mode in [GainsMode::Fixed, GainsMode::Adaptive] {
            let mut s = built_in(name).unwrap().unwrap();
            s.gains = mode;
            assert_eq!(s.fidelity, Fidelity::Ideal, "{name}");
            let mut watch = Accepted(CommandLimits::new(&s), None);
            let result = ClosedLoop::new(&s, mode).run(&mut watch);
            let what = format!("{name}, {} gains", mode.name());
            assert_eq!(watch.1, None, "{what}");
            assert_eq!(result.outcome, Outcome::Completed, "{what}");
        }
    }
}
