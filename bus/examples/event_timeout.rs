//! How far past its timeout an iceoryx2 listener's timed wait returns when nothing comes:
//! the bound on a blocked wait's give-up time. Not a test. Measured here (2026-12-13):
//! 6–12 ms late at p50 for timeouts of 0.2–2 ms, so a real-time plant blocked on a command
//! that never comes overruns by several ticks (counted as overruns). A ppoll on the
//! listener's file descriptor returns 30–70 µs late instead, which is what `bus::ports`
//! now blocks in.
//!
//! `cargo run --release -p bus --example event_timeout`

use bus::clock::monotonic_ns;
use bus::names::ServiceNames;
use bus::ports::{Bus, WaitStrategy};
use bus::SensorSample;

fn main() {
    let names = ServiceNames::new(&format!("event-timeout-{}", std::process::id())).unwrap();
    let bus = Bus::open(names, "listener").unwrap();
    let _publisher = bus.publisher::<SensorSample>().unwrap();
    let sub = bus.subscriber::<SensorSample>(8, true).unwrap();
    bus::rt::setup(bus::rt::RtPolicy::Other, 0, Some(1));
    for timeout_us in [200u64, 500, 800, 2000] {
        let mut late = Vec::new();
        for _ in 0..300 {
            let give_up = monotonic_ns() + timeout_us * 1000;
            let got = sub.wait(WaitStrategy::Event, None, give_up, |s| {
                s.try_recv().ok().flatten()
            });
            assert!(got.is_none());
            late.push(monotonic_ns() - give_up);
        }
        late.sort_unstable();
        let q = |p: f64| late[((late.len() - 1) as f64 * p) as usize] as f64 / 1000.0;
        println!(
            "timeout {timeout_us:>5} us: returned late by p50 {:.1} p90 {:.1} p99 {:.1} max {:.1} us",
            q(0.5),
            q(0.9),
            q(0.99),
            q(1.0)
        );
    }
}
