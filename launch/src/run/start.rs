//! The start of a run: the launcher creates and holds the run's services, starts every
//! process, waits until each says ready (an external controller: until its ports are seen)
//! and hands them all the same t0.

use super::supervisor::{Process, Spawner, Supervisor};
use super::Events;
use bus::clock::monotonic_ns;
use bus::names::{roles, ServiceNames};
use bus::ports::Bus;
use bus::topics::{CheckpointSample, StatusSample};
use role::clock_name;
use role::{install_stop_handler, stop_requested, ClockArg};
use setup::{RunOptions, ROLES};
use sim::run_dir::RunDir;
use std::io::Write;
use std::sync::mpsc;
use std::time::Duration;

/// A run whose processes are started: all ready and given t0, or with the reason they are
/// not (then the run goes straight to its stop).
pub(super) struct Started<'a> {
    pub(super) supervisor: Supervisor<'a>,
    pub(super) live_status: LiveStatus,
    /// [ns] CLOCK_MONOTONIC of tick 0.
    pub(super) t0: u64,
    /// Why the run could not begin; None when every process got t0.
    pub(super) failure: Option<String>,
}

/// Starts the run in `dir` under `names`: the launcher's services, every process, the wait
/// for their `ready`, then t0 for all. An error where nothing can run (the services of a run
/// with an external controller, the executable, a process that cannot start).
pub(super) fn start<'a>(
    opts: &'a RunOptions,
    dir: &RunDir,
    names: &'a ServiceNames,
    events: &mut Events,
) -> Result<Started<'a>, String> {
    install_stop_handler();
    let live_status = open_services(names, opts)?;
    // an external process learns t0 from its environment, so it is fixed before the start:
    // its ready_timeout from now
    let planned_t0 = opts
        .external_controller()
        .map(|x| monotonic_ns() + (x.ready_timeout * 1e9) as u64 + 50_000_000);

    let exe =
        std::env::current_exe().map_err(|e| format!("cannot find the quadloop executable: {e}"))?;
    let (tx, rx) = mpsc::channel::<(usize, String)>();
    let spawner = Spawner {
        exe,
        scenario_path: dir.file("scenario.toml"),
        names,
        opts,
        run_dir: dir.path().to_path_buf(),
        lines: tx,
        t0_ns: planned_t0,
    };
    let mut supervisor = Supervisor::spawn_all(spawner, rx, events)?;
    // every process says ready (an external one: its ports are seen), then all get the
    // same t0
    let deadline = planned_t0.map_or(monotonic_ns() + 30_000_000_000, |t| t - 20_000_000);
    let failure = wait_ready(&mut supervisor, &live_status, opts, deadline, events);
    let realtime = opts.clock == ClockArg::Realtime;
    let t0 = planned_t0.unwrap_or_else(|| monotonic_ns() + if realtime { 50_000_000 } else { 0 });
    if failure.is_none() {
        hand_t0(&mut supervisor.processes, t0, realtime);
        events.add(format!(
            "t0 = {t0} ns (CLOCK_MONOTONIC), clock {}",
            clock_name(opts.clock)
        ));
    }
    Ok(Started {
        supervisor,
        live_status,
        t0,
        failure,
    })
}

/// Opens the launcher's own ports. The launcher creates every service and holds it
/// (docs/controller-interface.md), so an external process only opens them, and the
/// launcher sees its ports appear; a run with an external controller cannot go on without.
fn open_services(names: &ServiceNames, opts: &RunOptions) -> Result<LiveStatus, String> {
    let live_status =
        Bus::open_with(names.clone(), roles::LAUNCHER, opts.transport).and_then(|b| {
            let status = b.subscriber::<StatusSample>(8, false)?;
            let checkpoints = b.subscriber::<CheckpointSample>(2, false)?;
            let held = b.hold_services()?;
            Ok((b, status, checkpoints, held))
        });
    if let Err(e) = &live_status {
        if opts.external_controller().is_some() {
            return Err(format!("cannot create the run's services: {e}"));
        }
    }
    Ok(live_status)
}

/// How far the start got: which processes said ready, and whether each of the external
/// process's ports was ever seen, for a failed start.
struct Readiness {
    ready: [bool; 4],
    external_seen: [(&'static str, bool); 3],
}

/// Waits until every process is ready; the reason it is not by `deadline` [ns]: a process
/// ended, they all stopped, the time ran out, a stop was requested. A start that failed
/// closes the processes' stdin and writes what the external process never opened.
fn wait_ready(
    sup: &mut Supervisor,
    live_status: &LiveStatus,
    opts: &RunOptions,
    deadline: u64,
    events: &mut Events,
) -> Option<String> {
    let mut r = Readiness {
        ready: [false; 4],
        external_seen: EXTERNAL_PORTS.map(|port| (port, false)),
    };
    let mut failure: Option<String> = None;
    let external = sup.processes.iter().position(|p| p.external);
    while !r.ready.iter().all(|r| *r) && failure.is_none() {
        if let (Ok((_, _, _, Some(held))), Some(i)) = (live_status, external) {
            r.see_external(held, i, events);
        }
        match sup.recv_line(Duration::from_millis(20)) {
            Ok((i, line)) if line == "ready" => {
                r.ready[i] = true;
                events.add(format!("{}: ready", ROLES[i]));
            }
            Ok(_) => {}
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                failure = Some("every process stopped before the run began".into())
            }
        }
        sup.reap_before_t0(&mut failure);
        if monotonic_ns() > deadline {
            failure = Some(not_ready(&r.ready, live_status, opts));
        }
        if stop_requested() {
            failure = Some("stopped before the run began".into());
        }
    }
    if failure.is_some() {
        // no t0 will come: EOF on stdin ends a process waiting for it at once (a read
        // interrupted by SIGTERM is retried)
        for p in sup.processes.iter_mut() {
            p.stdin = None;
        }
    }
    if let (Some(_), Some(i)) = (&failure, external) {
        r.log_unseen(i, events);
    }
    failure
}

impl Readiness {
    /// Notes which of the external process `i`'s ports `held` shows (once the logger is
    /// ready, so that its own subscribers are counted apart); all of them make it ready.
    fn see_external(&mut self, held: &bus::ports::HeldServices, i: usize, events: &mut Events) {
        let ready = &mut self.ready;
        let ports = external_ports(held);
        for (seen, (port, present)) in self.external_seen.iter_mut().zip(ports) {
            *seen = (port, seen.1 || (ready[3] && present));
        }
        if !ready[i] && ready[3] && ports.iter().all(|(_, present)| *present) {
            ready[i] = true;
            events.add(format!(
                "{}: ready: publishes command, subscribes to sensor and reference",
                ROLES[i]
            ));
        }
    }

    /// What the external process `i`, which failed to start, never opened, one line a port
    /// (`quadloop dut check`).
    fn log_unseen(&self, i: usize, events: &mut Events) {
        if !self.ready[i] {
            for (port, seen) in self.external_seen {
                let when = if seen { "seen, then gone" } else { "not seen" };
                events.add(format!("{}: not ready: {port}: {when}", ROLES[i]));
            }
        }
    }
}

/// Hands t0 to every built-in process, and marks the CPU time of the external one, from
/// which its share of the loop is counted.
fn hand_t0(processes: &mut [Process], t0: u64, realtime: bool) {
    for p in processes.iter_mut() {
        if let Some(stdin) = p.stdin.as_mut() {
            let _ = writeln!(stdin, "t0 {t0}");
            let _ = stdin.flush();
        }
        if p.external {
            let cpu = bus::rt::process_cpu_s(p.child.id()).unwrap_or(0.0);
            // lockstep starts now, whatever t0 says
            let start = if realtime {
                t0.max(monotonic_ns())
            } else {
                monotonic_ns()
            };
            p.cpu_mark = Some((cpu, start));
        }
    }
}

/// The ports an external controller must open, each with whether iceoryx2's dynamic
/// configuration shows it: a publisher on `command`, its subscribers on `sensor` and
/// `reference` (beside the logger's, which must be there already).
fn external_ports(held: &bus::ports::HeldServices) -> [(&'static str, bool); 3] {
    let count = |topic, publishers: bool| {
        held.ports(topic)
            .map_or(0, |(p, s)| if publishers { p } else { s })
    };
    let [command, sensor, reference] = EXTERNAL_PORTS;
    [
        (command, count("command", true) >= 1),
        (sensor, count("sensor", false) >= 2),
        (reference, count("reference", false) >= 2),
    ]
}

/// The ports of [`external_ports`], named.
const EXTERNAL_PORTS: [&str; 3] = [
    "a publisher on command",
    "a subscriber of its own on sensor",
    "a subscriber of its own on reference",
];

/// What an external controller has not opened yet ([`external_ports`]); empty when it is
/// there.
fn external_ports_missing(held: &bus::ports::HeldServices) -> Vec<String> {
    external_ports(held)
        .iter()
        .filter(|(_, present)| !present)
        .map(|(port, _)| format!("no {}", port.trim_start_matches("a ")))
        .collect()
}

/// The launcher's own ports: its bus, its subscribers of the live status and of the
/// controller's checkpoints, and the run's services it holds; an error where they could not
/// be opened (a run without an external controller goes on without them).
pub(super) type LiveStatus = Result<
    (
        Bus,
        bus::ports::TopicSubscriber<StatusSample>,
        bus::ports::TopicSubscriber<CheckpointSample>,
        Option<bus::ports::HeldServices>,
    ),
    bus::ports::BusError,
>;

/// The one line of a start that timed out: which process was not ready, and for an external
/// one which ports never appeared.
fn not_ready(ready: &[bool; 4], live: &LiveStatus, opts: &RunOptions) -> String {
    let waiting: Vec<&str> = (0..4).filter(|i| !ready[*i]).map(|i| ROLES[i]).collect();
    match (opts.external_controller(), live) {
        (Some(x), Ok((_, _, _, Some(held)))) if !ready[1] && ready[3] => format!(
            "the external controller ({}) was not ready within its ready_timeout of {} s: {} \
             (quadloop/<run>/…, see controller.log)",
            x.argv.join(" "),
            scenario::number::Short(x.ready_timeout),
            external_ports_missing(held).join("; ")
        ),
        _ => format!(
            "the processes were not ready in time: {} did not say ready",
            waiting.join(", ")
        ),
    }
}
