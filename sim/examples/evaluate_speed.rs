//! The time of one in-process run, the unit of a campaign: `sim::evaluate` of a
//! built-in scenario, repeated. Prints the minimum and median per run of the wall time and
//! of the thread's CPU time (which a busy machine disturbs less).
//!
//! Run: `cargo run --release -p sim --example evaluate_speed -- [SCENARIO] [RUNS]`

use std::hint::black_box;
use std::time::Instant;

/// [s] CPU time of the calling thread.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid clock id and a pointer to a timespec that lives across the call
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime");
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// "min x ms, median y ms" of `ms`.
fn summary(mut ms: Vec<f64>) -> String {
    ms.sort_by(f64::total_cmp);
    format!("min {:.2} ms, median {:.2} ms", ms[0], ms[ms.len() / 2])
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "exp1".into());
    let runs: usize = args
        .next()
        .map_or(20, |n| n.parse().expect("RUNS: a number"));
    let scenario = sim::scenarios::built_in(&name)
        .unwrap_or_else(|| panic!("no built-in scenario {name}"))
        .expect("a valid built-in scenario");
    let (wall, cpu): (Vec<f64>, Vec<f64>) = (0..runs)
        .map(|_| {
            let (started, cpu_started) = (Instant::now(), thread_cpu_s());
            black_box(sim::evaluate(black_box(&scenario)));
            let cpu = thread_cpu_s() - cpu_started;
            (started.elapsed().as_secs_f64() * 1e3, cpu * 1e3)
        })
        .unzip();
    println!(
        "{name}: {runs} runs; per run wall {}; cpu {}",
        summary(wall),
        summary(cpu)
    );
}
