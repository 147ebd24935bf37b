//! `quadloop`: the command line. Parses arguments and calls the `launch` library.

use clap::{Args, Parser, Subcommand, ValueEnum};
use logger::process::LoggerArgs;
use logger::recording::Recording;
use logger::report::{Outcome, Report};
use role::{ClockArg, RoleArgs, RtArg, TransportArg, WaitArg};
use scenario::{Fidelity, GainsMode, PlantModel};
use sim::scenarios;
use sim::Overrides;
use std::path::PathBuf;
use std::process::ExitCode;

/// Prints a line on stdout; a stdout closed early (`quadloop sim | head -1`) is not an error,
/// and the run directory or weights file is complete by the time anything is printed.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod test_cli;
mod tune_cli;

/// Adaptive robust quadrotor control (B-spline networks, PSO) as a real-time loop.
#[derive(Parser)]
#[command(
    name = "quadloop",
    version = sim::VERSION,
    about = "Adaptive robust quadrotor control (B-spline networks, PSO) as a real-time multi-process loop",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario as four processes over iceoryx2 shared memory (or Unix sockets) at
    /// 1 kHz (plant, controller, reference, logger) and write a run directory with latency
    /// figures.
    Run(RunArgs),
    /// Run a scenario in one process (the libraries without IPC) and write a run directory.
    Sim(SimArgs),
    /// Train the B-spline networks' initial weights by particle swarm optimisation (Section
    /// 4.3, Algorithm 1): each candidate is a full closed-loop run scored by f_o of eq. (41).
    Tune(TuneArgs),
    /// Draw a run directory's plots and report.html again, or, given several run directories,
    /// overlay their latency percentiles and compare them on one page.
    Report(ReportArgs),
    /// Fly a test suite (SUITE.toml: cases, faults, expectations, matrices) and write
    /// junit.xml, summary.md/html and results.json (docs/test-suites.md); exit code 0: every
    /// case passed, 1: some did not, 2: bad input. `quadloop test merge DIR…` merges shards.
    Test(TestArgs),
    /// Benchmarks of the four-process loop.
    Bench(BenchArgs),
    /// Check a device under test: fly the launch file's external controller through a short
    /// lockstep run and say in plain words what is wrong (exit code 0: it flew; 2: not).
    Dut(DutArgs),
    /// List the built-in scenarios.
    Scenarios,
    /// The interface for controllers in other languages: with --python or --c print that
    /// binding (made from the Rust sample types), alone print the types and fields as
    /// Markdown; --out writes the bindings under a directory, --check compares them.
    Abi(AbiArgs),
    /// The plant process of a run (started by `quadloop run`).
    #[command(hide = true)]
    Plant(RoleArgs),
    /// The controller process of a run (started by `quadloop run`).
    #[command(hide = true)]
    Controller(RoleArgs),
    /// The reference process of a run (started by `quadloop run`).
    #[command(hide = true)]
    Reference(RoleArgs),
    /// The logger process of a run (started by `quadloop run`).
    #[command(hide = true)]
    Logger(LoggerArgs),
}

#[derive(Args, Debug)]
struct RunArgs {
    #[command(flatten)]
    shared: SharedArgs,
    /// realtime: absolute deadlines t0 + k·dt; lockstep: the plant waits for each command,
    /// as fast as the machine allows.
    #[arg(long, value_enum, default_value = "realtime")]
    clock: ClockArg,
    /// How a process waits for a sample.
    #[arg(long, value_enum, default_value = "hybrid")]
    wait: WaitArg,
    /// The hybrid wait's margin before a sample is due [µs], 1 to 900: a waiting process
    /// wakes this early and polls [default: 130 under SCHED_FIFO, 100 under SCHED_OTHER, as
    /// obtained].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=900))]
    margin_us: Option<u64>,
    /// Scheduling policy: SCHED_OTHER, or SCHED_FIFO when permitted (falls back with a warning).
    #[arg(long, value_enum, default_value = "other")]
    rt: RtArg,
    /// Cores, comma-separated: four for plant, controller, reference, logger; or a shorter
    /// list whose second entry is the controller's alone and first everyone else's
    /// [default: 0,1 on a machine with two or more cores].
    #[arg(long, value_delimiter = ',')]
    cores: Option<Vec<usize>>,
    /// Restart the controller, the reference or the logger at once when it dies unplanned
    /// (the fault plan's `restart_after` applies to planned kills either way).
    #[arg(long)]
    restart: bool,
    /// A restarted controller starts from zero instead of its last checkpoint (to compare).
    #[arg(long)]
    fresh_restart: bool,
    /// What carries the samples: iceoryx2 shared memory, or Unix domain sockets (to compare;
    /// no fault plans, no restarts).
    #[arg(long, value_enum, default_value = "iceoryx2")]
    transport: TransportArg,
    /// A launch file: which process plays each role (an external controller, a device
    /// under test) and their settings (docs/controller-interface.md).
    #[arg(long, value_name = "FILE.toml")]
    launch: Option<PathBuf>,
    /// Write nothing after report.json: no report.html, figures or timeseries.mcap (for
    /// `quadloop test`, which draws them for the cases it keeps).
    #[arg(long, hide = true)]
    report_only: bool,
}

#[derive(Args, Debug)]
struct DutArgs {
    #[command(subcommand)]
    dut: DutCommand,
}

#[derive(Subcommand, Debug)]
enum DutCommand {
    /// Fly the external controller of a launch file through a short lockstep run: name the
    /// ports it never opened and what the bench offers there, translate iceoryx2's errors,
    /// relay its last output, and count answers that are missing, late, of the wrong seq or
    /// rejected (docs/controller-interface.md).
    Check(DutCheckArgs),
}

/// Flags of `quadloop dut check`.
#[derive(Args, Debug)]
struct DutCheckArgs {
    /// The launch file whose `[controller]` is checked.
    #[arg(long, value_name = "FILE.toml")]
    launch: PathBuf,
    /// A built-in scenario name (see `quadloop scenarios`) or a path to a TOML file.
    #[arg(default_value = "exp1")]
    scenario: String,
    /// Simulated seconds of the run.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    duration: f64,
    /// Keep the run directory here [default: a temporary one, removed].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Wall seconds before a run that does not finish is stopped, in (0, 86400]
    /// [default: ready_timeout + 5 + 10 per simulated second].
    #[arg(long, value_parser = wall_seconds_arg)]
    timeout: Option<f64>,
}

/// Flags of `quadloop test`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct TestArgs {
    #[command(subcommand)]
    merge: Option<TestCommand>,
    /// The suite file.
    #[arg(value_name = "SUITE.toml", required = true)]
    suite: Option<PathBuf>,
    /// The campaign directory [default: runs/test-<suite name>-<UTC stamp>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Cases at once (sim and lockstep; realtime cases run one at a time) [default: the
    /// suite's `jobs`, else the number of cores].
    #[arg(long)]
    jobs: Option<usize>,
    /// Only the cases whose id contains TEXT, or that have tag T (`tag:T`); repeat for
    /// several (a case matching any runs).
    #[arg(long, value_name = "TEXT|tag:T")]
    filter: Vec<String>,
    /// Run the I-th of N disjoint parts of the selection (I from 1): the ids sorted and dealt
    /// round-robin.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Print the selected case ids, one a line, and run nothing.
    #[arg(long)]
    list: bool,
    /// Which cases keep their time series and figures; every case keeps its report.
    #[arg(long, value_enum, default_value = "failed")]
    keep: suite::runner::Keep,
}

#[derive(Subcommand, Debug)]
enum TestCommand {
    /// Merge the results of shards (each a `quadloop test --shard I/N` directory) into one
    /// junit.xml, summary and results.json.
    Merge(TestMergeArgs),
}

/// Flags of `quadloop test merge`.
#[derive(Args, Debug)]
struct TestMergeArgs {
    /// The shards' campaign directories.
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Where to write the merged files.
    #[arg(long, required = true)]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct BenchArgs {
    #[command(subcommand)]
    bench: BenchCommand,
}

#[derive(Subcommand, Debug)]
enum BenchCommand {
    /// The four-process loop over iceoryx2 and over Unix domain sockets, once per wait
    /// strategy each (same scenario, clocks and scheduling), and their latency table side by
    /// side in <out>/transport.md.
    Transport(BenchTransportArgs),
}

/// Flags of `quadloop bench transport`.
#[derive(Args, Debug)]
struct BenchTransportArgs {
    /// A built-in scenario name (see `quadloop scenarios`) or a path to a TOML file.
    #[arg(default_value = "exp1")]
    scenario: String,
    /// Simulated seconds of each run.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    duration: f64,
    /// The wait strategies, comma-separated: each runs over both transports.
    #[arg(long, visible_alias = "waits", value_enum, value_delimiter = ',',
          default_values = ["event", "spin", "hybrid"])]
    wait: Vec<WaitArg>,
    /// The hybrid wait's margin before a sample is due [µs], 1 to 900: a waiting process
    /// wakes this early and polls [default: 130 under SCHED_FIFO, 100 under SCHED_OTHER, as
    /// obtained].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=900))]
    margin_us: Option<u64>,
    /// Scheduling policy: SCHED_OTHER, or SCHED_FIFO when permitted (falls back with a warning).
    #[arg(long, value_enum, default_value = "other")]
    rt: RtArg,
    /// realtime: absolute deadlines t0 + k·dt; lockstep: as fast as the machine allows.
    #[arg(long, value_enum, default_value = "realtime")]
    clock: ClockArg,
    /// Cores, as `quadloop run --cores` [default: 0,1 on a machine with two or more cores].
    #[arg(long, value_delimiter = ',')]
    cores: Option<Vec<usize>>,
    /// The bench directory: a run directory per (wait, transport) and transport.md
    /// [default: runs/bench-transport-<UTC stamp>].
    #[arg(long)]
    out: Option<PathBuf>,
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
    /// The plant's equations of motion, overriding `plant.model` (docs/frames.md).
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Seed for everything random in the run, in [0, 2^63 − 1].
    #[arg(long, value_parser = seed_arg, allow_negative_numbers = true)]
    seed: Option<u64>,
    /// A weights file from `quadloop tune`: its networks replace the scenario's.
    #[arg(long, value_name = "FILE")]
    weights: Option<PathBuf>,
    /// Do not draw plots.
    #[arg(long)]
    no_plots: bool,
    /// What goes into timeseries.csv: every tick, every Nth (from tick 0), or none (then
    /// only the report, the latency figures, the misses and the events). The metrics see
    /// every tick either way.
    #[arg(long, default_value = "all", value_name = "all|every=N|none")]
    record: Recording,
    /// Start even if the run is expected to need more disk than is free.
    #[arg(long)]
    no_space_check: bool,
}

/// Flags of `quadloop abi`.
#[derive(Args, Debug)]
struct AbiArgs {
    /// The Python module only (python/quadloop_bus.py: ctypes, standard library only).
    #[arg(long, conflicts_with = "c")]
    python: bool,
    /// The C and C++ header only (c/quadloop_bus.h).
    #[arg(long = "c")]
    c: bool,
    /// Compare the bindings under DIR with the Rust sample types; exit code 1 on any
    /// difference.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    check: Option<PathBuf>,
    /// Write the bindings under DIR (as bindings/ in the repository).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Flags of `quadloop report`.
#[derive(Args, Debug)]
struct ReportArgs {
    /// Run directories (each with its report.json).
    #[arg(required = true, value_name = "RUN_DIR")]
    dirs: Vec<PathBuf>,
    /// Where to write [default: the run directory itself for one run;
    /// runs/compare-<UTC stamp> for several].
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Flags of `quadloop tune`.
#[derive(Args, Debug)]
struct TuneArgs {
    /// A built-in scenario name (see `quadloop scenarios`) or a path to a TOML file.
    #[arg(default_value = "exp3")]
    scenario: String,
    /// Particles in the swarm.
    #[arg(long, default_value_t = 50)]
    particles: usize,
    /// Iterations after the initial swarm.
    #[arg(long, default_value_t = 100)]
    iterations: usize,
    /// The search box of every weight, LO,HI.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true,
          default_values_t = [-5.0, 5.0], value_name = "LO,HI")]
    bounds: Vec<f64>,
    /// Seed of the swarm (the scenario's own seed still drives its disturbances).
    #[arg(long, default_value_t = 1, value_parser = seed_arg, allow_negative_numbers = true)]
    seed: u64,
    /// The weights of eq. (41), f_o = ε (M_p + ITAE) + κ ISCI, over the scenario's
    /// [objective]: epsilon=E,kappa=K (either or both).
    #[arg(long, value_name = "epsilon=E,kappa=K")]
    objective: Option<String>,
    /// The axes whose networks are searched, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "z")]
    axes: Vec<AxisArg>,
    /// Gains during each evaluation: frozen (Algorithm 1, no online learning) or adaptive.
    #[arg(long, value_enum, default_value = "frozen")]
    gains: GainsArg,
    /// Simulated seconds of each evaluation, overriding the scenario's duration.
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// How u and τ reach the rigid body.
    #[arg(long, value_enum)]
    fidelity: Option<FidelityArg>,
    /// Start from this weights file's networks instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    weights: Option<PathBuf>,
    /// The weights file to write [default: runs/<scenario>-weights-<UTC stamp>.toml].
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum AxisArg {
    X,
    Y,
    Z,
    Phi,
    Theta,
    Psi,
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

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ModelArg {
    /// Eqs. (4)–(5) as the paper prints them: the thrust ignores yaw.
    Paper,
    /// One rigid body: the thrust turns with yaw.
    RigidBody,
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
            model: self.model.map(|m| match m {
                ModelArg::Paper => PlantModel::Paper,
                ModelArg::RigidBody => PlantModel::RigidBody,
            }),
            seed: self.seed,
            weights: self.weights.clone(),
        }
    }
}

/// `quadloop dut check`: the verdict on stdout (passed) or stderr (failed, exit code 2).
fn dut_check(args: &DutCheckArgs) -> ExitCode {
    let opts = launch::dut_check::CheckOptions {
        launch: &args.launch,
        scenario: &args.scenario,
        duration: args.duration,
        out: args.out.as_deref(),
        timeout: args.timeout,
    };
    match launch::dut_check::check(&opts) {
        Ok(v) if v.passed => {
            for line in &v.lines {
                say!("{line}");
            }
            ExitCode::SUCCESS
        }
        Ok(v) => {
            for line in &v.lines {
                eprintln!("{line}");
            }
            ExitCode::from(EXIT_USAGE)
        }
        Err(e) => {
            eprintln!("quadloop: error: {e}");
            ExitCode::from(EXIT_USAGE)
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
                    Some(Ok(s)) => say!("{name:<12} {}", s.description),
                    Some(Err(e)) => say!("{name:<12} (broken: {e})"),
                    None => {}
                }
            }
            ExitCode::SUCCESS
        }
        Command::Abi(args) => abi(&args),
        Command::Dut(args) => match &args.dut {
            DutCommand::Check(args) => dut_check(args),
        },
        Command::Sim(args) => sim(&args.shared),
        Command::Tune(args) => tune_cli::main(&args),
        Command::Test(args) => test_cli::main(&args),
        Command::Report(args) => report(&args),
        Command::Run(args) => run(&args),
        Command::Bench(args) => match &args.bench {
            BenchCommand::Transport(args) => bench_transport(args),
        },
        Command::Plant(args) => role("plant", &args, || plant::process::run(&args)),
        Command::Controller(args) => role("controller", &args, || controller::process::run(&args)),
        Command::Reference(args) => role("reference", &args, || reference::process::run(&args)),
        Command::Logger(args) => role("logger", &args.role, || logger::process::run(&args)),
    }
}

/// Runs a role: bad input (scenario file, namespace) is one line and exit code 2, a failure
/// while running one line and exit code 1.
fn role(name: &str, args: &RoleArgs, body: impl FnOnce() -> Result<(), String>) -> ExitCode {
    if let Err(e) = args.check_input() {
        eprintln!("quadloop {name}: error: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    role::install_stop_handler();
    match body() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e == role::START_CANCELLED => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("quadloop {name}: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The scenario with the command line's overrides, and a run directory that may be written;
/// bad input is one line on stderr and exit code 2.
fn prepare(shared: &SharedArgs) -> Result<(scenario::Scenario, PathBuf), ExitCode> {
    let usage = |e: String| {
        eprintln!("quadloop: error: {e}");
        ExitCode::from(EXIT_USAGE)
    };
    let scenario = scenarios::load(&shared.scenario)
        .map_err(|e| e.to_string())
        .and_then(|s| shared.overrides().apply(s))
        .map_err(usage)?;
    for warning in
        scenarios::plan_warnings(&scenario, shared.weights.is_some().then_some("--weights"))
    {
        eprintln!("quadloop: warning: {warning}");
    }
    let out = shared
        .out
        .clone()
        .unwrap_or_else(|| sim::run_dir::default_path(&scenario.name));
    sim::run_dir::check_available(&out).map_err(usage)?;
    if !shared.no_space_check {
        sim::disk_space::check(&out, &scenario, shared.record).map_err(usage)?;
    }
    Ok((scenario, out))
}

/// Prints a finished run's summary; exit code 0 only for a completed run.
fn finish(
    result: Result<(Report, PathBuf), String>,
    lines: impl FnOnce(&Report) -> Vec<String>,
) -> ExitCode {
    match result {
        Ok((report, dir)) => {
            for line in lines(&report) {
                say!("{line}");
            }
            let m = &report.metrics;
            say!(
                "  ITAE x {:.4} y {:.4} z {:.4} | ISCI u {:.1} | max tilt {:.3} rad | f_o {:.3}",
                m.itae.x,
                m.itae.y,
                m.itae.z,
                m.isci.u,
                m.max_tilt,
                m.f_o
            );
            say!("  {}", dir.display());
            if report.outcome == Outcome::Completed {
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

fn run(args: &RunArgs) -> ExitCode {
    let (scenario, out) = match prepare(&args.shared) {
        Ok(v) => v,
        Err(code) => return code,
    };
    let cores = match cores_or_default(&args.cores) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let launch_file = match args
        .launch
        .as_deref()
        .map(setup::launch_file::LaunchFile::load)
    {
        None => None,
        Some(Ok(f)) => Some(f),
        Some(Err(e)) => {
            eprintln!("quadloop: error: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let opts = setup::RunOptions {
        clock: args.clock,
        wait: args.wait,
        margin_us: args.margin_us,
        rt: args.rt,
        cores,
        live: true,
        restart: args.restart,
        fresh_restart: args.fresh_restart,
        plots: !args.shared.no_plots,
        report_only: args.report_only,
        transport: args.transport.transport(),
        recording: args.shared.record,
        launch: launch_file,
    };
    if let Err(e) = opts.check(&scenario) {
        eprintln!("quadloop: error: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    let wait = role::wait_name(args.wait);
    finish(launch::run::run(&scenario, &opts, &out), |report| {
        let mut lines = vec![format!(
            "{}: {} after {:.3} s simulated in {:.3} s wall ({} clock, {wait} wait)",
            report.scenario,
            report.outcome.name(),
            report.duration_s,
            report.wall_time_s,
            report.clock
        )];
        if let Some(lat) = &report.latency {
            let s = &lat.sense_to_actuate;
            lines.push(format!(
                "  sense-to-actuate p50 {:.1} / p99 {:.1} / max {:.1} µs | misses {} | lost {}",
                s.p50_ns as f64 / 1000.0,
                s.p99_ns as f64 / 1000.0,
                s.max_ns as f64 / 1000.0,
                report.deadline_misses.unwrap_or(0),
                report.lost_samples.map_or(0, |l| l.total())
            ));
        }
        lines
    })
}

/// `--cores`, or the default; a list of another length than 1, 2 or 4, or a core this
/// machine lacks, is one line and exit code 2.
fn cores_or_default(cores: &Option<Vec<usize>>) -> Result<Vec<usize>, ExitCode> {
    let cores = cores
        .clone()
        .unwrap_or_else(setup::RunOptions::default_cores);
    if ![1, 2, 4].contains(&cores.len()) {
        let list: Vec<String> = cores.iter().map(usize::to_string).collect();
        eprintln!(
            "quadloop: error: command line: --cores: {}: give 4 cores (plant, controller, reference, logger), 2 (the controller's second, everyone else's first) or 1",
            list.join(",")
        );
        return Err(ExitCode::from(EXIT_USAGE));
    }
    let available = std::thread::available_parallelism().map_or(1, |n| n.get());
    if let Some(bad) = cores.iter().find(|c| **c >= available) {
        eprintln!("quadloop: error: command line: --cores: core {bad} does not exist (this machine has {available})");
        return Err(ExitCode::from(EXIT_USAGE));
    }
    Ok(cores)
}

/// `quadloop bench transport`: bad input is one line and exit code 2 before anything runs;
/// exit code 0 only if every run completed.
fn bench_transport(args: &BenchTransportArgs) -> ExitCode {
    let usage = |e: String| {
        eprintln!("quadloop: error: {e}");
        ExitCode::from(EXIT_USAGE)
    };
    let overrides = Overrides {
        duration: Some(args.duration),
        ..Default::default()
    };
    let scenario = match scenarios::load(&args.scenario)
        .map_err(|e| e.to_string())
        .and_then(|s| overrides.apply(s))
    {
        Ok(s) => s,
        Err(e) => return usage(e),
    };
    let cores = match cores_or_default(&args.cores) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let template = setup::RunOptions {
        clock: args.clock,
        wait: args.wait.first().copied().unwrap_or(WaitArg::Hybrid),
        margin_us: args.margin_us,
        rt: args.rt,
        cores,
        live: false,
        restart: false,
        fresh_restart: false,
        // each run draws its own figures; the bench overlays their latency at the end
        plots: true,
        report_only: false,
        transport: bus::transport::Transport::Iceoryx2,
        recording: Default::default(),
        launch: None,
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| sim::run_dir::default_path("bench-transport"));
    if let Err(e) = launch::bench_transport::check(&scenario, &args.wait, &template, &out) {
        return usage(e);
    }
    let result =
        launch::bench_transport::run(&scenario, &args.wait, &template, &out, |name, i, n| {
            eprintln!("quadloop bench transport: run {i}/{n}: {name}")
        });
    match result {
        Ok(runs) => {
            let table = launch::bench_transport::table(&scenario, &template, &runs);
            say!("{table}");
            say!("  {}", out.display());
            let failed: Vec<String> = runs
                .iter()
                .filter(|r| !r.completed())
                .map(|r| r.dir.display().to_string())
                .collect();
            let planned = args.wait.len() * bus::transport::Transport::ALL.len();
            if role::stop_requested() {
                eprintln!(
                    "quadloop: bench transport: interrupted after {} of {planned} runs",
                    runs.len()
                );
                ExitCode::FAILURE
            } else if failed.is_empty() {
                ExitCode::SUCCESS
            } else {
                eprintln!(
                    "quadloop: bench transport: runs that did not complete: {}",
                    failed.join(", ")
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

/// A wall-time budget in seconds: finite, above 0, at most a day.
fn wall_seconds_arg(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s <= 86_400.0 => Ok(s),
        Ok(s) => Err(format!("{s} is out of range (0, 86400] s")),
        Err(e) => Err(e.to_string()),
    }
}

/// `--seed`: a non-negative integer; whether a scenario file can hold it (TOML integers are
/// i64) is checked with the scenario.
fn seed_arg(text: &str) -> Result<u64, String> {
    match text.parse::<i128>() {
        Ok(seed) if seed >= 0 => u64::try_from(seed).map_err(|e| e.to_string()),
        Ok(_) => Err(format!("{text} is out of range [0, {}]", i64::MAX)),
        Err(e) => Err(e.to_string()),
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
            let mut lines = rendered.lines();
            let mut first = lines
                .next()
                .unwrap_or("bad arguments")
                .trim_start_matches("error: ")
                .to_string();
            // "the following required arguments were not provided:" names them below
            if first.ends_with(':') {
                let named: Vec<&str> = lines
                    .take_while(|l| l.starts_with("  "))
                    .map(str::trim)
                    .collect();
                first = format!("{} {}", first, named.join(", "));
            }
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

/// `quadloop abi`: a difference found by --check, or a file that cannot be written, is one
/// line each and exit code 1.
fn abi(args: &AbiArgs) -> ExitCode {
    use abi::bindings::Lang;
    let langs: Vec<Lang> = match (args.python, args.c) {
        (true, _) => vec![Lang::Python],
        (_, true) => vec![Lang::C],
        _ => Lang::ALL.to_vec(),
    };
    if let Some(dir) = &args.check {
        let problems = abi::bindings::check(dir, &langs);
        for p in &problems {
            eprintln!("quadloop: error: {p}");
        }
        if !problems.is_empty() {
            return ExitCode::FAILURE;
        }
        for lang in &langs {
            say!("  {}: up to date", dir.join(lang.path()).display());
        }
        return ExitCode::SUCCESS;
    }
    if let Some(dir) = &args.out {
        return print_files(abi::bindings::write(dir, &langs));
    }
    let text = match (args.python, args.c) {
        (false, false) => abi::bindings::markdown(),
        _ => langs[0].generate(),
    };
    use std::io::Write as _;
    let _ = std::io::stdout().write_all(text.as_bytes());
    ExitCode::SUCCESS
}

/// `quadloop report`: bad input (no such run, an incomplete one) is exit code 2.
fn report(args: &ReportArgs) -> ExitCode {
    let usage = |e: String| {
        eprintln!("quadloop: error: {e}");
        ExitCode::from(EXIT_USAGE)
    };
    let reports: Result<Vec<Report>, String> = args
        .dirs
        .iter()
        .map(|d| figures::run_files::read_report(d))
        .collect();
    let reports = match reports {
        Ok(r) => r,
        Err(e) => return usage(e),
    };
    let out = match (&args.out, args.dirs.as_slice()) {
        (Some(out), _) => out.clone(),
        (None, [one]) => one.clone(),
        (None, _) => sim::run_dir::default_path("compare"),
    };
    if let Err(e) = std::fs::create_dir_all(&out) {
        return usage(format!("--out: {}: {e}", out.display()));
    }
    let written = match args.dirs.as_slice() {
        [one] => figures::render_run(one, &reports[0], &out, true),
        several => figures::compare_runs(several, &out),
    };
    print_files(written)
}

/// Lists the files written, one a line; or the error, exit code 1.
fn print_files(written: Result<Vec<PathBuf>, String>) -> ExitCode {
    match written {
        Ok(files) => {
            for f in files {
                say!("  {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("quadloop: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn sim(args: &SharedArgs) -> ExitCode {
    let (scenario, out) = match prepare(args) {
        Ok(v) => v,
        Err(code) => return code,
    };
    let skipped: Vec<String> = scenario
        .faults
        .iter()
        .filter(|f| !f.in_plant())
        .map(|f| f.describe())
        .collect();
    if !skipped.is_empty() {
        eprintln!(
            "quadloop sim: warning: process and sample faults need `quadloop run`; not applied: {}",
            skipped.join("; ")
        );
    }
    finish(
        sim::simulate_to_dir(&scenario, out, !args.no_plots, args.record),
        |report| {
            vec![format!(
                "{}: {} after {:.3} s simulated in {:.3} s wall ({:.0}x real time)",
                report.scenario,
                report.outcome.name(),
                report.duration_s,
                report.wall_time_s,
                report.duration_s / report.wall_time_s.max(1e-9)
            )]
        },
    )
}
