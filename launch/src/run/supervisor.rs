//! The supervisor of a run's processes, a table in [`ROLES`] order: it starts them
//! ([`Spawner`]), watches them (reaps them, notices their ends, restarts them) and stops
//! them (SIGTERM, the logger last, then SIGKILL).

use super::{Ending, Events};
use bus::clock::monotonic_ns;
use bus::names::ServiceNames;
use bus::topics::CheckpointSample;
use role::{clock_name, wait_name, EXIT_DIVERGED};
use role::{RoleStats, RtArg};
use setup::launch_file::External;
use setup::{RunOptions, ROLES};
use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

/// A started role.
pub(super) struct Process {
    pub(super) role: &'static str,
    pub(super) child: Child,
    pub(super) stdin: Option<ChildStdin>,
    pub(super) exit: Option<std::process::ExitStatus>,
    pub(super) stats: Option<RoleStats>,
    /// A restarted process waits for t0 after its `ready`.
    pub(super) awaiting_t0: bool,
    /// [ns] When the fault plan killed it, if it did.
    pub(super) killed_at_ns: Option<u64>,
    /// [ns] When to start it again, if it is to be.
    pub(super) restart_at_ns: Option<u64>,
    /// Times it was started again.
    pub(super) restarts: u32,
    /// [ns] When each restart after an unplanned end (`--restart`, `restart =
    /// "on-failure"`) was scheduled, the newest last: what the back-off and the limit count.
    pub(super) failure_restarts: Vec<u64>,
    /// Not a built-in role: no `ready`, `t0` or `stats` lines (docs/controller-interface.md).
    pub(super) external: bool,
    /// An external process's (core or -1, policy) as the kernel gave them just after its
    /// start ([`bus::rt::placement_of`]): what `settings` reports, since it sends no stats.
    pub(super) placement: Option<(i64, &'static str)>,
    /// (CPU time [s], CLOCK_MONOTONIC [ns]) when its share of the loop began: t0, or its
    /// restart; for the CPU figure of an external process, which sends no stats.
    pub(super) cpu_mark: Option<(f64, u64)>,
}

/// [s] (CPU, wall) of a process in the loop: an external one's lives summed
/// ([`Process::cpu_mark`] to its reaping), or a built-in's stats.
#[derive(Default, Clone, Copy)]
pub(super) struct CpuUse {
    pub(super) cpu_s: f64,
    pub(super) wall_s: f64,
}

impl CpuUse {
    pub(super) fn percent(self) -> f64 {
        if self.wall_s > 0.0 {
            100.0 * self.cpu_s / self.wall_s
        } else {
            0.0
        }
    }
}

/// Reaps `child` if it has ended (`try_wait`, by wait4 so as to learn its CPU time [s]).
pub(super) fn try_reap(child: &Child) -> Option<(std::process::ExitStatus, f64)> {
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: wait4 fills the status and the rusage it is given; the pid is our child's.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let reaped = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
    (reaped == pid).then(|| {
        (
            std::process::ExitStatus::from_raw(status),
            bus::rt::rusage_cpu_s(&usage),
        )
    })
}

/// Everything a role's command line needs.
pub(super) struct Spawner<'a> {
    pub(super) exe: PathBuf,
    pub(super) scenario_path: PathBuf,
    pub(super) names: &'a ServiceNames,
    pub(super) opts: &'a RunOptions,
    pub(super) run_dir: PathBuf,
    pub(super) lines: mpsc::Sender<(usize, String)>,
    /// [ns] CLOCK_MONOTONIC of tick 0, where it is fixed before the processes start (a run
    /// with an external process, which learns it from its environment).
    pub(super) t0_ns: Option<u64>,
}

/// `QUADLOOP_PEERS` for a process of the run: the launcher's own (`same-user`), else `run`,
/// so that no process inherits a wider setting than the launcher's.
fn peers_mode() -> &'static str {
    if bus::ports::same_user_peers() {
        "same-user"
    } else {
        "run"
    }
}

impl Spawner<'_> {
    /// Starts role `i` of [`ROLES`], built in or external; `restarted` when it joins a run
    /// under way.
    pub(super) fn spawn(&self, i: usize, restarted: bool) -> Result<Process, String> {
        match self.opts.external_controller() {
            Some(external) if i == 1 => self.spawn_external(i, external),
            _ => self.spawn_built_in(i, restarted),
        }
    }

    /// Starts an external process for role i (docs/controller-interface.md, "Environment"):
    /// its argv as given, found on PATH, with the run in `QUADLOOP_*` variables, its output
    /// appended to `<run dir>/<role>.log`, pinned and scheduled as the launch file says.
    fn spawn_external(&self, i: usize, external: &External) -> Result<Process, String> {
        let role = ROLES[i];
        let log_path = self.run_dir.join(format!("{role}.log"));
        let log = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&log_path)
            .map_err(|e| format!("{}: {e}", log_path.display()))?;
        let err_log = log
            .try_clone()
            .map_err(|e| format!("{}: {e}", log_path.display()))?;
        let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        let mut cmd = Command::new(&external.argv[0]);
        cmd.args(&external.argv[1..])
            .current_dir(&external.cwd)
            .env("QUADLOOP_RUN", self.names.run())
            .env("QUADLOOP_ROLE", role)
            .env("QUADLOOP_CLOCK", clock_name(self.opts.clock))
            .env("QUADLOOP_T0_NS", self.t0_ns.unwrap_or(0).to_string())
            .env("QUADLOOP_DT_NS", bus::clock::DT_NS.to_string())
            .env("QUADLOOP_SCENARIO", absolute(&self.scenario_path))
            .env("QUADLOOP_RUN_DIR", absolute(&self.run_dir))
            .env("QUADLOOP_COMMAND_FAULTS_ON_RECEIPT", "true")
            .env("QUADLOOP_WAIT", wait_name(self.opts.wait))
            .env(bus::ports::PEERS_VAR, peers_mode())
            .envs(&external.env)
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(err_log);
        let launcher = std::process::id();
        let core = self.opts.pinned_core(i);
        let fifo = self.opts.rt_of(i) == RtArg::Fifo;
        // SAFETY: prctl, getppid, sched_setaffinity and sched_setscheduler are
        // async-signal-safe, as pre_exec requires.
        unsafe {
            cmd.pre_exec(move || {
                bus::rt::die_with_parent(launcher)?;
                bus::rt::pin_and_schedule_raw(core, fifo.then_some(bus::rt::FIFO_PRIORITY - 5));
                Ok(())
            });
        }
        let child = cmd.spawn().map_err(|e| {
            format!(
                "{}: controller.command: cannot start {:?}: {e}",
                self.opts
                    .launch
                    .as_ref()
                    .map_or(String::new(), |l| l.path.display().to_string()),
                external.argv[0]
            )
        })?;
        let placement = bus::rt::placement_of(child.id());
        Ok(Process {
            role,
            child,
            stdin: None,
            exit: None,
            stats: None,
            awaiting_t0: false,
            killed_at_ns: None,
            restart_at_ns: None,
            restarts: 0,
            failure_restarts: Vec::new(),
            external: true,
            placement: Some(placement),
            cpu_mark: None,
        })
    }

    /// Starts built-in role i, a hidden subcommand of this executable.
    fn spawn_built_in(&self, i: usize, restarted: bool) -> Result<Process, String> {
        let role = ROLES[i];
        let mut cmd = self.built_in_command(i, restarted);
        cmd.stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        let launcher = std::process::id();
        // SAFETY: prctl and getppid are async-signal-safe, as pre_exec requires.
        unsafe {
            cmd.pre_exec(move || bus::rt::die_with_parent(launcher));
        }
        let mut child = cmd
            .spawn()
            .map_err(|e| format!("cannot start the {role} process: {e}"))?;
        let stdout = child.stdout.take().expect("piped stdout");
        let tx = self.lines.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send((i, line)).is_err() {
                    break;
                }
            }
        });
        let stdin = child.stdin.take();
        Ok(Process {
            role,
            child,
            stdin,
            exit: None,
            stats: None,
            awaiting_t0: restarted,
            killed_at_ns: None,
            restart_at_ns: None,
            restarts: 0,
            failure_restarts: Vec::new(),
            external: false,
            placement: None,
            cpu_mark: None,
        })
    }

    /// The command line of built-in role i: this executable's hidden subcommand with the
    /// run's settings, in an environment without the `QUADLOOP_*` variables.
    fn built_in_command(&self, i: usize, restarted: bool) -> Command {
        let role = ROLES[i];
        let opts = self.opts;
        let mut cmd = Command::new(&self.exe);
        // a launcher run from an external process's environment must not hand its run on
        for (key, _) in std::env::vars_os() {
            if key.to_string_lossy().starts_with("QUADLOOP_") {
                cmd.env_remove(key);
            }
        }
        cmd.env(bus::ports::PEERS_VAR, peers_mode());
        cmd.arg(role)
            .arg("--scenario")
            .arg(&self.scenario_path)
            .arg("--namespace")
            .arg(self.names.run())
            .arg("--clock")
            .arg(clock_name(opts.clock))
            .arg("--wait")
            .arg(wait_name(opts.wait))
            .args(
                opts.margin_us
                    .map(|us| ["--margin-us".to_string(), us.to_string()])
                    .into_iter()
                    .flatten(),
            )
            .arg("--rt")
            .arg(if opts.rt_of(i) == RtArg::Fifo {
                "fifo"
            } else {
                "other"
            })
            .arg("--transport")
            .arg(opts.transport.name())
            .arg("--t0-stdin");
        if restarted {
            cmd.arg("--restarted");
        }
        if let Some(core) = opts.pinned_core(i) {
            cmd.arg("--core").arg(core.to_string());
        }
        if let Some(launch) = &opts.launch {
            let us = (launch.command_timeout * 1e6).round() as u64;
            cmd.arg("--command-timeout-us").arg(us.to_string());
        }
        if opts.external_controller().is_some() && (role == "plant" || role == "logger") {
            cmd.arg("--command-faults-on-receipt");
        }
        if let Some(recording) = opts.replay_of.as_ref() {
            if role == "plant" || role == "controller" {
                cmd.arg("--replay-timing")
                    .arg(recording.join(replay::recording::TIMING_FILE));
            }
        }
        if role == "logger" {
            cmd.arg("--out").arg(&self.run_dir);
            cmd.arg("--record").arg(opts.recording.to_string());
        }
        cmd
    }
}

impl Process {
    /// The index in [`ROLES`] of a plan's process.
    pub(super) fn index(p: scenario::faults::Process) -> usize {
        scenario::faults::Process::ALL
            .iter()
            .position(|q| *q == p)
            .expect("every process is in ALL")
    }
}

/// How a process ended, in words: its exit code or the signal that ended it.
pub(super) fn describe(status: &std::process::ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exit code {c}"),
        (None, Some(s)) => format!("signal {s}"),
        _ => "unknown status".into(),
    }
}

/// Sends `sig` to `child`.
pub(super) fn signal(child: &Child, sig: libc::c_int) {
    // SAFETY: kill with a child's pid and a signal number.
    unsafe { libc::kill(child.id() as libc::pid_t, sig) };
}

/// The table of a run's processes, in [`ROLES`] order, with what starts them again and
/// what they write; it watches them through the run and stops them at its end.
pub(super) struct Supervisor<'a> {
    spawner: Spawner<'a>,
    /// The built-in processes' stdout lines, each with its process's index.
    lines: mpsc::Receiver<(usize, String)>,
    pub(super) processes: Vec<Process>,
    /// What the external process, if any, used of the CPU in the loop.
    pub(super) external_cpu: CpuUse,
    /// [ns] CLOCK_MONOTONIC when the stop began; None while the run goes on.
    pub(super) stopping_since: Option<u64>,
    /// A lockstep plant waits before this tick for the process faults due at it
    /// ([`Supervisor::release_pause`]).
    pub(super) paused_at: Option<u64>,
}

impl<'a> Supervisor<'a> {
    /// Starts every role, in [`ROLES`] order, each with its line in `events.log`; `lines`
    /// receives what `spawner` sends.
    pub(super) fn spawn_all(
        spawner: Spawner<'a>,
        lines: mpsc::Receiver<(usize, String)>,
        events: &mut Events,
    ) -> Result<Self, String> {
        let mut processes = Vec::new();
        for i in 0..ROLES.len() {
            let p = spawner.spawn(i, false)?;
            match spawner.opts.external_controller().filter(|_| p.external) {
                Some(x) => events.add(format!(
                    "{}: started, pid {} (external: {}; output in {}.log)",
                    p.role,
                    p.child.id(),
                    x.argv.join(" "),
                    p.role
                )),
                None => events.add(format!("{}: started, pid {}", p.role, p.child.id())),
            }
            processes.push(p);
        }
        Ok(Supervisor {
            spawner,
            lines,
            processes,
            external_cpu: CpuUse::default(),
            stopping_since: None,
            paused_at: None,
        })
    }

    /// The run's service names.
    pub(super) fn names(&self) -> &ServiceNames {
        self.spawner.names
    }
}

impl Supervisor<'_> {
    /// The next line a process wrote, waiting for it up to `timeout`.
    pub(super) fn recv_line(
        &self,
        timeout: Duration,
    ) -> Result<(usize, String), mpsc::RecvTimeoutError> {
        self.lines.recv_timeout(timeout)
    }

    /// Reaps, before t0, every process that ended: the first to end is the failure of the
    /// start.
    pub(super) fn reap_before_t0(&mut self, failure: &mut Option<String>) {
        for p in self.processes.iter_mut() {
            if let Some((status, _)) = try_reap(&p.child) {
                p.exit = Some(status);
                let log = self.spawner.run_dir.join(format!("{}.log", p.role));
                failure.get_or_insert(format!(
                    "the {} process ended before the run began ({}); its last output: {}",
                    p.role,
                    describe(&status),
                    last_line(&log)
                ));
            }
        }
    }

    /// Takes in the lines the processes wrote since the last round: their stats, the
    /// `ready` of a restarted process (answered with t0 and, to the controller, the
    /// checkpoint held unless `--fresh-restart`), and their events (the plant's divergence
    /// among them).
    pub(super) fn read_lines(
        &mut self,
        t0: u64,
        checkpoint: Option<&CheckpointSample>,
        events: &mut Events,
        ending: &mut Ending,
    ) {
        while let Ok((i, line)) = self.lines.try_recv() {
            if let Some(json) = line.strip_prefix("stats ") {
                self.processes[i].stats = serde_json::from_str(json).ok();
            } else if line == "ready" && self.processes[i].awaiting_t0 {
                let p = &mut self.processes[i];
                p.awaiting_t0 = false;
                if let Some(stdin) = p.stdin.as_mut() {
                    let _ = writeln!(stdin, "t0 {t0}");
                    if p.role == "controller" {
                        let held = checkpoint.filter(|_| !self.spawner.opts.fresh_restart);
                        let _ = writeln!(stdin, "{}", role::checkpoint_line(held));
                    }
                    let _ = stdin.flush();
                }
                events.add(format!("{}: ready, rejoined the run", p.role));
            } else if let Some(tick) = line.strip_prefix("paused ").filter(|_| i == 0) {
                self.paused_at = tick.parse().ok();
            } else if let Some(what) = line.strip_prefix("event ") {
                events.add(format!("{}: {what}", self.processes[i].role));
                if i == 0 && what.starts_with("diverged") {
                    ending.diverged = true;
                }
            }
        }
    }

    /// Lets a lockstep plant that paused for the process faults of a tick go on, once they
    /// have hit (or the run is stopping): `go` on its stdin.
    pub(super) fn release_pause(&mut self) {
        if self.paused_at.take().is_some() {
            if let Some(stdin) = self.processes[0].stdin.as_mut() {
                let _ = writeln!(stdin, "go");
                let _ = stdin.flush();
            }
        }
    }

    /// Starts again every process whose restart is due at `now` [ns] (a planned kill's
    /// `restart_after`, `--restart`); a restart that cannot start is the run's failure.
    pub(super) fn restart_due(
        &mut self,
        now: u64,
        events: &mut Events,
        failure: &mut Option<String>,
    ) {
        for (i, p) in self.processes.iter_mut().enumerate() {
            if p.exit.is_some() && p.restart_at_ns.is_some_and(|at| now >= at) {
                match self.spawner.spawn(i, true) {
                    Ok(mut fresh) => {
                        fresh.restarts = p.restarts + 1;
                        fresh.failure_restarts = std::mem::take(&mut p.failure_restarts);
                        events.add(format!(
                            "{}: restarted, pid {} (restart {})",
                            p.role,
                            fresh.child.id(),
                            fresh.restarts
                        ));
                        *p = fresh;
                        if p.external {
                            // a new process: its CPU time starts at 0
                            p.cpu_mark = Some((0.0, monotonic_ns()));
                        }
                    }
                    Err(e) => {
                        p.restart_at_ns = None;
                        failure.get_or_insert(e);
                    }
                }
            }
        }
    }

    /// Reaps the processes that ended since the last round (of `now` [ns]): the external
    /// one's CPU time, and [`ended`] for each.
    pub(super) fn reap(&mut self, now: u64, events: &mut Events, ending: &mut Ending) {
        let stopping = self.stopping_since.is_some();
        let opts = self.spawner.opts;
        for p in self.processes.iter_mut().filter(|p| p.exit.is_none()) {
            if let Some((status, cpu_s)) = try_reap(&p.child) {
                p.exit = Some(status);
                if let Some((cpu_at_mark, mark_ns)) = p.cpu_mark.take() {
                    self.external_cpu.cpu_s += cpu_s - cpu_at_mark;
                    self.external_cpu.wall_s +=
                        monotonic_ns().saturating_sub(mark_ns) as f64 * 1e-9;
                }
                ended(p, status, stopping, now, opts, events, ending);
            }
        }
    }

    /// Whether the logger has ended the run: it ends it when it has recorded the last tick;
    /// a logger that is gone for good ends it when the plant is done.
    pub(super) fn logger_done(&self) -> bool {
        let logger = &self.processes[3];
        let logger_gone = logger.exit.is_some() && logger.restart_at_ns.is_none();
        logger_gone
            && (logger.exit.is_some_and(|s| s.success()) || self.processes[0].stats.is_some())
    }

    /// Begins the stop at `now` [ns]: SIGTERM to the processes of the loop; the logger's
    /// comes last ([`Supervisor::stop_step`]), so it can record what came.
    pub(super) fn begin_stop(&mut self, now: u64) {
        // the loop first, the logger last so it can record what came
        for p in self
            .processes
            .iter()
            .filter(|p| p.exit.is_none() && p.role != "logger")
        {
            signal(&p.child, libc::SIGTERM);
        }
        self.stopping_since = Some(now);
    }

    /// A round of the stop, once begun, at `now` [ns]: SIGTERM to the logger when the loop
    /// is gone (or 500 ms on), SIGKILL to whatever is left 5 s on. True when every process
    /// has ended; false while the run goes on.
    pub(super) fn stop_step(&self, now: u64) -> bool {
        let Some(since) = self.stopping_since else {
            return false;
        };
        let loop_gone = self.processes[..3].iter().all(|p| p.exit.is_some());
        if loop_gone || now - since > 500_000_000 {
            if let Some(logger) = self
                .processes
                .iter()
                .find(|p| p.role == "logger" && p.exit.is_none())
            {
                if now - since > 300_000_000 || loop_gone {
                    signal(&logger.child, libc::SIGTERM);
                }
            }
        }
        if self.processes.iter().all(|p| p.exit.is_some()) {
            return true;
        }
        if now - since > 5_000_000_000 {
            for p in self.processes.iter().filter(|p| p.exit.is_none()) {
                signal(&p.child, libc::SIGKILL);
            }
        }
        false
    }

    /// Takes in the last stats lines, which the processes wrote as they ended.
    pub(super) fn read_last_stats(&mut self) {
        while let Ok((i, line)) = self.lines.recv_timeout(Duration::from_millis(50)) {
            if let Some(json) = line.strip_prefix("stats ") {
                self.processes[i].stats = serde_json::from_str(json).ok();
            }
        }
    }
}

/// [ns] `--restart`'s window: at most [`RESTART_LIMIT`] restarts after unplanned ends
/// within this much wall time, then it gives up (docs/running.md, "Restarts").
pub(super) const RESTART_WINDOW_NS: u64 = 10_000_000_000;

/// The most restarts after unplanned ends within [`RESTART_WINDOW_NS`].
pub(super) const RESTART_LIMIT: usize = 5;

/// [ns] The back-off: the n-th restart within the window waits 50 ms × 2^(n−2) (the first
/// at once), at most 1 s, so that a process that dies as it starts does not spin.
fn restart_delay_ns(recent: usize) -> u64 {
    match recent {
        0 => 0,
        n => (50_000_000u64 << (n - 1).min(5)).min(1_000_000_000),
    }
}

/// Schedules `p`'s restart after an unplanned end at `now` [ns], backing off; past
/// [`RESTART_LIMIT`] within the window it gives up, and the run ends `restart_limit`.
fn schedule_restart(
    p: &mut Process,
    now: u64,
    source: &str,
    events: &mut Events,
    ending: &mut Ending,
) {
    p.failure_restarts
        .retain(|at| now.saturating_sub(*at) < RESTART_WINDOW_NS);
    let recent = p.failure_restarts.len();
    if recent >= RESTART_LIMIT {
        let why = format!(
            "the {} process ended {} times within {} s; {source} gave up restarting it",
            p.role,
            recent + 1,
            RESTART_WINDOW_NS / 1_000_000_000
        );
        events.add(format!("{}: not restarted: {why}", p.role));
        ending.restarts_exhausted.get_or_insert(why);
        return;
    }
    let delay = restart_delay_ns(recent);
    p.failure_restarts.push(now);
    p.restart_at_ns = Some(now + delay);
    events.add(format!(
        "{}: restarting in {:.0} ms ({source}; restart {} of at most {RESTART_LIMIT} within {} s)",
        p.role,
        delay as f64 * 1e-6,
        recent + 1,
        RESTART_WINDOW_NS / 1_000_000_000
    ));
}

/// What the end of `p` (with `status`) means: its line in `events.log`, its restart if it
/// may have one (`--restart`, the launch file's `restart`; never the plant's), and for an end
/// that nobody expected the run's [`Ending`]. `stopping`: the run is being stopped; `now`
/// [ns]: this round's time, when a restart is due.
fn ended(
    p: &mut Process,
    status: std::process::ExitStatus,
    stopping: bool,
    now: u64,
    opts: &RunOptions,
    events: &mut Events,
    ending: &mut Ending,
) {
    let planned = p.role != "plant"
        && p.killed_at_ns.take().is_some_and(|at| {
            events.add(format!(
                "{}: ended, {} (the planned kill, noticed after {:.1} ms)",
                p.role,
                describe(&status),
                (monotonic_ns() - at) as f64 * 1e-6
            ));
            true
        });
    if !planned {
        events.add(format!("{}: ended, {}", p.role, describe(&status)));
    }
    let normal_end = stopping || (p.role == "logger" && status.success());
    // the plant is the world: it is not restarted
    let restartable = p.role != "plant";
    // a restarted process that ended before it rejoined would end so again:
    // restarted once more, it would be restarted without end, and the run would
    // wait for it to its time limit
    let rejoined = !p.awaiting_t0;
    let i = ROLES.iter().position(|r| *r == p.role).expect("a role");
    if !planned && !normal_end && opts.restarts_on_failure(i) && restartable {
        if rejoined {
            schedule_restart(p, now, opts.restart_source(i), events, ending);
        } else {
            events.add(format!(
                "{}: not restarted again: the restarted process ended before it rejoined the run",
                p.role
            ));
        }
    }
    let expected = normal_end || planned || p.restart_at_ns.is_some();
    if p.role == "plant" && status.code() == Some(EXIT_DIVERGED) {
        ending.diverged = true;
    } else if p.role == "plant" && !expected && ending.failure.is_none() {
        // a plant that ends after the run failed (its start did) ends for that failure
        ending.plant_lost = Some(describe(&status));
    } else if !expected && ending.failure.is_none() && ending.restarts_exhausted.is_none() {
        ending.failure = Some(format!(
            "the {} process ended during the run ({})",
            p.role,
            describe(&status)
        ));
    }
}

/// The last line a process wrote into its log (`<role>.log`), or `(no output)`.
fn last_line(log: &Path) -> String {
    std::fs::read_to_string(log)
        .ok()
        .and_then(|text| {
            text.lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .map(|l| l.trim().to_string())
        })
        .unwrap_or_else(|| "(no output)".to_string())
}
