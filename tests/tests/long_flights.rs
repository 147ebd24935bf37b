//! The adaptive gains keep the loop stable however long it flies (issue 28): every built-in
//! scenario, flown for three times its duration with adaptive gains, completes, and every
//! gain parameter stays inside its network's `bounds` (docs/scenarios.md,
//! "[[controller.<axis>.networks]]"), every tick. Before the lead gain was rescheduled
//! bumplessly (`controller::compensator::Compensator::retune_lead`), Exp. 5 tilted past
//! 80° at 56.8 s and exp5-ground at 61.2 s: the height reconstructor ê ramps under the
//! mass variation, and every change of γ_z kicked v_z by Δβ₄ ê.

use logger::report::Outcome;
use plant::failsafe::{check_command, CommandLimits};
use scenario::{GainsMode, Scenario};
use sim::closed_loop::{ClosedLoop, Tick, TickObserver};
use sim::scenarios::{built_in, BUILT_IN};

/// How much longer than its file says each scenario is flown.
const STRETCH: f64 = 3.0;

/// Checks every tick's gains against the scenario's bounds, and its command against the
/// plant's checks; keeps the first failure.
struct GainWatch {
    /// Per axis, per parameter: [lo, hi].
    bounds: Vec<Vec<[f64; 2]>>,
    limits: CommandLimits,
    /// (axis, parameter, lowest, highest) seen.
    seen: Vec<(usize, usize, f64, f64)>,
    failure: Option<String>,
}

impl GainWatch {
    fn new(s: &Scenario) -> Self {
        let bounds: Vec<Vec<[f64; 2]>> = s
            .controller
            .axes()
            .iter()
            .map(|a| a.networks.iter().map(|n| n.bounds).collect())
            .collect();
        let seen = bounds
            .iter()
            .enumerate()
            .flat_map(|(i, b)| (0..b.len()).map(move |j| (i, j, f64::INFINITY, f64::NEG_INFINITY)))
            .collect();
        Self {
            bounds,
            limits: CommandLimits::new(s),
            seen,
            failure: None,
        }
    }
}

impl TickObserver for GainWatch {
    fn record(&mut self, t: &Tick<'_>) -> bool {
        for (axis, param, lo, hi) in self.seen.iter_mut() {
            let p = t.command.gain_params[*axis][*param];
            let [min, max] = self.bounds[*axis][*param];
            *lo = lo.min(p);
            *hi = hi.max(p);
            if !(min..=max).contains(&p) && self.failure.is_none() {
                self.failure = Some(format!(
                    "t = {:.3} s: axis {axis} parameter {param} is {p}, outside [{min}, {max}]",
                    bus::tick_time(t.k)
                ));
            }
        }
        let lead_ok = t
            .command
            .lead_gain
            .iter()
            .all(|g| g.is_finite() && *g > 0.0);
        if self.failure.is_none() && !lead_ok {
            self.failure = Some(format!(
                "t = {:.3} s: lead gains {:?}",
                bus::tick_time(t.k),
                t.command.lead_gain
            ));
        }
        if let (None, Err(why)) = (&self.failure, check_command(t.command, t.k, &self.limits)) {
            self.failure = Some(format!(
                "t = {:.3} s: the plant refuses the command: {}",
                bus::tick_time(t.k),
                why.name()
            ));
        }
        self.failure.is_none()
    }
}

#[test]
fn every_built_in_scenario_flies_three_times_its_duration_with_adaptive_gains() {
    let mut failures = Vec::new();
    for (name, _) in BUILT_IN {
        let mut s = built_in(name).unwrap().unwrap();
        s.duration *= STRETCH;
        s.gains = GainsMode::Adaptive;
        let mut watch = GainWatch::new(&s);
        let result = ClosedLoop::new(&s, GainsMode::Adaptive).run(&mut watch);
        let ranges: Vec<String> = watch
            .seen
            .iter()
            .map(|(i, j, lo, hi)| format!("{i}.{j} [{lo:.3}, {hi:.3}]"))
            .collect();
        eprintln!(
            "{name} ({} s): {:?}, {}; gains {}",
            s.duration,
            result.outcome,
            result.reason,
            ranges.join(" ")
        );
        if let Some(f) = watch.failure {
            failures.push(format!("{name}: {f}"));
        } else if result.outcome != Outcome::Completed {
            failures.push(format!("{name}: {:?}: {}", result.outcome, result.reason));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
