//! A long run fits in memory (issue 14: a day-long soak must fit on the machine): the peak
//! RSS of `quadloop sim` with the default recording and figures does not grow with the run's
//! length. The figures read `timeseries.csv` into a bounded summary, the MCAP conversion goes
//! row by row, and nothing else keeps per-tick data; before, the figures held every row
//! (about 640 bytes a tick: 190 MB for 300 s, tens of GB for a day).

mod common;

use common::{serial, text, TempDir, BIN};
use std::fs;
use std::process::{Command, Stdio};

/// Runs `quadloop sim exp1 --duration <seconds>` into `dir`, checks that it completed with
/// its figures, removes its run directory (hundreds of MB) and returns its peak RSS in KiB,
/// from `wait4`'s rusage of that one child.
// wait4 reaps the child (std's `wait` has no rusage), which clippy cannot see
#[allow(clippy::zombie_processes)]
fn sim_peak_rss_kib(dir: &TempDir, seconds: u32) -> i64 {
    let out = dir.join(&format!("run-{seconds}"));
    let log = dir.join(&format!("stderr-{seconds}"));
    let child = Command::new(BIN)
        .args(["sim", "exp1", "--duration", &seconds.to_string(), "--out"])
        .arg(&out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(fs::File::create(&log).unwrap())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: all-zero is a valid rusage.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: wait4 on our own child with valid out-pointers; the child is not waited on
    // elsewhere (std's Child does not wait when dropped).
    assert_eq!(unsafe { libc::wait4(pid, &mut status, 0, &mut usage) }, pid);
    let stderr = text(&fs::read(&log).unwrap());
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "sim {seconds} s: status {status:#x}\n{stderr}"
    );
    for file in [
        "report.json",
        "report.html",
        "position.png",
        "timeseries.mcap",
    ] {
        assert!(
            out.join(file).is_file(),
            "sim {seconds} s: no {file}\n{stderr}"
        );
    }
    fs::remove_dir_all(&out).unwrap();
    usage.ru_maxrss
}

#[test]
fn a_long_sim_peaks_at_the_memory_of_a_short_one() {
    let _serial = serial();
    let dir = TempDir::new("long-runs");
    let short = sim_peak_rss_kib(&dir, 30);
    let long = sim_peak_rss_kib(&dir, 300);
    println!(
        "peak RSS of quadloop sim exp1 with figures: {:.1} MiB for 30 s, {:.1} MiB for 300 s",
        short as f64 / 1024.0,
        long as f64 / 1024.0
    );
    assert!(
        long < 150 * 1024,
        "300 s peaked at {long} KiB; issue 14 allows 150 MiB"
    );
    assert!(
        long - short < 32 * 1024,
        "the peak grows with the run's length: {short} KiB for 30 s, {long} KiB for 300 s"
    );
}
