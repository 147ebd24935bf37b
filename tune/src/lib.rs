//! `quadloop tune`: offline training of the B-spline networks' initial weights by particle
//! swarm optimisation (Section 4.3, Algorithm 1).
//!
//! The search vector is every weight of the tuned axes' networks (Exp. 3: the three networks
//! of ζ_c, ω_c, P_c of eq. 45, four weights each: twelve). Each candidate is one full
//! closed-loop run of the scenario through the same libs as `quadloop sim`
//! ([`sim::evaluate`]), scored by f_o = ε (M_p + ITAE) + κ ISCI of eq. (41) with the
//! scenario's ε, κ. A run that diverges ends there (the plant's divergence check) and scores
//! [`DIVERGED_PENALTY`] × (2 − t_diverged / T): worse than any run that holds, and better the
//! longer it held, so the swarm still has a slope to follow.

pub mod pso;

use crate::pso::{OnIteration, Swarm};
use bus::Axis;
use logger::report::Outcome;
use scenario::number::Short;
use scenario::weights::{AxisNetworks, AxisTables, Figures, PsoRecord, TuneFigures, WeightsFile};
use scenario::{GainsMode, Scenario};
use sim::{evaluate, VERSION};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// The score of a run that diverged at once; one that held longer scores less (module docs).
pub const DIVERGED_PENALTY: f64 = 1e6;

/// What to tune and how.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneOptions {
    pub swarm: Swarm,
    /// The axes whose networks are searched, in the order of eq. (2).
    pub axes: Vec<Axis>,
    /// `frozen` (Algorithm 1: no online learning during an evaluation) or `adaptive`.
    pub gains: GainsMode,
}

/// Progress of a search, for a progress bar.
pub trait TuneProgress: Send + Sync {
    /// One closed-loop run evaluated.
    fn evaluated(&self);
    /// The swarm finished `iteration` (0: the initial swarm) with `best` the lowest cost so far.
    fn iteration(&self, iteration: u64, best: f64);
}

/// No progress shown.
pub struct Quiet;

impl TuneProgress for Quiet {
    fn evaluated(&self) {}
    fn iteration(&self, _: u64, _: f64) {}
}

/// The weights of `axes`' networks, axis by axis, network by network.
pub fn pack(scenario: &Scenario, axes: &[Axis]) -> Vec<f64> {
    let all = scenario.controller.axes();
    axes.iter()
        .flat_map(|a| all[a.index()].networks.iter())
        .flat_map(|n| n.weights)
        .collect()
}

/// Writes `x` (laid out as [`pack`]) into the networks of `axes`.
pub fn unpack(scenario: &mut Scenario, axes: &[Axis], x: &[f64]) {
    let mut values = x.iter().copied();
    let all = scenario.controller.axes_mut();
    for a in axes {
        for net in all[a.index()].networks.iter_mut() {
            for w in net.weights.iter_mut() {
                *w = values.next().expect("x has a weight for every network");
            }
        }
    }
    assert!(
        values.next().is_none(),
        "x has no more weights than the networks"
    );
}

/// Runs `scenario` once and scores it (module docs).
pub fn score(scenario: &Scenario) -> Figures {
    let report = evaluate(scenario);
    let m = &report.metrics;
    let diverged = report.outcome == Outcome::Diverged;
    let cost = if diverged || !m.f_o.is_finite() {
        let held = (report.duration_s / scenario.duration).clamp(0.0, 1.0);
        DIVERGED_PENALTY * (2.0 - if diverged { held } else { 0.0 })
    } else {
        m.f_o
    };
    Figures {
        cost,
        f_o: m.f_o,
        overshoot_z: m.overshoot_z,
        itae_z: m.itae.z,
        isci_u: m.isci.u,
        diverged,
    }
}

/// The scenario a search evaluates: `gains` set, validated.
fn prepared(scenario: &Scenario, opts: &TuneOptions) -> Result<Scenario, String> {
    if opts.gains == GainsMode::Fixed {
        return Err(
            "command line: --gains: fixed has no networks to train (use frozen or adaptive)"
                .to_string(),
        );
    }
    if opts.axes.is_empty() {
        return Err("command line: --axes: no axis to tune".to_string());
    }
    opts.swarm
        .check()
        .map_err(|e| format!("command line: {e}"))?;
    let mut s = scenario.clone();
    s.gains = opts.gains;
    s.validate()
        .map_err(|(f, m)| format!("{}: {f}: {m}", scenario.name))?;
    start_inside_bounds(&s, opts)?;
    Ok(s)
}

/// The swarm searches inside `--bounds` only, and the result is never worse than the start
/// only if the start is a point it searches: a start weight outside the box is refused
/// (the swarm would clamp it, and the start would be scored where no particle is).
fn start_inside_bounds(scenario: &Scenario, opts: &TuneOptions) -> Result<(), String> {
    let [lo, hi] = opts.swarm.bounds;
    let all = scenario.controller.axes();
    for a in &opts.axes {
        for (n, net) in all[a.index()].networks.iter().enumerate() {
            for (i, w) in net.weights.iter().enumerate() {
                if !(lo..=hi).contains(w) {
                    return Err(format!(
                        "command line: --bounds: controller.{}.networks[{n}].weights[{i}] = {} starts outside [{}, {}]: widen --bounds or start from weights inside them (--weights)",
                        a.name(),
                        Short(*w),
                        Short(lo),
                        Short(hi)
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Searches the networks' weights of `opts.axes` and returns the weights file.
pub fn tune(
    scenario: &Scenario,
    opts: &TuneOptions,
    progress: Arc<dyn TuneProgress>,
) -> Result<WeightsFile, String> {
    let base = prepared(scenario, opts)?;
    let started = Instant::now();
    let start = pack(&base, &opts.axes);
    let diverged = AtomicU64::new(0);
    let cost = |x: &[f64]| {
        let mut s = base.clone();
        unpack(&mut s, &opts.axes, x);
        let figures = score(&s);
        if figures.diverged {
            diverged.fetch_add(1, Ordering::Relaxed);
        }
        progress.evaluated();
        figures.cost
    };
    let on_iteration: OnIteration = {
        let progress = progress.clone();
        Arc::new(move |i, best| progress.iteration(i, best))
    };
    let found = pso::minimise(cost, &start, &opts.swarm, on_iteration);
    let wall_time_s = started.elapsed().as_secs_f64();

    let mut best = base.clone();
    unpack(&mut best, &opts.axes, &found.best);
    let figures = TuneFigures {
        start: score(&base),
        best: score(&best),
    };
    let mut controller = AxisTables::default();
    let tables = best.controller.axes();
    for a in &opts.axes {
        let gains = tables[a.index()];
        controller.set(
            *a,
            AxisNetworks {
                polynomial: gains.polynomial,
                networks: gains.networks.clone(),
            },
        );
    }
    Ok(WeightsFile {
        quadloop_version: VERSION.to_string(),
        scenario: scenario.name.clone(),
        gains: opts.gains,
        duration: base.duration,
        seed: opts.swarm.seed,
        objective: base.objective,
        pso: PsoRecord {
            particles: opts.swarm.particles,
            iterations: opts.swarm.iterations,
            bounds: opts.swarm.bounds,
            axes: opts.axes.clone(),
            evaluations: found.evaluations,
            diverged: diverged.load(Ordering::Relaxed),
            wall_time_s,
        },
        figures,
        controller,
    })
}

/// Writes `file` at `path` atomically (a temporary file renamed into place), making its
/// directory if needed.
pub fn write(file: &WeightsFile, path: &std::path::Path) -> Result<(), String> {
    let io = |e: std::io::Error| format!("{}: {e}", path.display());
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file name", path.display()))?;
    let tmp = path.with_file_name(format!(".{}.partial", name.to_string_lossy()));
    let header = format!(
        "# B-spline network weights trained by `quadloop tune` (PSO, Section 4.3).\n\
         # Load them with `quadloop sim|run {} --gains {} --weights {}`.\n",
        file.scenario,
        file.gains.name(),
        path.display()
    );
    std::fs::write(&tmp, header + &file.to_toml()).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim::scenarios;

    #[test]
    fn pack_and_unpack_are_inverse_over_the_tuned_axes_only() {
        let s = scenarios::built_in("exp3").unwrap().unwrap();
        let axes = [Axis::Z, Axis::Psi];
        let x: Vec<f64> = (0..16).map(|i| i as f64 * 0.25).collect();
        let mut t = s.clone();
        unpack(&mut t, &axes, &x);
        assert_eq!(pack(&t, &axes), x);
        assert_eq!(t.controller.x, s.controller.x);
        assert_eq!(t.controller.z.networks[2].weights, [2.0, 2.25, 2.5, 2.75]);
    }

    #[test]
    fn a_diverging_candidate_is_scored_not_crashed_on() {
        let mut s = scenarios::built_in("exp3").unwrap().unwrap();
        s.gains = GainsMode::Frozen;
        let held = score(&s);
        assert!(!held.diverged && held.cost == held.f_o, "{held:?}");
        // a rotor that stops in flight tips the vehicle over
        let text = scenarios::BUILT_IN
            .iter()
            .find(|(n, _)| *n == "exp3")
            .unwrap()
            .1;
        let mut s = Scenario::parse(
            &format!(
                "{}\n[[faults]]\nkind = \"rotor-stuck\"\nrotor = 1\nat = 4.0\nspeed = 0.0\n",
                text.replace("fidelity = \"ideal\"", "fidelity = \"rotors\"")
            ),
            "exp3 with a stuck rotor",
        )
        .unwrap();
        s.gains = GainsMode::Frozen;
        let fell = score(&s);
        assert!(fell.diverged, "{fell:?}");
        assert!(
            fell.cost > DIVERGED_PENALTY && fell.cost < 2.0 * DIVERGED_PENALTY,
            "{fell:?}"
        );
    }

    /// Exp. 1's height network starts at weights 3: inside the paper's [−5, 5], outside
    /// [−2, 2], where the swarm could not search from it.
    #[test]
    fn a_start_outside_the_bounds_is_refused() {
        let s = scenarios::built_in("exp1").unwrap().unwrap();
        let mut opts = TuneOptions {
            swarm: Swarm::paper(1),
            axes: vec![Axis::Z],
            gains: GainsMode::Frozen,
        };
        opts.swarm.bounds = [-2.0, 2.0];
        let e = tune(&s, &opts, Arc::new(Quiet)).unwrap_err();
        assert_eq!(
            e,
            "command line: --bounds: controller.z.networks[0].weights[0] = 3 starts outside [-2, 2]: widen --bounds or start from weights inside them (--weights)"
        );
        opts.swarm.bounds = [-5.0, 5.0];
        assert!(prepared(&s, &opts).is_ok());
    }

    #[test]
    fn fixed_gains_and_empty_axes_are_refused() {
        let s = scenarios::built_in("exp3").unwrap().unwrap();
        let opts = TuneOptions {
            swarm: Swarm::paper(1),
            axes: vec![Axis::Z],
            gains: GainsMode::Fixed,
        };
        let e = tune(&s, &opts, Arc::new(Quiet)).unwrap_err();
        assert!(e.starts_with("command line: --gains: fixed"), "{e}");
        let e = tune(
            &s,
            &TuneOptions {
                axes: vec![],
                gains: GainsMode::Frozen,
                ..opts
            },
            Arc::new(Quiet),
        )
        .unwrap_err();
        assert!(e.starts_with("command line: --axes"), "{e}");
    }
}
