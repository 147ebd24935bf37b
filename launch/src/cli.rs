//! The `quadloop` command line as clap reads it: every subcommand, flag and value, with the
//! help text users see (docs/cli.md), and the checks of single values.

use clap::{Args, Parser, Subcommand, ValueEnum};
use logger::process::LoggerArgs;
use logger::recording::Recording;
use role::{ClockArg, RoleArgs, RtArg, TransportArg, WaitArg};
use scenario::{Fidelity, GainsMode, PlantModel};
use sim::{scenarios, Overrides};
use std::path::PathBuf;

/// Adaptive robust quadrotor control (B-spline networks, PSO) as a real-time loop.
#[derive(Parser)]
#[command(
    name = "quadloop",
    version = sim::VERSION,
    about = "Adaptive robust quadrotor control (B-spline networks, PSO) as a real-time multi-process loop",
    long_about = None
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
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
    /// Judge this host before a run: `quadloop host check` measures the 1 kHz timer, steal,
    /// SCHED_FIFO permission, the cores and the CPU's effective clock in a few seconds, and
    /// says whether quadloop can run here in real time (exit code 0: fit, 1: not, 2: bad
    /// input).
    Host(HostArgs),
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
pub struct RunArgs {
    #[command(flatten)]
    pub shared: SharedArgs,
    /// realtime: absolute deadlines t0 + k·dt; lockstep: the plant waits for each command,
    /// as fast as the machine allows.
    #[arg(long, value_enum, default_value = "realtime")]
    pub clock: ClockArg,
    /// How a process waits for a sample.
    #[arg(long, value_enum, default_value = "hybrid")]
    pub wait: WaitArg,
    /// The hybrid wait's margin before a sample is due [µs], 1 to 900: a waiting process
    /// wakes this early and polls [default: 130 under SCHED_FIFO, 100 under SCHED_OTHER, as
    /// obtained].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=900))]
    pub margin_us: Option<u64>,
    /// Scheduling policy: SCHED_OTHER, or SCHED_FIFO when permitted (falls back with a warning).
    #[arg(long, value_enum, default_value = "other")]
    pub rt: RtArg,
    /// Cores, comma-separated: four for plant, controller, reference, logger; or a shorter
    /// list whose second entry is the controller's alone and first everyone else's
    /// [default: 0,1 on a machine with two or more cores].
    #[arg(long, value_delimiter = ',')]
    pub cores: Option<Vec<usize>>,
    /// Restart the controller, the reference or the logger at once when it dies unplanned
    /// (the fault plan's `restart_after` applies to planned kills either way).
    #[arg(long)]
    pub restart: bool,
    /// A restarted controller starts from zero instead of its last checkpoint (to compare).
    #[arg(long)]
    pub fresh_restart: bool,
    /// What carries the samples: iceoryx2 shared memory, or Unix domain sockets (to compare;
    /// no fault plans, no restarts).
    #[arg(long, value_enum, default_value = "iceoryx2")]
    pub transport: TransportArg,
    /// A launch file: which process plays each role (an external controller, a device
    /// under test) and their settings (docs/controller-interface.md).
    #[arg(long, value_name = "FILE.toml")]
    pub launch: Option<PathBuf>,
    /// Write nothing after report.json: no report.html, figures or timeseries.mcap (for
    /// `quadloop test`, which draws them for the cases it keeps).
    #[arg(long, hide = true)]
    pub report_only: bool,
    /// Re-fly the finished run in RUN_DIR in lockstep with its recorded timing (the
    /// commands held, the overruns, the samples the controller skipped), its scenario,
    /// seed, gains, fidelity, model and launch file taken from RUN_DIR, and compare it with
    /// the recording: exit code 1 and `replay_drifted` at the first difference
    /// (docs/replay.md).
    #[arg(
        long,
        value_name = "RUN_DIR",
        conflicts_with_all = [
            "scenario", "duration", "gains", "fidelity", "model", "seed", "weights",
            "launch", "clock", "restart", "fresh_restart", "record",
        ]
    )]
    pub replay_timing: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct HostArgs {
    #[command(subcommand)]
    pub host: HostCommand,
}

#[derive(Subcommand, Debug)]
pub enum HostCommand {
    /// Measure this host for a few seconds and say whether it can run quadloop in real time,
    /// and if not, why (docs/running.md, "Is this host fit?").
    Check(HostCheckArgs),
}

/// Flags of `quadloop host check`.
#[derive(Args, Debug)]
pub struct HostCheckArgs {
    /// The scheduling policy to measure the timer under: the one the run would ask for.
    #[arg(long, value_enum, default_value = "other")]
    pub rt: RtArg,
    /// Print the figures as one JSON object (report.json's `host.preflight`) instead of words.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct DutArgs {
    #[command(subcommand)]
    pub dut: DutCommand,
}

#[derive(Subcommand, Debug)]
pub enum DutCommand {
    /// Fly the external controller of a launch file through a short lockstep run: name the
    /// ports it never opened and what the bench offers there, translate iceoryx2's errors,
    /// relay its last output, and count answers that are missing, late, of the wrong seq or
    /// rejected (docs/controller-interface.md).
    Check(DutCheckArgs),
}

/// Flags of `quadloop dut check`.
#[derive(Args, Debug)]
pub struct DutCheckArgs {
    /// The launch file whose `[controller]` is checked.
    #[arg(long, value_name = "FILE.toml")]
    pub launch: PathBuf,
    /// A built-in scenario name (see `quadloop scenarios`) or a path to a TOML file.
    #[arg(default_value = "exp1")]
    pub scenario: String,
    /// Simulated seconds of the run.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Keep the run directory here [default: a temporary one, removed].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Wall seconds before a run that does not finish is stopped, in (0, 86400]
    /// [default: ready_timeout + 5 + 10 per simulated second].
    #[arg(long, value_parser = wall_seconds_arg)]
    pub timeout: Option<f64>,
    /// The plant's equations of motion [default: the scenario's].
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// The actuator fidelity [default: the scenario's].
    #[arg(long, value_enum)]
    pub fidelity: Option<FidelityArg>,
}

/// Flags of `quadloop test`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct TestArgs {
    #[command(subcommand)]
    pub merge: Option<TestCommand>,
    /// The suite file.
    #[arg(value_name = "SUITE.toml", required = true)]
    pub suite: Option<PathBuf>,
    /// The campaign directory [default: runs/test-<suite name>-<UTC stamp>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Cases at once (sim and lockstep; realtime cases run one at a time) [default: the
    /// suite's `jobs`, else the number of cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Only the cases whose id contains TEXT, or that have tag T (`tag:T`); repeat for
    /// several (a case matching any runs).
    #[arg(long, value_name = "TEXT|tag:T")]
    pub filter: Vec<String>,
    /// Run the I-th of N disjoint parts of the selection (I from 1): the ids sorted and dealt
    /// round-robin.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Print the selected case ids, one a line, and run nothing.
    #[arg(long)]
    pub list: bool,
    /// Which cases keep their time series and figures; every case keeps its report.
    #[arg(long, value_enum, default_value = "failed")]
    pub keep: suite::runner::Keep,
    /// How many times a case that was inconclusive (its host could not keep time) is flown
    /// again before it stays inconclusive.
    #[arg(long, value_name = "N", default_value_t = suite::runner::DEFAULT_RETRIES)]
    pub retries: usize,
}

#[derive(Subcommand, Debug)]
pub enum TestCommand {
    /// Merge the results of shards (each a `quadloop test --shard I/N` directory) into one
    /// junit.xml, summary and results.json.
    Merge(TestMergeArgs),
}

/// Flags of `quadloop test merge`.
#[derive(Args, Debug)]
pub struct TestMergeArgs {
    /// The shards' campaign directories.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where to write the merged files.
    #[arg(long, required = true)]
    pub out: PathBuf,
    /// Merge even when shards of the split are missing (`1/3` and `3/3` without `2/3`): the
    /// merged report then says which. Without it such a merge fails (exit code 1).
    #[arg(long)]
    pub partial: bool,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub bench: BenchCommand,
}

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// The four-process loop over iceoryx2 and over Unix domain sockets, once per wait
    /// strategy each (same scenario, clocks and scheduling), and their latency table side by
    /// side in <out>/transport.md.
    Transport(BenchTransportArgs),
}

/// Flags of `quadloop bench transport`.
#[derive(Args, Debug)]
pub struct BenchTransportArgs {
    /// A built-in scenario name (see `quadloop scenarios`) or a path to a TOML file.
    #[arg(default_value = "exp1")]
    pub scenario: String,
    /// Simulated seconds of each run.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// The wait strategies, comma-separated: each runs over both transports.
    #[arg(long, visible_alias = "waits", value_enum, value_delimiter = ',',
          default_values = ["event", "spin", "hybrid"])]
    pub wait: Vec<WaitArg>,
    /// The hybrid wait's margin before a sample is due [µs], 1 to 900: a waiting process
    /// wakes this early and polls [default: 130 under SCHED_FIFO, 100 under SCHED_OTHER, as
    /// obtained].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=900))]
    pub margin_us: Option<u64>,
    /// Scheduling policy: SCHED_OTHER, or SCHED_FIFO when permitted (falls back with a warning).
    #[arg(long, value_enum, default_value = "other")]
    pub rt: RtArg,
    /// realtime: absolute deadlines t0 + k·dt; lockstep: as fast as the machine allows.
    #[arg(long, value_enum, default_value = "realtime")]
    pub clock: ClockArg,
    /// Cores, as `quadloop run --cores` [default: 0,1 on a machine with two or more cores].
    #[arg(long, value_delimiter = ',')]
    pub cores: Option<Vec<usize>>,
    /// The bench directory: a run directory per (wait, transport) and transport.md
    /// [default: runs/bench-transport-<UTC stamp>].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Flags shared by `sim` and `run`.
#[derive(Args, Debug)]
pub struct SharedArgs {
    /// A built-in scenario name (see `quadloop scenarios`) or a path to a TOML file.
    #[arg(default_value = scenarios::DEFAULT)]
    pub scenario: String,
    /// Run directory to write [default: runs/<scenario>-<UTC stamp>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulated seconds, overriding the scenario's duration.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Where the gains come from.
    #[arg(long, value_enum)]
    pub gains: Option<GainsArg>,
    /// How u and τ reach the rigid body.
    #[arg(long, value_enum)]
    pub fidelity: Option<FidelityArg>,
    /// The plant's equations of motion, overriding `plant.model` (docs/frames.md).
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Seed for everything random in the run, in [0, 2^63 − 1].
    #[arg(long, value_parser = seed_arg, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// A weights file from `quadloop tune`: its networks replace the scenario's.
    #[arg(long, value_name = "FILE")]
    pub weights: Option<PathBuf>,
    /// Do not draw plots.
    #[arg(long)]
    pub no_plots: bool,
    /// What goes into timeseries.csv: every tick, every Nth (from tick 0), or none (then
    /// only the report, the latency figures, the misses and the events). The metrics see
    /// every tick either way.
    #[arg(long, default_value = "all", value_name = "all|every=N|none")]
    pub record: Recording,
    /// Start even if the run is expected to need more disk than is free.
    #[arg(long)]
    pub no_space_check: bool,
}

/// Flags of `quadloop abi`.
#[derive(Args, Debug)]
pub struct AbiArgs {
    /// The Python module only (python/quadloop_bus.py: ctypes, standard library only).
    #[arg(long, conflicts_with = "c")]
    pub python: bool,
    /// The C and C++ header only (c/quadloop_bus.h).
    #[arg(long = "c")]
    pub c: bool,
    /// Compare the bindings under DIR with the Rust sample types; exit code 1 on any
    /// difference.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub check: Option<PathBuf>,
    /// Write the bindings under DIR (as bindings/ in the repository).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Flags of `quadloop report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Run directories (each with its report.json).
    #[arg(required = true, value_name = "RUN_DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where to write [default: the run directory itself for one run;
    /// runs/compare-<UTC stamp> for several].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Flags of `quadloop tune`.
#[derive(Args, Debug)]
pub struct TuneArgs {
    /// A built-in scenario name (see `quadloop scenarios`) or a path to a TOML file.
    #[arg(default_value = "exp3")]
    pub scenario: String,
    /// Particles in the swarm.
    #[arg(long, default_value_t = 50)]
    pub particles: usize,
    /// Iterations after the initial swarm.
    #[arg(long, default_value_t = 100)]
    pub iterations: usize,
    /// The search box of every weight, LO,HI.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true,
          default_values_t = [-5.0, 5.0], value_name = "LO,HI")]
    pub bounds: Vec<f64>,
    /// Seed of the swarm (the scenario's own seed still drives its disturbances).
    #[arg(long, default_value_t = 1, value_parser = seed_arg, allow_negative_numbers = true)]
    pub seed: u64,
    /// The weights of eq. (41), f_o = ε (M_p + ITAE) + κ ISCI, over the scenario's
    /// [objective]: epsilon=E,kappa=K (either or both).
    #[arg(long, value_name = "epsilon=E,kappa=K")]
    pub objective: Option<String>,
    /// The axes whose networks are searched, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "z")]
    pub axes: Vec<AxisArg>,
    /// Gains during each evaluation: frozen (Algorithm 1, no online learning) or adaptive.
    #[arg(long, value_enum, default_value = "frozen")]
    pub gains: GainsArg,
    /// Simulated seconds of each evaluation, overriding the scenario's duration.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// How u and τ reach the rigid body.
    #[arg(long, value_enum)]
    pub fidelity: Option<FidelityArg>,
    /// Start from this weights file's networks instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    pub weights: Option<PathBuf>,
    /// The weights file to write [default: runs/<scenario>-weights-<UTC stamp>.toml].
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum AxisArg {
    X,
    Y,
    Z,
    Phi,
    Theta,
    Psi,
}

#[derive(Args, Debug)]
pub struct SimArgs {
    #[command(flatten)]
    pub shared: SharedArgs,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum GainsArg {
    Fixed,
    Frozen,
    Adaptive,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum FidelityArg {
    Ideal,
    Rotors,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ModelArg {
    /// Eqs. (4)–(5) as the paper prints them: the thrust ignores yaw.
    Paper,
    /// One rigid body: the thrust turns with yaw.
    RigidBody,
}

impl SharedArgs {
    pub fn overrides(&self) -> Overrides {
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

/// A wall-time budget in seconds: finite, above 0, at most a day.
pub fn wall_seconds_arg(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s <= 86_400.0 => Ok(s),
        Ok(s) => Err(format!("{s} is out of range (0, 86400] s")),
        Err(e) => Err(e.to_string()),
    }
}

/// `--seed`: a non-negative integer; whether a scenario file can hold it (TOML integers are
/// i64) is checked with the scenario.
pub fn seed_arg(text: &str) -> Result<u64, String> {
    match text.parse::<i128>() {
        Ok(seed) if seed >= 0 => u64::try_from(seed).map_err(|e| e.to_string()),
        Ok(_) => Err(format!("{text} is out of range [0, {}]", i64::MAX)),
        Err(e) => Err(e.to_string()),
    }
}
