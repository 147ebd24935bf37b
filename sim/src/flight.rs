//! `quadloop sim`: the closed loop in one process, writing a run directory.

use crate::closed_loop::{ClosedLoop, Tick, TickObserver};
use logger::faults::FaultTracker;
use logger::recorder::TickRecorder;
use logger::recording::Recording;
use logger::report::{Outcome, Report, TickAccounting, SCHEMA_VERSION};
use logger::timeseries::TimeseriesWriter;
use scenario::faults::Fault;
use scenario::weights::WeightsFile;
use scenario::{Fidelity, GainsMode, PlantModel, Scenario};
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

/// The version written into reports: crate version + git commit.
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "+", env!("QUADLOOP_GIT_COMMIT"));

/// Command-line overrides shared by `sim` and `run` (docs/design.md, shared flags).
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    pub duration: Option<f64>,
    pub gains: Option<GainsMode>,
    pub fidelity: Option<Fidelity>,
    /// `--model`: the plant's equations of motion.
    pub model: Option<PlantModel>,
    pub seed: Option<u64>,
    /// A weights file (`quadloop tune`) whose networks replace the scenario's.
    pub weights: Option<PathBuf>,
}

impl Overrides {
    /// The scenario with the overrides applied, validated again.
    pub fn apply(&self, mut scenario: Scenario) -> Result<Scenario, String> {
        if let Some(path) = &self.weights {
            let origin = path.display().to_string();
            let file = WeightsFile::load(path).map_err(|e| e.to_string())?;
            file.apply(&mut scenario, &origin)
                .map_err(|e| e.to_string())?;
        }
        if let Some(d) = self.duration {
            scenario.duration = d;
        }
        if let Some(g) = self.gains {
            scenario.gains = g;
        }
        if let Some(f) = self.fidelity {
            scenario.fidelity = f;
        }
        if let Some(m) = self.model {
            scenario.plant.model = m;
        }
        if let Some(s) = self.seed {
            scenario.seed = s;
        }
        // the overridable keys are named after their flags
        scenario
            .validate()
            .map_err(|(field, message)| match field.as_str() {
                "duration" | "seed" => format!("command line: --{field}: {message}"),
                _ => format!("command line: {field}: {message}"),
            })?;
        Ok(scenario)
    }
}

/// A [`TickRecorder`] as the loop's observer; the first write error stops the run.
pub struct Recorder<W: std::io::Write> {
    pub ticks: TickRecorder<W>,
    pub io_error: Option<String>,
}

impl<W: std::io::Write> Recorder<W> {
    pub fn new(scenario: &Scenario, timeseries: Option<TimeseriesWriter<W>>) -> Self {
        let mut ticks = TickRecorder::new(scenario, timeseries);
        // one process runs only the plant's faults (sensor, actuator); process and sample
        // faults need `quadloop run` (the CLI warns), so the report lists only what ran
        let applied: Vec<Fault> = scenario
            .faults
            .iter()
            .filter(|f| f.in_plant())
            .cloned()
            .collect();
        ticks.faults = FaultTracker::new(&applied);
        Self {
            ticks,
            io_error: None,
        }
    }
}

impl<W: std::io::Write> TickObserver for Recorder<W> {
    #[inline]
    fn record(&mut self, t: &Tick<'_>) -> bool {
        match self.ticks.record_with_cos_tilt(
            t.k,
            t.sensor,
            t.truth,
            t.reference,
            t.command,
            t.cos_tilt,
        ) {
            Ok(()) => true,
            Err(e) => {
                self.io_error = Some(format!("timeseries.csv: {e}"));
                false
            }
        }
    }
}

/// Runs `scenario` in-process and returns its report, without writing anything.
pub fn evaluate(scenario: &Scenario) -> Report {
    evaluate_with(scenario, &mut ())
}

/// As [`evaluate`], with `also` shown every tick after the report's recorder; `also`
/// returning false stops the run early (an aborted run, as a failed recorder).
pub fn evaluate_with(scenario: &Scenario, also: &mut impl TickObserver) -> Report {
    struct Both<'a, O> {
        recorder: Recorder<std::io::Sink>,
        also: &'a mut O,
    }
    impl<O: TickObserver> TickObserver for Both<'_, O> {
        fn record(&mut self, tick: &Tick<'_>) -> bool {
            let go_on = self.recorder.record(tick);
            self.also.record(tick) && go_on
        }
    }
    let mut both = Both {
        recorder: Recorder::new(scenario, None),
        also,
    };
    let result = ClosedLoop::new(scenario, scenario.gains).run(&mut both);
    build_report(scenario, &both.recorder, &result)
}

fn build_report<W: std::io::Write>(
    scenario: &Scenario,
    recorder: &Recorder<W>,
    result: &crate::closed_loop::LoopResult,
) -> Report {
    // a flight that ran to its end may still have crashed on the way (logger::crash)
    let (outcome, reason) = match (result.outcome, recorder.ticks.crash.first) {
        (Outcome::Completed, Some(crash)) => (crash.outcome(), crash.describe()),
        _ => (result.outcome, result.reason.clone()),
    };
    Report {
        schema_version: SCHEMA_VERSION,
        quadloop_version: VERSION.to_string(),
        scenario: scenario.name.clone(),
        mode: "sim".into(),
        clock: "sim".into(),
        gains: scenario.gains.name().into(),
        fidelity: scenario.fidelity.name().into(),
        model: scenario.plant.model.name().into(),
        duration_s: bus::tick_time(result.ticks),
        ticks: result.ticks,
        wall_time_s: result.wall_time_s,
        outcome,
        outcome_reason: reason,
        vehicle_outcome: Some(outcome),
        host: None,
        commands: None,
        metrics: recorder.ticks.metrics.summary(),
        counters: recorder.ticks.counters,
        settings: None,
        latency: None,
        deadline_misses: None,
        host_stall_ticks: None,
        plan_stall_ticks: None,
        metrics_ticks_left_out: None,
        replay: None,
        miss_causes: None,
        overruns: None,
        lost_samples: None,
        logger_gap_ticks: None,
        recording: None,
        tick_accounting: Some(TickAccounting {
            recorded: recorder.ticks.recorded,
            ..TickAccounting::default()
        }),
        refused_peers: None,
        processes: None,
        faults: recorder.ticks.faults.outcomes(),
    }
}

/// Runs `scenario` and writes its run directory at `out` (with plots unless `plots` is false),
/// its time series as `recording` says; returns the report.
pub fn simulate_to_dir(
    scenario: &Scenario,
    out: PathBuf,
    plots: bool,
    recording: Recording,
) -> Result<(Report, PathBuf), String> {
    simulate_to_dir_until(scenario, out, plots, recording, None)
}

/// Stops the run when `ticks` ticks are recorded, as the observer of a first flight that
/// stopped there did (the loop is deterministic: the same ticks, the same aborted outcome).
struct StopAfter<'a, W: std::io::Write> {
    recorder: &'a mut Recorder<W>,
    ticks: u64,
}

impl<W: std::io::Write> TickObserver for StopAfter<'_, W> {
    #[inline]
    fn record(&mut self, t: &Tick<'_>) -> bool {
        self.recorder.record(t) && t.k + 1 < self.ticks
    }
}

/// As [`simulate_to_dir`]; with `stop_after` Some(n), the run is stopped after its n-th tick
/// (aborted there), so that a flight stopped from outside (a test suite's timeout) is flown
/// again to the same end.
pub fn simulate_to_dir_until(
    scenario: &Scenario,
    out: PathBuf,
    plots: bool,
    recording: Recording,
    stop_after: Option<u64>,
) -> Result<(Report, PathBuf), String> {
    let dir = crate::run_dir::RunDir::create(&out)?;
    let io = |e: std::io::Error| format!("{}: {e}", dir.path().display());
    dir.write_scenario(scenario).map_err(io)?;
    let ts = if recording.has_timeseries() {
        let file = File::create(dir.file("timeseries.csv")).map_err(io)?;
        let writer = TimeseriesWriter::new(BufWriter::with_capacity(1 << 20, file), scenario)
            .map_err(|e| format!("timeseries.csv: {e}"))?;
        Some(writer)
    } else {
        None
    };
    let mut recorder = Recorder::new(scenario, ts);
    recorder.ticks.recording = recording;
    let mut closed_loop = ClosedLoop::new(scenario, scenario.gains);
    let result = match stop_after {
        Some(ticks) => closed_loop.run(&mut StopAfter {
            recorder: &mut recorder,
            ticks,
        }),
        None => closed_loop.run(&mut recorder),
    };
    if let Some(e) = recorder.io_error.take() {
        return Err(e);
    }
    if let Some(ts) = recorder.ticks.timeseries.take() {
        ts.finish().map_err(io)?;
    }
    let mut report = build_report(scenario, &recorder, &result);
    report.recording = Some(recording.to_string());
    dir.complete(&report, plots).map_err(io)?;
    Ok((report, dir.path().to_path_buf()))
}
