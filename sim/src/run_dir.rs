//! The run directory (docs/design.md, "Run directory"): created first, filled as the run goes,
//! completed by `report.json`, written atomically once the run's record is whole. The figures,
//! `report.html` and `timeseries.mcap` come after it: they are drawn from what is already
//! on disk, and may be absent when drawing failed or the process ended first.

use logger::report::Report;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// A run directory being written.
#[derive(Debug)]
pub struct RunDir {
    path: PathBuf,
}

/// Where a run goes: `--out DIR`, or `runs/<scenario>-<UTC stamp>`, with `-2`, `-3`, … after
/// the stamp when a run of the same second already took it.
pub fn default_path(scenario: &str) -> PathBuf {
    default_path_with(scenario, "")
}

/// As [`default_path`] for a file of that name with `extension` (".toml").
pub fn default_file(scenario: &str, extension: &str) -> PathBuf {
    default_path_with(scenario, extension)
}

fn default_path_with(scenario: &str, extension: &str) -> PathBuf {
    let stamp = humantime::format_rfc3339_seconds(std::time::SystemTime::now())
        .to_string()
        .replace([':', '-'], "")
        .trim_end_matches('Z')
        .to_string();
    let base = format!("{scenario}-{stamp}");
    (1..)
        .map(|n| match n {
            1 => PathBuf::from("runs").join(format!("{base}{extension}")),
            n => PathBuf::from("runs").join(format!("{base}-{n}{extension}")),
        })
        .find(|path| !path.exists())
        .expect("some suffix is free")
}

/// Checks that `path` can become a run directory: absent, or an empty directory, so that no
/// run mixes its files with another's.
pub fn check_available(path: &Path) -> Result<(), String> {
    if path.exists() {
        if !path.is_dir() {
            return Err(format!(
                "{}: --out: exists and is not a directory",
                path.display()
            ));
        }
        let empty = fs::read_dir(path)
            .map_err(|e| format!("{}: --out: cannot read the directory: {e}", path.display()))?
            .next()
            .is_none();
        if !empty {
            return Err(format!(
                "{}: --out: the directory exists and is not empty",
                path.display()
            ));
        }
    }
    Ok(())
}

impl RunDir {
    /// Creates the directory; refuses one that [`check_available`] refuses.
    pub fn create(path: &Path) -> Result<Self, String> {
        check_available(path)?;
        fs::create_dir_all(path).map_err(|e| {
            format!(
                "{}: cannot create the output directory: {e}",
                path.display()
            )
        })?;
        Ok(Self {
            path: path.to_path_buf(),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The path of a file in the run directory.
    pub fn file(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    /// Writes `scenario.toml`: the scenario as it ran, every default written out
    /// ([`crate::closed_loop::as_ran`]).
    pub fn write_scenario(&self, scenario: &scenario::Scenario) -> io::Result<()> {
        self.write(
            "scenario.toml",
            &crate::closed_loop::as_ran(scenario).to_toml(),
        )
    }

    /// Writes a whole file.
    pub fn write(&self, name: &str, contents: &str) -> io::Result<()> {
        fs::write(self.file(name), contents)
    }

    /// Writes `report.md`, then `report.json` through a temporary file and a rename (a run
    /// directory with `report.json` is complete), and only then the figures, `report.html`
    /// and `timeseries.mcap` (`figures::render_run`; no plots when `plots` is false). The
    /// record so never depends on a figure or a conversion: one that fails is a warning on
    /// stderr, and a process killed while drawing (out of memory, say) leaves its report.
    pub fn complete(&self, report: &Report, plots: bool) -> io::Result<()> {
        self.write("report.md", &report.to_markdown())?;
        self.write_report(report)?;
        if let Err(e) = figures::render_run(&self.path, report, &self.path, plots) {
            eprintln!("quadloop: warning: figures not drawn: {e}");
        }
        Ok(())
    }

    /// `report.md`, then `report.json`, without figures (a campaign's passed case).
    pub fn complete_report_only(&self, report: &Report) -> io::Result<()> {
        self.write("report.md", &report.to_markdown())?;
        self.write_report(report)
    }

    /// `report.json`, atomically: a temporary file, then a rename.
    fn write_report(&self, report: &Report) -> io::Result<()> {
        let json = serde_json::to_string_pretty(report).map_err(io::Error::other)?;
        let tmp = self.file(".report.json.tmp");
        fs::write(&tmp, json + "\n")?;
        fs::rename(&tmp, self.file("report.json"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::time::{Duration, Instant};

    /// The report of a short exp1, flown in-process.
    fn short_report() -> Report {
        let mut scenario = crate::scenarios::built_in("exp1").unwrap().unwrap();
        scenario.duration = 0.05;
        crate::flight::evaluate(&scenario)
    }

    /// Waits up to `limit` for `path` to exist; returns its text.
    fn wait_for(path: &Path, limit: Duration) -> Option<String> {
        let start = Instant::now();
        while start.elapsed() < limit {
            if let Ok(text) = fs::read_to_string(path) {
                return Some(text);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }

    /// `timeseries.csv` is a FIFO, so the figures block on it as a figure that never ends
    /// would (or a process killed while drawing): `report.json` must be there all the same.
    /// Then the FIFO gives them a corrupt file, which fails them with a warning.
    #[test]
    fn report_json_is_written_before_the_figures_and_survives_their_failure() {
        let path = std::env::temp_dir().join(format!("quadloop-run-dir-{}", std::process::id()));
        let _ = fs::remove_dir_all(&path);
        let dir = RunDir::create(&path).unwrap();
        let csv = dir.file("timeseries.csv");
        let c_path = std::ffi::CString::new(csv.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo on a NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
        let report = short_report();
        let expected = serde_json::to_string_pretty(&report).unwrap() + "\n";
        let worker = std::thread::spawn(move || dir.complete(&report, true));
        let seen = wait_for(&path.join("report.json"), Duration::from_secs(10));
        // opening for writing waits for the figures' reader; closing ends their file
        let mut fifo = fs::OpenOptions::new().write(true).open(&csv).unwrap();
        fifo.write_all(b"t,x\n0,not a number\n").unwrap();
        drop(fifo);
        let result = worker.join().unwrap();
        assert_eq!(
            seen.as_deref(),
            Some(expected.as_str()),
            "report.json, whole, while the figures were still waiting"
        );
        assert!(
            result.is_ok(),
            "a figure's failure is a warning: {result:?}"
        );
        assert!(path.join("report.md").is_file());
        assert!(!path.join("report.html").exists(), "the figures did fail");
        assert!(!path.join(".report.json.tmp").exists());
        fs::remove_dir_all(&path).unwrap();
    }
}
