//! What the controller lets into its compensators: every measured channel and every
//! reference value is checked before it is used, so that a corrupt or missing value never
//! reaches an integrator (the compensators of eqs. 13–14 and the reconstructors of eq. 11
//! would carry it for the rest of the run).
//!
//! A measured channel is valid if it is finite, within ±[`MAX_MAGNITUDE`], and within
//! [`MAX_RATE`] · (ticks since its last valid value) of that value: no vehicle this
//! controller flies moves 1 m or turns 1 rad in 10 ms, so a larger jump is a corrupt
//! sample, not motion. An invalid channel is replaced by its last valid value (a
//! zero-order hold) and counted. The bound grows with the ticks held, so a channel that
//! comes back after a dropout is accepted again even if the vehicle moved meanwhile.
//!
//! A reference is valid if every value is finite and within ±[`MAX_MAGNITUDE`]; it has no
//! rate bound, since a planned reference may step (Exp. 3's take-off is a 1 m step at
//! t = 0). An invalid one is replaced by the last valid reference and counted.

use bus::{ReferenceSample, SensorSample};

/// [m or rad] The largest magnitude a measured or reference value may have.
pub const MAX_MAGNITUDE: f64 = 1e4;

/// [m/s or rad/s] The fastest a measured channel may change.
pub const MAX_RATE: f64 = 100.0;

/// Counts of what was held.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GuardCounters {
    /// Measured channels replaced by their last valid value (one per channel and tick).
    pub sensor_channels_held: u64,
    /// Sensor samples with at least one channel held.
    pub sensor_samples_held: u64,
    /// Reference samples replaced by the last valid one (invalid values).
    pub references_invalid: u64,
}

/// The last valid inputs and what was held.
#[derive(Debug, Clone)]
pub struct InputGuard {
    measured: [f64; 6],
    /// Ticks since each channel's last valid value; `None` before the first.
    since_valid: [Option<u64>; 6],
    reference: Option<([f64; 3], f64)>,
    counters: GuardCounters,
}

impl Default for InputGuard {
    fn default() -> Self {
        Self {
            measured: [0.0; 6],
            since_valid: [None; 6],
            reference: None,
            counters: GuardCounters::default(),
        }
    }
}

impl InputGuard {
    /// The last valid values, for a checkpoint ([`crate::checkpoint`]); counters stay with
    /// the process that counted them.
    pub(crate) fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.put_all(&self.measured);
        for n in self.since_valid {
            w.put(n.map_or(-1.0, |n| n as f64));
        }
        match self.reference {
            Some((p, yaw)) => {
                w.put(1.0);
                w.put_all(&p);
                w.put(yaw);
            }
            None => w.put_all(&[0.0; 5]),
        }
    }

    pub(crate) fn load_state(&mut self, r: &mut crate::checkpoint::StateReader) {
        r.take_all(&mut self.measured);
        for n in self.since_valid.iter_mut() {
            let v = r.take();
            *n = (v >= 0.0).then_some(v as u64);
        }
        let have = r.take() == 1.0;
        let mut p = [0.0; 3];
        r.take_all(&mut p);
        let yaw = r.take();
        self.reference = have.then_some((p, yaw));
    }

    /// The measured channels to use for `sensor`: its own where valid, the last valid ones
    /// elsewhere. Returns a bit mask of the channels held (bit i: channel i of q).
    pub fn sensor(&mut self, sensor: &SensorSample, out: &mut [f64; 6]) -> u8 {
        let mut held = 0u8;
        for (i, slot) in out.iter_mut().enumerate() {
            let v = sensor.measured[i];
            let valid = v.is_finite()
                && v.abs() <= MAX_MAGNITUDE
                && match self.since_valid[i] {
                    None => true,
                    Some(n) => (v - self.measured[i]).abs() <= MAX_RATE * bus::DT * (n + 1) as f64,
                };
            if valid {
                self.measured[i] = v;
                self.since_valid[i] = Some(0);
            } else {
                held |= 1 << i;
                self.counters.sensor_channels_held += 1;
                // before any valid value there is nothing to hold but 0, and the first
                // valid value is taken as it comes
                self.since_valid[i] = self.since_valid[i].map(|n| n + 1);
            }
            *slot = self.measured[i];
        }
        if held != 0 {
            self.counters.sensor_samples_held += 1;
        }
        held
    }

    /// The reference to use: `reference` if every value is finite and in range, else the
    /// last valid one (position, yaw). Returns true if it was held.
    pub fn reference(&mut self, reference: &ReferenceSample) -> (([f64; 3], f64), bool) {
        let valid = reference
            .position
            .iter()
            .chain(std::iter::once(&reference.yaw))
            .all(|v| v.is_finite() && v.abs() <= MAX_MAGNITUDE);
        if valid {
            let r = (reference.position, reference.yaw);
            self.reference = Some(r);
            return (r, false);
        }
        self.counters.references_invalid += 1;
        (self.reference.unwrap_or(([0.0; 3], 0.0)), true)
    }

    /// What was held so far.
    pub fn counters(&self) -> GuardCounters {
        self.counters
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensor(q: [f64; 6]) -> SensorSample {
        SensorSample {
            measured: q,
            ..Default::default()
        }
    }

    #[test]
    fn invalid_channels_are_held_and_counted() {
        let mut g = InputGuard::default();
        let mut q = [0.0; 6];
        assert_eq!(g.sensor(&sensor([1.0, 2.0, 3.0, 0.1, 0.2, 0.3]), &mut q), 0);
        let held = g.sensor(
            &sensor([1.0, f64::NAN, 3.001, 1e9, 0.2, f64::INFINITY]),
            &mut q,
        );
        assert_eq!(held, 0b10_1010);
        assert_eq!(q, [1.0, 2.0, 3.001, 0.1, 0.2, 0.3]);
        // a jump of 1 m in one tick is corrupt, 1 cm is motion (bound: 0.1 per tick)
        let held = g.sensor(&sensor([2.0, 2.01, 3.0, 0.1, 0.2, 0.3]), &mut q);
        assert_eq!(held, 0b1);
        assert_eq!(q[0], 1.0);
        assert_eq!(q[1], 2.01);
        let c = g.counters();
        assert_eq!(c.sensor_channels_held, 4);
        assert_eq!(c.sensor_samples_held, 2);
    }

    #[test]
    fn a_channel_back_from_a_dropout_is_accepted_though_the_vehicle_moved() {
        let mut g = InputGuard::default();
        let mut q = [0.0; 6];
        g.sensor(&sensor([0.0; 6]), &mut q);
        for _ in 0..500 {
            g.sensor(&sensor([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]), &mut q);
        }
        // 0.5 s later, 2 m away (4 m/s): within 100 m/s · 0.5 s
        assert_eq!(g.sensor(&sensor([2.0, 0.0, 0.0, 0.0, 0.0, 0.0]), &mut q), 0);
        assert_eq!(q[0], 2.0);
    }

    #[test]
    fn an_invalid_reference_is_held() {
        let mut g = InputGuard::default();
        let good = ReferenceSample {
            position: [1.0, 2.0, 3.0],
            yaw: 0.5,
            ..Default::default()
        };
        assert_eq!(g.reference(&good), (([1.0, 2.0, 3.0], 0.5), false));
        let bad = ReferenceSample {
            position: [1.0, f64::NAN, 3.0],
            ..good
        };
        assert_eq!(g.reference(&bad), (([1.0, 2.0, 3.0], 0.5), true));
        assert_eq!(g.counters().references_invalid, 1);
    }

    /// A reference may step, faster than [`MAX_RATE`] allows a measurement to move: only
    /// its magnitude is bounded.
    #[test]
    fn a_reference_that_steps_is_let_through_and_one_out_of_range_is_held() {
        let mut g = InputGuard::default();
        let at = |z: f64| ReferenceSample {
            position: [0.0, 0.0, z],
            ..Default::default()
        };
        assert_eq!(g.reference(&at(0.0)), (([0.0; 3], 0.0), false));
        // 5 m in one tick: 5000 m/s
        assert_eq!(g.reference(&at(5.0)), (([0.0, 0.0, 5.0], 0.0), false));
        assert_eq!(
            g.reference(&at(2.0 * MAX_MAGNITUDE)),
            (([0.0, 0.0, 5.0], 0.0), true)
        );
        assert_eq!(g.counters().references_invalid, 1);
    }
}
