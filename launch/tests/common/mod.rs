//! Helpers of the tests that start `quadloop` processes: the host-wide lock that runs them
//! one at a time, temporary run directories, and reading what a run wrote; [`junit`] checks a
//! JUnit report against `schemas/junit.xsd`.
#![allow(dead_code)] // each test file uses its own share

pub mod junit;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

pub const BIN: &str = env!("CARGO_BIN_EXE_quadloop");

/// Holds the host-wide lock of the process tests (flock, released on drop).
pub struct Serial {
    _lock: fs::File,
}

pub fn serial() -> Serial {
    use std::os::unix::io::AsRawFd;
    let file = fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(std::env::temp_dir().join("quadloop-process-tests.lock"))
        .unwrap();
    // SAFETY: flock on an open file descriptor.
    assert_eq!(unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX) }, 0);
    Serial { _lock: file }
}

/// A fresh directory for one test, removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(test: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("quadloop-proc-{test}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path).unwrap();
        Self(path)
    }
    pub fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

pub fn quadloop(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

pub fn report(dir: &Path) -> serde_json::Value {
    let text = fs::read_to_string(dir.join("report.json"))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    serde_json::from_str(&text).unwrap()
}

/// Every number under `metrics` of a report, with its path, as f64 bits (invariant I1's
/// comparisons).
pub fn metric_bits(r: &serde_json::Value) -> Vec<(String, u64)> {
    fn walk(prefix: String, v: &serde_json::Value, out: &mut Vec<(String, u64)>) {
        match v {
            serde_json::Value::Object(m) => m
                .iter()
                .for_each(|(k, v)| walk(format!("{prefix}.{k}"), v, out)),
            serde_json::Value::Number(n) => out.push((prefix, n.as_f64().unwrap().to_bits())),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("metrics".into(), &r["metrics"], &mut out);
    out
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The run's service names from `events.log`'s first line, `start: namespace <run id>, …`.
pub fn run_names(log: &str) -> bus::names::ServiceNames {
    let first = log.lines().next().expect("a first line");
    let run = first
        .split("start: namespace ")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .unwrap_or_else(|| panic!("first line {first:?}"));
    bus::names::ServiceNames::new(run).unwrap()
}

/// Waits for `child` to end, calling `meanwhile` between looks; fails the test past
/// `limit_s` (a run that hangs).
pub fn until_exit(
    child: &mut std::process::Child,
    limit_s: u64,
    mut meanwhile: impl FnMut(),
) -> std::process::ExitStatus {
    let started = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(limit_s),
            "the run hangs"
        );
        meanwhile();
    }
}

/// Waits until `events.log` in `run` has a line containing `needle`; returns the log.
pub fn wait_for_event(run: &Path, needle: &str) -> String {
    let started = Instant::now();
    loop {
        if let Ok(log) = fs::read_to_string(run.join("events.log")) {
            if log.contains(needle) {
                return log;
            }
        }
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "no {needle:?} in events.log"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Exp. 1 with `faults` appended, written into `dir`.
pub fn exp1_with(dir: &TempDir, faults: &str) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/exp1.toml");
    let text = std::fs::read_to_string(base).unwrap();
    let path = dir.join("scenario.toml");
    std::fs::write(&path, format!("{text}\n{faults}\n")).unwrap();
    path
}

/// Says on the test's output (shown with `--nocapture`, and with a failing test's output)
/// that a test's main check did not run, and why: a check the machine does not allow is
/// never passed quietly.
pub fn skipped(check: &str, why: &str) {
    eprintln!("SKIPPED main check: {check}: {why}");
}

/// Whether this machine lets a thread of ours take SCHED_FIFO at the priority the plant and
/// the controller ask for (`bus::rt::FIFO_PRIORITY`); `Err` says why not. Tried on a
/// thread of its own, which ends at once.
pub fn fifo_permitted() -> Result<(), String> {
    std::thread::spawn(|| {
        let param = libc::sched_param {
            sched_priority: bus::rt::FIFO_PRIORITY,
        };
        // SAFETY: pid 0 is the calling thread; param is a valid sched_param.
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
            Ok(())
        } else {
            Err(format!(
                "SCHED_FIFO {} refused: {}",
                bus::rt::FIFO_PRIORITY,
                std::io::Error::last_os_error()
            ))
        }
    })
    .join()
    .unwrap()
}

/// A run's `timeseries.csv`: its header and each row, as text and as numbers, by tick
/// (t / DT).
pub struct Series {
    pub header: Vec<String>,
    pub rows: std::collections::BTreeMap<u64, String>,
    values: std::collections::BTreeMap<u64, Vec<f64>>,
}

impl Series {
    pub fn read(dir: &Path) -> Self {
        let path = dir.join("timeseries.csv");
        let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        assert_eq!(header[0], "t");
        let (mut rows, mut values) = (Default::default(), Default::default());
        for line in lines {
            let v: Vec<f64> = line.split(',').map(|f| f.parse().unwrap()).collect();
            let k = (v[0] / bus::DT).round() as u64;
            std::collections::BTreeMap::insert(&mut rows, k, line.to_string());
            std::collections::BTreeMap::insert(&mut values, k, v);
        }
        Self {
            header,
            rows,
            values,
        }
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in timeseries.csv"))
    }

    /// Column `column` of tick `k`'s row.
    pub fn value(&self, k: u64, column: usize) -> f64 {
        self.values[&k][column]
    }
}

/// The repository's root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The examples' Python venv with the pinned iceoryx2 package, made if needed by
/// `examples/python/venv.sh` (under `target/`); call it with the process tests' lock held,
/// so that two tests do not make it at once.
pub fn python_venv() -> PathBuf {
    let o = Command::new(repo_root().join("examples/python/venv.sh"))
        .output()
        .expect("examples/python/venv.sh runs");
    assert!(
        o.status.success(),
        "could not make the Python environment (python3 and PyPI are needed):\n{}",
        text(&o.stderr)
    );
    PathBuf::from(text(&o.stdout).trim())
}

/// A launch file in `dir` whose controller is `examples/python/faulty_controller.py` with
/// `mistake` (`layout`, `seq`, `silent`, `crash`, `nan`, `slow`), and the `[controller]`
/// keys of `extra`; its path.
pub fn faulty_launch_file(dir: &TempDir, mistake: &str, extra: &str) -> String {
    let script = repo_root().join("examples/python/faulty_controller.py");
    let path = dir.join(&format!("faulty-{mistake}.toml"));
    std::fs::write(
        &path,
        format!(
            "[controller]\ncommand = [\"python3\", {:?}, \"--mistake\", \"{mistake}\"]\nready_timeout = 5.0\n{extra}\n",
            script.display().to_string()
        ),
    )
    .unwrap();
    path.to_str().unwrap().to_string()
}

/// `quadloop args` with the venv's python3 first on PATH, as the examples' launch files
/// expect.
pub fn run_with_venv(venv: &Path, args: &[&str]) -> Output {
    let path = format!(
        "{}:{}",
        venv.join("bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new(BIN)
        .args(args)
        .env("PATH", path)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}
