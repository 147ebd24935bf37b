//! What the plant accepts as a command, and what its motors do without one: the checks an
//! ESC or a flight controller's output stage makes before it drives motors.
//!
//! [`check_command`]: a command is valid if it answers the current tick (seq = k) and every
//! value is finite and within [`CommandLimits`]; an invalid one is rejected and the last
//! valid command stays held. [`Failsafe`]: with no valid command for `hold` seconds the
//! held command is ramped linearly to zero (thrust, torques and rotor speed commands) over
//! `ramp_down` seconds (`scenario::FailsafeSpec`); the next valid command ends it.

use bus::{CommandSample, DT, NUM_ROTORS};
use scenario::{FailsafeSpec, Fidelity};

/// Why a command was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// It does not answer this tick.
    WrongSequence,
    /// A value is NaN or infinite.
    NotFinite,
    /// A value is beyond what the vehicle could ever be asked for.
    OutOfRange,
}

impl Rejection {
    /// The counter name in the plant's stats.
    pub const fn name(self) -> &'static str {
        match self {
            Rejection::WrongSequence => "commands_out_of_sequence",
            Rejection::NotFinite => "commands_not_finite",
            Rejection::OutOfRange => "commands_out_of_range",
        }
    }
}

pub use scenario::limits::{CommandLimits, LIMIT_WEIGHTS};

/// Whether command `c` may drive the motors at tick `k`: its seq is k, and the fields that
/// drive the plant in its fidelity are finite and within the limits (u and τ in `ideal`,
/// the rotor speeds in `rotors`). Any other field may hold anything, NaN included.
pub fn check_command(c: &CommandSample, k: u64, limits: &CommandLimits) -> Result<(), Rejection> {
    if c.seq != k {
        return Err(Rejection::WrongSequence);
    }
    let (finite, in_range) = match limits.fidelity {
        Fidelity::Ideal => (
            c.thrust.is_finite() && c.torque.iter().all(|v| v.is_finite()),
            // a thrust slightly below zero is rounding; far below is corrupt
            c.thrust >= -limits.thrust
                && c.thrust <= limits.thrust
                && c.torque.iter().all(|t| t.abs() <= limits.torque),
        ),
        Fidelity::Rotors => (
            c.rotor_speed.iter().all(|v| v.is_finite()),
            (0..NUM_ROTORS)
                .all(|i| c.rotor_speed[i] >= 0.0 && c.rotor_speed[i] <= limits.rotor_speed),
        ),
    };
    if !finite {
        return Err(Rejection::NotFinite);
    }
    if !in_range {
        return Err(Rejection::OutOfRange);
    }
    Ok(())
}

/// The failsafe's state: ticks since the last valid command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Failsafe {
    hold_ticks: u64,
    ramp_ticks: u64,
    ticks_without: u64,
}

/// What the motors do this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// A valid command this tick.
    Commanded,
    /// The last valid command, held (an ESC's set-point).
    Holding,
    /// The held command times `scale`, ramping from 1 to 0.
    RampDown { scale: f64 },
}

impl Failsafe {
    pub fn new(spec: &FailsafeSpec) -> Self {
        Self {
            hold_ticks: (spec.hold / DT).round() as u64,
            ramp_ticks: ((spec.ramp_down / DT).round() as u64).max(1),
            ticks_without: 0,
        }
    }

    /// Advances one tick: `valid` if a valid command came for it.
    pub fn tick(&mut self, valid: bool) -> Mode {
        if valid {
            self.ticks_without = 0;
            return Mode::Commanded;
        }
        self.ticks_without += 1;
        if self.ticks_without <= self.hold_ticks {
            return Mode::Holding;
        }
        let into_ramp = (self.ticks_without - self.hold_ticks) as f64;
        Mode::RampDown {
            scale: (1.0 - into_ramp / self.ramp_ticks as f64).max(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use scenario::Scenario;

    fn scenario() -> Scenario {
        Scenario::parse(
            "name = \"t\"\nduration = 1.0\n[reference]\nxy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }\n",
            "t.toml",
        )
        .unwrap()
    }

    fn hover(k: u64) -> CommandSample {
        CommandSample {
            seq: k,
            thrust: 14.0,
            torque: [0.01, -0.02, 0.0],
            rotor_speed: [600.0; NUM_ROTORS],
            ..Default::default()
        }
    }

    #[test]
    fn valid_commands_pass_and_each_fault_is_named() {
        let limits = CommandLimits::new(&scenario());
        assert_eq!(check_command(&hover(5), 5, &limits), Ok(()));
        assert_eq!(
            check_command(&hover(4), 5, &limits),
            Err(Rejection::WrongSequence)
        );
        let mut c = hover(5);
        c.torque[1] = f64::NAN;
        assert_eq!(check_command(&c, 5, &limits), Err(Rejection::NotFinite));
        let mut c = hover(5);
        c.thrust = 1e9;
        assert_eq!(check_command(&c, 5, &limits), Err(Rejection::OutOfRange));
        // in `ideal`, the rotor speeds do not drive the plant: not checked
        let mut c = hover(5);
        c.rotor_speed = [f64::NAN; NUM_ROTORS];
        assert_eq!(check_command(&c, 5, &limits), Ok(()));
        // in `rotors`, only they do
        let rotors = CommandLimits {
            fidelity: Fidelity::Rotors,
            ..limits
        };
        let mut c = hover(5);
        c.thrust = f64::NAN;
        c.torque = [f64::NAN; 3];
        assert_eq!(check_command(&c, 5, &rotors), Ok(()));
        c.rotor_speed[2] = f64::NEG_INFINITY;
        assert_eq!(check_command(&c, 5, &rotors), Err(Rejection::NotFinite));
        let mut c = hover(5);
        c.rotor_speed[0] = -1.0;
        assert_eq!(check_command(&c, 5, &rotors), Err(Rejection::OutOfRange));
    }

    #[test]
    fn holds_then_ramps_to_zero_then_recovers_on_a_valid_command() {
        let mut f = Failsafe::new(&FailsafeSpec {
            hold: 0.01,
            ramp_down: 0.02,
        });
        assert_eq!(f.tick(true), Mode::Commanded);
        for _ in 0..10 {
            assert_eq!(f.tick(false), Mode::Holding);
        }
        let mut last = 1.0;
        for i in 1..=20 {
            match f.tick(false) {
                Mode::RampDown { scale } => {
                    assert!(scale < last, "tick {i}: {scale} after {last}");
                    last = scale;
                }
                m => panic!("tick {i}: {m:?}"),
            }
        }
        assert_eq!(last, 0.0);
        assert_eq!(f.tick(false), Mode::RampDown { scale: 0.0 });
        assert_eq!(f.tick(true), Mode::Commanded);
        assert_eq!(f.tick(false), Mode::Holding);
    }
}
