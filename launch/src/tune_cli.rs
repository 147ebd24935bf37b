//! `quadloop tune` on the command line: flags into [`tune::TuneOptions`], a progress
//! bar with the best f_o so far, a summary, the weights file.

use super::EXIT_USAGE;
use crate::cli::{AxisArg, FidelityArg, GainsArg, TuneArgs};
use bus::Axis;
use indicatif::{ProgressBar, ProgressStyle};
use scenario::{Fidelity, GainsMode, Objective};
use sim::Overrides;
use std::process::ExitCode;
use std::sync::Arc;
use tune::pso::Swarm;
use tune::{TuneOptions, TuneProgress};

/// Runs `quadloop tune`: exit 0 with the file written, 2 on bad input, 1 on a failed write.
pub fn main(args: &TuneArgs) -> ExitCode {
    let usage = |e: String| {
        eprintln!("quadloop: error: {e}");
        ExitCode::from(EXIT_USAGE)
    };
    let overrides = Overrides {
        duration: args.duration,
        fidelity: args.fidelity.map(|f| match f {
            FidelityArg::Ideal => Fidelity::Ideal,
            FidelityArg::Rotors => Fidelity::Rotors,
        }),
        weights: args.weights.clone(),
        ..Overrides::default()
    };
    let mut scenario = match sim::scenarios::load(&args.scenario)
        .map_err(|e| e.to_string())
        .and_then(|s| overrides.apply(s))
    {
        Ok(s) => s,
        Err(e) => return usage(e),
    };
    if let Some(text) = &args.objective {
        match parse_objective(text, scenario.objective) {
            Ok(o) => scenario.objective = o,
            Err(e) => return usage(e),
        }
    }
    // the weights file writes the seed out: refuse one it cannot hold before the search
    if let Err(message) = scenario::check_seed(args.seed) {
        return usage(format!("command line: --seed: {message}"));
    }
    let [lo, hi] = args.bounds[..] else {
        return usage(format!(
            "command line: --bounds: {} value(s) given, 2 needed (LO,HI)",
            args.bounds.len()
        ));
    };
    let opts = TuneOptions {
        swarm: Swarm {
            particles: args.particles,
            iterations: args.iterations,
            bounds: [lo, hi],
            seed: args.seed,
        },
        axes: args.axes.iter().map(|a| axis(*a)).collect(),
        gains: match args.gains {
            GainsArg::Fixed => GainsMode::Fixed,
            GainsArg::Frozen => GainsMode::Frozen,
            GainsArg::Adaptive => GainsMode::Adaptive,
        },
    };
    let out = args.out.clone().unwrap_or_else(|| {
        sim::run_dir::default_file(&format!("{}-weights", scenario.name), ".toml")
    });
    if out.is_dir() {
        return usage(format!(
            "command line: --out: {} is a directory, not a file",
            out.display()
        ));
    }

    let bar = Bar::new(opts.swarm.evaluations());
    let file = match tune::tune(&scenario, &opts, bar.clone()) {
        Ok(f) => f,
        Err(e) => return usage(e),
    };
    bar.0.finish_and_clear();

    if let Err(e) = tune::write(&file, &out) {
        eprintln!("quadloop: error: {e}");
        return ExitCode::FAILURE;
    }
    let p = &file.pso;
    let per_iteration = p.wall_time_s / (p.iterations + 1) as f64;
    say!(
        "{}: {} particles x {} iterations = {} runs of {:.1} s in {:.1} s ({:.0} runs/s, {:.3} s an iteration); {} diverged",
        file.scenario,
        p.particles,
        p.iterations,
        p.evaluations,
        file.duration,
        p.wall_time_s,
        p.evaluations as f64 / p.wall_time_s.max(1e-9),
        per_iteration,
        p.diverged
    );
    for (name, f) in [("start", file.figures.start), ("best", file.figures.best)] {
        say!(
            "  {name:<5} f_o {:.4} (M_p {:.3} %, ITAE z {:.4}, ISCI u {:.2}){}",
            f.f_o,
            f.overshoot_z,
            f.itae_z,
            f.isci_u,
            if f.diverged { ", diverged" } else { "" }
        );
    }
    if let Err(e) = tune::write(&file, &out) {
        eprintln!("quadloop: error: {e}");
        return ExitCode::FAILURE;
    }
    say!("  {}", out.display());
    ExitCode::SUCCESS
}

fn axis(a: AxisArg) -> Axis {
    match a {
        AxisArg::X => Axis::X,
        AxisArg::Y => Axis::Y,
        AxisArg::Z => Axis::Z,
        AxisArg::Phi => Axis::Phi,
        AxisArg::Theta => Axis::Theta,
        AxisArg::Psi => Axis::Psi,
    }
}

/// `epsilon=E,kappa=K` (either or both) over `base`.
fn parse_objective(text: &str, base: Objective) -> Result<Objective, String> {
    let mut o = base;
    for item in text.split(',') {
        let bad = |why: &str| format!("command line: --objective: {item:?} {why}");
        let (key, value) = item
            .split_once('=')
            .ok_or_else(|| bad("is not KEY=VALUE"))?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| bad("has no number after '='"))?;
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad("must be finite and at least 0"));
        }
        match key.trim() {
            "epsilon" => o.epsilon = v,
            "kappa" => o.kappa = v,
            _ => return Err(bad("has an unknown key (keys: epsilon, kappa)")),
        }
    }
    Ok(o)
}

/// The progress bar: evaluations done, best f_o so far; hidden when stderr is no terminal.
#[derive(Clone)]
struct Bar(ProgressBar);

impl Bar {
    fn new(total: u64) -> Arc<Self> {
        let bar = ProgressBar::new(total);
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} runs, best {msg} (eta {eta})",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        );
        bar.set_message("-");
        Arc::new(Self(bar))
    }
}

impl TuneProgress for Bar {
    fn evaluated(&self) {
        self.0.inc(1);
    }

    fn iteration(&self, iteration: u64, best: f64) {
        self.0
            .set_message(format!("f_o {best:.4} at iteration {iteration}"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objective_takes_either_key_and_names_a_bad_one() {
        let base = Objective::default();
        let o = parse_objective("kappa=0.2", base).unwrap();
        assert_eq!((o.epsilon, o.kappa), (0.5, 0.2));
        let o = parse_objective("epsilon=1,kappa=0", base).unwrap();
        assert_eq!((o.epsilon, o.kappa), (1.0, 0.0));
        assert_eq!(
            parse_objective("lambda=1", base).unwrap_err(),
            "command line: --objective: \"lambda=1\" has an unknown key (keys: epsilon, kappa)"
        );
        assert!(parse_objective("kappa=-1", base)
            .unwrap_err()
            .contains("at least 0"));
        assert!(parse_objective("kappa", base)
            .unwrap_err()
            .contains("KEY=VALUE"));
    }
}
