//! The preflight: what a host gives a real-time loop, measured in a few seconds before
//! anyone waits on a run (`quadloop host check`; a real-time `run` does a short one first).
//!
//! It measures the 1 kHz timer's wake-up latency under the policy a run would get (a
//! thread that sleeps to absolute deadlines 1 ms apart, as the plant does), the steal over
//! the check, whether SCHED_FIFO is permitted, the cores, and the CPU's effective clock (a
//! chain of dependent adds, one a cycle, as `bench/host_clock.c`: VMs have no cpufreq).
//!
//! The host is fit when the wake-ups are late by at most half a tick at p99 and by at most
//! the run rule's longest stall ([`crate::THRESHOLDS`]), and the steal is within the run
//! rule's threshold. The clock and the cores are told, not judged: they explain a verdict.

use crate::THRESHOLDS;
use bus::clock::{monotonic_ns, sleep_until, DT_NS};
use bus::rt::{steal_ticks, RtPolicy, FIFO_PRIORITY};
use serde::{Deserialize, Serialize};

/// [ns] The wake-up latency at p99 above which a host cannot keep the loop's time: half a
/// tick, the delay that makes a deadline miss a host stall.
pub const WAKEUP_P99_LIMIT_NS: u64 = 500_000;

/// How long the preflight measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Length {
    /// [ticks] timer wake-ups at 1 kHz.
    pub wakeups: u64,
    /// Dependent adds of the clock measurement.
    pub adds: u64,
}

/// `quadloop host check`: 3 s of wake-ups, 400 M adds (about 0.15 s at 3 GHz).
pub const FULL: Length = Length {
    wakeups: 3000,
    adds: 400_000_000,
};

/// What a real-time `run` measures first: 0.3 s.
pub const SHORT: Length = Length {
    wakeups: 300,
    adds: 50_000_000,
};

/// What the preflight measured, and its verdict; `report.json`'s `host.preflight` and
/// `quadloop host check --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreflightSummary {
    pub fit: bool,
    /// One line: the verdict's figures, each failed limit named.
    pub reason: String,
    /// The policy the wake-ups were measured under: "fifo" or "other".
    pub policy: String,
    pub fifo_permitted: bool,
    /// CPUs online.
    pub cores: usize,
    pub wakeups: u64,
    /// [µs] lateness of the wake-ups after their deadline.
    pub wakeup_p50_us: f64,
    pub wakeup_p99_us: f64,
    pub wakeup_max_us: f64,
    /// [%] steal of the host's CPU time over the check; null if `/proc/stat` is unreadable.
    pub steal_percent: Option<f64>,
    /// [G adds/s ≈ GHz] the clock this CPU gave the check.
    pub effective_clock_ghz: f64,
    /// [s] how long the check took.
    pub wall_s: f64,
}

/// Measures the host for `length`, the wake-ups under `policy` (SCHED_OTHER when SCHED_FIFO
/// is refused: what a run would get).
pub fn check(policy: RtPolicy, length: Length) -> PreflightSummary {
    let start = monotonic_ns();
    let steal_start = steal_ticks();
    let fifo_permitted = fifo_permitted();
    let policy = if fifo_permitted {
        policy
    } else {
        RtPolicy::Other
    };
    let mut lateness = wakeup_lateness(policy, length.wakeups);
    let effective_clock_ghz = effective_clock_ghz(length.adds);
    let wall_s = (monotonic_ns() - start) as f64 * 1e-9;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let steal_percent = steal_start
        .zip(steal_ticks())
        .map(|(a, b)| 100.0 * ticks_to_s(b.saturating_sub(a)) / (wall_s * cores as f64));
    lateness.sort_unstable();
    let at = |q: f64| {
        let i = ((lateness.len() as f64 * q) as usize).min(lateness.len().saturating_sub(1));
        lateness.get(i).map_or(0.0, |ns| *ns as f64 * 1e-3)
    };
    let mut summary = PreflightSummary {
        fit: true,
        reason: String::new(),
        policy: policy.name().into(),
        fifo_permitted,
        cores,
        wakeups: length.wakeups,
        wakeup_p50_us: at(0.5),
        wakeup_p99_us: at(0.99),
        wakeup_max_us: lateness.last().map_or(0.0, |ns| *ns as f64 * 1e-3),
        steal_percent,
        effective_clock_ghz,
        wall_s,
    };
    judge(&mut summary);
    summary
}

/// [s] `ticks` of `/proc/stat` (USER_HZ).
fn ticks_to_s(ticks: u64) -> f64 {
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
    ticks as f64 / hz
}

/// Sets the verdict and its reason from the figures.
fn judge(s: &mut PreflightSummary) {
    let p99_limit_us = WAKEUP_P99_LIMIT_NS as f64 * 1e-3;
    let max_limit_us = THRESHOLDS.longest_stall_ms * 1e3;
    let mut failed = Vec::new();
    if s.wakeup_p99_us > p99_limit_us {
        failed.push(format!(
            "the 1 kHz timer wakes {:.0} µs late at p99 (limit {p99_limit_us:.0} µs)",
            s.wakeup_p99_us
        ));
    }
    if s.wakeup_max_us > max_limit_us {
        failed.push(format!(
            "one wake-up came {:.1} ms late (limit {:.0} ms)",
            s.wakeup_max_us * 1e-3,
            THRESHOLDS.longest_stall_ms
        ));
    }
    if let Some(steal) = s.steal_percent.filter(|p| *p > THRESHOLDS.steal_percent) {
        failed.push(format!(
            "the hypervisor took {steal:.1} % of the CPU time as steal (limit {} %)",
            THRESHOLDS.steal_percent
        ));
    }
    s.fit = failed.is_empty();
    s.reason = if s.fit {
        format!(
            "wake-ups {:.0} µs late at p99, {:.1} ms at most, steal {}: within the limits",
            s.wakeup_p99_us,
            s.wakeup_max_us * 1e-3,
            s.steal_percent
                .map_or("unknown".to_string(), |p| format!("{p:.1} %"))
        )
    } else {
        failed.join("; ")
    };
}

/// Whether this process may make a thread SCHED_FIFO: tried on a thread of its own, which
/// then ends.
fn fifo_permitted() -> bool {
    std::thread::spawn(|| {
        let param = libc::sched_param { sched_priority: 1 };
        // SAFETY: pid 0 is this thread; param is a valid sched_param.
        unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0 }
    })
    .join()
    .unwrap_or(false)
}

/// [ns] How late each of `n` wake-ups at 1 kHz came after its deadline, on a thread of
/// `policy` (at the loop's priority) with a timer slack of 1 ns, as a run's plant sleeps.
fn wakeup_lateness(policy: RtPolicy, n: u64) -> Vec<u64> {
    std::thread::spawn(move || {
        if policy == RtPolicy::Fifo {
            let param = libc::sched_param {
                sched_priority: FIFO_PRIORITY,
            };
            // SAFETY: pid 0 is this thread; param is a valid sched_param.
            unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
        }
        // SAFETY: prctl(PR_SET_TIMERSLACK) takes a plain integer argument.
        unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong) };
        let mut lateness = Vec::with_capacity(n as usize);
        let t0 = monotonic_ns() + DT_NS;
        for k in 0..n {
            let deadline = t0 + k * DT_NS;
            sleep_until(deadline);
            lateness.push(monotonic_ns().saturating_sub(deadline));
        }
        lateness
    })
    .join()
    .unwrap_or_default()
}

/// [G adds/s] `n` dependent integer adds over the time they took: one a cycle on x86-64 and
/// AArch64, so the clock [GHz] this CPU gave the thread (turbo, a busy SMT sibling and a
/// hypervisor's time slicing all show); 0 on other architectures.
fn effective_clock_ghz(n: u64) -> f64 {
    let start = monotonic_ns();
    let done = dependent_adds(n);
    let s = (monotonic_ns() - start) as f64 * 1e-9;
    if done == 0 || s <= 0.0 {
        0.0
    } else {
        done as f64 / s * 1e-9
    }
}

/// Runs `n` dependent adds; returns how many ran (0 where the architecture has none here).
#[allow(unused_mut, unused_variables)]
fn dependent_adds(n: u64) -> u64 {
    let mut x: u64 = 1;
    #[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
    {
        for _ in 0..n {
            // SAFETY: one register add, no memory, no flags relied upon.
            #[cfg(target_arch = "x86_64")]
            unsafe {
                std::arch::asm!("add {0}, 1", inout(reg) x, options(nomem, nostack));
            }
            // SAFETY: as above.
            #[cfg(target_arch = "aarch64")]
            unsafe {
                std::arch::asm!("add {0}, {0}, #1", inout(reg) x, options(nomem, nostack));
            }
        }
        std::hint::black_box(x);
        return n;
    }
    #[allow(unreachable_code)]
    0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(p99_us: f64, max_us: f64, steal: Option<f64>) -> PreflightSummary {
        let mut s = PreflightSummary {
            fit: true,
            reason: String::new(),
            policy: "other".into(),
            fifo_permitted: true,
            cores: 2,
            wakeups: 3000,
            wakeup_p50_us: 60.0,
            wakeup_p99_us: p99_us,
            wakeup_max_us: max_us,
            steal_percent: steal,
            effective_clock_ghz: 3.0,
            wall_s: 3.2,
        };
        judge(&mut s);
        s
    }

    #[test]
    fn the_verdict_names_each_limit_passed() {
        assert!(summary(300.0, 2_000.0, Some(0.1)).fit);
        let late = summary(900.0, 2_000.0, Some(0.1));
        assert!(
            !late.fit && late.reason.contains("at p99"),
            "{}",
            late.reason
        );
        let frozen = summary(300.0, 80_000.0, Some(0.1));
        assert!(
            !frozen.fit && frozen.reason.contains("ms late"),
            "{}",
            frozen.reason
        );
        let stolen = summary(300.0, 2_000.0, Some(60.0));
        assert!(
            !stolen.fit && stolen.reason.contains("steal"),
            "{}",
            stolen.reason
        );
        assert!(summary(300.0, 2_000.0, None).fit);
    }

    #[test]
    fn a_short_check_measures_every_figure() {
        let s = check(
            RtPolicy::Other,
            Length {
                wakeups: 50,
                adds: 1_000_000,
            },
        );
        assert_eq!(s.wakeups, 50);
        assert!(s.cores >= 1);
        assert!(s.wakeup_p50_us <= s.wakeup_p99_us && s.wakeup_p99_us <= s.wakeup_max_us);
        // 50 wake-ups 1 ms apart
        assert!(s.wall_s >= 0.049, "{}", s.wall_s);
        if cfg!(any(target_arch = "x86_64", target_arch = "aarch64")) {
            assert!(s.effective_clock_ghz > 0.0);
        }
        assert_eq!(s.policy, "other");
    }
}
