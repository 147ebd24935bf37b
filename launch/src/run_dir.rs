//! The run directory (docs/design.md, "Run directory"): created first, filled as the run goes,
//! completed by `report.json`, written last and atomically.

use logger::report::Report;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// A run directory being written.
#[derive(Debug)]
pub struct RunDir {
    path: PathBuf,
}

/// Where a run goes: `--out DIR`, or `runs/<scenario>-<UTC stamp>`.
pub fn default_path(scenario: &str) -> PathBuf {
    let stamp = humantime::format_rfc3339_seconds(std::time::SystemTime::now())
        .to_string()
        .replace([':', '-'], "")
        .trim_end_matches('Z')
        .to_string();
    PathBuf::from("runs").join(format!("{scenario}-{stamp}"))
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

    /// Writes a whole file.
    pub fn write(&self, name: &str, contents: &str) -> io::Result<()> {
        fs::write(self.file(name), contents)
    }

    /// Writes `report.md`, the figures and `report.html` (`figures::render_run`; no plots
    /// when `plots` is false), then `report.json` through a temporary file and a rename: a run
    /// directory with `report.json` is complete. Figures that cannot be drawn are a warning on
    /// stderr, never a lost run.
    pub fn complete(&self, report: &Report, plots: bool) -> io::Result<()> {
        self.write("report.md", &report.to_markdown())?;
        if let Err(e) = figures::render_run(&self.path, report, &self.path, plots) {
            eprintln!("quadloop: warning: figures not drawn: {e}");
        }
        let json = serde_json::to_string_pretty(report).map_err(io::Error::other)?;
        let tmp = self.file(".report.json.tmp");
        fs::write(&tmp, json + "\n")?;
        fs::rename(&tmp, self.file("report.json"))
    }
}
