//! The options of one run, as the command line (or a suite case) gives them, with the
//! launch file that says which process plays each role, and the checks that refuse what the
//! run could not honour before anything starts.

use crate::launch_file::{External, LaunchFile, Restart, RoleEntry};
use bus::transport::Transport;
use logger::recording::Recording;
use role::{ClockArg, RtArg, WaitArg};
use scenario::Scenario;

/// The four roles, in the order of `--cores` and of `settings.cores`.
pub const ROLES: [&str; 4] = ["plant", "controller", "reference", "logger"];

/// How to run the processes.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub clock: ClockArg,
    pub wait: WaitArg,
    /// [µs] The hybrid margin; None: each process's policy default.
    pub margin_us: Option<u64>,
    pub rt: RtArg,
    /// Cores for plant, controller, reference, logger; see [`RunOptions::core_of`].
    pub cores: Vec<usize>,
    /// Show the live status line (on a terminal).
    pub live: bool,
    /// Restart a process other than the plant at once when it dies unplanned.
    pub restart: bool,
    /// Restart the controller from zero, not from its last checkpoint (to compare).
    pub fresh_restart: bool,
    /// Draw the run's plots at the end (`report.html` is written either way).
    pub plots: bool,
    /// Write nothing after `report.json` (`--report-only`): no `report.html`, figures or
    /// `timeseries.mcap`, which a test runner draws only for the cases it keeps.
    pub report_only: bool,
    /// What carries the samples.
    pub transport: Transport,
    /// What goes into `timeseries.csv` (`--record`).
    pub recording: Recording,
    /// `--launch`: which process plays each role, and their settings.
    pub launch: Option<LaunchFile>,
    /// `--replay-timing`: the recorded run directory this lockstep run replays; the plant
    /// and the built-in controller follow its `timing.csv` (docs/replay.md).
    pub replay_of: Option<std::path::PathBuf>,
}

impl RunOptions {
    /// Refuses what the transport cannot run: a fault plan or `--restart` on a transport
    /// without the fault shim's tests, late subscribers' history and rejoining processes
    /// ([`Transport::carries_faults_and_restarts`]). The error is one line naming the flag.
    pub fn check(&self, scenario: &Scenario) -> Result<(), String> {
        let t = self.transport;
        if t == Transport::Uds && self.external_controller().is_some() {
            return Err(format!(
                "command line: --launch: {} runs an external controller, which speaks \
                 iceoryx2: --transport uds cannot carry it",
                self.launch
                    .as_ref()
                    .map_or(String::new(), |l| l.path.display().to_string())
            ));
        }
        if t.carries_faults_and_restarts() {
            return Ok(());
        }
        if !scenario.faults.is_empty() {
            return Err(format!(
                "command line: --transport {t}: scenario {:?} has [[faults]] ({}), which need --transport iceoryx2",
                scenario.name,
                scenario.faults.len()
            ));
        }
        if self.restart {
            return Err(format!(
                "command line: --transport {t}: --restart needs --transport iceoryx2 (a restarted process cannot rejoin a run on {t})"
            ));
        }
        Ok(())
    }

    /// The external process that plays the controller, if the launch file names one.
    pub fn external_controller(&self) -> Option<&External> {
        self.launch.as_ref().and_then(|l| l.controller.as_ref())
    }

    /// The launch file's settings of role i, if any.
    pub fn entry(&self, i: usize) -> Option<&RoleEntry> {
        self.launch.as_ref().map(|l| &l.roles[i])
    }

    /// Whether role i is started again when it dies unplanned: the launch file's `restart`,
    /// else `--restart` (never the plant).
    pub fn restarts_on_failure(&self, i: usize) -> bool {
        i != 0
            && self
                .entry(i)
                .and_then(|e| e.restart)
                .map_or(self.restart, |r| r == Restart::OnFailure)
    }

    /// What made role i restart on failure, for `events.log`: the launch file's `restart`,
    /// else `--restart`.
    pub fn restart_source(&self, i: usize) -> &'static str {
        match self.entry(i).and_then(|e| e.restart) {
            Some(_) => "restart = \"on-failure\" in the launch file",
            None => "--restart",
        }
    }

    /// The scheduling policy of role i: the launch file's `rt`, else `--rt`.
    pub fn rt_of(&self, i: usize) -> RtArg {
        self.entry(i).and_then(|e| e.rt).unwrap_or(self.rt)
    }

    /// The core of role i: the launch file's `cores`, else [`RunOptions::core_of`].
    pub fn pinned_core(&self, i: usize) -> Option<usize> {
        self.entry(i)
            .and_then(|e| e.core)
            .or_else(|| self.core_of(i))
    }

    /// The core of role i (in [`ROLES`] order): a list of four is taken as it is; a
    /// shorter one gives the controller (the process that polls longest) its second entry
    /// and puts the others on the first, so nothing shares the poller's core.
    pub fn core_of(&self, i: usize) -> Option<usize> {
        match self.cores.len() {
            0 => None,
            4 => Some(self.cores[i]),
            n => Some(if i == 1 {
                self.cores[1 % n]
            } else {
                self.cores[0]
            }),
        }
    }

    /// The default cores: plant and controller apart when there are two or more.
    pub fn default_cores() -> Vec<usize> {
        let n = core_count();
        if n >= 2 {
            vec![0, 1]
        } else {
            vec![0]
        }
    }
}

fn core_count() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
