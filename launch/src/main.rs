//! `quadloop`: the command line. Parses arguments and calls the `launch` library.

use bus::scenario::{Fidelity, GainsMode};
use clap::{Args, Parser, Subcommand, ValueEnum};
use launch::scenarios;
use launch::sim::Overrides;
use std::path::PathBuf;
use std::process::ExitCode;

/// Adaptive robust quadrotor control (B-spline networks, PSO) as a real-time loop.
#[derive(Parser)]
#[command(name = "quadloop", version = launch::sim::VERSION, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario in one process (the libraries without IPC) and write a run directory.
    Sim(SimArgs),
    /// List the built-in scenarios.
    Scenarios,
}

/// Flags shared by `sim` and `run`.
#[derive(Args, Debug)]
struct SharedArgs {
    /// A built-in scenario name (see `quadloop scenarios`) or a path to a TOML file.
    #[arg(default_value = scenarios::DEFAULT)]
    scenario: String,
    /// Run directory to write [default: runs/<scenario>-<UTC stamp>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Simulated seconds, overriding the scenario's duration.
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Where the gains come from.
    #[arg(long, value_enum)]
    gains: Option<GainsArg>,
    /// How u and τ reach the rigid body.
    #[arg(long, value_enum)]
    fidelity: Option<FidelityArg>,
    /// Seed for everything random in the run.
    #[arg(long)]
    seed: Option<u64>,
    /// Do not draw plots.
    #[arg(long)]
    no_plots: bool,
}

#[derive(Args, Debug)]
struct SimArgs {
    #[command(flatten)]
    shared: SharedArgs,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum GainsArg {
    Fixed,
    Frozen,
    Adaptive,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum FidelityArg {
    Ideal,
    Rotors,
}

impl SharedArgs {
    fn overrides(&self) -> Overrides {
        Overrides {
            duration: self.duration,
            gains: self.gains.map(|g| match g {
                GainsArg::Fixed => GainsMode::Fixed,
                GainsArg::Frozen => GainsMode::Frozen,
                GainsArg::Adaptive => GainsMode::Adaptive,
            }),
            fidelity: self.fidelity.map(|f| match f {
                FidelityArg::Ideal => Fidelity::Ideal,
                FidelityArg::Rotors => Fidelity::Rotors,
            }),
            seed: self.seed,
        }
    }
}

/// Bad input: exit code 2, one line.
const EXIT_USAGE: u8 = 2;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return argument_error(e),
    };
    match cli.command {
        Command::Scenarios => {
            for (name, _) in scenarios::BUILT_IN {
                match scenarios::built_in(name) {
                    Some(Ok(s)) => println!("{name:<12} {}", s.description),
                    Some(Err(e)) => println!("{name:<12} (broken: {e})"),
                    None => {}
                }
            }
            ExitCode::SUCCESS
        }
        Command::Sim(args) => sim(&args.shared),
    }
}

/// `--help` and `--version` print as clap has them; a bad argument gets one line and exit 2.
fn argument_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp
        | ErrorKind::DisplayVersion
        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                ExitCode::from(EXIT_USAGE)
            } else {
                ExitCode::SUCCESS
            }
        }
        _ => {
            let rendered = e.render().to_string();
            let first = rendered
                .lines()
                .next()
                .unwrap_or("bad arguments")
                .trim_start_matches("error: ");
            let possible = rendered
                .lines()
                .find_map(|l| l.trim().strip_prefix("[possible values: "))
                .map(|v| v.trim_end_matches(']'));
            match possible {
                Some(values) => eprintln!("quadloop: error: {first} (possible values: {values})"),
                None => eprintln!("quadloop: error: {first}"),
            }
            ExitCode::from(EXIT_USAGE)
        }
    }
}

fn sim(args: &SharedArgs) -> ExitCode {
    let scenario = match scenarios::load(&args.scenario)
        .map_err(|e| e.to_string())
        .and_then(|s| args.overrides().apply(s))
    {
        Ok(s) => s,
        Err(e) => {
            eprintln!("quadloop: error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| launch::run_dir::default_path(&scenario.name));
    if let Err(e) = launch::run_dir::check_available(&out) {
        eprintln!("quadloop: error: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    match launch::sim::simulate_to_dir(&scenario, out) {
        Ok((report, dir)) => {
            let m = &report.metrics;
            println!(
                "{}: {} after {:.3} s simulated in {:.3} s wall ({:.0}x real time)",
                report.scenario,
                report.outcome.name(),
                report.duration_s,
                report.wall_time_s,
                report.duration_s / report.wall_time_s.max(1e-9)
            );
            println!(
                "  ITAE x {:.4} y {:.4} z {:.4} | ISCI u {:.1} | max tilt {:.3} rad | f_o {:.3}",
                m.itae.x, m.itae.y, m.itae.z, m.isci.u, m.max_tilt, m.f_o
            );
            println!("  {}", dir.display());
            if report.outcome == logger::report::Outcome::Completed {
                ExitCode::SUCCESS
            } else {
                eprintln!(
                    "quadloop: {}: {}",
                    report.outcome.name(),
                    report.outcome_reason
                );
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("quadloop: error: {e}");
            ExitCode::FAILURE
        }
    }
}
