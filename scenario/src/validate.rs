//! The ranges of a scenario's values ([`Scenario::validate`]): the first value out of range
//! becomes the error, as (field, message).

use crate::experiment::*;
use crate::number::Short;

impl Scenario {
    /// Checks every value's range; the error is (dotted field path, message with value).
    pub fn validate(&self) -> Result<(), (String, String)> {
        let mut v = Validator::default();
        v.range("duration", self.duration, 1e-3, 86_400.0);
        if let Err(message) = check_seed(self.seed) {
            v.fail("seed", message);
        }
        v.nonempty("name", &self.name);
        let veh = &self.vehicle;
        v.range("vehicle.mass", veh.mass, 0.01, 100.0);
        v.range("vehicle.arm", veh.arm, 0.01, 10.0);
        for (i, j) in veh.inertia.iter().enumerate() {
            v.range(&format!("vehicle.inertia[{i}]"), *j, 1e-6, 100.0);
        }
        let rot = &self.rotors;
        v.range("rotors.k_thrust", rot.k_thrust, 1e-12, 1.0);
        v.range("rotors.k_drag", rot.k_drag, 1e-14, 1.0);
        v.range("rotors.omega_min", rot.omega_min, 0.0, 1e5);
        v.range("rotors.omega_max", rot.omega_max, 0.0, 1e5);
        if !greater(rot.omega_max, rot.omega_min) {
            v.fail(
                "rotors.omega_max",
                format!(
                    "{} must be above omega_min = {}",
                    Short(rot.omega_max),
                    Short(rot.omega_min)
                ),
            );
        }
        v.range("rotors.time_constant", rot.time_constant, 0.0, 10.0);
        v.range_u32("plant.substeps", self.plant.substeps, 1, 64);
        v.range("plant.mass_factor", self.plant.mass_factor, 0.5, 2.0);
        for (i, f) in self.plant.inertia_factor.iter().enumerate() {
            v.range(&format!("plant.inertia_factor[{i}]"), *f, 0.5, 2.0);
        }
        for (name, val) in [
            ("x", self.start.x),
            ("y", self.start.y),
            ("psi", self.start.psi),
        ] {
            if let Some(val) = val {
                v.range(&format!("start.{name}"), val, -1e4, 1e4);
            }
        }
        if let Some(z) = self.start.z {
            v.range("start.z", z, 0.0, 1e4);
        }
        v.scalar_reference("reference.z", &self.reference.z);
        v.scalar_reference("reference.psi", &self.reference.psi);
        v.plane_reference("reference.xy", &self.reference.xy);
        if let Some(clock) = &self.reference.path_clock {
            v.path_clock("reference.path_clock", clock);
        }
        v.controller(&self.controller);
        for (i, d) in self.disturbances.iter().enumerate() {
            let field = format!("disturbances[{i}]");
            v.disturbance(&field, d);
            if let Disturbance::MassVariation { b, d, .. } = d {
                let flown = veh.mass * self.plant.mass_factor;
                let lightest = flown + b.min(*d);
                if !greater(lightest, 0.1 * veh.mass) {
                    let key = if b <= d { "b" } else { "d" };
                    v.fail(
                        &format!("{field}.{key}"),
                        format!("{}: the mass would fall to {lightest} kg, below a tenth of vehicle.mass = {}", b.min(*d), veh.mass),
                    );
                }
            }
        }
        v.range("plant.failsafe.hold", self.plant.failsafe.hold, 0.0, 60.0);
        v.range(
            "plant.failsafe.ramp_down",
            self.plant.failsafe.ramp_down,
            1e-3,
            600.0,
        );
        for (i, f) in self.faults.iter().enumerate() {
            if let Err((field, message)) = f.check(self.fidelity == Fidelity::Rotors) {
                v.fail(&format!("faults[{i}].{field}"), message);
            }
        }
        v.range("objective.epsilon", self.objective.epsilon, 0.0, 1e6);
        v.range("objective.kappa", self.objective.kappa, 0.0, 1e6);
        match v.error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Collects the first range error.
#[derive(Default)]
pub(crate) struct Validator {
    pub(crate) error: Option<(String, String)>,
}

impl Validator {
    pub(crate) fn fail(&mut self, field: &str, message: String) {
        if self.error.is_none() {
            self.error = Some((field.to_string(), message));
        }
    }

    fn range(&mut self, field: &str, value: f64, lo: f64, hi: f64) {
        if let Err(message) = crate::number::check_range(value, lo, hi) {
            self.fail(field, message);
        }
    }

    fn range_u32(&mut self, field: &str, value: u32, lo: u32, hi: u32) {
        if value < lo || value > hi {
            self.fail(field, format!("{value} is out of range [{lo}, {hi}]"));
        }
    }

    fn finite(&mut self, field: &str, value: f64) {
        self.range(field, value, -1e6, 1e6);
    }

    fn nonempty(&mut self, field: &str, value: &str) {
        let ok = !value.is_empty()
            && value
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.');
        if !ok {
            self.fail(
                field,
                format!("{value:?} must be non-empty ASCII letters, digits, '-', '_' or '.'"),
            );
        }
    }

    fn window(&mut self, field: &str, t1: f64, t2: f64) {
        self.range(&format!("{field}.t1"), t1, 0.0, 1e6);
        if !greater(t2, t1) || !t2.is_finite() {
            self.fail(
                &format!("{field}.t2"),
                format!("{} must be after t1 = {}", Short(t2), Short(t1)),
            );
        }
    }

    fn scalar_reference(&mut self, field: &str, r: &ScalarReference) {
        match r {
            ScalarReference::Constant { value } => self.finite(&format!("{field}.value"), *value),
            ScalarReference::Step { from, to, at } => {
                self.finite(&format!("{field}.from"), *from);
                self.finite(&format!("{field}.to"), *to);
                self.range(&format!("{field}.at"), *at, 0.0, 1e6);
            }
            ScalarReference::Profile { start, moves } => {
                self.finite(&format!("{field}.start"), *start);
                let mut previous_end = 0.0;
                for (i, m) in moves.iter().enumerate() {
                    let f = format!("{field}.moves[{i}]");
                    self.finite(&format!("{f}.to"), m.to);
                    self.window(&f, m.t1, m.t2);
                    if m.t1 < previous_end {
                        self.fail(
                            &format!("{f}.t1"),
                            format!(
                                "{} starts before the previous move ends at {previous_end}",
                                m.t1
                            ),
                        );
                    }
                    previous_end = m.t2;
                }
            }
        }
    }

    fn path_clock(&mut self, field: &str, c: &PathClock) {
        self.range(&format!("{field}.start"), c.start, 0.0, 86_400.0);
        self.range(&format!("{field}.ease"), c.ease, 0.0, 3_600.0);
        self.range(&format!("{field}.stop"), c.stop, 0.0, 86_400.0);
        if c.stop < c.start + 2.0 * c.ease {
            self.fail(
                &format!("{field}.stop"),
                format!(
                    "{} leaves no room to speed up and slow down: it must be at least start + 2 ease = {}",
                    Short(c.stop),
                    Short(c.start + 2.0 * c.ease)
                ),
            );
        }
    }

    fn plane_reference(&mut self, field: &str, r: &PlaneReference) {
        match r {
            PlaneReference::Hold { x, y } => {
                self.finite(&format!("{field}.x"), *x);
                self.finite(&format!("{field}.y"), *y);
            }
            PlaneReference::BezierPath { segments } => {
                if segments.is_empty() {
                    self.fail(
                        &format!("{field}.segments"),
                        "[] must hold at least one segment".into(),
                    );
                }
                let mut previous_end = 0.0;
                for (i, s) in segments.iter().enumerate() {
                    let f = format!("{field}.segments[{i}]");
                    self.window(&f, s.t1, s.t2);
                    if s.t1 < previous_end {
                        self.fail(
                            &format!("{f}.t1"),
                            format!(
                                "{} starts before the previous segment ends at {previous_end}",
                                s.t1
                            ),
                        );
                    }
                    previous_end = s.t2;
                    for (j, p) in s.points.iter().enumerate() {
                        self.finite(&format!("{f}.points[{j}][0]"), p[0]);
                        self.finite(&format!("{f}.points[{j}][1]"), p[1]);
                    }
                }
            }
            PlaneReference::Polar {
                center,
                radius,
                ripple,
                ripple_rate,
                rate,
            } => {
                self.finite(&format!("{field}.center[0]"), center[0]);
                self.finite(&format!("{field}.center[1]"), center[1]);
                self.range(&format!("{field}.radius"), *radius, 0.0, 1e4);
                self.range(&format!("{field}.ripple"), *ripple, -1e4, 1e4);
                self.range(&format!("{field}.ripple_rate"), *ripple_rate, -100.0, 100.0);
                self.range(&format!("{field}.rate"), *rate, -100.0, 100.0);
            }
        }
    }

    /// The networks of one axis (`f` its dotted path): one per parameter of `polynomial`, each
    /// well formed.
    pub(crate) fn networks(&mut self, f: &str, polynomial: Polynomial, networks: &[NetworkSpec]) {
        let n = polynomial.num_params();
        if networks.len() != n {
            self.fail(
                &format!("{f}.networks"),
                format!(
                    "{} network(s) given, {n} needed for polynomial = {:?}: {:?}",
                    networks.len(),
                    polynomial.name(),
                    polynomial.param_names()
                ),
            );
        }
        for (i, net) in networks.iter().enumerate() {
            self.network(&format!("{f}.networks[{i}]"), net);
        }
    }

    /// One B-spline network's spec (eqs. 27–28); `nf` is its dotted path.
    pub(crate) fn network(&mut self, nf: &str, net: &NetworkSpec) {
        for (j, w) in net.weights.iter().enumerate() {
            self.finite(&format!("{nf}.weights[{j}]"), *w);
        }
        self.range(&format!("{nf}.learning_rate"), net.learning_rate, 0.0, 1.0);
        self.range(
            &format!("{nf}.input_range[0]"),
            net.input_range[0],
            1e-9,
            1e6,
        );
        self.range(
            &format!("{nf}.input_range[1]"),
            net.input_range[1],
            1e-9,
            1e6,
        );
        self.range(&format!("{nf}.error_scale"), net.error_scale, 1e-9, 1e6);
        self.range(&format!("{nf}.leak"), net.leak, 0.0, 1e3);
        self.range(&format!("{nf}.smoothing"), net.smoothing, 0.0, 100.0);
        self.range(&format!("{nf}.bounds[0]"), net.bounds[0], 1e-3, 1e3);
        if !greater(net.bounds[1], net.bounds[0]) || net.bounds[1] > 1e3 {
            self.fail(
                &format!("{nf}.bounds[1]"),
                format!(
                    "{} must be above bounds[0] = {} and at most 1000",
                    Short(net.bounds[1]),
                    Short(net.bounds[0])
                ),
            );
        }
    }

    fn controller(&mut self, c: &ControllerSpec) {
        self.range_u32("controller.taylor_order", c.taylor_order, 1, 4);
        self.range("controller.tilt_limit", c.tilt_limit, 0.01, 1.4);
        self.range("controller.ground_height", c.ground_height, 0.0, 1.0);
        self.range("controller.rate_washout", c.rate_washout, 1e-3, 100.0);
        for (axis, gains) in crate::AXES.iter().zip(c.axes()) {
            let f = format!("controller.{}", axis.name());
            let n = gains.polynomial.num_params();
            if gains.polynomial == Polynomial::Pair && c.taylor_order != 1 {
                self.fail(
                    &format!("{f}.polynomial"),
                    format!(
                        "\"pair\" (eq. 45) is degree 5 and needs taylor_order = 1, not {}",
                        c.taylor_order
                    ),
                );
            }
            if gains.fixed.len() != n {
                self.fail(
                    &format!("{f}.fixed"),
                    format!(
                        "{:?} must hold {n} value(s) {:?}",
                        gains.fixed,
                        gains.polynomial.param_names()
                    ),
                );
            }
            for (i, p) in gains.fixed.iter().enumerate() {
                self.range(&format!("{f}.fixed[{i}]"), *p, 1e-3, 1e3);
            }
            self.networks(&f, gains.polynomial, &gains.networks);
        }
        // The cascade of eq. (8): the attitude loop must be clearly faster than the
        // position loop (docs/paper-notes.md: limit near γ_attitude ≈ 3 γ_position). Every γ a
        // binomial axis can take counts: its fixed value and its network's bounds.
        let candidates = |names: [&'static str; 2], pick_upper: bool| {
            let mut out: Vec<(String, f64)> = Vec::new();
            for name in names {
                let g = match name {
                    "x" => &c.x,
                    "y" => &c.y,
                    "phi" => &c.phi,
                    _ => &c.theta,
                };
                if g.polynomial != Polynomial::Binomial {
                    continue;
                }
                if let Some(f) = g.fixed.first() {
                    out.push((format!("controller.{name}.fixed[0]"), *f));
                }
                if let Some(n) = g.networks.first() {
                    let i = usize::from(pick_upper);
                    out.push((
                        format!("controller.{name}.networks[0].bounds[{i}]"),
                        n.bounds[i],
                    ));
                }
            }
            out
        };
        let fastest = candidates(["x", "y"], true)
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let slowest = candidates(["phi", "theta"], false)
            .into_iter()
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some((pos_field, pos)), Some((att_field, att))) = (fastest, slowest) {
            if att < CASCADE_RATIO * pos {
                self.fail(
                    &att_field,
                    format!(
                        "attitude γ {att} is below {CASCADE_RATIO} × the fastest position γ {pos} ({pos_field}): the cascade of eq. (8) would not be stable"
                    ),
                );
            }
        }
    }

    fn disturbance(&mut self, field: &str, d: &Disturbance) {
        let (start, end) = d.window();
        self.range(&format!("{field}.start"), start, 0.0, 1e6);
        if end.is_nan() {
            self.fail(
                &format!("{field}.end"),
                "NaN: a time, or inf (or no end) for none".to_string(),
            );
        } else if !greater(end, start) {
            self.fail(
                &format!("{field}.end"),
                format!("{} must be after start = {}", Short(end), Short(start)),
            );
        }
        match d {
            Disturbance::Vibration {
                amplitude,
                omega,
                phase,
                ..
            } => {
                for i in 0..3 {
                    self.range(&format!("{field}.amplitude[{i}]"), amplitude[i], -1e3, 1e3);
                    self.range(&format!("{field}.omega[{i}]"), omega[i], 0.0, 1e4);
                    self.finite(&format!("{field}.phase[{i}]"), phase[i]);
                }
            }
            Disturbance::GroundEffect {
                rho,
                rotor_radius,
                rotor_height,
                ..
            } => {
                self.range(&format!("{field}.rho"), *rho, 0.0, 100.0);
                self.range(&format!("{field}.rotor_radius"), *rotor_radius, 1e-3, 10.0);
                self.range(&format!("{field}.rotor_height"), *rotor_height, 1e-3, 10.0);
                let at_rest = rho * (rotor_radius / (4.0 * rotor_height)).powi(2);
                if at_rest >= 0.9 {
                    self.fail(
                        &format!("{field}.rho"),
                        format!(
                            "{}: ρ (r / 4 z_r)² = {} on the ground, eq. (35) needs it below 0.9",
                            Short(*rho),
                            Short(at_rest)
                        ),
                    );
                }
            }
            Disturbance::WindGust {
                phi, theta, psi, ..
            } => {
                for (name, g) in [("phi", phi), ("theta", theta), ("psi", psi)] {
                    let f = format!("{field}.{name}");
                    self.range(&format!("{f}.static_torque"), g.static_torque, -1e3, 1e3);
                    let n = g.amplitude.len();
                    if g.omega_over_pi.len() != n || g.phase.len() != n {
                        self.fail(
                            &format!("{f}.omega_over_pi"),
                            format!(
                                "{} frequencies and {} phases for {n} amplitudes: the three lists must be as long",
                                g.omega_over_pi.len(),
                                g.phase.len()
                            ),
                        );
                    }
                    if n > MAX_GUST_TERMS {
                        self.fail(
                            &format!("{f}.amplitude"),
                            format!("{n} terms, at most {MAX_GUST_TERMS}"),
                        );
                    }
                    for (i, a) in g.amplitude.iter().enumerate() {
                        self.range(&format!("{f}.amplitude[{i}]"), *a, -1e3, 1e3);
                    }
                    for (i, w) in g.omega_over_pi.iter().enumerate() {
                        self.range(&format!("{f}.omega_over_pi[{i}]"), *w, 0.0, 1e3);
                    }
                    for (i, p) in g.phase.iter().enumerate() {
                        self.finite(&format!("{f}.phase[{i}]"), *p);
                    }
                }
            }
            Disturbance::MassVariation {
                a,
                b,
                c,
                d,
                sigma,
                switch_time,
                ..
            } => {
                self.finite(&format!("{field}.a"), *a);
                self.range(&format!("{field}.b"), *b, -10.0, 100.0);
                self.finite(&format!("{field}.c"), *c);
                self.range(&format!("{field}.d"), *d, -10.0, 100.0);
                self.range(&format!("{field}.sigma"), *sigma, 1e-3, 1e3);
                self.finite(&format!("{field}.switch_time"), *switch_time);
            }
        }
    }
}

/// a > b, false when either is NaN (so `!greater(..)` rejects NaN).
pub(crate) fn greater(a: f64, b: f64) -> bool {
    a.partial_cmp(&b) == Some(std::cmp::Ordering::Greater)
}

/// A seed must fit a TOML integer (i64), since scenario and weights files write it out;
/// the error is the message with the value.
pub fn check_seed(seed: u64) -> Result<(), String> {
    if seed > i64::MAX as u64 {
        return Err(format!(
            "{seed} is out of range [0, {}] (a TOML integer)",
            i64::MAX
        ));
    }
    Ok(())
}
