//! Raw iceoryx2 round trip A→B→A of a 256-byte sample, to compare the pipeline's overhead
//! against the bare transport. Run without arguments it is process A; it spawns itself with
//! `--role b` as process B.
//!
//! `iceoryx2_roundtrip [--strategy spin|event|paced-spin|paced-hybrid|paced-hybrid-warm|paced-event]
//!  [--count N] [--cores A,B] [--fifo] [--margin-us M]`; the margin defaults to `quadloop
//!  run`'s for the policy (130 µs under `--fifo`, else 100).
//!
//! The paced strategies are the pipeline's waits without its work, A as the plant and B as
//! the controller, so that `quadloop run`'s sense-to-actuate over them is its overhead:
//! - `paced-hybrid-warm` is `paced-hybrid` with the warm-ups of `quadloop run`'s hybrid wait:
//!   under `--fifo` A wakes a margin before its deadline, loans and drops a sample, looks at
//!   its subscriber, and polls the clock to the deadline (the plant does this only under
//!   SCHED_FIFO, and so does A); B loans and drops a sample after its sleep.
//! - `paced-spin` is `quadloop run --wait spin`'s: A paced at 1 kHz with the same warm-up
//!   before each deadline under `--fifo`, B busy-polling, giving 50 µs back after each answer
//!   under FIFO (as the controller does, so that the kernel's RT throttling never stops it).

use core::time::Duration;
use hdrhistogram::Histogram;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::port::{listener::Listener, notifier::Notifier};
use iceoryx2::port::{publisher::Publisher, subscriber::Subscriber};
use iceoryx2::prelude::*;
use std::process::{Command, Stdio};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

const PERIOD_NS: u64 = 1_000_000;
const SEC_NS: u64 = 1_000_000_000;
const HELLO: u64 = u64::MAX - 1;
const BYE: u64 = u64::MAX;
const WARMUP: usize = 100;

#[repr(C)]
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("quadloop::bench::Ping")]
struct Ping {
    seq: u64,
    stamp_ns: u64,
    pad: [u8; 240],
}
const _: () = assert!(core::mem::size_of::<Ping>() == 256);

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Strategy {
    Spin,
    Event,
    PacedSpin,
    PacedHybrid,
    PacedHybridWarm,
    PacedEvent,
}

impl Strategy {
    fn parse(s: &str) -> Res<Self> {
        Ok(match s {
            "spin" => Self::Spin,
            "event" => Self::Event,
            "paced-spin" => Self::PacedSpin,
            "paced-hybrid" => Self::PacedHybrid,
            "paced-hybrid-warm" => Self::PacedHybridWarm,
            "paced-event" => Self::PacedEvent,
            _ => return Err(format!("unknown strategy {s:?}").into()),
        })
    }
    fn name(self) -> &'static str {
        match self {
            Self::Spin => "spin",
            Self::Event => "event",
            Self::PacedSpin => "paced-spin",
            Self::PacedHybrid => "paced-hybrid",
            Self::PacedHybridWarm => "paced-hybrid-warm",
            Self::PacedEvent => "paced-event",
        }
    }
    fn paced(self) -> bool {
        matches!(
            self,
            Self::PacedSpin | Self::PacedHybrid | Self::PacedHybridWarm | Self::PacedEvent
        )
    }

    /// B busy-polls for every ping.
    fn b_spins(self) -> bool {
        matches!(self, Self::Spin | Self::PacedSpin)
    }
}

struct Opts {
    role_b: bool,
    strategy: Strategy,
    count: usize,
    cores: (usize, usize),
    fifo: bool,
    /// [ns] The hybrid margin: `--margin-us`, else `quadloop run`'s default for the policy.
    margin_ns: u64,
    t0: u64,
    svc: String,
}

fn parse_opts() -> Res<Opts> {
    let mut o = Opts {
        role_b: false,
        strategy: Strategy::Spin,
        count: 20_000,
        cores: (0, 1),
        fifo: false,
        margin_ns: 0,
        t0: 0,
        svc: format!("quadloop/bench/rt{}", std::process::id()),
    };
    let mut margin_us = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--role" => o.role_b = val()? == "b",
            "--strategy" => o.strategy = Strategy::parse(&val()?)?,
            "--count" => o.count = val()?.parse()?,
            "--cores" => {
                let v = val()?;
                let (x, y) = v.split_once(',').ok_or("--cores wants A,B")?;
                o.cores = (x.parse()?, y.parse()?);
            }
            "--fifo" => o.fifo = true,
            "--margin-us" => margin_us = Some(val()?.parse::<u64>()?),
            "--t0" => o.t0 = val()?.parse()?,
            "--svc" => o.svc = val()?,
            _ => return Err(format!("unknown argument {a:?}").into()),
        }
    }
    let policy = if o.fifo {
        bus::rt::RtPolicy::Fifo
    } else {
        bus::rt::RtPolicy::Other
    };
    o.margin_ns = margin_us.map_or_else(
        || bus::ports::WaitStrategy::default_margin_ns(policy),
        |us| us * 1000,
    );
    Ok(o)
}

fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * SEC_NS + ts.tv_nsec as u64
}

fn sleep_until(ns: u64) {
    let ts = libc::timespec {
        tv_sec: (ns / SEC_NS) as libc::time_t,
        tv_nsec: (ns % SEC_NS) as libc::c_long,
    };
    let flags = libc::TIMER_ABSTIME;
    while unsafe { libc::clock_nanosleep(libc::CLOCK_MONOTONIC, flags, &ts, core::ptr::null_mut()) }
        == libc::EINTR
    {}
}

/// user + sys CPU time of this process in ns.
fn cpu_ns() -> u64 {
    let mut ru: libc::rusage = unsafe { core::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut ru) };
    let tv = |t: libc::timeval| t.tv_sec as u64 * SEC_NS + t.tv_usec as u64 * 1000;
    tv(ru.ru_utime) + tv(ru.ru_stime)
}

/// Pins to `core` (if the machine has at least two cores), sets the timer slack to 1 ns and,
/// with `fifo`, SCHED_FIFO 80 plus mlockall. Returns whether FIFO is in effect.
fn setup_rt(core: usize, fifo: bool, who: &str) -> bool {
    let ids = core_affinity::get_core_ids().unwrap_or_default();
    match ids.iter().find(|c| c.id == core) {
        Some(c) if ids.len() >= 2 => {
            if !core_affinity::set_for_current(*c) {
                eprintln!("{who}: warning: pinning to core {core} failed");
            }
        }
        _ => eprintln!("{who}: warning: not pinned ({} cores)", ids.len()),
    }
    unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong) };
    if !fifo {
        return false;
    }
    let param = libc::sched_param { sched_priority: 80 };
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
        let e = std::io::Error::last_os_error();
        eprintln!("{who}: warning: SCHED_FIFO refused ({e}); staying SCHED_OTHER");
        return false;
    }
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
        let e = std::io::Error::last_os_error();
        eprintln!("{who}: warning: mlockall failed ({e})");
    }
    true
}

/// One side's ports. Fields drop in order, the node last.
struct Ports {
    tx: Publisher<ipc::Service, Ping, ()>,
    rx: Subscriber<ipc::Service, Ping, ()>,
    notifier: Notifier<ipc::Service>,
    listener: Listener<ipc::Service>,
    _node: Node<ipc::Service>,
}

impl Ports {
    fn open(svc: &str, role_b: bool) -> Res<Self> {
        // An explicit config: no lookup of iceoryx2.toml files (and no warning about them).
        let node = NodeBuilder::new()
            .config(&Config::default())
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()?;
        let ping: ServiceName = format!("{svc}/ping").as_str().try_into()?;
        let pong: ServiceName = format!("{svc}/pong").as_str().try_into()?;
        let (out, inp) = if role_b { (pong, ping) } else { (ping, pong) };
        // Both sides ask for the same QoS, so open_or_create succeeds for whoever comes second.
        let pubsub = |name: &ServiceName| {
            node.service_builder(name)
                .publish_subscribe::<Ping>()
                .history_size(0)
                .subscriber_max_buffer_size(4)
                .max_publishers(1)
                .max_subscribers(1)
                .open_or_create()
        };
        // The same name may carry an event service too: services are keyed by (name, pattern).
        let event = |name: &ServiceName| node.service_builder(name).event().open_or_create();
        Ok(Self {
            tx: pubsub(&out)?.publisher_builder().create()?,
            rx: pubsub(&inp)?.subscriber_builder().create()?,
            notifier: event(&out)?.notifier_builder().create()?,
            listener: event(&inp)?.listener_builder().create()?,
            _node: node,
        })
    }

    fn send(&self, seq: u64, stamp_ns: u64, notify: bool) -> Res<()> {
        let sample = self.tx.loan_uninit()?;
        let sample = sample.write_payload(Ping {
            seq,
            stamp_ns,
            pad: [0; 240],
        });
        sample.send()?;
        if notify {
            self.notifier.notify()?;
        }
        Ok(())
    }

    /// Walks the send and receive paths without sending or taking anything.
    fn warm(&self) {
        drop(self.tx.loan_uninit());
        let _ = self.tx.update_connections();
        let _ = self.rx.has_samples();
    }

    /// Busy-polls until a sample arrives or `deadline` (CLOCK_MONOTONIC ns) passes.
    fn poll_until(&self, deadline: u64) -> Res<Option<Ping>> {
        loop {
            if let Some(s) = self.rx.receive()? {
                return Ok(Some(*s));
            }
            if now_ns() >= deadline {
                return Ok(None);
            }
            core::hint::spin_loop();
        }
    }

    /// Blocks on the listener until a sample arrives or `deadline` passes. `timed_wait` drains
    /// every pending event, so a stale event costs one extra loop, never a spin.
    fn wait_event(&self, deadline: u64) -> Res<Option<Ping>> {
        loop {
            if let Some(s) = self.rx.receive()? {
                return Ok(Some(*s));
            }
            let now = now_ns();
            if now >= deadline {
                return Ok(None);
            }
            self.listener
                .timed_wait(|_| {}, Duration::from_nanos(deadline - now))?;
        }
    }
}

fn run_b(o: &Opts) -> Res<()> {
    unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL as libc::c_ulong) };
    if unsafe { libc::getppid() } == 1 {
        return Err("B: parent already gone".into());
    }
    setup_rt(o.cores.1, o.fifo, "B");
    let p = Ports::open(&o.svc, true)?;
    let s = o.strategy;
    // every answer notifies, after the send (off the round trip); A waits on it only when
    // it falls back to the event
    let notify = !s.b_spins();
    let mut next_due: Option<u64> = None; // paced-hybrid: when the next ping is due
    let mut start: Option<(u64, u64)> = None; // (cpu, wall) at seq 0
    loop {
        let bound = now_ns()
            + if s == Strategy::Spin {
                SEC_NS
            } else if s == Strategy::PacedSpin {
                3 * SEC_NS
            } else {
                5 * SEC_NS
            };
        let mut polled = false;
        let got = match (s, next_due) {
            (Strategy::Spin | Strategy::PacedSpin, _) => p.poll_until(bound)?,
            (Strategy::PacedHybrid | Strategy::PacedHybridWarm, Some(due)) => {
                sleep_until(due.saturating_sub(o.margin_ns));
                if s == Strategy::PacedHybridWarm {
                    p.warm();
                }
                match p.poll_until(now_ns() + 2 * o.margin_ns)? {
                    Some(ping) => {
                        polled = true;
                        Some(ping)
                    }
                    None => p.wait_event(bound)?,
                }
            }
            _ => p.wait_event(bound)?,
        };
        let ping = got.ok_or("B: no ping within the bound")?;
        if ping.seq == BYE {
            break;
        }
        if ping.seq == 0 && start.is_none() {
            start = Some((cpu_ns(), now_ns()));
        }
        p.send(ping.seq, ping.stamp_ns, notify || ping.seq == HELLO)?;
        if polled {
            p.listener.try_wait(|_| {})?; // drop A's notification for the polled ping
        }
        if s == Strategy::PacedSpin && o.fifo {
            sleep_until(now_ns() + 50_000);
        }
        next_due = Some(match ping.seq {
            HELLO => o.t0,
            k => o.t0 + (k + 1) * PERIOD_NS,
        });
    }
    let (c0, w0) = start.unwrap_or((cpu_ns(), now_ns()));
    let pct = 100.0 * (cpu_ns() - c0) as f64 / (now_ns() - w0).max(1) as f64;
    println!("cpu_b={pct:.1}");
    Ok(())
}

fn run_a(o: &Opts) -> Res<()> {
    let p = Ports::open(&o.svc, false)?;
    let s = o.strategy;
    let t0 = now_ns() + SEC_NS;
    let mut cmd = Command::new(std::env::current_exe()?);
    cmd.args(["--role", "b", "--strategy", s.name(), "--svc", &o.svc]);
    cmd.args([
        "--t0",
        &t0.to_string(),
        "--margin-us",
        &(o.margin_ns / 1000).to_string(),
    ]);
    cmd.args(["--cores", &format!("{},{}", o.cores.0, o.cores.1)]);
    if o.fifo {
        cmd.arg("--fifo");
    }
    // Spawn before A turns FIFO: the child inherits policy and CPU mask at fork.
    let child = cmd.stdout(Stdio::piped()).spawn()?;
    let fifo = setup_rt(o.cores.0, o.fifo, "A");

    // Handshake: B's subscriber may not exist yet (history 0), so repeat until echoed.
    let hs_end = now_ns() + 10 * SEC_NS;
    loop {
        p.send(HELLO, now_ns(), true)?;
        if let Some(pong) = p.wait_event(now_ns() + 20_000_000)? {
            if pong.seq == HELLO {
                break;
            }
        }
        if now_ns() > hs_end {
            return Err("A: B did not answer the handshake".into());
        }
    }
    if s.paced() {
        if now_ns() + PERIOD_NS > t0 {
            eprintln!("A: warning: handshake finished after t0; first pings are late");
        }
        sleep_until(t0);
    }

    let mut hist = Histogram::<u64>::new(3)?;
    let (c0, w0) = (cpu_ns(), now_ns());
    for k in 0..o.count as u64 {
        if fifo && matches!(s, Strategy::PacedHybridWarm | Strategy::PacedSpin) {
            let due = t0 + k * PERIOD_NS;
            sleep_until(due.saturating_sub(o.margin_ns));
            p.warm();
            while now_ns() < due {
                core::hint::spin_loop();
            }
        } else if s.paced() {
            sleep_until(t0 + k * PERIOD_NS);
        }
        let stamp = now_ns();
        // hybrid: sent silently, as `quadloop run` does; B is woken only if it has not
        // answered within its poll window (a notification costs the sender 14–20 µs)
        let hybrid = matches!(s, Strategy::PacedHybrid | Strategy::PacedHybridWarm);
        p.send(k, stamp, !hybrid && !s.b_spins())?;
        let deadline = stamp + SEC_NS;
        let mut woken = !hybrid;
        let rt = loop {
            let got = match s {
                Strategy::Spin | Strategy::PacedSpin => p.poll_until(deadline)?,
                _ if !woken => match p.poll_until(stamp + 2 * o.margin_ns)? {
                    Some(pong) => Some(pong),
                    None => {
                        p.notifier.notify()?;
                        woken = true;
                        p.wait_event(deadline)?
                    }
                },
                _ => p.wait_event(deadline)?,
            };
            match got {
                Some(pong) if pong.seq == k => {
                    let rt = now_ns() - pong.stamp_ns;
                    if hybrid {
                        p.listener.try_wait(|_| {})?; // B's notification, had by polling
                    }
                    break rt;
                }
                Some(_) => continue, // a late handshake echo
                None => return Err(format!("A: no pong for seq {k}").into()),
            }
        };
        if k as usize >= WARMUP {
            hist.record(rt)?;
        }
    }
    let cpu_a = 100.0 * (cpu_ns() - c0) as f64 / (now_ns() - w0).max(1) as f64;
    p.send(BYE, now_ns(), true)?;
    let out = child.wait_with_output()?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let cpu_b = stdout
        .lines()
        .find_map(|l| l.strip_prefix("cpu_b="))
        .unwrap_or("?");
    if !out.status.success() {
        eprintln!("A: warning: B exited with {}", out.status);
    }
    let q = |x: f64| hist.value_at_quantile(x) as f64 / 1000.0;
    println!(
        "strategy={} rt={} count={} p50_us={:.1} p90_us={:.1} p99_us={:.1} p999_us={:.1} \
         max_us={:.1} cpu_a={cpu_a:.1}% cpu_b={cpu_b}%",
        s.name(),
        if fifo { "fifo" } else { "other" },
        hist.len(),
        q(0.5),
        q(0.9),
        q(0.99),
        q(0.999),
        hist.max() as f64 / 1000.0,
    );
    Ok(())
}

fn main() -> Res<()> {
    let o = parse_opts()?;
    if o.role_b {
        run_b(&o)
    } else {
        run_a(&o)
    }
}
