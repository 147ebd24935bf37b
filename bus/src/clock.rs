//! The tick clock: CLOCK_MONOTONIC nanoseconds, comparable across the processes of one host,
//! and absolute sleeps to the deadlines t0 + k · dt (docs/design.md, "Time").

/// [ns] The tick period, 1 ms.
pub const DT_NS: u64 = 1_000_000;

/// [ns] CLOCK_MONOTONIC now.
#[inline]
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes the timespec it is given; CLOCK_MONOTONIC always exists.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns` (clock_nanosleep, TIMER_ABSTIME), so
/// that lateness does not accumulate from tick to tick. Returns at once if it has passed.
#[inline]
pub fn sleep_until(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: a valid absolute timespec; a null remainder is allowed with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            return;
        }
    }
}

/// Polls the clock until `t_ns`.
#[inline]
pub fn spin_until(t_ns: u64) {
    while monotonic_ns() < t_ns {
        std::hint::spin_loop();
    }
}

/// The schedule of a real-time run: tick k is due at t0 + k · dt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickClock {
    /// [ns] CLOCK_MONOTONIC of tick 0, the same for every process of a run.
    pub t0_ns: u64,
}

impl TickClock {
    /// [ns] When tick k is due.
    #[inline]
    pub fn deadline(&self, k: u64) -> u64 {
        self.t0_ns + k * DT_NS
    }

    /// [ns] The first half-tick point t0 + k · dt + dt/2 after `now_ns`: when a process off
    /// the loop's critical path (the reference, the logger) wakes, so that neither its
    /// timer interrupt nor its wake-up lands near a deadline, where the plant and the
    /// controller run.
    #[inline]
    pub fn next_mid_tick(&self, now_ns: u64) -> u64 {
        let first = self.t0_ns + DT_NS / 2;
        if now_ns < first {
            return first;
        }
        first + ((now_ns - first) / DT_NS + 1) * DT_NS
    }
}

/// How the processes keep time (docs/design.md, "Clocks").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ClockMode {
    /// Absolute deadlines t0 + k · dt.
    #[default]
    Realtime,
    /// The plant waits for command_k; as fast as the machine allows, deterministic.
    Lockstep,
}

impl ClockMode {
    pub const fn name(self) -> &'static str {
        match self {
            ClockMode::Realtime => "realtime",
            ClockMode::Lockstep => "lockstep",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sleeps_to_an_absolute_deadline() {
        let start = monotonic_ns();
        let deadline = start + 2_000_000;
        sleep_until(deadline);
        let woke = monotonic_ns();
        assert!(woke >= deadline, "woke {} ns early", deadline - woke);
        // a passed deadline returns at once
        let before = monotonic_ns();
        sleep_until(start);
        assert!(monotonic_ns() - before < 50_000_000);
    }

    #[test]
    fn deadlines_are_t0_plus_k_dt() {
        let c = TickClock { t0_ns: 5 };
        assert_eq!(c.deadline(0), 5);
        assert_eq!(c.deadline(3), 5 + 3 * DT_NS);
    }

    #[test]
    fn mid_ticks_are_halfway_between_deadlines_and_always_ahead() {
        let c = TickClock { t0_ns: 1_000 };
        let half = DT_NS / 2;
        assert_eq!(c.next_mid_tick(0), 1_000 + half);
        assert_eq!(c.next_mid_tick(1_000 + half - 1), 1_000 + half);
        // a mid-tick point itself: the next one
        assert_eq!(c.next_mid_tick(1_000 + half), 1_000 + half + DT_NS);
        assert_eq!(c.next_mid_tick(c.deadline(7)), c.deadline(7) + half);
        for now in [0, 999, 1_000, 123_456_789, 9 * DT_NS + 3] {
            let t = c.next_mid_tick(now);
            assert!(t > now && t - now <= DT_NS, "{now} → {t}");
            assert_eq!((t - 1_000) % DT_NS, half);
        }
    }
}
