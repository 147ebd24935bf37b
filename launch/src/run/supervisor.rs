//! The supervisor of a run's processes, a table in [`ROLES`] order: it starts them
//! ([`Spawner`]), watches them (reaps them, notices their ends, restarts them) and stops
//! them (SIGTERM, the logger last, then SIGKILL).

use super::{clock_name, wait_name, RunOptions, ROLES};
use crate::launch_file::External;
use crate::roles::{RoleStats, RtArg};
use bus::names::ServiceNames;
use std::io::{BufRead, BufReader};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;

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
    /// Not a built-in role: no `ready`, `t0` or `stats` lines (docs/controller-interface.md).
    pub(super) external: bool,
    /// (CPU time [s], CLOCK_MONOTONIC [ns]) when its share of the loop began: t0, or its
    /// restart; for the CPU figure of an external process, which sends no stats.
    pub(super) cpu_mark: Option<(f64, u64)>,
}

/// [s] (CPU, wall) of the lives of an external process in the loop, summed
/// ([`Process::cpu_mark`] to its reaping).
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
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    (reaped == pid).then(|| {
        (
            std::process::ExitStatus::from_raw(status),
            tv(usage.ru_utime) + tv(usage.ru_stime),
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
            external: true,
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
            external: false,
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
        if role == "logger" {
            cmd.arg("--out").arg(&self.run_dir);
            cmd.arg("--record").arg(opts.recording.to_string());
        }
        cmd
    }
}

impl Process {
    /// The index in [`ROLES`] of a plan's process.
    pub(super) fn index(p: bus::faults::Process) -> usize {
        bus::faults::Process::ALL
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
