//! Reading what a run wrote: `report.json`, `timeseries.csv` (columns by name, bounded:
//! [`crate::timeseries`]) and `latency/<figure>.hgrm` (HdrHistogram's percentile-distribution
//! text). Errors are one line naming the file.

pub use crate::timeseries::{Series, Timeseries};
use logger::report::Report;
use std::path::{Path, PathBuf};

/// `report.json` of `dir`.
pub fn read_report(dir: &Path) -> Result<Report, String> {
    let path = dir.join("report.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "{}: cannot read: {e} (a run directory without report.json is incomplete)",
            path.display()
        )
    })?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// One row of a percentile distribution: the value at a percentile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Percentile {
    /// [µs]
    pub value_us: f64,
    /// [-] in [0, 1]
    pub percentile: f64,
}

impl Percentile {
    /// 1 / (1 − p): the "1 in N" of HdrHistogram's plotter; infinite at p = 1.
    pub fn one_in_n(&self) -> f64 {
        1.0 / (1.0 - self.percentile)
    }
}

/// A latency figure's percentile distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct Distribution {
    /// The figure: the file's stem (`sense_to_actuate`, `hop_sensor`, …).
    pub figure: String,
    pub rows: Vec<Percentile>,
}

/// Parses HdrHistogram's percentile-distribution text (values in µs, as the logger writes
/// them): the rows of "Value Percentile TotalCount 1/(1-Percentile)", comments skipped.
pub fn read_hgrm(path: &Path) -> Result<Distribution, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("Value") {
            continue;
        }
        let mut fields = line.split_whitespace();
        let mut number = |what: &str| {
            fields
                .next()
                .and_then(|f| f.parse::<f64>().ok())
                .ok_or_else(|| format!("{}: line {}: no {what}", path.display(), n + 1))
        };
        let value_us = number("value")?;
        let percentile = number("percentile")?;
        rows.push(Percentile {
            value_us,
            percentile,
        });
    }
    let figure = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    Ok(Distribution { figure, rows })
}

/// Every `latency/*.hgrm` of `dir`, sorted by figure name; empty for a `sim` run.
pub fn read_latency(dir: &Path) -> Result<Vec<Distribution>, String> {
    let latency = dir.join("latency");
    if !latency.is_dir() {
        return Ok(Vec::new());
    }
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&latency)
        .map_err(|e| format!("{}: {e}", latency.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "hgrm"))
        .collect();
    paths.sort();
    paths.iter().map(|p| read_hgrm(p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("figures-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn an_hgrm_reads_its_percentile_rows() {
        let path = temp(
            "sense_to_actuate.hgrm",
            "       Value     Percentile TotalCount 1/(1-Percentile)\n\n       2.747 0.000000000000          1           1.00\n       5.375 0.500000000000       4486           2.00\n    1050.623 1.000000000000          0\n#[Mean    =        8.779, StdDeviation   =       27.866]\n",
        );
        let d = read_hgrm(&path).unwrap();
        assert_eq!(d.figure, "sense_to_actuate");
        assert_eq!(d.rows.len(), 3);
        assert_eq!(d.rows[1].value_us, 5.375);
        assert_eq!(d.rows[1].one_in_n(), 2.0);
        assert!(d.rows[2].one_in_n().is_infinite());
    }
}
