//! The plant: the paper's non-linear quadrotor with its disturbances, stepped one 1 ms tick
//! at a time with the command held over the tick.
//!
//! - [`rigid_body`]: eqs. (4)–(6), corrected by docs/paper-notes.md 2–3;
//! - [`actuators`]: eq. (1) and the motor lag of the `rotors` fidelity;
//! - [`disturbances`]: eqs. (32), (35)–(40), (46), (48)–(49);
//! - [`faults`]: the scenario's sensor and actuator faults;
//! - [`failsafe`]: command validation and the actuator failsafe;
//! - [`divergence`]: the bounds past which a run cannot go on, checked as the plant integrates;
//! - [`Plant`]: state, RK4 integration, ground contact, sensor and truth samples.
//! - [`process`]: the plant process of a run (`quadloop plant`): its ports, its clock, its loop.
//!
//! Fidelities: `ideal` applies the commanded u and τ_η as they are (the paper);
//! `rotors` applies the commanded rotor speeds through motor lag and eq. (1), the body
//! torques entering eq. (5) as τ_η = Wᵀ τ_b.
//!
//! Ground contact (docs/paper-notes.md, "Ground"): the vehicle starts resting on the ground when
//! its start height is 0. While it rests, its pose is held (the landing gear takes
//! torques and friction holds it in place) until the net upward force is positive. When
//! it comes down to z < 0 it lands: z = 0, level (φ = θ = 0), every velocity zero.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, Sections 2 and 4.

pub mod actuators;
pub mod disturbances;
pub mod divergence;
pub mod failsafe;
pub mod faults;
pub mod process;
pub mod replay_pacing;
pub mod rigid_body;

use bus::topics::{TRUTH_FLAG_FAILSAFE, TRUTH_FLAG_ON_GROUND, TRUTH_FLAG_REJECTED};
use bus::{
    CommandSample, RotorParams, SensorSample, TruthSample, VehicleParams, DT, GRAVITY, NUM_ROTORS,
};
use disturbances::{Disturbances, TimeTerms};
pub use divergence::Divergence;
use failsafe::{check_command, CommandLimits, Failsafe, Mode, Rejection};
use faults::{PlantFaults, RotorCondition};
use frames::kinematics::{self, TiltTrig};
use nalgebra::{SVector, Vector3};
use rigid_body::{BodyInput, RateMap};
use scenario::{Fidelity, PlantModel, Scenario};

/// Integration state: position, attitude, their rates, rotor speeds.
pub type State = SVector<f64, 16>;

const POS: usize = 0;
const ETA: usize = 3;
const VEL: usize = 6;
const ETA_DOT: usize = 9;
const ROTOR: usize = 12;

/// The input held over one tick: what the last valid command asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HeldInput {
    thrust: f64,
    torque: Vector3<f64>,
    rotor_speed: [f64; NUM_ROTORS],
}

/// sin and cos of roll φ and pitch θ at one state, and of yaw ψ where the model needs it:
/// taken once per state and shared by eqs. (4)–(6), the rotors' W(η)ᵀ and the tilt factor.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Attitude {
    trig: TiltTrig,
    /// sin ψ, cos ψ under `rigid-body`; (0, 1) under `paper`, which ignores yaw.
    spsi: f64,
    cpsi: f64,
}

impl Attitude {
    #[inline]
    fn of(state: &State, model: PlantModel) -> Self {
        let (spsi, cpsi) = match model {
            PlantModel::Paper => (0.0, 1.0),
            PlantModel::RigidBody => state[ETA + 2].sin_cos(),
        };
        Self {
            trig: TiltTrig::of(state[ETA], state[ETA + 1]),
            spsi,
            cpsi,
        }
    }

    /// The attitude of `state`, which is the state of `self` moved by `step`: by angle
    /// addition from `self` ([`kinematics::sin_cos_near`]), for the RK4 stages.
    #[inline]
    fn near(&self, state: &State, step: &State, model: PlantModel) -> Self {
        let (spsi, cpsi) = match model {
            PlantModel::Paper => (0.0, 1.0),
            PlantModel::RigidBody => {
                kinematics::sin_cos_near(state[ETA + 2], (self.spsi, self.cpsi), step[ETA + 2])
            }
        };
        Self {
            trig: self
                .trig
                .near(state[ETA], state[ETA + 1], step[ETA], step[ETA + 1]),
            spsi,
            cpsi,
        }
    }

    /// cos φ cos θ, for the tilt check and the ground effect: the world z component of
    /// the body z axis in both models.
    #[inline]
    fn tilt_factor(&self) -> f64 {
        self.trig.cphi * self.trig.ctheta
    }
}

/// The simulated vehicle.
#[derive(Debug, Clone)]
pub struct Plant {
    /// The rigid body flown: `vehicle` scaled by the scenario's `plant` factors
    /// ([`Scenario::plant_vehicle`]), which the controller is not told.
    vehicle: VehicleParams,
    rotors: RotorParams,
    inertia: rigid_body::Inertia,
    fidelity: Fidelity,
    model: PlantModel,
    ground: bool,
    substeps: u32,
    disturbances: Disturbances,
    state: State,
    on_ground: bool,
    k: u64,
    held: HeldInput,
    /// The time-only disturbances at t_k, kept from the end of the last step.
    terms_now: TimeTerms,
    /// sin and cos of φ and θ of the current state: the first RK4 stage's, and the tilt.
    attitude: Attitude,
    applied_command_seq: u64,
    command_received_ns: u64,
    faults: PlantFaults,
    /// The rotors under their faults over the current tick.
    rotor_condition: RotorCondition,
    limits: CommandLimits,
    failsafe: Failsafe,
    /// What the last step did with its command.
    last_step: StepOutcome,
    /// The bound the state left, once it left one: the plant then integrates no further.
    diverged: Option<Divergence>,
}

/// What one [`Plant::step`] did with its command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// The failsafe's mode over the tick.
    pub mode: Mode,
    /// Why the command was not applied, if one came and was invalid.
    pub rejected: Option<Rejection>,
}

impl Plant {
    /// A plant at rest at `pose` = (x, y, z, φ, θ, ψ) at tick 0, motors stopped.
    pub fn new(scenario: &Scenario, pose: [f64; 6]) -> Self {
        let mut state = State::zeros();
        for (i, p) in pose.iter().enumerate() {
            state[i] = *p;
        }
        let ground = scenario.plant.ground;
        let disturbances = Disturbances::new(&scenario.disturbances);
        let vehicle = scenario.plant_vehicle();
        let terms_now = disturbances.time_terms(0.0, vehicle.mass);
        let mut plant = Self {
            vehicle,
            rotors: scenario.rotors,
            inertia: rigid_body::Inertia::new(Vector3::from(vehicle.inertia)),
            fidelity: scenario.fidelity,
            model: scenario.plant.model,
            ground,
            substeps: scenario.plant.substeps,
            disturbances,
            state,
            on_ground: ground && pose[2] <= 0.0,
            k: 0,
            held: HeldInput {
                thrust: 0.0,
                torque: Vector3::zeros(),
                rotor_speed: [scenario.rotors.omega_min; NUM_ROTORS],
            },
            terms_now,
            attitude: Attitude::of(&state, scenario.plant.model),
            applied_command_seq: u64::MAX,
            command_received_ns: 0,
            faults: PlantFaults::new(&scenario.faults, scenario.seed),
            rotor_condition: RotorCondition::HEALTHY,
            limits: CommandLimits::new(scenario),
            failsafe: Failsafe::new(&scenario.plant.failsafe),
            last_step: StepOutcome {
                mode: Mode::Commanded,
                rejected: None,
            },
            diverged: None,
        };
        plant.diverged = plant.pose_divergence();
        plant
    }

    /// The tick k of the current state.
    pub fn tick(&self) -> u64 {
        self.k
    }

    /// The full state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// True while the vehicle rests on the ground.
    pub fn on_ground(&self) -> bool {
        self.on_ground
    }

    /// cos φ cos θ of the current state (the truth sample's attitude), already taken.
    pub fn tilt_factor(&self) -> f64 {
        self.attitude.tilt_factor()
    }

    /// Writes sensor sample k: positions and angles only, with the sensor faults active at
    /// t_k. Leaves `stamp_ns` to the caller.
    pub fn sense(&mut self, out: &mut SensorSample) {
        out.seq = self.k;
        for i in 0..6 {
            out.measured[i] = self.state[i];
        }
        self.faults
            .apply_to_sensor(bus::tick_time(self.k), &mut out.measured);
    }

    /// Writes truth sample k: full state and what was applied at t_k. Leaves the stamps to
    /// the caller except the command's receive stamp, which the plant keeps.
    pub fn truth(&self, out: &mut TruthSample) {
        out.seq = self.k;
        out.applied_command_seq = self.applied_command_seq;
        out.command_received_ns = self.command_received_ns;
        out.flags = 0;
        if self.on_ground {
            out.flags |= TRUTH_FLAG_ON_GROUND;
        }
        if matches!(self.last_step.mode, Mode::RampDown { .. }) {
            out.flags |= TRUTH_FLAG_FAILSAFE;
        }
        if self.last_step.rejected.is_some() {
            out.flags |= TRUTH_FLAG_REJECTED;
        }
        for i in 0..6 {
            out.position[i] = self.state[POS + i];
            out.velocity[i] = self.state[VEL + i];
        }
        let t = bus::tick_time(self.k);
        let (thrust, torque) = self.actuation(&self.state, &self.attitude);
        let tilt = self.attitude.tilt_factor();
        let applied = self.disturbances_at(t, &self.terms_now, &self.state, tilt, thrust);
        out.mass = applied.mass;
        out.force_disturbance = applied.force.into();
        out.ground_effect = applied.ground_effect;
        out.torque_disturbance = applied.torque.into();
        out.applied_thrust = thrust;
        out.applied_torque = torque.into();
        for i in 0..NUM_ROTORS {
            out.rotor_speed[i] = match self.fidelity {
                Fidelity::Ideal => self.input().rotor_speed[i],
                Fidelity::Rotors => self.state[ROTOR + i],
            };
        }
    }

    /// Integrates [t_k, t_k+1]. A valid `Some(command)` (checked by
    /// [`failsafe::check_command`]) becomes the held input, stamped as received at
    /// `received_ns`; an invalid one is rejected; without a valid one the last is held and,
    /// after the failsafe's hold time, ramped down ([`failsafe`]).
    ///
    /// Each RK4 sub-step is checked against the bounds of [`divergence`] as it is taken;
    /// the first past one ends the integration, and [`Plant::divergence`] names it from
    /// then on. A diverged plant integrates no further: `step` then changes nothing and
    /// returns the last step's outcome, so that every tick of an overrun stepped after
    /// the divergence leaves the state as it was, finite.
    pub fn step(&mut self, command: Option<(&CommandSample, u64)>) -> StepOutcome {
        if self.diverged.is_some() {
            return self.last_step;
        }
        let mut rejected = None;
        if let Some((c, received_ns)) = command {
            match check_command(c, self.k, &self.limits) {
                Ok(()) => {
                    self.held = HeldInput {
                        thrust: c.thrust,
                        torque: Vector3::from(c.torque),
                        rotor_speed: c.rotor_speed,
                    };
                    self.applied_command_seq = c.seq;
                    self.command_received_ns = received_ns;
                }
                Err(why) => rejected = Some(why),
            }
        }
        let valid = command.is_some() && rejected.is_none();
        let mode = self.failsafe.tick(valid);
        self.last_step = StepOutcome { mode, rejected };
        let t0 = bus::tick_time(self.k);
        if !self.faults.no_rotor_faults() {
            self.rotor_condition = self.faults.rotors_at(t0);
        }
        if self.fidelity == Fidelity::Rotors {
            let input = self.input();
            for i in 0..NUM_ROTORS {
                if let Some(speed) = self.rotor_condition.stuck[i] {
                    self.state[ROTOR + i] = speed;
                } else if self.rotors.time_constant == 0.0 {
                    self.state[ROTOR + i] =
                        actuators::clip_speed(input.rotor_speed[i], &self.rotors);
                }
            }
        }
        if self.on_ground && self.net_lift(t0) > 0.0 {
            self.on_ground = false;
        }
        self.integrate(t0);
        if self.diverged.is_none() {
            if self.ground && !self.on_ground && self.state[POS + 2] < 0.0 {
                self.land();
            }
            self.diverged = self.pose_divergence();
        }
        self.k += 1;
        self.last_step
    }

    /// The RK4 sub-steps of [t_k, t_k+1] from t_k = `t0`, each checked against the bounds
    /// on motion ([`Plant::substep_divergence`]): the first past one stops the integration,
    /// its result kept only if finite.
    #[inline]
    fn integrate(&mut self, t0: f64) {
        let h = DT / f64::from(self.substeps);
        let mass = self.vehicle.mass;
        let mut start = self.terms_now;
        for j in 0..self.substeps {
            let t = t0 + f64::from(j) * h;
            // the last stage ends exactly at t_{k+1}, so its terms serve the next tick
            let t_end = if j + 1 == self.substeps {
                bus::tick_time(self.k + 1)
            } else {
                t + h
            };
            let mid = self.disturbances.time_terms(t + 0.5 * h, mass);
            let end = self.disturbances.time_terms(t_end, mass);
            let next = self.rk4(t, h, t_end, [&start, &mid, &end]);
            let diverged = self.substep_divergence(&next);
            // a result past a bound is kept if finite, so the state shows how far it went
            if diverged.is_none() || next.iter().all(|v| v.is_finite()) {
                self.state = next;
                self.attitude = Attitude::of(&self.state, self.model);
            }
            if diverged.is_some() {
                self.diverged = diverged;
                return;
            }
            start = end;
        }
        self.terms_now = start;
    }

    /// The input over this tick: the held command, scaled down while the failsafe ramps.
    #[inline]
    fn input(&self) -> HeldInput {
        match self.last_step.mode {
            Mode::RampDown { scale } => HeldInput {
                thrust: self.held.thrust * scale,
                torque: self.held.torque * scale,
                rotor_speed: self.held.rotor_speed.map(|w| w * scale),
            },
            Mode::Commanded | Mode::Holding => self.held,
        }
    }

    /// The bound the state left, if it left one ([`divergence`]): past it the run cannot go
    /// on, and the plant integrates no further. The state is finite all the same.
    pub fn divergence(&self) -> Option<Divergence> {
        self.diverged
    }

    /// The bound on the tilt or the distance that the current state left, if any: checked
    /// at the end of each tick, after ground contact.
    #[inline]
    fn pose_divergence(&self) -> Option<Divergence> {
        let position = self.state.fixed_rows::<3>(POS).into_owned();
        Divergence::of_pose(&position, self.attitude.tilt_factor())
    }

    /// The bound on the Euler-angle rates or the speed that the sub-step result `next` left,
    /// if any ([`Divergence::of_motion`]). A result within those but not finite is named by
    /// the bound on the tilt or the distance it left, else [`Divergence::NotFinite`].
    #[inline]
    fn substep_divergence(&self, next: &State) -> Option<Divergence> {
        let angle_rate = next.fixed_rows::<3>(ETA_DOT).into_owned();
        let velocity = next.fixed_rows::<3>(VEL).into_owned();
        let found = Divergence::of_motion(&angle_rate, &velocity);
        if found.is_some() || next.iter().all(|v| v.is_finite()) {
            return found;
        }
        let position = next.fixed_rows::<3>(POS).into_owned();
        let tilt = Attitude::of(next, self.model).tilt_factor();
        Some(Divergence::of_pose(&position, tilt).unwrap_or(Divergence::NotFinite))
    }

    fn land(&mut self) {
        self.on_ground = true;
        self.state[POS + 2] = 0.0;
        self.state[ETA] = 0.0;
        self.state[ETA + 1] = 0.0;
        for i in 0..6 {
            self.state[VEL + i] = 0.0;
        }
        self.attitude = Attitude::of(&self.state, self.model);
    }

    /// Net upward force on the resting vehicle [N].
    fn net_lift(&self, t: f64) -> f64 {
        let (thrust, _) = self.actuation(&self.state, &self.attitude);
        let tilt = self.attitude.tilt_factor();
        let applied = self.disturbances_at(t, &self.terms_now, &self.state, tilt, thrust);
        thrust * tilt + applied.force.z - applied.mass * GRAVITY
    }

    /// Thrust u and generalised torques τ_η acting at `state`, whose φ, θ give `attitude`.
    #[inline]
    fn actuation(&self, state: &State, attitude: &Attitude) -> (f64, Vector3<f64>) {
        match self.fidelity {
            Fidelity::Ideal => {
                let input = self.input();
                (input.thrust, input.torque)
            }
            Fidelity::Rotors => {
                let mut speed = [
                    state[ROTOR],
                    state[ROTOR + 1],
                    state[ROTOR + 2],
                    state[ROTOR + 3],
                ];
                // a rotor at efficiency e gives e F_i and e τ_Mi: the speed ω √e in eq. (1)
                for (w, e) in speed.iter_mut().zip(self.rotor_condition.efficiency) {
                    if e != 1.0 {
                        *w *= e.sqrt();
                    }
                }
                let (thrust, body_torque) =
                    actuators::thrust_and_torques(&speed, &self.rotors, self.vehicle.arm);
                let w = attitude.trig.rate_matrix(self.model);
                (thrust, w.transpose() * body_torque)
            }
        }
    }

    /// The disturbances at time t: the time-only `terms` evaluated there, plus the ground
    /// effect for this state and thrust.
    #[inline]
    fn disturbances_at(
        &self,
        t: f64,
        terms: &TimeTerms,
        state: &State,
        tilt: f64,
        thrust: f64,
    ) -> disturbances::Applied {
        let z = if self.ground {
            state[POS + 2].max(0.0)
        } else {
            state[POS + 2]
        };
        terms.with_ground_effect(self.disturbances.ground_effect(t, z, tilt, thrust))
    }

    /// dx/dt at (t, state) with the held input; `terms` are the time-only disturbances at t,
    /// `attitude` the state's attitude, taken by the caller.
    #[inline]
    fn derivative(&self, t: f64, terms: &TimeTerms, state: &State, attitude: &Attitude) -> State {
        let mut d = State::zeros();
        if self.fidelity == Fidelity::Rotors && self.rotors.time_constant > 0.0 {
            let speed = [
                state[ROTOR],
                state[ROTOR + 1],
                state[ROTOR + 2],
                state[ROTOR + 3],
            ];
            let rate = actuators::speed_rate(&speed, &self.input().rotor_speed, &self.rotors);
            for i in 0..NUM_ROTORS {
                // a stuck rotor keeps its speed
                if self.rotor_condition.stuck[i].is_none() {
                    d[ROTOR + i] = rate[i];
                }
            }
        }
        if self.on_ground {
            return d;
        }
        let (thrust, torque) = self.actuation(state, attitude);
        let applied = self.disturbances_at(t, terms, state, attitude.tilt_factor(), thrust);
        let input = BodyInput {
            thrust,
            torque,
            force_disturbance: applied.force,
            torque_disturbance: applied.torque,
            mass: applied.mass,
        };
        let eta_dot = Vector3::new(state[ETA_DOT], state[ETA_DOT + 1], state[ETA_DOT + 2]);
        let trig = &attitude.trig;
        let acc = match self.model {
            PlantModel::Paper => rigid_body::translational_acceleration(
                trig.sphi,
                trig.cphi,
                trig.stheta,
                trig.ctheta,
                &input,
            ),
            PlantModel::RigidBody => rigid_body::rigid_body_translational_acceleration(
                trig,
                attitude.spsi,
                attitude.cpsi,
                &input,
            ),
        };
        let map = RateMap::of(self.model, trig);
        let alpha = rigid_body::angular_acceleration(&map, &eta_dot, &self.inertia, &input);
        for i in 0..3 {
            d[POS + i] = state[VEL + i];
            d[ETA + i] = state[ETA_DOT + i];
            d[VEL + i] = acc[i];
            d[ETA_DOT + i] = alpha[i];
        }
        d
    }

    /// One classical Runge–Kutta step of length h from t to `t_end` (= t + h); `terms` are
    /// the time-only disturbances at t, t + h/2 and t_end. The first stage is the current
    /// state, whose attitude is known; the others turn it by their step's angles.
    #[inline]
    fn rk4(&self, t: f64, h: f64, t_end: f64, terms: [&TimeTerms; 3]) -> State {
        let s = &self.state;
        let t_mid = t + 0.5 * h;
        let stage = |t: f64, terms: &TimeTerms, step: State| {
            let state = s + step;
            let attitude = self.attitude.near(&state, &step, self.model);
            self.derivative(t, terms, &state, &attitude)
        };
        let k1 = self.derivative(t, terms[0], s, &self.attitude);
        let k2 = stage(t_mid, terms[1], k1 * (0.5 * h));
        let k3 = stage(t_mid, terms[1], k2 * (0.5 * h));
        let k4 = stage(t_end, terms[2], k3 * h);
        s + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(text: &str) -> Scenario {
        Scenario::parse(text, "test.toml").unwrap()
    }

    const HOVER: &str = r#"
        name = "t"
        duration = 1.0
        [reference]
        xy = { kind = "hold", x = 0.0, y = 0.0 }
        z = { kind = "constant", value = 1.0 }
    "#;

    /// Torque-free rotation conserves ½ η̇ᵀ J η̇ (docs/paper-notes.md 3), to RK4 accuracy,
    /// under both models.
    #[test]
    fn torque_free_rotation_conserves_energy() {
        for model in [PlantModel::Paper, PlantModel::RigidBody] {
            torque_free_rotation_conserves_energy_under(model);
        }
    }

    fn torque_free_rotation_conserves_energy_under(model: PlantModel) {
        let mut s = scenario(HOVER);
        s.plant.model = model;
        let mut plant = Plant::new(&s, [0.0, 0.0, 100.0, 0.2, -0.3, 0.5]);
        plant.state[ETA_DOT] = 1.5;
        plant.state[ETA_DOT + 1] = -0.8;
        plant.state[ETA_DOT + 2] = 2.0;
        let energy = |p: &Plant| {
            let eta = Vector3::new(p.state[ETA], p.state[ETA + 1], p.state[ETA + 2]);
            let rate = Vector3::new(p.state[ETA_DOT], p.state[ETA_DOT + 1], p.state[ETA_DOT + 2]);
            rigid_body::rotational_energy(p.model, &eta, &rate, &p.inertia.moments)
        };
        let e0 = energy(&plant);
        let mut worst: f64 = 0.0;
        for _ in 0..2000 {
            plant.step(None);
            worst = worst.max((energy(&plant) - e0).abs() / e0);
        }
        assert!(worst < 1e-9, "{model:?}: relative energy drift {worst}");
        // and the body really tumbled: the Euler rates changed
        assert!((plant.state[ETA_DOT] - 1.5).abs() > 1e-3);
    }

    #[test]
    fn rests_on_the_ground_without_thrust_and_lifts_off_with_it() {
        let s = scenario(HOVER);
        let mut plant = Plant::new(&s, [0.0; 6]);
        for _ in 0..100 {
            plant.step(None);
        }
        assert!(plant.on_ground());
        assert_eq!(plant.state[POS + 2], 0.0);
        let lift = CommandSample {
            seq: plant.tick(),
            thrust: 1.2 * 0.98 * GRAVITY,
            ..Default::default()
        };
        plant.step(Some((&lift, 0)));
        // held for the failsafe's hold time (0.1 s), the whole check
        for _ in 0..100 {
            plant.step(None);
        }
        assert!(!plant.on_ground());
        let expected = 0.5 * 0.2 * GRAVITY * 0.101_f64.powi(2);
        assert!(
            (plant.state[POS + 2] - expected).abs() < 1e-3 * expected,
            "{}",
            plant.state[POS + 2]
        );
    }

    /// The attitude kept for the first RK4 stage and the tilt is the current state's, bit
    /// for bit, after steps in flight and after a landing.
    #[test]
    fn the_kept_attitude_is_the_states() {
        let s = scenario(HOVER);
        let mut plant = Plant::new(&s, [0.0, 0.0, 0.05, 0.05, -0.02, 0.3]);
        plant.state[ETA_DOT] = 0.4;
        for _ in 0..300 {
            plant.step(None);
            assert_eq!(plant.attitude, Attitude::of(&plant.state, plant.model));
        }
        assert!(plant.on_ground(), "landed");
        assert_eq!(plant.tilt_factor(), 1.0);
    }

    #[test]
    fn lands_level_and_at_rest() {
        let s = scenario(HOVER);
        let mut plant = Plant::new(&s, [0.0, 0.0, 0.5, 0.05, 0.0, 0.3]);
        for _ in 0..1000 {
            plant.step(None);
        }
        assert!(plant.on_ground());
        assert_eq!(plant.state[POS + 2], 0.0);
        assert_eq!(plant.state[ETA], 0.0);
        assert_eq!(plant.state[ETA + 2], 0.3);
        assert!(plant.state.rows(VEL, 6).iter().all(|v| *v == 0.0));
    }

    /// The largest accepted pitch torque spins the vehicle up past the rate bound within a
    /// few ticks: the sub-step that crosses it ends the integration (so with 64 sub-steps
    /// the rate is found within one sub-step's gain of the bound), and the plant then
    /// integrates no further, whatever it is stepped with.
    #[test]
    fn a_plant_past_a_bound_integrates_no_further() {
        for substeps in [1, 64] {
            let mut s = scenario(HOVER);
            s.plant.substeps = substeps;
            let mut plant = Plant::new(&s, [0.0, 0.0, 100.0, 0.0, 0.0, 0.0]);
            let torque = plant.limits.torque;
            let spin = |k| CommandSample {
                seq: k,
                thrust: 0.98 * GRAVITY,
                torque: [0.0, torque, 0.0],
                ..Default::default()
            };
            while plant.divergence().is_none() && plant.tick() < 100 {
                plant.step(Some((&spin(plant.tick()), 0)));
            }
            assert_eq!(plant.divergence(), Some(Divergence::Rate), "{substeps}");
            // one sub-step adds at most τ / I_y h of rate (Table 1: 120 N m / 0.01245 kg m²)
            let gain = torque / 0.01245 * DT / f64::from(substeps);
            let rate = plant.state[ETA_DOT + 1];
            assert!(
                rate > divergence::MAX_ANGLE_RATE
                    && rate <= divergence::MAX_ANGLE_RATE + 1.01 * gain,
                "{substeps}: {rate}"
            );
            let (state, k) = (plant.state, plant.tick());
            for _ in 0..50 {
                plant.step(None);
            }
            plant.step(Some((&spin(k), 0)));
            assert_eq!((plant.state, plant.tick()), (state, k));
            assert_eq!(plant.divergence(), Some(Divergence::Rate));
        }
    }

    /// A sub-step result that is not finite but within the bounds on motion is named by the
    /// bound on the pose it left, or as not finite when no bound covers it (a rotor speed).
    #[test]
    fn a_sub_step_result_that_is_not_finite_is_named_by_the_bound_it_left() {
        let plant = Plant::new(&scenario(HOVER), [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        let with = |i: usize, v: f64| {
            let mut next = plant.state;
            next[i] = v;
            next
        };
        assert_eq!(plant.substep_divergence(&plant.state), None);
        for bad in [f64::NAN, f64::INFINITY] {
            for (i, expected) in [
                (POS + 1, Divergence::Distance),
                (ETA, Divergence::Tilt),
                (ETA + 2, Divergence::NotFinite), // ψ: no bound covers yaw under `paper`
                (VEL + 2, Divergence::Speed),
                (ETA_DOT, Divergence::Rate),
                (ROTOR + 3, Divergence::NotFinite),
            ] {
                assert_eq!(
                    plant.substep_divergence(&with(i, bad)),
                    Some(expected),
                    "{i}"
                );
            }
        }
    }
}
