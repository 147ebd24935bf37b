//! The faults the plant applies (the scenario's `[[faults]]`, `scenario::faults`): sensor faults
//! in its sensor model and actuator faults in its rotor model, so that `quadloop sim` and
//! every clock of `quadloop run` hit the same ticks with the same numbers. The controller
//! is not told (docs/design.md, I5).
//!
//! - `sensor-noise`: N(0, σ²) added to the channel, a ChaCha8 stream per fault seeded from
//!   the scenario seed and the fault's index, one draw a tick (reproducible);
//! - `sensor-bias`: b added; `sensor-drift`: rate · (t − at) added;
//! - `sensor-dropout`: the channel reads NaN (no measurement);
//! - `rotor-efficiency`: rotor i produces e · F_i and e · τ_Mi, applied as the speed
//!   ω √e in eq. (1) (both scale with ω²);
//! - `rotor-stuck`: rotor i turns at the given speed whatever is commanded.

use bus::NUM_ROTORS;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use scenario::faults::{Channel, Fault, Window};

/// What one sensor fault does to its channel.
#[derive(Debug, Clone)]
enum SensorEffect {
    Noise(Normal<f64>, Box<ChaCha8Rng>),
    Bias(f64),
    Drift(f64),
    Dropout,
}

#[derive(Debug, Clone)]
struct SensorFault {
    channel: Channel,
    window: Window,
    effect: SensorEffect,
}

/// What one rotor fault does to its rotor.
#[derive(Debug, Clone, Copy, PartialEq)]
enum RotorEffect {
    Efficiency(f64),
    Stuck(f64),
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct RotorFault {
    rotor: usize,
    window: Window,
    effect: RotorEffect,
}

/// The sensor and rotor faults of a scenario, built once.
#[derive(Debug, Clone, Default)]
pub struct PlantFaults {
    sensor: Vec<SensorFault>,
    rotor: Vec<RotorFault>,
}

/// The state of the rotors under their faults at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorCondition {
    /// [-] thrust and drag factor per rotor (1: healthy).
    pub efficiency: [f64; NUM_ROTORS],
    /// [rad/s] the speed a stuck rotor turns at.
    pub stuck: [Option<f64>; NUM_ROTORS],
}

impl RotorCondition {
    /// Every rotor healthy.
    pub const HEALTHY: Self = Self {
        efficiency: [1.0; NUM_ROTORS],
        stuck: [None; NUM_ROTORS],
    };

    /// True if no rotor is faulty.
    pub fn is_healthy(&self) -> bool {
        *self == Self::HEALTHY
    }
}

impl PlantFaults {
    /// The plant's share of `faults`; `seed` is the scenario's.
    pub fn new(faults: &[Fault], seed: u64) -> Self {
        let mut out = Self::default();
        for (index, f) in faults.iter().enumerate() {
            let window = f.window();
            let sensor = |channel: Channel, effect| SensorFault {
                channel,
                window,
                effect,
            };
            match *f {
                Fault::SensorNoise { channel, sigma, .. } => {
                    let rng = ChaCha8Rng::seed_from_u64(fault_seed(seed, index));
                    let normal = Normal::new(0.0, sigma).expect("validated: σ ≥ 0 and finite");
                    out.sensor
                        .push(sensor(channel, SensorEffect::Noise(normal, Box::new(rng))));
                }
                Fault::SensorBias { channel, bias, .. } => {
                    out.sensor.push(sensor(channel, SensorEffect::Bias(bias)))
                }
                Fault::SensorDrift { channel, rate, .. } => {
                    out.sensor.push(sensor(channel, SensorEffect::Drift(rate)))
                }
                Fault::SensorDropout { channel, .. } => {
                    out.sensor.push(sensor(channel, SensorEffect::Dropout))
                }
                Fault::RotorEfficiency {
                    rotor, efficiency, ..
                } => out.rotor.push(RotorFault {
                    rotor: rotor as usize - 1,
                    window,
                    effect: RotorEffect::Efficiency(efficiency),
                }),
                Fault::RotorStuck { rotor, speed, .. } => out.rotor.push(RotorFault {
                    rotor: rotor as usize - 1,
                    window,
                    effect: RotorEffect::Stuck(speed),
                }),
                _ => {}
            }
        }
        out
    }

    /// True if the plan has no rotor fault (the plant's fast path).
    pub fn no_rotor_faults(&self) -> bool {
        self.rotor.is_empty()
    }

    /// Applies the sensor faults active at tick time `t` to the measured channels
    /// q = [x y z φ θ ψ], in plan order.
    pub fn apply_to_sensor(&mut self, t: f64, measured: &mut [f64; 6]) {
        for f in &mut self.sensor {
            if !f.window.contains(t) {
                continue;
            }
            let value = &mut measured[f.channel.index()];
            match &mut f.effect {
                SensorEffect::Noise(normal, rng) => *value += normal.sample(rng.as_mut()),
                SensorEffect::Bias(b) => *value += *b,
                SensorEffect::Drift(rate) => *value += *rate * (t - f.window.at),
                SensorEffect::Dropout => *value = f64::NAN,
            }
        }
    }

    /// The rotors' condition at tick time `t`; a later fault on the same rotor wins.
    pub fn rotors_at(&self, t: f64) -> RotorCondition {
        let mut c = RotorCondition::HEALTHY;
        for f in self.rotor.iter().filter(|f| f.window.contains(t)) {
            match f.effect {
                RotorEffect::Efficiency(e) => c.efficiency[f.rotor] = e,
                RotorEffect::Stuck(speed) => c.stuck[f.rotor] = Some(speed),
            }
        }
        c
    }
}

/// A stream per fault: the scenario seed mixed with the fault's index (SplitMix64's
/// increment), so that adding a fault does not change another's numbers.
fn fault_seed(seed: u64, index: usize) -> u64 {
    seed ^ (index as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(text: &str) -> Vec<Fault> {
        #[derive(serde::Deserialize)]
        struct Plan {
            faults: Vec<Fault>,
        }
        toml::from_str::<Plan>(text).unwrap().faults
    }

    #[test]
    fn sensor_faults_hit_their_channel_inside_their_window_only() {
        let faults = plan(
            r#"
            [[faults]]
            kind = "sensor-bias"
            channel = "z"
            at = 1.0
            duration = 0.5
            bias = 0.2
            [[faults]]
            kind = "sensor-drift"
            channel = "x"
            at = 1.0
            rate = 0.1
            [[faults]]
            kind = "sensor-dropout"
            channel = "psi"
            at = 2.0
            duration = 0.001
        "#,
        );
        let mut f = PlantFaults::new(&faults, 7);
        let mut q = [0.0; 6];
        f.apply_to_sensor(0.999, &mut q);
        assert_eq!(q, [0.0; 6]);
        f.apply_to_sensor(1.25, &mut q);
        assert_eq!(q[2], 0.2);
        assert!((q[0] - 0.025).abs() < 1e-15);
        let mut q = [0.0; 6];
        f.apply_to_sensor(1.5, &mut q);
        assert_eq!(q[2], 0.0, "the bias window is [1.0, 1.5)");
        let mut q = [0.0; 6];
        f.apply_to_sensor(2.0, &mut q);
        assert!(q[5].is_nan());
        let mut q = [0.0; 6];
        f.apply_to_sensor(2.001, &mut q);
        assert!(q[5] == 0.0);
    }

    #[test]
    fn noise_is_reproducible_from_the_seed_and_has_its_sigma() {
        let faults = plan(
            "[[faults]]\nkind = \"sensor-noise\"\nchannel = \"theta\"\nat = 0.0\nsigma = 0.01\n",
        );
        let draws = |seed| {
            let mut f = PlantFaults::new(&faults, seed);
            (0..20_000)
                .map(|k| {
                    let mut q = [0.0; 6];
                    f.apply_to_sensor(k as f64 * 1e-3, &mut q);
                    q[4]
                })
                .collect::<Vec<_>>()
        };
        let a = draws(1);
        assert_eq!(a, draws(1));
        assert_ne!(a, draws(2));
        let var = a.iter().map(|v| v * v).sum::<f64>() / a.len() as f64;
        assert!((var.sqrt() - 0.01).abs() < 0.0005, "σ = {}", var.sqrt());
    }

    #[test]
    fn rotor_faults_set_efficiency_and_stuck_speed_in_their_window() {
        let faults = plan(
            r#"
            [[faults]]
            kind = "rotor-efficiency"
            rotor = 2
            at = 1.0
            efficiency = 0.6
            [[faults]]
            kind = "rotor-stuck"
            rotor = 4
            at = 1.0
            duration = 1.0
            speed = 300.0
        "#,
        );
        let f = PlantFaults::new(&faults, 0);
        assert!(f.rotors_at(0.5).is_healthy());
        let c = f.rotors_at(1.5);
        assert_eq!(c.efficiency, [1.0, 0.6, 1.0, 1.0]);
        assert_eq!(c.stuck, [None, None, None, Some(300.0)]);
        assert_eq!(f.rotors_at(2.5).stuck, [None; 4]);
    }
}
