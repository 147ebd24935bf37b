//! How a process waits for a sample (`--wait`): the strategies, written once for every
//! transport. A transport offers two things: a non-blocking read of the next sample
//! ([`TopicSubscriber::try_recv`]) and a descriptor to block on until something may have
//! come ([`TopicSubscriber::block_once`]): the listener's socket on iceoryx2, the topic's own
//! socket on uds.

use super::{Topic, TopicSubscriber};
use crate::clock::{monotonic_ns, sleep_until, spin_until};

/// How a process waits for a sample (`--wait`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaitStrategy {
    /// Block on the topic's wake-up: no spinning.
    Event,
    /// Busy-poll the subscriber, bounded by the wait's deadline.
    Spin,
    /// Sleep to `margin_ns` before the sample is due, poll until 2 × margin after it is due
    /// (a sleep to a deadline already passed costs about 20 µs here, so it is skipped), then
    /// fall back to the event.
    Hybrid { margin_ns: u64 },
}

impl WaitStrategy {
    /// The default hybrid margin under SCHED_OTHER: 100 µs. With the warm-ups a process
    /// spins about its margin each tick (9–12 % of a core at 100 µs). A wider margin buys
    /// p99, but under SCHED_OTHER beside CPU hogs every µs spun is taken from the slice: 4 s
    /// of exp1 beside two hogs missed 200–530 ticks at 130 µs, once tipping over in the
    /// climb, against 210–290 at 100 µs and 80–110 at 30 µs.
    pub const DEFAULT_MARGIN_NS: u64 = 100_000;

    /// The default hybrid margin under SCHED_FIFO: 130 µs. Other work cannot take a FIFO
    /// process's time, so the wider margin costs only CPU: exp1, 20 s, four interleaved
    /// triples, sense-to-actuate p99 63.9 / 43.1 / 53.2 / 65.6 µs at 100 µs, 44.4 / 13.8 /
    /// 38.0 / 17.4 at 130 µs (11.7–12.2 % of a core each for the plant and the controller,
    /// against 8.7–9.7 %), 37.3 / 17.5 / 72.6 / 17.6 at 160 µs (15 %).
    pub const DEFAULT_MARGIN_FIFO_NS: u64 = 130_000;

    /// The default hybrid margin for a process running under `policy` (the one obtained).
    pub fn default_margin_ns(policy: crate::rt::RtPolicy) -> u64 {
        match policy {
            crate::rt::RtPolicy::Fifo => Self::DEFAULT_MARGIN_FIFO_NS,
            crate::rt::RtPolicy::Other => Self::DEFAULT_MARGIN_NS,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            WaitStrategy::Event => "event",
            WaitStrategy::Spin => "spin",
            WaitStrategy::Hybrid { .. } => "hybrid",
        }
    }

    /// [ns] How long before a known time a waiting process stops sleeping and warms up:
    /// the margin on `hybrid`, the default margin on `spin`; `event` never polls.
    fn lead_ns(self) -> Option<u64> {
        match self {
            WaitStrategy::Event => None,
            WaitStrategy::Spin => Some(Self::DEFAULT_MARGIN_NS),
            WaitStrategy::Hybrid { margin_ns } => Some(margin_ns),
        }
    }

    /// True if the strategy needs the topic's event.
    pub fn wakes(self) -> bool {
        !matches!(self, WaitStrategy::Spin)
    }

    /// Waits until CLOCK_MONOTONIC reaches `t_ns`: `event` sleeps to it; `spin` and `hybrid`
    /// sleep to a margin before it and poll the clock for the rest, so that a timer that
    /// wakes late by less than the margin (38 µs at p50 here, docs/realtime.md) costs nothing, and
    /// the process starts on time with its caches warm.
    ///
    /// `warm_up` runs once between the sleep and the polling (not on `event`): the moment to
    /// bring back into the cache what the process will touch at `t_ns`.
    pub fn wait_until(self, t_ns: u64, warm_up: impl FnOnce()) {
        let Some(lead_ns) = self.lead_ns() else {
            sleep_until(t_ns);
            return;
        };
        let wake_at = t_ns.saturating_sub(lead_ns);
        if wake_at > monotonic_ns() {
            sleep_until(wake_at);
        }
        warm_up();
        spin_until(t_ns);
    }
}

/// [ns] How long before its time [`sleep_until_warmed`] wakes to warm up: timer wake-ups
/// here are late by 38 µs at p50 (docs/realtime.md), so that most warm-ups land just before it.
pub const WARM_LEAD_NS: u64 = 50_000;

/// Sleeps until CLOCK_MONOTONIC reaches `t_ns` in two parts: to [`WARM_LEAD_NS`] before
/// it, then `warm_up`, then to `t_ns`. What `warm_up` touched is in the cache at `t_ns`,
/// and nothing spins: for a process that must not spin (under SCHED_OTHER beside other
/// work, the time spun is taken back as whole slices). If the first sleep woke past `t_ns`,
/// it warms up and returns.
///
/// The plant under SCHED_OTHER (exp1, 20 s, hybrid, three interleaved pairs): sensor hop
/// p50 / p90 1.8–2.6 / 3.7–6.3 µs with one sleep, 1.4 / 1.9–2.1 µs with this; sense-to-
/// actuate p50 3.5–4.8 → 3.2–3.4 µs, for 2.3–3.8 → 4.9–5.6 % of a core (a second wake-up a
/// tick). Beside two CPU hogs none of 16 runs diverged.
pub fn sleep_until_warmed(t_ns: u64, warm_up: impl FnOnce()) {
    let wake_at = t_ns.saturating_sub(WARM_LEAD_NS);
    if wake_at > monotonic_ns() {
        sleep_until(wake_at);
    }
    warm_up();
    sleep_until(t_ns);
}

/// [ns] The longest a blocked wait sleeps before it looks at the samples again.
const BLOCK_SLICE_NS: u64 = 250_000;

impl<T: Topic> TopicSubscriber<T> {
    /// Waits until `poll` returns Some, or CLOCK_MONOTONIC passes `give_up_ns`. `due_ns` is
    /// when the sample is expected (for the hybrid sleep), if known. `poll` reads the
    /// subscriber (and may keep what it reads).
    pub fn wait<R>(
        &self,
        strategy: WaitStrategy,
        due_ns: Option<u64>,
        give_up_ns: u64,
        poll: impl FnMut(&Self) -> Option<R>,
    ) -> Option<R> {
        self.wait_then(strategy, due_ns, give_up_ns, poll, || {}, || {})
    }

    /// [`wait`](Self::wait), calling `warm_up` once: after the hybrid sleep, or for `spin` the
    /// default margin before `due_ns` (at once if not known): the moment to bring back into
    /// the cache what the answer will touch (a publisher's send path,
    /// [`TopicPublisher::warm`](super::TopicPublisher::warm)); and `before_blocking` once if the wait is about to block on the event (after the
    /// hybrid poll window, or at once for `event`): the moment to wake the peer whose sample
    /// was sent silently.
    ///
    /// A sample had by polling leaves its wake-up queued: call
    /// [`drain_wake_ups`](Self::drain_wake_ups) once the answer is out (a syscall of a few
    /// µs, kept off the critical path), or the next blocking wait returns at once.
    pub fn wait_then<R>(
        &self,
        strategy: WaitStrategy,
        due_ns: Option<u64>,
        give_up_ns: u64,
        mut poll: impl FnMut(&Self) -> Option<R>,
        warm_up: impl FnOnce(),
        before_blocking: impl FnOnce(),
    ) -> Option<R> {
        if let Some(r) = poll(self) {
            return Some(r);
        }
        match strategy {
            WaitStrategy::Spin => {
                // warm up shortly before the sample is due, so that what it brought back is
                // still in the cache when the sample comes; at once if the time is not known
                if let Some((due, lead)) = due_ns.zip(strategy.lead_ns()) {
                    let warm_at = due.saturating_sub(lead).min(give_up_ns);
                    if let Some(r) = self.spin(warm_at, &mut poll) {
                        return Some(r);
                    }
                }
                warm_up();
                self.spin(give_up_ns, &mut poll)
            }
            WaitStrategy::Event => {
                before_blocking();
                self.block(give_up_ns, &mut poll)
            }
            WaitStrategy::Hybrid { margin_ns } => {
                if let Some(due) = due_ns {
                    let wake_at = due.saturating_sub(margin_ns).min(give_up_ns);
                    if wake_at > monotonic_ns() {
                        sleep_until(wake_at);
                        warm_up();
                    }
                }
                let spin_until = monotonic_ns()
                    .max(due_ns.unwrap_or(0))
                    .saturating_add(2 * margin_ns)
                    .min(give_up_ns);
                if let Some(r) = self.spin(spin_until, &mut poll) {
                    return Some(r);
                }
                before_blocking();
                self.block(give_up_ns, &mut poll)
            }
        }
    }

    fn spin<R>(&self, until_ns: u64, poll: &mut impl FnMut(&Self) -> Option<R>) -> Option<R> {
        poll_until(until_ns, || poll(self))
    }

    fn block<R>(&self, give_up_ns: u64, poll: &mut impl FnMut(&Self) -> Option<R>) -> Option<R> {
        let mut blocked = false;
        loop {
            // the time before the look, as in `poll_until`
            let now = monotonic_ns();
            if let Some(r) = poll(self) {
                // its wake-up stays queued for the caller's `drain_wake_ups`, after the answer
                return Some(r);
            }
            if now >= give_up_ns {
                return None;
            }
            if blocked {
                // woken (or timed out) with nothing to read: take the wake-up, or the
                // level-triggered wait would return at once again; then look once more, for
                // a sample whose wake-up was just taken
                self.drain_wake_ups();
                blocked = false;
                continue;
            }
            // in slices, so that a notification the socket might not show costs at most a
            // slice; an A/B with and without slices measured the same misses
            blocked = self.block_once((give_up_ns - now).min(BLOCK_SLICE_NS));
            if !blocked {
                sleep_until(now + 50_000);
            }
        }
    }
}

/// Busy-polls until `poll` returns Some, or CLOCK_MONOTONIC passes `until_ns`. The clock is
/// read before each look, so a sample that came before `until_ns` is always had, even by a
/// waiter preempted between its last look and the clock: looking first and reading the clock
/// after turned such a stall into a miss (spin, fifo, 45 s: command_k sent 1.6 µs after the
/// deadline, the plant off its vCPU for 1.5 ms from its last look, then past its give-up).
fn poll_until<R>(until_ns: u64, mut poll: impl FnMut() -> Option<R>) -> Option<R> {
    loop {
        let now = monotonic_ns();
        if let Some(r) = poll() {
            return Some(r);
        }
        if now >= until_ns {
            return None;
        }
        std::hint::spin_loop();
    }
}

/// Blocks until `fd` is readable (or hung up) or `timeout_ns` passed: ppoll, precise to the
/// timer (slack 1 ns), where SO_RCVTIMEO would round to jiffies.
pub(super) fn ppoll_readable(fd: libc::c_int, timeout_ns: u64) {
    ppoll_any_readable([fd, -1], timeout_ns);
}

/// [`ppoll_readable`] on up to two descriptors at once; a negative one is left out (ppoll
/// ignores it).
pub(super) fn ppoll_any_readable(fds: [libc::c_int; 2], timeout_ns: u64) {
    let mut pollfds = fds.map(|fd| libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    });
    let timeout = libc::timespec {
        tv_sec: (timeout_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (timeout_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: two valid pollfds, a valid timespec, no signal mask change.
    unsafe { libc::ppoll(pollfds.as_mut_ptr(), 2, &timeout, std::ptr::null()) };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_strategy_waits_until_the_time_and_no_longer_than_a_lenient_bound() {
        for strategy in [
            WaitStrategy::Event,
            WaitStrategy::Spin,
            WaitStrategy::Hybrid { margin_ns: 200_000 },
        ] {
            let t = monotonic_ns() + 2_000_000;
            let mut warmed = false;
            strategy.wait_until(t, || warmed = true);
            let woke = monotonic_ns();
            assert!(woke >= t, "{strategy:?}: {} ns early", t - woke);
            assert!(woke - t < 50_000_000, "{strategy:?}: {} ns late", woke - t);
            assert_eq!(warmed, strategy != WaitStrategy::Event, "{strategy:?}");
            // a time already passed returns at once
            let before = monotonic_ns();
            strategy.wait_until(before - 1_000_000, || {});
            assert!(monotonic_ns() - before < 50_000_000, "{strategy:?}");
        }
    }

    #[test]
    fn a_sample_that_came_in_time_is_had_by_a_waiter_stalled_past_its_give_up() {
        // the first look finds nothing and is stalled past the give-up; the sample came
        // meanwhile, before it
        let give_up = monotonic_ns() + 1_000_000;
        let mut looks = 0;
        let got = poll_until(give_up, || {
            looks += 1;
            if looks == 1 {
                sleep_until(give_up + 1_000_000);
                None
            } else {
                Some(looks)
            }
        });
        assert_eq!(got, Some(2));
        // nothing came: given up after one look past the time
        let mut looks = 0;
        let got: Option<()> = poll_until(monotonic_ns() + 100_000, || {
            looks += 1;
            None
        });
        assert!(got.is_none() && looks > 1);
    }

    #[test]
    fn a_warmed_sleep_warms_up_once_shortly_before_the_time_and_returns_after_it() {
        let t = monotonic_ns() + 2_000_000;
        let mut warmed_at = Vec::new();
        sleep_until_warmed(t, || warmed_at.push(monotonic_ns()));
        let woke = monotonic_ns();
        assert_eq!(warmed_at.len(), 1);
        // woken the lead before t (never early), and before t unless the timer was late
        assert!(
            warmed_at[0] + WARM_LEAD_NS >= t,
            "{} ns early",
            t - warmed_at[0]
        );
        assert!(woke >= t && woke - t < 50_000_000, "{woke} for {t}");
        // a time already passed: warmed, and back at once
        let before = monotonic_ns();
        let mut warmed = false;
        sleep_until_warmed(before - 1_000_000, || warmed = true);
        assert!(warmed && monotonic_ns() - before < 50_000_000);
    }
}
