//! `quadloop run`: starts the four processes of a run from this one executable, hands them
//! t0 and the namespace, shows a live status line, stops them at the end or on Ctrl-C, and
//! composes `report.json` from the logger's measurements, the processes' own figures and
//! its events.
//!
//! Children die with the launcher (PR_SET_PDEATHSIG); stale shared memory of dead runs is
//! removed at start (invariant I3); every run has its own namespace (I4).
//!
//! [`run`] reads in its steps: the run directory is prepared, `start.rs` starts the
//! processes and hands them t0, `supervise` watches them through the run over the table of
//! processes of `supervisor.rs`, applying the fault plan (`fault_plan.rs`), and stops them,
//! and `report.rs` composes the report.

mod fault_plan;
mod intruders;
mod replay_check;
mod report;
mod start;
mod supervisor;
mod verdict;

use bus::clock::monotonic_ns;
use bus::names::ServiceNames;
use bus::topics::{CheckpointSample, StatusSample};
use fault_plan::FaultPlan;
use logger::report::Report;
use role::{stop_requested, ClockArg};
use scenario::Scenario;
use setup::RunOptions;
use sim::run_dir::RunDir;
use start::{LiveStatus, Started};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;
use supervisor::Supervisor;

/// The run's event log, `events.log`: one line an event, seconds since the launch.
/// Written line by line as things happen, so a supervisor (or a test) can follow a run.
struct Events {
    start_ns: u64,
    file: std::fs::File,
}

impl Events {
    fn add(&mut self, what: impl AsRef<str>) {
        let t = (monotonic_ns() - self.start_ns) as f64 * 1e-9;
        let _ = writeln!(self.file, "{t:10.6} {}", what.as_ref());
        let _ = self.file.flush();
    }
}

/// How the run ended, as the supervision saw it; the report's outcome comes from it.
#[derive(Default)]
struct Ending {
    /// Why the run failed: the first reason, from its start or its supervision.
    failure: Option<String>,
    /// The plant said, or its exit code did, that the closed loop diverged.
    diverged: bool,
    /// How the plant died, if it died unplanned.
    plant_lost: Option<String>,
    /// SIGINT or SIGTERM stopped the run.
    aborted_by_user: bool,
    /// `--restart` gave up on a process that kept ending, and why.
    restarts_exhausted: Option<String>,
}

/// What the launcher follows of a run besides its processes: the loop's t0 and time limit,
/// its live status and the controller's newest checkpoint.
struct Watch {
    /// [ns] CLOCK_MONOTONIC of tick 0.
    t0: u64,
    realtime: bool,
    /// [ns] CLOCK_MONOTONIC when the supervision began.
    loop_start: u64,
    /// [ns] How long the supervision waits for the run to end before it stops it.
    limit_ns: u64,
    /// The launcher's own ports: the live status, the checkpoints, the services held.
    live_status: LiveStatus,
    /// The newest status sample.
    live: StatusSample,
    /// The controller's newest state, held here because the launcher survives it (I3).
    latest_checkpoint: Option<Box<CheckpointSample>>,
    /// Whether the live status line is shown (`--live`, on a terminal).
    tty: bool,
    /// [ns] When the live status line was last shown.
    last_live: u64,
    /// Processes not of the run found on its iceoryx2 services.
    intruders: intruders::Intruders,
    /// What the short preflight measured before a real-time run.
    preflight: Option<host::preflight::PreflightSummary>,
    /// A process besides the logger subscribed to `state` (an external controller that
    /// reads the true state): sensor faults may not reach it.
    state_read: bool,
}

impl Watch {
    /// The watch of a run of `scenario` begun at t0 (its time limit from now).
    fn new(
        scenario: &Scenario,
        opts: &RunOptions,
        t0: u64,
        live_status: LiveStatus,
        preflight: Option<host::preflight::PreflightSummary>,
    ) -> Self {
        let loop_start = monotonic_ns();
        let realtime = opts.clock == ClockArg::Realtime;
        let limit_ns = if realtime {
            (scenario.duration * 1e9) as u64 + 60_000_000_000
        } else {
            (scenario.duration * 20e9) as u64 + 300_000_000_000
        };
        Watch {
            t0,
            realtime,
            loop_start,
            limit_ns,
            live_status,
            live: StatusSample::default(),
            latest_checkpoint: None,
            tty: opts.live && unsafe { libc::isatty(2) } == 1,
            last_live: 0,
            intruders: intruders::Intruders::default(),
            preflight,
            state_read: false,
        }
    }

    /// Looks for processes not of the run on its services, every 100 ms (iceoryx2), and
    /// whether a process besides the logger reads `state`.
    fn audit(&mut self, now: u64, events: &mut Events) {
        if let Ok((_, _, _, Some(held))) = &self.live_status {
            self.intruders.audit_due(held, now, events);
            self.state_read |= held
                .ports("state")
                .is_some_and(|(_, subscribers)| subscribers >= 2);
        }
    }

    /// Takes in the status and checkpoint samples published since the last round.
    fn read_live(&mut self) {
        if let Ok((_, sub, checkpoints, _)) = &self.live_status {
            while let Ok(Some(s)) = sub.try_recv() {
                self.live = s;
            }
            while let Ok(Some(c)) = checkpoints.try_recv() {
                match self.latest_checkpoint.as_mut() {
                    Some(held) => **held = c,
                    None => self.latest_checkpoint = Some(Box::new(c)),
                }
            }
        }
    }

    /// The tick the loop is at, at `now` [ns], for the plan's process faults: the clock's
    /// in real time, the loop's progress in lockstep: the controller's newest checkpoint,
    /// as the plant may run up to half the logger's buffer (2 s) ahead of what the logger
    /// has recorded, beyond the report's 1 s window for a fault's reactions.
    fn tick_now(&self, now: u64) -> u64 {
        if self.realtime {
            now.saturating_sub(self.t0) / bus::clock::DT_NS
        } else {
            let answered = self.latest_checkpoint.as_ref().map_or(0, |c| c.seq + 1);
            self.live.ticks_recorded.max(answered)
        }
    }

    /// Shows the live status line, every 200 ms, when it is shown at all.
    fn show(&mut self, now: u64) {
        if self.tty && now - self.last_live > 200_000_000 {
            let live = &self.live;
            eprint!(
                "\r  t {:8.3} s | sense-to-actuate p99 {:7.1} µs | misses {} | lost {} | |e| {:.3} m   ",
                bus::tick_time(live.ticks_recorded),
                live.sense_to_actuate_p99_ns as f64 / 1000.0,
                live.deadline_misses,
                live.lost_samples,
                live.position_error
            );
            self.last_live = now;
        }
    }
}

/// Supervises the run until every process has ended. Each round (2 ms) takes in the
/// processes' lines and the live status, applies the fault plan and the restarts due
/// (until the run fails or stops), reaps what ended, and stops the run once it is over.
fn supervise(
    sup: &mut Supervisor,
    watch: &mut Watch,
    plan: &mut FaultPlan,
    events: &mut Events,
    ending: &mut Ending,
) {
    loop {
        sup.read_lines(watch.t0, watch.latest_checkpoint.as_deref(), events, ending);
        watch.read_live();
        let now = monotonic_ns();
        // a lockstep plant waiting at a process fault's tick is there: that tick has come
        let tick_now = watch.tick_now(now).max(sup.paused_at.unwrap_or(0));
        if sup.stopping_since.is_none() && ending.failure.is_none() {
            plan.apply(now, tick_now, &mut sup.processes, events);
            sup.restart_due(now, events, &mut ending.failure);
        }
        sup.release_pause();
        watch.show(now);
        watch.audit(now, events);
        sup.reap(now, events, ending);
        if sup.stopping_since.is_none() && stop_due(sup, watch, now, events, ending) {
            // a stalled process cannot stop
            plan.release_stalled(&sup.processes);
            sup.begin_stop(now);
        }
        if sup.stop_step(now) {
            break;
        }
        // 2 ms: a dead process is noticed within a few ticks
        std::thread::sleep(Duration::from_millis(2));
    }
    if watch.tty {
        eprintln!();
    }
}

/// Whether the run is over at `now` [ns]: the logger is done, the run failed, the loop
/// diverged, the plant was lost, a stop was requested, or the time limit passed; a
/// requested stop and the time limit go into `ending` (and `events.log`).
fn stop_due(
    sup: &Supervisor,
    watch: &Watch,
    now: u64,
    events: &mut Events,
    ending: &mut Ending,
) -> bool {
    let logger_done = sup.logger_done();
    let too_long = |now: u64| now - watch.loop_start > watch.limit_ns;
    if !(logger_done
        || ending.failure.is_some()
        || ending.restarts_exhausted.is_some()
        || ending.diverged
        || ending.plant_lost.is_some()
        || stop_requested()
        || too_long(now))
    {
        return false;
    }
    if stop_requested() {
        ending.aborted_by_user = true;
        events.add("stop requested (SIGINT/SIGTERM): stopping every process");
    } else if too_long(now) && ending.failure.is_none() && !logger_done {
        ending.failure = Some(format!(
            "the run did not finish within {:.0} s",
            watch.limit_ns as f64 * 1e-9
        ));
    }
    true
}

/// An I/O error in the run directory `dir`, as one line naming it.
fn io_error(dir: &RunDir) -> impl Fn(std::io::Error) -> String + '_ {
    |e| format!("{}: {e}", dir.path().display())
}

/// Prepares a run of `scenario` into `out`: its directory with `scenario.toml` and
/// `events.log` (the first line written), its namespace, and the stale nodes of dead
/// processes removed (I3).
fn prepare(
    scenario: &Scenario,
    opts: &RunOptions,
    out: &Path,
) -> Result<(RunDir, ServiceNames, Events), String> {
    let dir = RunDir::create(out)?;
    dir.write_scenario(scenario).map_err(io_error(&dir))?;
    let names = ServiceNames::new(&format!(
        "{}-{}-{}",
        scenario.name,
        std::process::id(),
        monotonic_ns() % 1_000_000_000
    ))?;
    let mut events = Events {
        start_ns: monotonic_ns(),
        file: std::fs::File::create(dir.file("events.log")).map_err(io_error(&dir))?,
    };
    let cleaned = bus::ports::remove_dead_nodes();
    events.add(format!(
        "start: namespace {}, transport {}, removed {cleaned} stale node(s) of dead processes",
        names.run(),
        opts.transport
    ));
    if bus::ports::same_user_peers() {
        events.add(format!(
            "security: {}=same-user: every process of this user is of the run",
            bus::ports::PEERS_VAR
        ));
    }
    Ok((dir, names, events))
}

/// The short preflight of a real-time run ([`host::preflight::SHORT`], 0.3 s) under the
/// policy asked for: into `events.log`, and one warning line when the host looks unfit.
fn preflight(opts: &RunOptions, events: &mut Events) -> host::preflight::PreflightSummary {
    let policy = match opts.rt {
        role::RtArg::Fifo => bus::rt::RtPolicy::Fifo,
        role::RtArg::Other => bus::rt::RtPolicy::Other,
    };
    let summary = host::preflight::check(policy, host::preflight::SHORT);
    let verdict = if summary.fit { "fit" } else { "unfit" };
    events.add(format!("preflight: {verdict}: {}", summary.reason));
    if !summary.fit {
        eprintln!(
            "quadloop: warning: this host looks unfit for real time ({}); see `quadloop host check`",
            summary.reason
        );
    }
    summary
}

/// Runs `scenario` (already resolved) as four processes into `out`; refuses what
/// [`RunOptions::check`] refuses.
pub fn run(
    scenario: &Scenario,
    opts: &RunOptions,
    out: &Path,
) -> Result<(Report, PathBuf), String> {
    opts.check(scenario)?;
    let (dir, names, mut events) = prepare(scenario, opts, out)?;
    let preflight = (opts.clock == ClockArg::Realtime).then(|| preflight(opts, &mut events));
    let Started {
        mut supervisor,
        live_status,
        t0,
        failure,
    } = start::start(opts, &dir, &names, &mut events)?;
    let mut plan = FaultPlan::new(scenario);
    if opts.replay_of.is_some() {
        // the recording's timing holds what the process faults did: none is hit again
        plan = FaultPlan::none();
    }
    let mut watch = Watch::new(scenario, opts, t0, live_status, preflight);
    let mut ending = Ending {
        failure,
        ..Ending::default()
    };
    supervise(
        &mut supervisor,
        &mut watch,
        &mut plan,
        &mut events,
        &mut ending,
    );
    supervisor.read_last_stats();
    report::compose(
        scenario,
        opts,
        &dir,
        &supervisor,
        watch,
        ending,
        &mut events,
    )
}
