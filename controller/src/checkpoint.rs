//! The controller's internal state as a flat list of numbers, so that a restarted controller
//! resumes where the killed one was (issue 4): compensator integrators δ and reconstructors
//! ê (eqs. 11, 14), network weights and smoothed outputs (eqs. 27–28), washout states, the
//! gains of the tick, the ground logic's rest flag, and the input guard's last valid values.
//! Configuration (orders, gains of the scenario, limits) is not saved: the restarted
//! controller builds it from the same scenario, and [`restore`] checks the length matches.
//!
//! The controller publishes its state every tick (`bus::topics::CheckpointSample`), the
//! launcher keeps the newest copy (a process that survives the controller, docs/design.md I3)
//! and hands it to the restarted controller.

use crate::Controller;

/// Why a checkpoint could not be restored.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CheckpointError {
    #[error("the checkpoint holds {got} values, this controller's state has {expected}")]
    Length { got: usize, expected: usize },
    #[error("the state does not fit the {capacity} values of a checkpoint")]
    TooLarge { capacity: usize },
    #[error("value {index} of the checkpoint is not finite")]
    NotFinite { index: usize },
}

/// Appends numbers to a checkpoint buffer.
pub struct StateWriter<'a> {
    buf: &'a mut [f64],
    len: usize,
    overflow: bool,
}

impl<'a> StateWriter<'a> {
    pub fn new(buf: &'a mut [f64]) -> Self {
        Self {
            buf,
            len: 0,
            overflow: false,
        }
    }

    #[inline]
    pub fn put(&mut self, v: f64) {
        match self.buf.get_mut(self.len) {
            Some(slot) => *slot = v,
            None => self.overflow = true,
        }
        self.len += 1;
    }

    #[inline]
    pub fn put_all(&mut self, values: &[f64]) {
        for v in values {
            self.put(*v);
        }
    }
}

/// Takes numbers from a checkpoint buffer in the order they were put.
pub struct StateReader<'a> {
    buf: &'a [f64],
    next: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(buf: &'a [f64]) -> Self {
        Self { buf, next: 0 }
    }

    /// The next value (0 past the end: [`restore`] checks the length before reading).
    #[inline]
    pub fn take(&mut self) -> f64 {
        let v = self.buf.get(self.next).copied().unwrap_or(0.0);
        self.next += 1;
        v
    }

    #[inline]
    pub fn take_all(&mut self, out: &mut [f64]) {
        for v in out {
            *v = self.take();
        }
    }
}

/// Writes the controller's state into `buf`; returns how many values it took.
pub fn save(controller: &Controller, buf: &mut [f64]) -> Result<usize, CheckpointError> {
    let mut w = StateWriter::new(buf);
    controller.save_state(&mut w);
    if w.overflow {
        return Err(CheckpointError::TooLarge {
            capacity: w.buf.len(),
        });
    }
    Ok(w.len)
}

/// Restores a state [`save`] wrote, from a controller of the same scenario. NaN is allowed
/// where the state holds it (a network's smoothed output before its first tick);
/// infinities are not.
pub fn restore(controller: &mut Controller, state: &[f64]) -> Result<(), CheckpointError> {
    let mut scratch = [0.0; 1024];
    let expected = save(controller, &mut scratch)?;
    if state.len() != expected {
        return Err(CheckpointError::Length {
            got: state.len(),
            expected,
        });
    }
    if let Some(index) = state.iter().position(|v| v.is_infinite()) {
        return Err(CheckpointError::NotFinite { index });
    }
    controller.load_state(&mut StateReader::new(state));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use bus::{CommandSample, ReferenceSample, SensorSample};
    use scenario::{GainsMode, Scenario};

    fn scenario() -> Scenario {
        Scenario::parse(
            "name = \"t\"\nduration = 5.0\n[start]\nz = 1.0\n[reference]\nxy = { kind = \"hold\", x = 0.5, y = 0.0 }\nz = { kind = \"constant\", value = 1.5 }\n",
            "t.toml",
        )
        .unwrap()
    }

    /// Steps a controller on a made-up measurement that moves with k.
    fn step(c: &mut Controller, k: u64, out: &mut CommandSample) {
        let t = k as f64 * 1e-3;
        let sensor = SensorSample {
            seq: k,
            measured: [0.1 * t, 0.0, 1.0 + 0.2 * t, 0.01, -0.01, 0.0],
            ..Default::default()
        };
        let reference = ReferenceSample {
            seq: k,
            position: [0.5, 0.0, 1.5],
            ..Default::default()
        };
        c.step(&sensor, &reference, out);
    }

    #[test]
    fn a_restored_controller_continues_bit_for_bit() {
        let s = scenario();
        let mut original = Controller::new(&s, GainsMode::Adaptive);
        let mut out = CommandSample::default();
        for k in 0..1500 {
            step(&mut original, k, &mut out);
        }
        let mut buf = [0.0; 512];
        let n = save(&original, &mut buf).unwrap();
        let mut restored = Controller::new(&s, GainsMode::Adaptive);
        restore(&mut restored, &buf[..n]).unwrap();
        let mut fresh = Controller::new(&s, GainsMode::Adaptive);
        let (mut a, mut b, mut c) = Default::default();
        for k in 1500..2500 {
            step(&mut original, k, &mut a);
            step(&mut restored, k, &mut b);
            step(&mut fresh, k, &mut c);
            assert_eq!(a.thrust.to_bits(), b.thrust.to_bits(), "tick {k}");
            assert_eq!(a.torque, b.torque, "tick {k}");
            let bits = |c: &CommandSample| c.gain_params.map(|row| row.map(f64::to_bits));
            assert_eq!(bits(&a), bits(&b), "tick {k}");
        }
        // and a fresh one does not: its integrators start from zero
        assert_ne!(a.thrust, c.thrust);
    }

    #[test]
    fn a_checkpoint_of_another_shape_is_refused() {
        let s = scenario();
        let mut c = Controller::new(&s, GainsMode::Fixed);
        let mut buf = [0.0; 512];
        let n = save(&c, &mut buf).unwrap();
        assert!(matches!(
            restore(&mut c, &buf[..n - 1]),
            Err(CheckpointError::Length { .. })
        ));
        buf[3] = f64::INFINITY;
        assert_eq!(
            restore(&mut c, &buf[..n]),
            Err(CheckpointError::NotFinite { index: 3 })
        );
        assert!(matches!(
            save(&c, &mut [0.0; 8]),
            Err(CheckpointError::TooLarge { capacity: 8 })
        ));
    }
}
