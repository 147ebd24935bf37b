//! `quadloop`: the command line. Parses arguments and calls the `launch` library.

use clap::Parser;
use logger::report::{Outcome, Report};
use role::{RoleArgs, WaitArg};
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

mod cli;
mod host_cli;
mod replay_cli;
mod test_cli;
mod tune_cli;

use cli::*;
use replay_cli::replay_run;

/// `quadloop dut check`: the verdict on stdout (passed) or stderr (failed, exit code 2).
fn dut_check(args: &DutCheckArgs) -> ExitCode {
    let (model, fidelity) = (args.model.map(value_name), args.fidelity.map(value_name));
    let opts = launch::dut_check::CheckOptions {
        launch: &args.launch,
        scenario: &args.scenario,
        duration: args.duration,
        out: args.out.as_deref(),
        timeout: args.timeout,
        model: model.as_deref(),
        fidelity: fidelity.as_deref(),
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

/// A clap value's name as the command line spells it (`rigid-body`).
fn value_name(v: impl clap::ValueEnum) -> String {
    v.to_possible_value()
        .map(|p| p.get_name().to_string())
        .unwrap_or_default()
}

/// Bad input: exit code 2, one line.
const EXIT_USAGE: u8 = 2;

/// `run`: the host could not keep the loop's time and the run did not complete: no verdict
/// (docs/cli.md, "Exit codes").
const EXIT_HOST_UNFIT: u8 = 3;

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
        Command::Host(args) => match &args.host {
            HostCommand::Check(args) => host_cli::check(args),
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

/// Prints a finished run's summary; exit code 0 only for a completed run, 3 for one whose
/// host could not keep its time (`host_unfit`), else 1.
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
                return ExitCode::SUCCESS;
            }
            eprintln!(
                "quadloop: {}: {}",
                report.outcome.name(),
                report.outcome_reason
            );
            if report.outcome == Outcome::HostUnfit {
                ExitCode::from(EXIT_HOST_UNFIT)
            } else {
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
    if let Some(recording) = &args.replay_timing {
        return replay_run(args, recording);
    }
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
        replay_of: None,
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
/// exit code 0 only if every run completed, 3 if the only runs that did not were
/// `host_unfit`.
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
        replay_of: None,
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
                // only the host's: no verdict (docs/cli.md, "Exit codes")
                let unfit_only = runs.iter().all(|r| r.completed() || r.host_unfit());
                if unfit_only {
                    ExitCode::from(EXIT_HOST_UNFIT)
                } else {
                    ExitCode::FAILURE
                }
            }
        }
        Err(e) => {
            eprintln!("quadloop: error: {e}");
            ExitCode::FAILURE
        }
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
