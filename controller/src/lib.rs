//! The controller: per-axis dynamic compensators with integral reconstructors, gain maps
//! from B-spline neural networks, under-actuation and input maps, and the mixer.
//!
//! - [`compensator`]: eqs. (11), (13)–(14), (20)–(22);
//! - [`gains`]: eqs. (16)–(17), (34), (45);
//! - [`bsann`]: eqs. (27)–(28), with the decisions the paper leaves open;
//! - [`underactuation`]: eq. (8), read in the yaw frame under the rigid body
//!   ([`Scenario::eq8_in_yaw_frame`]); [`input_map`]: eq. (26); [`mixer`]: inverse of eq. (1);
//! - [`input_guard`]: what is let into the compensators (invalid values are held);
//! - [`checkpoint`]: the evolving state as numbers, for a restarted controller;
//! - [`Controller`]: one tick, from a sensor and a reference sample to a command.
//! - [`process`]: the controller process of a run (`quadloop controller`).
//!
//! The controller sees only the measured positions and angles of the `sensor` topic and the
//! `reference` topic: it never depends on the plant and never sees velocities.
//!
//! **Ground (anti-windup).** Below `ground_height` the vehicle is on the ground (only where
//! the scenario's `ground_rest` holds; without it every loop runs from t = 0, as in the
//! paper's experiments, which have no ground). If the
//! height reference is below it too, nothing is asked: every compensator is held at rest,
//! learning pauses, and the motors idle (u = 0). If the height reference rises, the height
//! loop runs (it must build up thrust to lift off) and so do the attitude loops (so that a
//! torque disturbance meets an engaged loop at lift-off), while the lateral loops stay at
//! rest, since the vehicle cannot move sideways on its gear; they engage bumplessly once
//! it is off the ground.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, Section 3.

pub mod bsann;
pub mod checkpoint;
pub mod compensator;
pub mod gains;
pub mod input_guard;
pub mod input_map;
pub mod mixer;
pub mod process;
pub mod underactuation;

use bsann::{BsplineNetwork, Washout};
use bus::topics::{
    COMMAND_FLAG_IDLE, COMMAND_FLAG_REFERENCE_HELD, COMMAND_FLAG_ROTOR_SATURATED,
    COMMAND_FLAG_SENSOR_HELD, COMMAND_FLAG_TILT_LIMITED, MAX_GAIN_PARAMS,
};
use bus::{Axis, CommandSample, ReferenceSample, RotorParams, SensorSample, DT, NUM_AXES};
use compensator::Compensator;
use frames::kinematics::{self, TiltTrig};
use gains::MAX_GAINS;
use input_guard::{GuardCounters, InputGuard};
use scenario::limits::CommandLimits;
use scenario::{AxisGains, GainsMode, PlantModel, Polynomial, Scenario};

/// One axis: its compensator and where its gains come from.
#[derive(Debug, Clone)]
struct AxisLoop {
    polynomial: Polynomial,
    order: usize,
    networks: [Option<BsplineNetwork>; MAX_GAIN_PARAMS],
    use_networks: bool,
    compensator: Compensator,
    washout: Washout,
    params: [f64; MAX_GAIN_PARAMS],
    beta: [f64; MAX_GAINS],
    /// Held at rest last tick: the next active tick engages bumplessly.
    resting: bool,
    /// The inputs of the last [`AxisLoop::update`], replayed by [`AxisLoop::coast`]; not
    /// checkpointed (the next tick sets them again).
    last_update: LastUpdate,
}

/// What one tick's update of eqs. (11) and (14) was given.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct LastUpdate {
    error: f64,
    realised: f64,
    saturated: bool,
    /// An update happened since the last rest.
    valid: bool,
}

impl AxisLoop {
    fn save_state(&self, w: &mut checkpoint::StateWriter) {
        self.compensator.save_state(w);
        self.washout.save_state(w);
        for net in self.networks.iter().flatten() {
            net.save_state(w);
        }
        w.put_all(&self.params);
        w.put_all(&self.beta);
        w.put(if self.resting { 1.0 } else { 0.0 });
    }

    fn load_state(&mut self, r: &mut checkpoint::StateReader) {
        self.compensator.load_state(r);
        self.washout.load_state(r);
        for net in self.networks.iter_mut().flatten() {
            net.load_state(r);
        }
        r.take_all(&mut self.params);
        r.take_all(&mut self.beta);
        self.resting = r.take() == 1.0;
    }

    fn new(spec: &AxisGains, mode: GainsMode, order: usize, washout_corner: f64) -> Self {
        let n = spec.polynomial.num_params();
        let mut fixed = [f64::NAN; MAX_GAIN_PARAMS];
        let mut networks = [None; MAX_GAIN_PARAMS];
        for i in 0..n {
            fixed[i] = spec.fixed[i];
            networks[i] = Some(BsplineNetwork::new(
                &spec.networks[i],
                mode == GainsMode::Adaptive,
            ));
        }
        let mut axis = Self {
            polynomial: spec.polynomial,
            order,
            networks,
            use_networks: mode != GainsMode::Fixed,
            compensator: Compensator::new(order, DT),
            washout: Washout::new(order + 2, washout_corner, DT),
            params: fixed,
            beta: [0.0; MAX_GAINS],
            resting: false,
            last_update: LastUpdate::default(),
        };
        axis.schedule(0.0, false);
        axis
    }

    /// This tick's parameters and gains; `learn` lets the networks take a step of eq. (28).
    #[inline]
    fn schedule(&mut self, error: f64, learn: bool) {
        if self.use_networks {
            let rate = if learn {
                self.washout.step(self.compensator.reconstructed_rate())
            } else {
                0.0
            };
            let n = self.polynomial.num_params();
            for (param, net) in self.params[..n].iter_mut().zip(&mut self.networks[..n]) {
                if let Some(net) = net {
                    *param = if learn {
                        net.step(error, rate)
                    } else {
                        net.evaluate(error, rate)
                    };
                }
            }
        }
        let lead = self.lead_gain();
        gains::gains(self.polynomial, &self.params, self.order, &mut self.beta);
        self.compensator.retune_lead(lead, self.lead_gain());
    }

    /// Eq. (13) for this tick, engaging bumplessly after a rest.
    #[inline]
    fn output(&mut self, error: f64) -> f64 {
        if self.resting {
            self.resting = false;
            self.compensator.engage(error, &self.beta);
        }
        self.compensator.output(error, &self.beta)
    }

    #[inline]
    fn update(&mut self, error: f64, realised: f64, saturated: bool) {
        self.compensator
            .update(error, &self.beta, realised, saturated);
        self.last_update = LastUpdate {
            error,
            realised,
            saturated,
            valid: true,
        };
    }

    /// Advances eqs. (11) and (14) over `ticks` ticks that had no sample, with the last
    /// tick's inputs held: the plant held the last command meanwhile, so the reconstructor
    /// integrates the acceleration it asked for, and the integrators the last error.
    fn coast(&mut self, ticks: u64) {
        let held = self.last_update;
        if self.resting || !held.valid {
            return;
        }
        for _ in 0..ticks {
            self.compensator
                .update(held.error, &self.beta, held.realised, held.saturated);
        }
    }

    /// Held at rest (on the ground): gains follow the networks without learning.
    fn rest(&mut self, error: f64) {
        self.resting = true;
        self.last_update = LastUpdate::default();
        self.compensator.reset();
        self.washout.reset();
        self.schedule(error, false);
    }

    fn lead_gain(&self) -> f64 {
        self.beta[self.order + 3]
    }
}

/// The u and τ_η a command carries ([`Controller::applied`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Applied {
    /// [N] u.
    thrust: f64,
    /// [N m] generalised torques τ_η of eq. (5).
    torque: [f64; 3],
    /// Some channel carries less than the loops asked.
    reduced: bool,
}

/// The loops' demand of one tick ([`Controller::demand`]); all zero when idle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Demand {
    /// The virtual controls v_μ.
    v: [f64; NUM_AXES],
    /// [N] u of eq. (26).
    thrust: f64,
    /// [rad] φ*, θ* of eq. (8).
    attitude_ref: [f64; 2],
    height: HeightUpdate,
    /// Eq. (8)'s tilt limit clipped a reference.
    tilt_limited: bool,
}

/// What the height loop's update after the command needs, from before the mixer.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct HeightUpdate {
    /// [m/s²] the v_z that eq. (26)'s u realises (−g where u was clipped at 0).
    realised: f64,
    /// u was clipped, or the ground held the vehicle up.
    saturated: bool,
    /// [-] cos φ cos θ at the measured attitude.
    tilt_factor: f64,
    on_ground: bool,
}

/// The whole controller; built once, [`Controller::step`] each tick without allocating.
#[derive(Debug, Clone)]
pub struct Controller {
    axes: [AxisLoop; NUM_AXES],
    mass: f64,
    inertia: [f64; 3],
    arm: f64,
    rotors: RotorParams,
    /// `fidelity = "rotors"`: the command carries, and the loops integrate, what the mixer
    /// realises (anti-windup); under `ideal`, what the plant's command limits let through.
    rotor_feedback: bool,
    /// The plant's command checks; `ideal` keeps u and τ inside them.
    limits: CommandLimits,
    /// sin of the tilt limit on |φ*| and |θ*| of eq. (8).
    sin_tilt_limit: f64,
    /// Eq. (8) reads (v_x, v_y) turned into the yaw frame ([`Scenario::eq8_in_yaw_frame`]).
    eq8_in_yaw_frame: bool,
    /// The plant model whose W(η) converts τ_η to body torques for the mixer.
    model: PlantModel,
    /// Below this measured height [m] the vehicle is on the ground; `-inf` when the loops
    /// never rest (`Scenario::ground_rest` false).
    ground_height: f64,
    guard: InputGuard,
    /// [ticks] The longest gap [`Controller::coast`] bridges: the plant's failsafe hold,
    /// after which the plant no longer applies the held command.
    coast_limit: u64,
}

/// Wraps an angle difference into (−π, π]; one already there is returned as it is.
#[inline]
fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        return a;
    }
    let w = a.rem_euclid(TAU);
    if w > PI {
        w - TAU
    } else {
        w
    }
}

impl Controller {
    /// Writes every state that evolves (see [`checkpoint`]).
    pub(crate) fn save_state(&self, w: &mut checkpoint::StateWriter) {
        for axis in &self.axes {
            axis.save_state(w);
        }
        self.guard.save_state(w);
    }

    /// Reads what [`Controller::save_state`] wrote.
    pub(crate) fn load_state(&mut self, r: &mut checkpoint::StateReader) {
        for axis in self.axes.iter_mut() {
            axis.load_state(r);
        }
        self.guard.load_state(r);
    }

    /// What the input guard held so far.
    pub fn guard_counters(&self) -> GuardCounters {
        self.guard.counters()
    }

    /// The controller of `scenario` with gains from `mode`. It knows only the nominal mass
    /// `vehicle.mass` (eq. 48's m_n), the inertia and the rotor constants.
    pub fn new(scenario: &Scenario, mode: GainsMode) -> Self {
        let c = &scenario.controller;
        let order = c.taylor_order as usize;
        let specs = c.axes();
        let axes = std::array::from_fn(|i| AxisLoop::new(specs[i], mode, order, c.rate_washout));
        Self {
            axes,
            mass: scenario.vehicle.mass,
            inertia: scenario.vehicle.inertia,
            arm: scenario.vehicle.arm,
            rotors: scenario.rotors,
            rotor_feedback: scenario.fidelity == scenario::Fidelity::Rotors,
            limits: CommandLimits::new(scenario),
            sin_tilt_limit: c.tilt_limit.sin(),
            eq8_in_yaw_frame: scenario.eq8_in_yaw_frame(),
            model: scenario.plant.model,
            ground_height: if scenario.ground_rest() {
                c.ground_height
            } else {
                f64::NEG_INFINITY
            },
            guard: InputGuard::default(),
            coast_limit: (scenario.plant.failsafe.hold / DT).round() as u64,
        }
    }

    /// Ticks without a sample (skipped, dropped or late sensor samples, or a stalled
    /// controller): advances every active loop's integral reconstructor and integrators as
    /// if the last tick's inputs had come again, up to the plant's failsafe hold, so that
    /// the controller's time keeps to the plant's. Without it, a gap of n ticks leaves the
    /// compensators n ticks behind the vehicle, and the next output jumps: Exp. 1 after an
    /// 8 ms gap asked for a roll acceleration of 127 rad/s² against 2 before it.
    /// The networks do not learn over the gap. Returns the ticks advanced.
    pub fn coast(&mut self, ticks: u64) -> u64 {
        let ticks = ticks.min(self.coast_limit);
        for axis in self.axes.iter_mut() {
            axis.coast(ticks);
        }
        ticks
    }

    /// Eq. (8) for the virtual controls (v_x, v_y) at measured yaw ψ, in the frame of
    /// [`Scenario::eq8_in_yaw_frame`]: the references and the world-frame (v_x, v_y) they
    /// realise, exactly the asked ones unless the tilt limit clipped them.
    #[inline]
    fn plane_references(
        &self,
        v_x: f64,
        v_y: f64,
        thrust: f64,
        psi: f64,
        cos_theta: f64,
    ) -> (underactuation::AttitudeReferences, [f64; 2]) {
        let limit = self.sin_tilt_limit;
        if !self.eq8_in_yaw_frame {
            let att =
                underactuation::attitude_references(v_x, v_y, thrust, self.mass, cos_theta, limit);
            return (att, att.realised);
        }
        let (spsi, cpsi) = psi.sin_cos();
        let (x, y) = kinematics::turn_by_yaw(v_x, v_y, -spsi, cpsi);
        let att = underactuation::attitude_references(x, y, thrust, self.mass, cos_theta, limit);
        let realised = if att.limited {
            let (x, y) = kinematics::turn_by_yaw(att.realised[0], att.realised[1], spsi, cpsi);
            [x, y]
        } else {
            [v_x, v_y]
        };
        (att, realised)
    }

    /// The height loop's demand: v_z, and u by eq. (26)'s first row, with what the update
    /// after the command needs.
    #[inline]
    fn height_demand(
        &mut self,
        error: f64,
        tilt_factor: f64,
        on_ground: bool,
    ) -> (f64, f64, HeightUpdate) {
        let z = &mut self.axes[Axis::Z.index()];
        z.schedule(error, true);
        let v_z = z.output(error);
        let (u, mut realised, mut saturated) = input_map::thrust(v_z, self.mass, tilt_factor);
        if on_ground && realised < 0.0 {
            // the ground holds the vehicle up: no downward acceleration is realised
            realised = 0.0;
            saturated = true;
        }
        let height = HeightUpdate {
            realised,
            saturated,
            tilt_factor,
            on_ground,
        };
        (v_z, u, height)
    }

    /// The demand of a tick that is not idle: height first, then the plane by eq. (8) (whose
    /// loops are updated here, with what the tilt limit let through), then the attitude
    /// about the references eq. (8) gave; `error` gets the attitude errors.
    #[inline]
    fn demand(
        &mut self,
        q: &[f64; 6],
        error: &mut [f64; NUM_AXES],
        on_ground: bool,
        cos_theta: f64,
        tilt_factor: f64,
    ) -> Demand {
        let mut d = Demand::default();
        (d.v[2], d.thrust, d.height) = self.height_demand(error[2], tilt_factor, on_ground);
        // plane, eq. (8): on the ground the vehicle cannot move sideways, so the
        // lateral loops rest and ask for a level attitude
        if on_ground {
            for i in [0, 1] {
                self.axes[i].rest(error[i]);
            }
        } else {
            for i in [0, 1] {
                self.axes[i].schedule(error[i], true);
                d.v[i] = self.axes[i].output(error[i]);
            }
            let (att, realised) = self.plane_references(d.v[0], d.v[1], d.thrust, q[5], cos_theta);
            d.tilt_limited = att.limited;
            for i in [0, 1] {
                self.axes[i].update(error[i], realised[i], realised[i] != d.v[i]);
            }
            d.attitude_ref = [att.roll, att.pitch];
        }
        // attitude, eq. (26) last three rows: running from the first thrust on, so that
        // a torque disturbance meets an engaged loop at lift-off
        error[3] = q[3] - d.attitude_ref[0];
        error[4] = q[4] - d.attitude_ref[1];
        for i in [3, 4, 5] {
            self.axes[i].schedule(error[i], true);
            d.v[i] = self.axes[i].output(error[i]);
        }
        d
    }

    /// What a command carries of the loops' demand u, τ_η (eq. 26). Under `rotors`, what
    /// the mixer's rotor speeds realise (eq. 1, [`mixer::mix_at`]): u and τ never ask for
    /// more than the rotors give. Under `ideal`, the demand inside the plant's command
    /// limits ([`CommandLimits`]), so that the plant never refuses it; a non-finite demand
    /// becomes u = 0, τ = 0, as the mixer stops the rotors for one.
    #[inline]
    fn applied(&self, thrust: f64, torque: &[f64; 3], mixed: &mixer::Mixed) -> Applied {
        if self.rotor_feedback {
            return Applied {
                thrust: mixed.thrust,
                torque: mixed.torque,
                reduced: mixed.saturated,
            };
        }
        if !(thrust.is_finite() && torque.iter().all(|t| t.is_finite())) {
            return Applied {
                thrust: 0.0,
                torque: [0.0; 3],
                reduced: true,
            };
        }
        let limits = &self.limits;
        let bounded_thrust = thrust.clamp(0.0, limits.thrust);
        let bounded_torque = torque.map(|t| t.clamp(-limits.torque, limits.torque));
        Applied {
            thrust: bounded_thrust,
            torque: bounded_torque,
            reduced: bounded_thrust != thrust || bounded_torque != *torque,
        }
    }

    /// Eqs. (11) and (14) of the height and attitude loops after the command: each
    /// integrates what `applied` realises of its demand (anti-windup,
    /// [`compensator`]: ê takes the realised acceleration, the δ hold while it differs
    /// from v). `thrust` is the u the height loop asked.
    #[inline]
    fn update_height_and_attitude(
        &mut self,
        error: &[f64; NUM_AXES],
        v: &[f64; NUM_AXES],
        thrust: f64,
        applied: &Applied,
        height: HeightUpdate,
    ) {
        let (mut realised_z, mut height_saturated) = (height.realised, height.saturated);
        let mut realised = [v[3], v[4], v[5]];
        let mut attitude_saturated = [false; 3];
        if applied.reduced {
            if applied.thrust != thrust {
                let v_z = input_map::realised_v_z(applied.thrust, self.mass, height.tilt_factor);
                // the ground holds the vehicle up: no downward acceleration is realised
                realised_z = if height.on_ground { v_z.max(0.0) } else { v_z };
                height_saturated = true;
            }
            for j in 0..3 {
                let r = applied.torque[j] / self.inertia[j];
                if (r - v[3 + j]).abs() > 1e-9 * (1.0 + v[3 + j].abs()) {
                    realised[j] = r;
                    attitude_saturated[j] = true;
                }
            }
        }
        self.axes[Axis::Z.index()].update(error[2], realised_z, height_saturated);
        for j in 0..3 {
            self.axes[3 + j].update(error[3 + j], realised[j], attitude_saturated[j]);
        }
    }

    /// One tick: command k from sensor k and reference k. Sets every field of `out` but
    /// `stamp_ns` and `sensor_received_ns`, which belong to the caller.
    pub fn step(
        &mut self,
        sensor: &SensorSample,
        reference: &ReferenceSample,
        out: &mut CommandSample,
    ) {
        let mut q = [0.0; 6];
        let held_channels = self.guard.sensor(sensor, &mut q);
        let ((reference_position, reference_yaw), reference_held) = self.guard.reference(reference);
        let mut error = [0.0; NUM_AXES];
        for i in 0..3 {
            error[i] = q[i] - reference_position[i];
        }
        error[Axis::Psi.index()] = wrap_angle(q[5] - reference_yaw);
        let on_ground = q[2] < self.ground_height;
        let idle = on_ground && reference_position[2] < self.ground_height;
        let (sphi, cphi) = q[3].sin_cos();
        let (stheta, ctheta) = q[4].sin_cos();
        let mut flags = 0;
        if held_channels != 0 {
            flags |= COMMAND_FLAG_SENSOR_HELD;
        }
        if reference_held {
            flags |= COMMAND_FLAG_REFERENCE_HELD;
        }
        let demand = if idle {
            flags |= COMMAND_FLAG_IDLE;
            for (i, axis) in self.axes.iter_mut().enumerate() {
                axis.rest(error[i]);
            }
            Demand::default()
        } else {
            self.demand(&q, &mut error, on_ground, ctheta, cphi * ctheta)
        };
        if demand.tilt_limited {
            flags |= COMMAND_FLAG_TILT_LIMITED;
        }
        let (v, thrust) = (demand.v, demand.thrust);
        let torque = input_map::torques([v[3], v[4], v[5]], &self.inertia);
        let frame = mixer::TorqueFrame::new(
            self.model,
            TiltTrig {
                sphi,
                cphi,
                stheta,
                ctheta,
            },
        );
        let mixed = mixer::mix_at(thrust, &torque, &frame, &self.rotors, self.arm);
        let applied = self.applied(thrust, &torque, &mixed);
        if !idle {
            self.update_height_and_attitude(&error, &v, thrust, &applied, demand.height);
        }
        if mixed.saturated {
            flags |= COMMAND_FLAG_ROTOR_SATURATED;
        }

        out.seq = sensor.seq;
        out.sensor_stamp_ns = sensor.stamp_ns;
        out.flags = flags;
        out.thrust = applied.thrust;
        out.torque = applied.torque;
        out.rotor_speed = mixed.speed;
        out.virtual_control = v;
        out.attitude_ref = demand.attitude_ref;
        out.error = error;
        for (i, axis) in self.axes.iter().enumerate() {
            out.gain_params[i] = axis.params;
            out.lead_gain[i] = axis.lead_gain();
            out.reconstructed_rate[i] = axis.compensator.reconstructed_rate();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bus::topics::CHECKPOINT_CAPACITY;

    /// Hovering at 1 m with adaptive gains; `hold` is the plant's failsafe hold.
    fn hover(hold: f64) -> Scenario {
        let text = format!(
            r#"
            name = "hover"
            duration = 1.0
            gains = "adaptive"
            [reference]
            xy = {{ kind = "hold", x = 0.0, y = 0.0 }}
            z = {{ kind = "constant", value = 1.0 }}
            [plant.failsafe]
            hold = {hold}
            ramp_down = 1.0
            "#
        );
        Scenario::parse(&text, "hover.toml").unwrap()
    }

    /// Every evolving state, as bits (unused gain parameters are NaN).
    fn state(c: &Controller) -> Vec<u64> {
        let mut buf = [0.0; CHECKPOINT_CAPACITY];
        let n = checkpoint::save(c, &mut buf).unwrap();
        buf[..n].iter().map(|v| v.to_bits()).collect()
    }

    /// A sensor sample off the hover point, so that every loop has an error.
    fn sensor(seq: u64, z: f64) -> SensorSample {
        SensorSample {
            seq,
            measured: [0.05, -0.03, z, 0.02, -0.01, 0.03],
            ..Default::default()
        }
    }

    fn reference(seq: u64) -> ReferenceSample {
        ReferenceSample {
            seq,
            position: [0.0, 0.0, 1.0],
            ..Default::default()
        }
    }

    /// A controller of [`hover`] after one tick 2 cm below the hover point.
    fn stepped_once(hold: f64) -> Controller {
        let mut c = Controller::new(&hover(hold), GainsMode::Adaptive);
        c.step(
            &sensor(0, 0.98),
            &reference(0),
            &mut CommandSample::default(),
        );
        c
    }

    #[test]
    fn coast_replays_the_last_update_with_the_networks_still() {
        let mut c = stepped_once(0.1);
        let mut by_hand = c.clone();
        for axis in by_hand.axes.iter_mut() {
            let held = axis.last_update;
            assert!(held.valid);
            for _ in 0..7 {
                axis.compensator
                    .update(held.error, &axis.beta, held.realised, held.saturated);
            }
        }
        let before = c.clone();
        c.coast(7);
        assert_eq!(state(&c), state(&by_hand));
        assert_ne!(state(&c), state(&before), "coasting moved nothing");
        for (a, b) in c.axes.iter().zip(&before.axes) {
            assert_eq!(a.networks, b.networks, "a network learnt while coasting");
            // eq. (11) over 7 ticks of the held acceleration
            let moved = a.compensator.reconstructed_rate() - b.compensator.reconstructed_rate();
            let expected = 7.0 * DT * b.last_update.realised;
            assert!(
                (moved - expected).abs() <= 1e-12 * (1.0 + expected.abs()),
                "ê moved {moved}, expected {expected}"
            );
        }
        c.coast(0);
        assert_eq!(state(&c), state(&by_hand));
    }

    #[test]
    fn coast_stops_at_the_failsafe_hold_and_leaves_resting_loops_alone() {
        // hold 5 ms: 5 ticks at most
        let c = stepped_once(0.005);
        let (mut five, mut many) = (c.clone(), c.clone());
        assert_eq!(five.coast(5), 5);
        assert_eq!(many.coast(1_000), 5);
        assert_eq!(state(&five), state(&many));
        assert_ne!(state(&five), state(&c));

        // on the ground with the reference on the ground: every loop rests, nothing moves
        let mut ground = Controller::new(&hover(0.005), GainsMode::Adaptive);
        let mut out = CommandSample::default();
        let mut on_ground = reference(0);
        on_ground.position[2] = 0.0;
        ground.step(&sensor(0, 0.0), &on_ground, &mut out);
        assert_ne!(out.flags & COMMAND_FLAG_IDLE, 0);
        let rested = state(&ground);
        ground.coast(5);
        assert_eq!(state(&ground), rested);
    }

    /// On the ground with z* on the ground: every loop rests and the motors idle where the
    /// loops rest on the ground (`plant.ground`, by default); without a ground (the paper's
    /// set-up) every loop runs, the lateral ones too.
    #[test]
    fn loops_rest_on_the_ground_only_where_the_scenario_has_one() {
        let on_the_ground = |text: &str| {
            let s = Scenario::parse(text, "ground.toml").unwrap();
            let mut c = Controller::new(&s, GainsMode::Fixed);
            let mut out = CommandSample::default();
            let mut r = reference(0);
            r.position = [0.3, 0.0, 0.0];
            c.step(&sensor(0, 0.0), &r, &mut out);
            out
        };
        let base = "name = \"g\"\nduration = 1.0\n[reference]\nxy = { kind = \"hold\", x = 0.3, y = 0.0 }\nz = { kind = \"constant\", value = 0.0 }\n";
        for text in [
            base.to_string(),
            format!("{base}[controller]\nground_rest = true\n"),
        ] {
            let out = on_the_ground(&text);
            assert_ne!(out.flags & COMMAND_FLAG_IDLE, 0, "{text}");
            assert_eq!((out.thrust, out.virtual_control), (0.0, [0.0; NUM_AXES]));
        }
        for text in [
            format!("{base}[plant]\nground = false\n"),
            format!("{base}[controller]\nground_rest = false\n"),
        ] {
            let out = on_the_ground(&text);
            assert_eq!(out.flags & COMMAND_FLAG_IDLE, 0, "{text}");
            assert!(out.thrust > 0.0, "{text}");
            // 0.25 m behind in x: the x loop asks to move on at once
            assert!(
                out.virtual_control[0] > 0.0,
                "{text}: {:?}",
                out.virtual_control
            );
        }
    }

    /// Under `ideal` a demand beyond the plant's command limits is cut to them, so the
    /// plant never refuses it, and the loops integrate what was cut (anti-windup).
    #[test]
    fn under_ideal_the_command_stays_inside_the_plants_limits() {
        let s = hover(0.1);
        let limits = CommandLimits::new(&s);
        let mut c = Controller::new(&s, GainsMode::Fixed);
        let mut out = CommandSample::default();
        // 999 m below the reference and 3 rad off in yaw: far beyond 50 weights and 120 N m
        let far = ReferenceSample {
            position: [0.0, 0.0, 1000.0],
            yaw: 3.0,
            ..reference(0)
        };
        c.step(&sensor(0, 1.0), &far, &mut out);
        assert!(s.vehicle.mass * out.virtual_control[2] > limits.thrust);
        assert!(s.vehicle.inertia[2] * out.virtual_control[5].abs() > limits.torque);
        assert_eq!(out.thrust, limits.thrust);
        assert!(
            out.torque.iter().all(|t| t.abs() <= limits.torque),
            "{:?}",
            out.torque
        );
        // the reconstructors took what was applied, not what was asked
        let realised_yaw = out.torque[2] / s.vehicle.inertia[2];
        let rate = c.axes[Axis::Psi.index()].compensator.reconstructed_rate();
        assert!(
            (rate - realised_yaw * DT).abs() < 1e-12,
            "{rate} vs {realised_yaw}"
        );
    }

    #[test]
    fn wrap_angle_stays_in_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(0.1) - 0.1).abs() < 1e-15);
    }
}
