//! How late an absolute sleep wakes on this machine, by sleep length, and what polling the
//! clock for the last stretch of each 1 ms tick buys and costs: the floor under every
//! timer-paced wait (the hybrid margin, the plant's tick). Not a test; prints one line a case.
//!
//! `cargo run --release -p bus --example timer_wakeup [fifo]`

use bus::clock::{monotonic_ns, sleep_until, spin_until};
use bus::rt::{cpu_time_s, setup, RtPolicy};

const ROUNDS: usize = 4000;

fn report(what: &str, mut late: Vec<u64>, cpu_s: f64, wall_ns: u64) {
    late.sort_unstable();
    let q = |p: f64| late[((late.len() - 1) as f64 * p) as usize] as f64 / 1000.0;
    println!(
        "{what:<28} late p50 {:>6.1} p90 {:>6.1} p99 {:>6.1} p99.9 {:>7.1} max {:>7.1} us  cpu {:>5.1} %",
        q(0.5),
        q(0.9),
        q(0.99),
        q(0.999),
        q(1.0),
        100.0 * cpu_s / (wall_ns as f64 * 1e-9)
    );
}

fn main() {
    // what every quadloop process does first: timer slack 1 ns, mlockall, core 1
    let policy = match std::env::args().nth(1).as_deref() {
        Some("fifo") => RtPolicy::Fifo,
        _ => RtPolicy::Other,
    };
    let rt = setup(policy, bus::rt::FIFO_PRIORITY, Some(1));
    println!("{rt:?}");
    for sleep_us in [1000u64, 300, 100, 20] {
        let (cpu0, wall0) = (cpu_time_s(), monotonic_ns());
        let mut late = Vec::with_capacity(ROUNDS);
        for _ in 0..ROUNDS {
            let deadline = monotonic_ns() + sleep_us * 1000;
            sleep_until(deadline);
            late.push(monotonic_ns() - deadline);
        }
        let what = format!("sleep {sleep_us} us");
        report(&what, late, cpu_time_s() - cpu0, monotonic_ns() - wall0);
    }
    // a 1 kHz schedule: one sleep to `spin_us` before each deadline, then poll the clock
    for spin_us in [0u64, 20, 50, 100, 200] {
        let (cpu0, wall0) = (cpu_time_s(), monotonic_ns());
        let mut late = Vec::with_capacity(ROUNDS);
        let t0 = monotonic_ns() + 1_000_000;
        for k in 0..ROUNDS as u64 {
            let deadline = t0 + k * 1_000_000;
            sleep_until(deadline - spin_us * 1000);
            spin_until(deadline);
            late.push(monotonic_ns().saturating_sub(deadline));
        }
        let what = format!("1 kHz, then spin {spin_us} us");
        report(&what, late, cpu_time_s() - cpu0, monotonic_ns() - wall0);
    }
}
