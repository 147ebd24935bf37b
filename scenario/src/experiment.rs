//! The scenario: one TOML file describes a whole experiment (docs/scenarios.md).
//!
//! Parsing rejects unknown keys and wrong types, [`Scenario::validate`] rejects values out
//! of range; both answer with one line that names the file, the field and the value.

use crate::faults::Fault;
use crate::params::{RotorParams, VehicleParams};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A whole experiment. Every key but `name`, `duration` and `reference` has a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, used for run directories (`runs/<name>-<stamp>`).
    pub name: String,
    /// One line for `quadloop scenarios`.
    #[serde(default)]
    pub description: String,
    /// [s] simulated time; the run has duration / 1 ms ticks.
    pub duration: f64,
    /// How u and τ reach the rigid body.
    #[serde(default)]
    pub fidelity: Fidelity,
    /// Gain mode when the command line does not say.
    #[serde(default)]
    pub gains: GainsMode,
    /// [-] seed for everything random in a run (noise, random faults).
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub vehicle: VehicleParams,
    #[serde(default)]
    pub rotors: RotorParams,
    #[serde(default)]
    pub plant: PlantSettings,
    /// Where the vehicle starts; by default on the ground under the reference's first point.
    #[serde(default)]
    pub start: StartSpec,
    pub reference: ReferenceSpec,
    #[serde(default)]
    pub controller: ControllerSpec,
    #[serde(default)]
    pub disturbances: Vec<Disturbance>,
    #[serde(default)]
    pub objective: Objective,
    /// The fault plan (`[[faults]]`), empty by default (written out as `faults = []`).
    #[serde(default)]
    pub faults: Vec<Fault>,
}

/// How the controller's u and τ reach the rigid body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fidelity {
    /// u and τ applied as computed, as in the paper.
    #[default]
    Ideal,
    /// Through the mixer, rotor-speed limits and motor lag (eq. 1).
    Rotors,
}

impl Fidelity {
    pub const fn name(self) -> &'static str {
        match self {
            Fidelity::Ideal => "ideal",
            Fidelity::Rotors => "rotors",
        }
    }
}

/// The plant's equations of motion (docs/frames.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantModel {
    /// The paper's eqs. (4)–(5): the thrust direction (−sθ, cθ sφ, cθ cφ) ignores yaw, and
    /// eq. (5) takes the Z-Y-X rate map W(η).
    #[default]
    Paper,
    /// One rigid body of attitude R(η) = Rz(ψ) Rx(−φ) Ry(−θ): the thrust turns with yaw, and
    /// eq. (5) takes the rate map of that R. Equal to `paper` while φ = θ = ψ = 0.
    RigidBody,
}

impl PlantModel {
    pub const fn name(self) -> &'static str {
        match self {
            PlantModel::Paper => "paper",
            PlantModel::RigidBody => "rigid-body",
        }
    }
}

/// The frame in which the controller's eq. (8) reads the virtual controls (v_x, v_y).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Eq8Frame {
    /// `yaw` under `plant.model = "rigid-body"`, `world` under `paper`.
    #[default]
    Auto,
    /// Rotated into the yaw frame, (v_x', v_y') = Rz(−ψ) (v_x, v_y): what a plant whose
    /// thrust turns with yaw needs.
    Yaw,
    /// As the paper prints eq. (8): world-frame v_x, v_y, right for a plant that ignores yaw.
    World,
}

/// Where the gain-map parameters come from (docs/design.md, shared flags).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GainsMode {
    /// Constant parameters `controller.<axis>.fixed`, no network.
    Fixed,
    /// The B-spline networks with their initial weights, no online learning.
    Frozen,
    /// The B-spline networks with online learning, eq. (28).
    #[default]
    Adaptive,
}

impl GainsMode {
    pub const fn name(self) -> &'static str {
        match self {
            GainsMode::Fixed => "fixed",
            GainsMode::Frozen => "frozen",
            GainsMode::Adaptive => "adaptive",
        }
    }
}

/// Integration settings of the plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSettings {
    /// [-] RK4 steps per 1 ms tick, command held over the tick (1..=64).
    pub substeps: u32,
    /// Ground contact at z = 0 (the vehicle rests on it before take-off and after landing).
    pub ground: bool,
    /// What the motors do without a valid command.
    pub failsafe: FailsafeSpec,
    /// The equations of motion: "paper" (eqs. 4–5 as printed) or "rigid-body".
    pub model: PlantModel,
    /// [-] The mass the plant flies, as a factor of `vehicle.mass`, the model the controller
    /// is given: 1.1 flies a vehicle 10 % heavier than the controller knows.
    pub mass_factor: f64,
    /// [-] The moments of inertia the plant flies, as factors of `vehicle.inertia`, axis by
    /// axis.
    #[serde(deserialize_with = "crate::exact::array")]
    pub inertia_factor: [f64; 3],
}

impl Default for PlantSettings {
    fn default() -> Self {
        Self {
            substeps: 1,
            ground: true,
            failsafe: FailsafeSpec::default(),
            model: PlantModel::Paper,
            mass_factor: 1.0,
            inertia_factor: [1.0; 3],
        }
    }
}

/// The actuator failsafe, as an ESC's: without a valid command the plant holds the last
/// valid one for `hold` seconds, then ramps it down to zero (thrust, torques, rotor speed
/// commands) over `ramp_down` seconds; a valid command ends the failsafe at once.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FailsafeSpec {
    /// [s] how long the last valid command is held
    pub hold: f64,
    /// [s] how long the ramp to zero takes after the hold
    pub ramp_down: f64,
}

impl Default for FailsafeSpec {
    fn default() -> Self {
        Self {
            hold: 0.1,
            ramp_down: 2.0,
        }
    }
}

/// Initial pose; velocities start at zero. Unset fields follow the reference at t = 0,
/// except z, which defaults to the ground (0 m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psi: Option<f64>,
}

/// The planned trajectory, composed of pieces of the `reference` crate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// (x*, y*) on the plane.
    pub xy: PlaneReference,
    /// z*.
    pub z: ScalarReference,
    /// ψ*; default: regulation about 0 rad.
    #[serde(default = "ScalarReference::zero")]
    pub psi: ScalarReference,
    /// The clock the plane path runs on; default: simulated time itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path_clock: Option<PathClock>,
}

/// When the plane path (x*, y*) moves: its own time stands at 0 until `start`, speeds up to
/// simulated time over `ease` seconds, runs with it, slows down over the `ease` seconds
/// before `stop` and stands from `stop` on. Lets a scenario fly its path only while the
/// vehicle is in the air (the `-ground` scenarios); the `reference` crate's `path_clock`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathClock {
    /// [s] simulated time at which the path starts to move.
    pub start: f64,
    /// [s] simulated time from which the path stands still.
    pub stop: f64,
    /// [s] how long the path takes to speed up and to slow down (0: at once).
    #[serde(default)]
    pub ease: f64,
}

/// A reference for one coordinate (z* or ψ*).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ScalarReference {
    /// Regulation about a constant value.
    Constant { value: f64 },
    /// A chain of smooth Bézier transitions, eq. (30): holds `start`, then for each move
    /// goes to `to` between `t1` and `t2`. Eq. (29) is two moves, eq. (52) one.
    Profile { start: f64, moves: Vec<Move> },
    /// A step from `from` to `to` at time `at` (Exp. 3, Algorithm 1).
    Step { from: f64, to: f64, at: f64 },
}

impl ScalarReference {
    fn zero() -> Self {
        ScalarReference::Constant { value: 0.0 }
    }
}

/// One transition of a [`ScalarReference::Profile`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Move {
    /// [m or rad] value reached at `t2`.
    pub to: f64,
    /// [s] start of the transition.
    pub t1: f64,
    /// [s] end of the transition (> t1).
    pub t2: f64,
}

/// A reference on the plane (x*, y*).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PlaneReference {
    /// A fixed point.
    Hold { x: f64, y: f64 },
    /// Cubic Bézier segments, eq. (31) and Table 2; the end point is held after the last.
    BezierPath { segments: Vec<BezierSegment> },
    /// A polar curve about `center`: r(t) = radius + ripple cos(ripple_rate t), angle
    /// T = rate t. Eq. (47): radius 5, ripple 1, ripple_rate 0.3, rate 0.1; eqs. (50)–(51):
    /// radius 5, ripple 0.2, ripple_rate 1, rate 1/6.
    Polar {
        #[serde(default, deserialize_with = "crate::exact::array")]
        center: [f64; 2],
        radius: f64,
        #[serde(default)]
        ripple: f64,
        #[serde(default)]
        ripple_rate: f64,
        rate: f64,
    },
}

/// One segment of a [`PlaneReference::BezierPath`]: 𝒯 = (t − t1)/(t2 − t1) clamped to [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BezierSegment {
    /// [s] start of the segment.
    pub t1: f64,
    /// [s] end of the segment (> t1).
    pub t2: f64,
    /// [m] (X₁, Y₁) … (X₄, Y₄): end point, two control points, end point.
    #[serde(deserialize_with = "crate::exact::arrays")]
    pub points: [[f64; 2]; 4],
}

/// The controller: one compensator per axis (eqs. 13–14) with its gain map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    /// [-] order r of the Taylor model of the disturbance, eq. (10); 1 in the paper (1..=4).
    pub taylor_order: u32,
    /// [rad] bound on |φ*| and |θ*| from eq. (8).
    pub tilt_limit: f64,
    /// [m] below this measured height the vehicle counts as on the ground (anti-windup).
    pub ground_height: f64,
    /// Whether the loops rest while the vehicle is on the ground (below `ground_height`);
    /// unset: as `plant.ground` says. `false` runs every loop from t = 0, as the paper flies
    /// its experiments without a ground (Section 4.1); see [`Scenario::ground_rest`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_rest: Option<bool>,
    /// [rad/s] corner of the washout that turns the reconstructor ê into the networks' rate
    /// input (module `bsann` of the `controller` crate).
    pub rate_washout: f64,
    /// The frame in which eq. (8) reads the virtual controls v_x, v_y (docs/frames.md).
    pub eq8_frame: Eq8Frame,
    pub x: AxisGains,
    pub y: AxisGains,
    pub z: AxisGains,
    pub phi: AxisGains,
    pub theta: AxisGains,
    pub psi: AxisGains,
}

impl Default for ControllerSpec {
    /// Position γ = 2, height γ = 3, attitude γ = 24: the attitude loop 12 times faster than
    /// the position loop; with the networks' bounds [γ/2, 2γ] the slowest attitude γ (12)
    /// is still 3 times the fastest position γ (4), the limit of docs/paper-notes.md.
    fn default() -> Self {
        Self {
            taylor_order: 1,
            tilt_limit: 0.6,
            ground_height: 0.02,
            ground_rest: None,
            rate_washout: 1.0,
            eq8_frame: Eq8Frame::Auto,
            x: AxisGains::binomial(2.0, 1.0),
            y: AxisGains::binomial(2.0, 1.0),
            z: AxisGains::binomial(3.0, 1.0),
            phi: AxisGains::binomial(24.0, 0.2),
            theta: AxisGains::binomial(24.0, 0.2),
            psi: AxisGains::binomial(24.0, 0.2),
        }
    }
}

impl ControllerSpec {
    /// The axis gains in the order of eq. (2).
    pub fn axes(&self) -> [&AxisGains; 6] {
        [&self.x, &self.y, &self.z, &self.phi, &self.theta, &self.psi]
    }

    /// Mutable axis gains in the order of eq. (2).
    pub fn axes_mut(&mut self) -> [&mut AxisGains; 6] {
        [
            &mut self.x,
            &mut self.y,
            &mut self.z,
            &mut self.phi,
            &mut self.theta,
            &mut self.psi,
        ]
    }
}

/// The closed-loop polynomial an axis's gains come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Polynomial {
    /// (s + γ)^(r+4), eqs. (16)–(17); (34) for r = 1. Parameters: [γ].
    #[default]
    Binomial,
    /// (s² + 2ζ_c ω_c s + ω_c²)² (s + P_c), eq. (45) (docs/paper-notes.md 7); r = 1 only.
    /// Parameters: [ζ_c, ω_c, P_c].
    Pair,
}

impl Polynomial {
    /// The name in scenario files.
    pub const fn name(self) -> &'static str {
        match self {
            Polynomial::Binomial => "binomial",
            Polynomial::Pair => "pair",
        }
    }

    /// Number of parameters of the map.
    pub const fn num_params(self) -> usize {
        match self {
            Polynomial::Binomial => 1,
            Polynomial::Pair => 3,
        }
    }

    /// Parameter names, for headers and reports.
    pub const fn param_names(self) -> &'static [&'static str] {
        match self {
            Polynomial::Binomial => &["gamma"],
            Polynomial::Pair => &["zeta", "omega", "pole"],
        }
    }
}

/// Gains of one axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisGains {
    #[serde(default)]
    pub polynomial: Polynomial,
    /// Parameters for `gains = "fixed"`, as many as the polynomial has.
    pub fixed: Vec<f64>,
    /// One B-spline network per parameter, for `frozen` and `adaptive`.
    pub networks: Vec<NetworkSpec>,
}

impl AxisGains {
    /// Binomial map with γ fixed, and a network whose initial output is γ everywhere.
    pub fn binomial(gamma: f64, error_scale: f64) -> Self {
        Self {
            polynomial: Polynomial::Binomial,
            fixed: vec![gamma],
            networks: vec![NetworkSpec {
                weights: [gamma / 2.0; 4],
                error_scale,
                input_range: [error_scale, error_scale],
                bounds: [gamma * 0.5, gamma * 2.0],
                ..NetworkSpec::default()
            }],
        }
    }
}

/// One B-spline network (eqs. 27–28) computing one gain-map parameter; the design the
/// paper leaves open is documented in the `controller` crate (module `bsann`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetworkSpec {
    /// [-] initial weights w₁..w₄: two for |e|, two for |ê| (Table 3 for Exp. 2).
    #[serde(deserialize_with = "crate::exact::array")]
    pub weights: [f64; 4],
    /// [-] learning rate ℓ of eq. (28); 0 freezes the network.
    pub learning_rate: f64,
    /// [m or rad, m/s or rad/s] the input magnitudes |e|, |ê| that reach the second basis
    /// function's peak.
    #[serde(deserialize_with = "crate::exact::array")]
    pub input_range: [f64; 2],
    /// [m or rad] error magnitude at which the learning signal is 1.
    pub error_scale: f64,
    /// [-] pull of the learning signal back to the initial weights.
    pub leak: f64,
    /// [-] the parameter's range: the output is clamped (`identity`) or squashed (`logistic`)
    /// into it.
    #[serde(deserialize_with = "crate::exact::array")]
    pub bounds: [f64; 2],
    pub map: OutputMap,
    /// [s] time constant of the low-pass between the network and the gain map: a gain must
    /// vary slowly against the loop it tunes, or the modulation itself destabilises it.
    pub smoothing: f64,
}

impl Default for NetworkSpec {
    fn default() -> Self {
        Self {
            weights: [1.0; 4],
            learning_rate: 5e-4,
            input_range: [1.0, 1.0],
            error_scale: 1.0,
            leak: 0.1,
            bounds: [1.0, 4.0],
            map: OutputMap::Identity,
            smoothing: 0.5,
        }
    }
}

/// How a network output y becomes a parameter in `bounds` = [lo, hi].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutputMap {
    /// p = clamp(y, lo, hi): y is the parameter, as γ in Exps. 1, 2, 4, 5.
    #[default]
    Identity,
    /// p = lo + (hi − lo) / (1 + e^(−y)): any weight gives a valid parameter (Exp. 3, PSO).
    Logistic,
}

/// One disturbance with its active window [start, end).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Disturbance {
    /// Eq. (32): world-frame forces ξ_j = A_j sin(ω_j t + φ_j), j = x, y, z (t absolute).
    Vibration {
        #[serde(default)]
        start: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        end: Option<f64>,
        /// [N]
        #[serde(deserialize_with = "crate::exact::array")]
        amplitude: [f64; 3],
        /// [rad/s]
        #[serde(deserialize_with = "crate::exact::array")]
        omega: [f64; 3],
        /// [rad]
        #[serde(default, deserialize_with = "crate::exact::array")]
        phase: [f64; 3],
    },
    /// Eqs. (35)–(40): extra lift near the ground, rotor height z_r = z + `rotor_height`.
    GroundEffect {
        #[serde(default)]
        start: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        end: Option<f64>,
        /// [-] ρ
        rho: f64,
        /// [m] propeller radius r
        rotor_radius: f64,
        /// [m] rotor height above the ground when the vehicle stands on it
        rotor_height: f64,
    },
    /// Eq. (46) with Table 5: generalised torques ξ_η = d + Σ A sin(ω t + φ).
    WindGust {
        #[serde(default)]
        start: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        end: Option<f64>,
        phi: GustAxis,
        theta: GustAxis,
        psi: GustAxis,
    },
    /// Eqs. (48)–(49): m = m_n + M_Δ(t), two Gaussian bumps switching at `switch_time`.
    MassVariation {
        #[serde(default)]
        start: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        end: Option<f64>,
        /// [s] centre of the first bump
        a: f64,
        /// [kg] offset before the switch
        b: f64,
        /// [s] centre of the second bump
        c: f64,
        /// [kg] offset after the switch
        d: f64,
        /// [s] σ_Δ
        sigma: f64,
        /// [s] the switch, 20.4 s in eq. (49)
        switch_time: f64,
    },
}

impl Disturbance {
    /// The active window [start, end).
    pub fn window(&self) -> (f64, f64) {
        let (start, end) = match self {
            Disturbance::Vibration { start, end, .. }
            | Disturbance::GroundEffect { start, end, .. }
            | Disturbance::WindGust { start, end, .. }
            | Disturbance::MassVariation { start, end, .. } => (*start, *end),
        };
        (start, end.unwrap_or(f64::INFINITY))
    }

    /// The `kind` key.
    pub fn kind(&self) -> &'static str {
        match self {
            Disturbance::Vibration { .. } => "vibration",
            Disturbance::GroundEffect { .. } => "ground-effect",
            Disturbance::WindGust { .. } => "wind-gust",
            Disturbance::MassVariation { .. } => "mass-variation",
        }
    }
}

/// One axis of eq. (46): d_w + Σ_σ A_σ sin(π ω̄_σ t + φ_σ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustAxis {
    /// [N m] static term d_w^s.
    pub static_torque: f64,
    /// [N m] A₁..A_n.
    pub amplitude: Vec<f64>,
    /// [-] ω_σ / π, as Table 5 prints them.
    pub omega_over_pi: Vec<f64>,
    /// [rad] φ₁..φ_n.
    pub phase: Vec<f64>,
}

/// Weights of the objective f_o = ε (M_p + ITAE) + κ ISCI, eq. (41).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Objective {
    pub epsilon: f64,
    pub kappa: f64,
}

impl Default for Objective {
    /// ε = 0.5, κ = 0.1 (Section 4.3).
    fn default() -> Self {
        Self {
            epsilon: 0.5,
            kappa: 0.1,
        }
    }
}

/// The slowest attitude γ must be at least this many times the fastest position γ.
pub const CASCADE_RATIO: f64 = 3.0;

/// Most sinusoids one axis of a wind gust may have.
pub const MAX_GUST_TERMS: usize = 16;

impl fmt::Display for Polynomial {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Polynomial::Binomial => "binomial",
            Polynomial::Pair => "pair",
        })
    }
}
