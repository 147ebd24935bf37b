//! `quadloop run --replay-timing RUN_DIR`: a finished run flown again in lockstep with its
//! recorded timing, and compared with it (docs/replay.md). Everything that decides the
//! flight comes from RUN_DIR; a flag that would change it is refused by the command line.

use crate::cli::RunArgs;
use crate::{cores_or_default, finish, EXIT_USAGE};
use replay::recording::Recording;
use role::ClockArg;
use std::path::Path;
use std::process::ExitCode;

/// Loads the recording in `recording`, refuses what a replay cannot reproduce, flies it in
/// lockstep and prints the summary; exit code 0 only for a replay identical to a completed
/// recording.
pub fn replay_run(args: &RunArgs, recording: &Path) -> ExitCode {
    let usage = |e: String| {
        eprintln!("quadloop: error: {e}");
        ExitCode::from(EXIT_USAGE)
    };
    let rec = match Recording::open(recording, sim::VERSION) {
        Ok(r) => r,
        Err(e) => return usage(format!("--replay-timing: {e}")),
    };
    let scenario = match sim::scenarios::load(&rec.scenario.display().to_string()) {
        Ok(s) => s,
        Err(e) => return usage(format!("--replay-timing: {e}")),
    };
    if let Some(kill) = scenario
        .faults
        .iter()
        .find(|f| matches!(f, scenario::faults::Fault::Kill { .. }))
    {
        return usage(format!(
            "--replay-timing: {}: scenario.toml: [[faults]]: kill of the {}: a replay of a run whose processes were restarted is not supported yet",
            recording.display(),
            kill.process().map_or("process", |p| p.name())
        ));
    }
    let launch = match rec
        .launch_file
        .as_deref()
        .map(setup::launch_file::LaunchFile::load)
    {
        None => None,
        Some(Ok(f)) => Some(f),
        Some(Err(e)) => return usage(format!("--replay-timing: the recording's launch file: {e}")),
    };
    let cores = match cores_or_default(&args.cores) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let out = args
        .shared
        .out
        .clone()
        .unwrap_or_else(|| sim::run_dir::default_path(&format!("{}-replay", scenario.name)));
    if let Err(e) = sim::run_dir::check_available(&out) {
        return usage(e);
    }
    let opts = setup::RunOptions {
        clock: ClockArg::Lockstep,
        wait: args.wait,
        margin_us: args.margin_us,
        rt: args.rt,
        cores,
        live: true,
        restart: false,
        fresh_restart: false,
        plots: !args.shared.no_plots,
        report_only: args.report_only,
        transport: args.transport.transport(),
        // every tick, to compare with whatever the recording kept
        recording: logger::recording::Recording::All,
        launch,
        replay_of: Some(rec.dir.clone()),
    };
    if let Err(e) = opts.check(&scenario) {
        return usage(e);
    }
    finish(launch::run::run(&scenario, &opts, &out), |report| {
        let mut lines = vec![format!(
            "{}: replay of {}: {} after {:.3} s simulated in {:.3} s wall",
            report.scenario,
            rec.dir.display(),
            report.outcome.name(),
            report.duration_s,
            report.wall_time_s
        )];
        if let Some(r) = &report.replay {
            lines.push(match &r.drift {
                None => format!("  identical to its recording ({})", r.compared.join(", ")),
                Some(d) => format!("  {}", d.sentence()),
            });
        }
        lines
    })
}
