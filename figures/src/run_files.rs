//! Reading what a run wrote: `report.json`, `timeseries.csv` (columns by name) and
//! `latency/<figure>.hgrm` (HdrHistogram's percentile-distribution text). Errors are one line
//! naming the file.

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

/// The columns of `timeseries.csv`, one `Vec` a column, by header name.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeseries {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Timeseries {
    /// Reads `path`; an empty cell or `NaN` reads as NaN.
    pub fn read(path: &Path) -> Result<Timeseries, String> {
        let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let mut reader = csv::Reader::from_path(path).map_err(|e| at(&e))?;
        let names: Vec<String> = reader
            .headers()
            .map_err(|e| at(&e))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut columns = vec![Vec::new(); names.len()];
        let mut record = csv::StringRecord::new();
        while reader.read_record(&mut record).map_err(|e| at(&e))? {
            for (i, cell) in record.iter().enumerate() {
                let v = if cell.is_empty() {
                    f64::NAN
                } else {
                    cell.parse().map_err(|_| {
                        at(&format!(
                            "line {}, column {}: {cell:?} is not a number",
                            record.position().map_or(0, |p| p.line()),
                            names[i]
                        ))
                    })?
                };
                columns[i].push(v);
            }
        }
        Ok(Timeseries { names, columns })
    }

    /// The column called `name`, if the run wrote one.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// The column called `name`, or an error naming it.
    pub fn column(&self, name: &str) -> Result<&[f64], String> {
        self.get(name)
            .ok_or_else(|| format!("timeseries.csv: no column {name:?}"))
    }

    /// Header names in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Rows (ticks).
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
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
    fn a_timeseries_reads_by_name_with_empty_cells_as_nan() {
        let path = temp("ts.csv", "t,x,y\n0,1.5,\n0.001,2.5,3\n");
        let ts = Timeseries::read(&path).unwrap();
        assert_eq!(ts.len(), 2);
        assert_eq!(ts.column("x").unwrap(), &[1.5, 2.5]);
        assert!(ts.column("y").unwrap()[0].is_nan());
        assert!(ts.get("z").is_none());
        let bad = temp("bad.csv", "t,x\n0,1\n0.001,abc\n");
        let e = Timeseries::read(&bad).unwrap_err();
        assert!(
            e.ends_with("bad.csv: line 3, column x: \"abc\" is not a number"),
            "{e}"
        );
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
