use super::TruthSample;
use crate::wire::wire_sample;
use iceoryx2::prelude::ZeroCopySend;

wire_sample! {
    /// Topic `state`: the true state at tick k as a standard controller expects a full state
    /// estimate: position and velocity in the world frame (ENU), attitude as a unit
    /// quaternion, body rates in the body frame (FLU) (docs/frames.md). Made from truth_k by
    /// [`StateSample::from_truth`]. The paper's controller never reads it (it measures
    /// positions and angles only, `sensor`); it is there for foreign controllers.
    ///
    /// Published every tick that has a sensor sample, just before it: a controller woken by
    /// sensor_k finds state_k already there. Ticks a real-time plant integrates as overruns
    /// have neither.
    ///
    /// Publisher: plant. Subscribers: logger, and any foreign controller that asks (iceoryx2).
    #[repr(C)]
    #[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
    #[type_name("quadloop::StateSample")]
    pub struct StateSample {
        /// [-] tick k.
        pub seq: u64,
        /// [ns] CLOCK_MONOTONIC when published.
        pub stamp_ns: u64,
        /// [m] world frame (ENU, z up): true (x, y, z).
        pub position: [f64; 3],
        /// [m/s] world frame: true (ẋ, ẏ, ż).
        pub velocity: [f64; 3],
        /// [-] unit quaternion (w, x, y, z), Hamilton, body (FLU) to world, w ≥ 0: the
        /// attitude R(η) = Rz(ψ) Rx(−φ) Ry(−θ) of the true angles η = (φ, θ, ψ).
        pub quaternion: [f64; 4],
        /// [rad/s] body frame (FLU): true body rates ω of that attitude, q̇ = ½ q ⊗ (0, ω).
        pub body_rates: [f64; 3],
    }
}

impl StateSample {
    /// The state of `truth` (its q and q̇) stamped `stamp_ns`: position and velocity as they
    /// are, the quaternion and body rates of its angles by [`frames::quaternion_from_euler`]
    /// and [`frames::body_rates`]. No allocation.
    #[inline]
    pub fn from_truth(truth: &TruthSample, stamp_ns: u64) -> Self {
        let (q, qd) = (&truth.position, &truth.velocity);
        let eta = [q[3], q[4], q[5]];
        let eta_dot = [qd[3], qd[4], qd[5]];
        Self {
            seq: truth.seq,
            stamp_ns,
            position: [q[0], q[1], q[2]],
            velocity: [qd[0], qd[1], qd[2]],
            quaternion: frames::quaternion_from_euler(eta),
            body_rates: frames::body_rates(eta, eta_dot),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(position: [f64; 6], velocity: [f64; 6]) -> TruthSample {
        TruthSample {
            seq: 7,
            position,
            velocity,
            ..TruthSample::default()
        }
    }

    fn close<const N: usize>(a: [f64; N], b: [f64; N]) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn level_rest_is_the_identity_quaternion_and_zero_rates() {
        let s = StateSample::from_truth(&truth([1.0, -2.0, 3.0, 0.0, 0.0, 0.0], [0.0; 6]), 42);
        assert_eq!((s.seq, s.stamp_ns), (7, 42));
        assert_eq!(s.position, [1.0, -2.0, 3.0]);
        assert_eq!(s.velocity, [0.0; 3]);
        assert_eq!(s.quaternion, [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(s.body_rates, [0.0; 3]);
    }

    /// Yaw ψ alone is a turn about world z: q = (cos ψ/2, 0, 0, sin ψ/2), and a yaw rate
    /// alone is a body z rate.
    #[test]
    fn a_yawed_attitude_is_a_turn_about_z() {
        let psi = 0.8;
        let s = StateSample::from_truth(
            &truth(
                [0.0, 0.0, 1.0, 0.0, 0.0, psi],
                [0.5, -0.25, 0.1, 0.0, 0.0, 0.3],
            ),
            0,
        );
        assert!(
            close(
                s.quaternion,
                [(psi / 2.0).cos(), 0.0, 0.0, (psi / 2.0).sin()]
            ),
            "{:?}",
            s.quaternion
        );
        assert!(close(s.body_rates, [0.0, 0.0, 0.3]), "{:?}", s.body_rates);
        assert_eq!(s.velocity, [0.5, -0.25, 0.1]);
        // a negative yaw keeps w ≥ 0
        let s = StateSample::from_truth(&truth([0.0, 0.0, 0.0, 0.0, 0.0, -3.0], [0.0; 6]), 0);
        assert!(s.quaternion[0] >= 0.0);
        assert!(close(
            s.quaternion,
            [(1.5f64).cos(), 0.0, 0.0, (-1.5f64).sin()]
        ));
    }

    /// The conversions are the frames crate's, not copies: a tilted, turning attitude gives what
    /// they give.
    #[test]
    fn the_attitude_and_rates_are_those_of_bus_frames() {
        let (eta, eta_dot) = ([0.3, -0.2, 1.1], [0.4, -0.5, 0.6]);
        let s = StateSample::from_truth(
            &truth(
                [0.0, 0.0, 0.0, eta[0], eta[1], eta[2]],
                [0.0, 0.0, 0.0, eta_dot[0], eta_dot[1], eta_dot[2]],
            ),
            0,
        );
        assert_eq!(s.quaternion, frames::quaternion_from_euler(eta));
        assert_eq!(s.body_rates, frames::body_rates(eta, eta_dot));
        let norm: f64 = s.quaternion.iter().map(|x| x * x).sum();
        assert!((norm - 1.0).abs() < 1e-12);
    }
}
