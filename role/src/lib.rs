//! What the four processes of a run share. Each process lives in the crate of its name
//! (`plant::process`, `controller::process`, `reference::process`, `logger::process`) and is
//! a hidden subcommand of the one `quadloop` executable (`quadloop
//! plant|controller|reference|logger`): parse arguments, set up real time, open ports, loop
//! over ticks. This crate holds their common arguments ([`RoleArgs`]), the real-time set-up,
//! the start-up handshake, the stats line and the stop signals.
//!
//! Start-up protocol with the launcher: a role opens its ports, prints `ready` on stdout,
//! then (with `--t0-stdin`) reads `t0 <ns>` from stdin, the CLOCK_MONOTONIC of tick 0 shared
//! by every process. At the end it prints one `stats <json>` line ([`RoleStats`]) and, once
//! its part is done, lingers until SIGTERM/SIGINT so that its last samples stay readable.

use bus::clock::{monotonic_ns, ClockMode, TickClock};
use bus::names::ServiceNames;
use bus::ports::WaitStrategy;
use bus::rt::{RtOutcome, RtPolicy};
use bus::transport::Transport;
use scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// [ns] Lockstep waits give up after this much wall time (a missing sample is a miss, not a
/// deadlock).
pub const LOCKSTEP_TIMEOUT_NS: u64 = 200_000_000;

/// Exit code of a plant process whose vehicle diverged (`quadloop plant`; the launcher reads
/// it as the run's end, outcome `diverged`).
pub const EXIT_DIVERGED: i32 = 3;

/// [ns] A delay this long counts as a host stall: the plant starting its tick this late, or
/// the controller receiving the sensor sample or computing this late. Half a tick: the loop's
/// own work is a few µs a hop (`spin` and `hybrid` measure p99 ≤ 60 µs sense to actuate), a
/// 1 kHz timer wakes a FIFO process late by 363 µs at p99 on these guests (docs/realtime.md), and
/// no part of the pipeline waits this long of itself; the host stalls a vCPU for anything
/// up to about 20 ms now and then. A deadline miss with such a delay on either side is
/// counted in `host_stall_ticks`; `misses.csv` shows the delays of every miss.
pub const HOST_STALL_THRESHOLD_NS: u64 = 500_000;

/// Set by SIGINT or SIGTERM.
static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_stop_signal(_: libc::c_int) {
    STOP.store(true, Ordering::Relaxed);
}

/// Installs the handler that turns SIGINT and SIGTERM into [`stop_requested`].
pub fn install_stop_handler() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: a plain handler that only stores to an atomic is async-signal-safe.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_stop_signal as *const () as usize;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(sig, &action, std::ptr::null_mut());
        }
    }
}

/// True once SIGINT or SIGTERM arrived.
#[inline]
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// Sleeps until a stop is requested: a role whose part is done keeps its ports open.
pub fn linger() {
    while !stop_requested() {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// The pause between the polls of a process off the loop's critical path (the reference,
/// an idle logger): in real time (`clock` given) to the next half-tick point, so that
/// neither its wake-up nor its timer interrupt lands on a core near a deadline, where the
/// plant and the controller run ([`TickClock::next_mid_tick`]); in lockstep `lockstep_pause`.
pub fn pause_off_critical_path(clock: Option<&TickClock>, lockstep_pause: std::time::Duration) {
    match clock {
        Some(clock) => bus::clock::sleep_until(clock.next_mid_tick(monotonic_ns())),
        None => std::thread::sleep(lockstep_pause),
    }
}

/// What a role reports at its end (one `stats <json>` line on stdout).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RoleStats {
    pub role: String,
    /// [s] CPU time used while looping.
    pub cpu_s: f64,
    /// [s] wall time of the loop.
    pub wall_s: f64,
    /// "other" or "fifo", as obtained.
    pub rt: String,
    /// Pinned core, or -1.
    pub core: i64,
    pub warnings: Vec<String>,
    /// Role-specific counters (misses seen by the plant, sensors skipped by the controller…).
    pub counters: std::collections::BTreeMap<String, u64>,
    /// The first peers its ports refused (uds: not of the run), one line each, as
    /// `bus::ports::TopicSubscriber::refused_peers` gives them; all are counted in
    /// `uds_refused.<topic>`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub refused_peers: Vec<String>,
}

impl RoleStats {
    /// Adds a publisher's sample-fault counters as `fault.<topic>.<kind>`.
    pub fn add_fault_counters(&mut self, counters: &[(String, u64)]) {
        for (label, n) in counters {
            self.counters.insert(format!("fault.{label}"), *n);
        }
    }

    /// Adds a port's transport counters as they are named and the peers it refused
    /// ([`bus::ports::TopicPublisher::transport_counters`] and `refused_peers`, or the
    /// subscriber's; none on iceoryx2).
    pub fn add_transport(&mut self, counters: Vec<(String, u64)>, refused_peers: Vec<String>) {
        self.counters.extend(counters);
        self.refused_peers.extend(refused_peers);
    }
}

/// `--clock`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClockArg {
    Realtime,
    Lockstep,
}

/// `--wait`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaitArg {
    Event,
    Spin,
    Hybrid,
}

/// `--rt`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum RtArg {
    Other,
    Fifo,
}

/// `--transport`: [`Transport`] on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransportArg {
    /// iceoryx2 shared memory (the design's).
    Iceoryx2,
    /// Unix domain sockets (SOCK_SEQPACKET), to compare.
    Uds,
}

impl TransportArg {
    pub fn transport(self) -> Transport {
        match self {
            TransportArg::Iceoryx2 => Transport::Iceoryx2,
            TransportArg::Uds => Transport::Uds,
        }
    }
}

/// The arguments every role takes.
#[derive(clap::Args, Debug, Clone)]
pub struct RoleArgs {
    /// The resolved scenario file of the run (the run directory's `scenario.toml`).
    #[arg(long, env = "QUADLOOP_SCENARIO")]
    pub scenario: PathBuf,
    /// The run's namespace: every service is named under it.
    #[arg(long, env = "QUADLOOP_RUN")]
    pub namespace: String,
    #[arg(long, value_enum, default_value = "realtime", env = "QUADLOOP_CLOCK")]
    pub clock: ClockArg,
    #[arg(long, value_enum, default_value = "hybrid", env = "QUADLOOP_WAIT")]
    pub wait: WaitArg,
    /// The hybrid wait's margin before a sample is due [µs]: a waiting process wakes this
    /// early and polls [default: 130 under SCHED_FIFO, 100 under SCHED_OTHER, as obtained].
    #[arg(long)]
    pub margin_us: Option<u64>,
    #[arg(long, value_enum, default_value = "other")]
    pub rt: RtArg,
    /// What carries the samples.
    #[arg(long, value_enum, default_value = "iceoryx2")]
    pub transport: TransportArg,
    /// Pin to this core.
    #[arg(long)]
    pub core: Option<usize>,
    /// CLOCK_MONOTONIC of tick 0 [ns]; without it and without --t0-stdin, tick 0 is 100 ms
    /// after start-up. A role started as an external process of a launch file takes these
    /// settings from the `QUADLOOP_*` variables of its environment.
    #[arg(long, env = "QUADLOOP_T0_NS")]
    pub t0_ns: Option<u64>,
    /// Read `t0 <ns>` from stdin after printing `ready` (how the launcher starts a run).
    #[arg(long)]
    pub t0_stdin: bool,
    /// Joining a run already under way (the launcher restarted this process).
    #[arg(long)]
    pub restarted: bool,
    /// Lockstep: how long the plant waits for each command before it counts a miss [µs]
    /// (the launch file's `controller.command_timeout`).
    #[arg(long, default_value_t = LOCKSTEP_TIMEOUT_NS / 1000)]
    pub command_timeout_us: u64,
    /// The controller is an external process (a launch file's): the plan's faults on
    /// `command` are applied where the plant and the logger receive it, not by the
    /// controller's publisher (docs/controller-interface.md, "Faults"). The launcher tells an
    /// external process so in its environment, which the built-in controller, started as
    /// one, obeys.
    #[arg(long, env = "QUADLOOP_COMMAND_FAULTS_ON_RECEIPT")]
    pub command_faults_on_receipt: bool,
    /// Lockstep replay of a recorded run: the recording's `timing.csv`, whose events the
    /// plant and the built-in controller follow (docs/replay.md).
    #[arg(long, value_name = "timing.csv")]
    pub replay_timing: Option<PathBuf>,
}

/// [ns] The hybrid margin a process under `obtained` waits with: `--margin-us` if given,
/// else the policy's default ([`WaitStrategy::default_margin_ns`]).
pub fn resolve_margin_ns(margin_us: Option<u64>, obtained: RtPolicy) -> u64 {
    margin_us.map_or_else(|| WaitStrategy::default_margin_ns(obtained), |us| us * 1000)
}

/// A role's settings, parsed.
pub struct RoleSetup {
    pub scenario: Scenario,
    pub names: ServiceNames,
    pub clock: ClockMode,
    pub wait: WaitStrategy,
    pub rt: RtOutcome,
    pub transport: Transport,
}

impl RoleArgs {
    /// Checks what the command line names before anything starts: the scenario file reads
    /// and validates, the namespace is one.
    pub fn check_input(&self) -> Result<(), String> {
        let text = std::fs::read_to_string(&self.scenario)
            .map_err(|e| format!("{}: file: cannot read: {e}", self.scenario.display()))?;
        Scenario::parse(&text, &self.scenario.display().to_string()).map_err(|e| e.to_string())?;
        ServiceNames::new(&self.namespace).map_err(|e| format!("--namespace: {e}"))?;
        let transport = self.transport.transport();
        if self.restarted && !transport.carries_faults_and_restarts() {
            return Err(format!(
                "--restarted: a process cannot rejoin a run on --transport {transport}"
            ));
        }
        Ok(())
    }

    /// Loads the scenario and the namespace, and does the real-time set-up at `priority`.
    pub fn setup(&self, priority: i32) -> Result<RoleSetup, String> {
        let text = std::fs::read_to_string(&self.scenario)
            .map_err(|e| format!("{}: file: cannot read: {e}", self.scenario.display()))?;
        let scenario = Scenario::parse(&text, &self.scenario.display().to_string())
            .map_err(|e| e.to_string())?;
        let names = ServiceNames::new(&self.namespace).map_err(|e| format!("--namespace: {e}"))?;
        let clock = match self.clock {
            ClockArg::Realtime => ClockMode::Realtime,
            ClockArg::Lockstep => ClockMode::Lockstep,
        };
        let policy = match self.rt {
            RtArg::Other => RtPolicy::Other,
            RtArg::Fifo => RtPolicy::Fifo,
        };
        let rt = bus::rt::setup(policy, priority, self.core);
        let wait = match self.wait {
            WaitArg::Event => WaitStrategy::Event,
            WaitArg::Spin => WaitStrategy::Spin,
            WaitArg::Hybrid => WaitStrategy::Hybrid {
                margin_ns: resolve_margin_ns(self.margin_us, rt.policy),
            },
        };
        Ok(RoleSetup {
            scenario,
            names,
            clock,
            wait,
            rt,
            transport: self.transport.transport(),
        })
    }

    /// Says `ready`, then learns t0.
    pub fn ready_then_t0(&self) -> Result<TickClock, String> {
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "ready");
        let _ = out.flush();
        drop(out);
        if let Some(t0) = self.t0_ns {
            return Ok(TickClock { t0_ns: t0 });
        }
        if !self.t0_stdin {
            return Ok(TickClock {
                t0_ns: monotonic_ns() + 100_000_000,
            });
        }
        let mut line = String::new();
        let read = std::io::stdin()
            .lock()
            .read_line(&mut line)
            .map_err(|e| format!("stdin: {e}"))?;
        if read == 0 {
            return Err(START_CANCELLED.to_string());
        }
        line.trim()
            .strip_prefix("t0 ")
            .and_then(|v| v.parse().ok())
            .map(|t0_ns| TickClock { t0_ns })
            .ok_or_else(|| format!("stdin: expected `t0 <ns>`, got {:?}", line.trim()))
    }
}

/// The error of a role whose launcher closed its stdin before t0: the start failed
/// elsewhere, and the launcher says why; the role ends without a word of its own.
pub const START_CANCELLED: &str = "stdin: closed before t0: the launcher gave up the start";

/// One line from the launcher on stdin (after `t0`), trimmed.
pub fn read_stdin_line() -> Result<String, String> {
    let mut line = String::new();
    std::io::stdin()
        .lock()
        .read_line(&mut line)
        .map_err(|e| format!("stdin: {e}"))?;
    Ok(line.trim().to_string())
}

/// The checkpoint line the launcher hands a restarted controller:
/// `checkpoint <seq> <value bits in hex>…`, or `checkpoint none`.
pub fn checkpoint_line(c: Option<&bus::topics::CheckpointSample>) -> String {
    match c {
        None => "checkpoint none".to_string(),
        Some(c) => {
            let mut line = format!("checkpoint {}", c.seq);
            for v in c.values() {
                line.push_str(&format!(" {:x}", v.to_bits()));
            }
            line
        }
    }
}

/// Parses [`checkpoint_line`]: (seq, values), or None for `checkpoint none`.
pub fn parse_checkpoint_line(line: &str) -> Result<Option<(u64, Vec<f64>)>, String> {
    let rest = line
        .strip_prefix("checkpoint ")
        .ok_or_else(|| format!("stdin: expected `checkpoint …`, got {:.40?}", line))?;
    if rest == "none" {
        return Ok(None);
    }
    let mut words = rest.split(' ');
    let seq = words
        .next()
        .and_then(|w| w.parse().ok())
        .ok_or("stdin: checkpoint: no tick")?;
    let values = words
        .map(|w| u64::from_str_radix(w, 16).map(f64::from_bits))
        .collect::<Result<Vec<f64>, _>>()
        .map_err(|e| format!("stdin: checkpoint: {e}"))?;
    Ok(Some((seq, values)))
}

impl RoleSetup {
    /// The stats line of this role.
    pub fn stats(&self, role: &str, cpu_start_s: f64, wall_start_ns: u64) -> RoleStats {
        RoleStats {
            role: role.to_string(),
            cpu_s: bus::rt::cpu_time_s() - cpu_start_s,
            wall_s: (monotonic_ns() - wall_start_ns) as f64 * 1e-9,
            rt: self.rt.policy.name().to_string(),
            core: self.rt.core.map_or(-1, |c| c as i64),
            warnings: self.rt.warnings.clone(),
            counters: Default::default(),
            refused_peers: Vec::new(),
        }
    }
}

/// Prints the stats line.
pub fn print_stats(stats: &RoleStats) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "stats {}",
        serde_json::to_string(stats).unwrap_or_default()
    );
    let _ = out.flush();
}

/// The `--clock` value as written on the command line and in reports.
pub fn clock_name(c: ClockArg) -> &'static str {
    match c {
        ClockArg::Realtime => "realtime",
        ClockArg::Lockstep => "lockstep",
    }
}

/// The `--wait` value as written on the command line and in reports.
pub fn wait_name(w: WaitArg) -> &'static str {
    match w {
        WaitArg::Event => "event",
        WaitArg::Spin => "spin",
        WaitArg::Hybrid => "hybrid",
    }
}
