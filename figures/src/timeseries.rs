//! `timeseries.csv` as the figures draw it, read in one streaming pass into a bounded
//! summary: memory stays the same whatever the run's length (a day at 1 kHz is 86.4 M rows
//! of about 80 numbers, tens of GB were it kept whole).
//!
//! The rows are grouped into buckets of k consecutive rows, k a power of two, at most
//! [`MAX_BUCKETS`] of them. k starts at 1, so a run of up to [`MAX_BUCKETS`] ticks is kept
//! whole. When a row would open one bucket too many, neighbouring buckets merge in pairs and
//! k doubles; a day-long run ends with k = 32 768 and about 2 600 buckets. Each bucket keeps
//!
//! - its first row, every column: the *samples*, real rows aligned across columns (every
//!   k-th row of the file). The paths are drawn from them, since a point of a path needs x,
//!   y and z of one tick;
//! - per column, its lowest and its highest finite value, each with its row and time: the
//!   *envelope*, which the time panels draw. Merging keeps the lower of two lows and the
//!   higher of two highs, so a one-tick spike survives any amount of merging, as it survives
//!   [`crate::draw::decimate`] after it.
//!
//! The file's first and last rows are always kept, in the samples and in every envelope, so
//! every line spans the whole run. While reading, a bucket costs 7 numbers a column (56 bytes);
//! with 85 columns and [`MAX_BUCKETS`] buckets that is under 20 MB, and the result at most 14 MB.

use std::path::Path;

/// At most this many buckets: a little more than the 1 500 buckets of min/max that
/// [`crate::draw::decimate`] draws of each line, so that the figures of a 45 s run (k = 16)
/// look as they would drawn from every row.
pub const MAX_BUCKETS: usize = 4096;

/// One column as the time panels draw it: points (t, v) in the order of the file's rows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// [s] the time of each point's row.
    pub t: Vec<f64>,
    /// The value of each point.
    pub v: Vec<f64>,
}

/// `timeseries.csv`, summarised as the module's documentation says: per column the samples
/// (every k-th row, and the last) and the envelope (the lowest and highest value of every k
/// rows).
#[derive(Debug, Clone, PartialEq)]
pub struct Timeseries {
    names: Vec<String>,
    rows: u64,
    stride: u64,
    samples: Vec<Vec<f64>>,
    envelope: Vec<Series>,
}

impl Timeseries {
    /// Reads `path` into at most [`MAX_BUCKETS`] buckets; an empty cell or `NaN` reads as
    /// NaN. The header must have a column `t`.
    pub fn read(path: &Path) -> Result<Timeseries, String> {
        Self::read_bounded(path, MAX_BUCKETS)
    }

    /// As [`Timeseries::read`], into at most `max_buckets` buckets (rounded up to an even
    /// number, at least 2).
    pub fn read_bounded(path: &Path, max_buckets: usize) -> Result<Timeseries, String> {
        let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let mut reader = csv::Reader::from_path(path).map_err(|e| at(&e))?;
        let names: Vec<String> = reader
            .headers()
            .map_err(|e| at(&e))?
            .iter()
            .map(str::to_string)
            .collect();
        let time = names
            .iter()
            .position(|n| n == "t")
            .ok_or_else(|| at(&"no column \"t\" in the header"))?;
        let mut buckets = Buckets::new(names.len(), time, max_buckets);
        let mut record = csv::StringRecord::new();
        let mut row = vec![f64::NAN; names.len()];
        while reader.read_record(&mut record).map_err(|e| at(&e))? {
            parse_row(&record, &names, &mut row).map_err(|e| at(&e))?;
            buckets.push(&row);
        }
        Ok(buckets.finish(names, &row))
    }

    /// The envelope of the column called `name`, if the run wrote one.
    pub fn get(&self, name: &str) -> Option<&Series> {
        self.index(name).map(|i| &self.envelope[i])
    }

    /// The envelope of the column called `name`, or an error naming it.
    pub fn column(&self, name: &str) -> Result<&Series, String> {
        self.get(name).ok_or_else(|| missing(name))
    }

    /// The samples of the column called `name` (every [`Timeseries::stride`]-th row and the
    /// last), aligned with every other column's; or an error naming it.
    pub fn samples(&self, name: &str) -> Result<&[f64], String> {
        self.index(name)
            .map(|i| self.samples[i].as_slice())
            .ok_or_else(|| missing(name))
    }

    /// Header names in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Data rows (ticks) the file has.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Rows per bucket, k: 1 while the file has no more rows than buckets.
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// Rows kept as samples: one a bucket, and the last row.
    pub fn kept_rows(&self) -> usize {
        self.samples.first().map_or(0, Vec::len)
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

fn missing(name: &str) -> String {
    format!("timeseries.csv: no column {name:?}")
}

/// Parses `record` into `row`; an empty cell is NaN. The error names the line and column.
fn parse_row(record: &csv::StringRecord, names: &[String], row: &mut [f64]) -> Result<(), String> {
    for ((cell, v), name) in record.iter().zip(row.iter_mut()).zip(names) {
        *v = if cell.is_empty() {
            f64::NAN
        } else {
            cell.parse().map_err(|_| {
                format!(
                    "line {}, column {name}: {cell:?} is not a number",
                    record.position().map_or(0, |p| p.line())
                )
            })?
        };
    }
    Ok(())
}

/// A finite value of one column and the row it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Extreme {
    row: u64,
    t: f64,
    v: f64,
}

impl Extreme {
    /// No finite value yet.
    const NONE: Extreme = Extreme {
        row: u64::MAX,
        t: f64::NAN,
        v: f64::NAN,
    };

    fn is_none(&self) -> bool {
        self.row == u64::MAX
    }

    /// The lower of two; the earlier on a tie.
    fn lower(self, later: Extreme) -> Extreme {
        if self.is_none() || (!later.is_none() && later.v < self.v) {
            later
        } else {
            self
        }
    }

    /// The higher of two; the earlier on a tie.
    fn higher(self, later: Extreme) -> Extreme {
        if self.is_none() || (!later.is_none() && later.v > self.v) {
            later
        } else {
            self
        }
    }
}

/// The buckets being filled, one row at a time. Bucket-major: bucket b's value of column c
/// is at `b * columns + c`.
struct Buckets {
    columns: usize,
    /// The index of column `t`.
    time: usize,
    /// Even, at least 2.
    max: usize,
    /// Rows per bucket, k.
    per: u64,
    /// Rows in the last bucket.
    in_last: u64,
    /// Rows pushed.
    rows: u64,
    first: Vec<f64>,
    lo: Vec<Extreme>,
    hi: Vec<Extreme>,
}

impl Buckets {
    fn new(columns: usize, time: usize, max: usize) -> Self {
        let max = max.max(2).next_multiple_of(2);
        let capacity = max * columns;
        Self {
            columns,
            time,
            max,
            per: 1,
            in_last: 0,
            rows: 0,
            first: Vec::with_capacity(capacity),
            lo: Vec::with_capacity(capacity),
            hi: Vec::with_capacity(capacity),
        }
    }

    fn len(&self) -> usize {
        self.first.len() / self.columns.max(1)
    }

    /// Adds the next row (one value a column).
    fn push(&mut self, row: &[f64]) {
        if self.rows == 0 || self.in_last == self.per {
            if self.len() == self.max {
                self.merge_pairs();
            }
            self.first.extend_from_slice(row);
            self.lo.resize(self.first.len(), Extreme::NONE);
            self.hi.resize(self.first.len(), Extreme::NONE);
            self.in_last = 0;
        }
        let t = row[self.time];
        if t.is_finite() {
            let start = self.first.len() - self.columns;
            for (c, &v) in row.iter().enumerate().filter(|(_, v)| v.is_finite()) {
                let here = Extreme {
                    row: self.rows,
                    t,
                    v,
                };
                self.lo[start + c] = self.lo[start + c].lower(here);
                self.hi[start + c] = self.hi[start + c].higher(here);
            }
        }
        self.in_last += 1;
        self.rows += 1;
    }

    /// Halves the buckets: bucket b becomes buckets 2b and 2b + 1 together; k doubles.
    fn merge_pairs(&mut self) {
        let (n, columns) = (self.len() / 2, self.columns);
        // writes go to b·columns + c, reads come from 2b·columns + c and after: none is
        // overwritten before it is read
        for b in 0..n {
            for c in 0..columns {
                let (to, a, z) = (
                    b * columns + c,
                    2 * b * columns + c,
                    (2 * b + 1) * columns + c,
                );
                self.first[to] = self.first[a];
                self.lo[to] = self.lo[a].lower(self.lo[z]);
                self.hi[to] = self.hi[a].higher(self.hi[z]);
            }
        }
        self.first.truncate(n * columns);
        self.lo.truncate(n * columns);
        self.hi.truncate(n * columns);
        self.per *= 2;
    }

    /// The summary, given the header and the file's last row.
    fn finish(self, names: Vec<String>, last: &[f64]) -> Timeseries {
        let samples = (0..self.columns).map(|c| self.samples(c, last)).collect();
        let envelope = (0..self.columns).map(|c| self.envelope(c, last)).collect();
        Timeseries {
            names,
            rows: self.rows,
            stride: self.per,
            samples,
            envelope,
        }
    }

    /// Column `c`'s value in every bucket's first row, and in the last row when that is not
    /// a bucket's first.
    fn samples(&self, c: usize, last: &[f64]) -> Vec<f64> {
        let mut out: Vec<f64> = self
            .first
            .iter()
            .skip(c)
            .step_by(self.columns)
            .copied()
            .collect();
        if self.in_last > 1 {
            out.push(last[c]);
        }
        out
    }

    /// Column `c`'s envelope: the first row's point, each bucket's low and high in row
    /// order, the last row's point; non-finite values left out, no row twice.
    fn envelope(&self, c: usize, last: &[f64]) -> Series {
        let mut out = Series::default();
        if self.rows == 0 {
            return out;
        }
        let mut newest = None;
        let mut add = |p: Extreme| {
            if p.t.is_finite() && p.v.is_finite() && newest.is_none_or(|r| p.row > r) {
                out.t.push(p.t);
                out.v.push(p.v);
                newest = Some(p.row);
            }
        };
        add(Extreme {
            row: 0,
            t: self.first[self.time],
            v: self.first[c],
        });
        for b in 0..self.len() {
            let (lo, hi) = (self.lo[b * self.columns + c], self.hi[b * self.columns + c]);
            let (a, z) = if lo.row <= hi.row { (lo, hi) } else { (hi, lo) };
            add(a);
            add(z);
        }
        add(Extreme {
            row: self.rows - 1,
            t: last[self.time],
            v: last[c],
        });
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::path::PathBuf;

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("figures-ts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn write(name: &str, text: &str) -> PathBuf {
        let path = temp(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn a_short_file_is_kept_whole_with_empty_cells_as_nan() {
        let path = write("ts.csv", "t,x,y\n0,1.5,\n0.001,2.5,3\n");
        let ts = Timeseries::read(&path).unwrap();
        assert_eq!((ts.rows(), ts.stride(), ts.kept_rows()), (2, 1, 2));
        assert_eq!(ts.samples("x").unwrap(), &[1.5, 2.5]);
        let x = ts.column("x").unwrap();
        assert_eq!(
            (x.t.as_slice(), x.v.as_slice()),
            (&[0.0, 0.001][..], &[1.5, 2.5][..])
        );
        assert!(ts.samples("y").unwrap()[0].is_nan());
        assert_eq!(
            ts.column("y").unwrap().v,
            [3.0],
            "the envelope leaves NaN out"
        );
        assert!(ts.get("z").is_none());
        assert_eq!(
            ts.samples("z").unwrap_err(),
            "timeseries.csv: no column \"z\""
        );
    }

    #[test]
    fn bad_input_is_one_line_naming_the_file_line_and_column() {
        let bad = write("bad.csv", "t,x\n0,1\n0.001,abc\n");
        let e = Timeseries::read(&bad).unwrap_err();
        assert!(
            e.ends_with("bad.csv: line 3, column x: \"abc\" is not a number"),
            "{e}"
        );
        let no_t = write("no-t.csv", "time,x\n0,1\n");
        let e = Timeseries::read(&no_t).unwrap_err();
        assert!(
            e.ends_with("no-t.csv: no column \"t\" in the header"),
            "{e}"
        );
        let short = write("short.csv", "t,x\n0,1\n0.001\n");
        let e = Timeseries::read(&short).unwrap_err();
        assert!(e.contains("short.csv: ") && !e.contains('\n'), "{e}");
        let e = Timeseries::read(&temp("absent.csv")).unwrap_err();
        assert!(e.contains("absent.csv: ") && !e.contains('\n'), "{e}");
    }

    /// A file of `rows` ticks of a slow sine, with one spike up and one down.
    fn long_file(name: &str, rows: u64, up: u64, down: u64) -> PathBuf {
        let path = temp(name);
        let mut out = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        writeln!(out, "t,x,y").unwrap();
        for k in 0..rows {
            let t = k as f64 * 1e-3;
            let x = match k {
                _ if k == up => 50.0,
                _ if k == down => -40.0,
                _ => t.sin(),
            };
            writeln!(out, "{t},{x},{}", k % 7).unwrap();
        }
        out.into_inner().unwrap().sync_all().unwrap();
        path
    }

    #[test]
    fn a_long_file_stays_within_the_bound_keeping_ends_and_spikes() {
        let (rows, max) = (100_003, 64);
        let path = long_file("long.csv", rows, 77_777, 12_345);
        let ts = Timeseries::read_bounded(&path, max).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(ts.rows(), rows);
        assert!(ts.kept_rows() <= max + 1, "{} samples", ts.kept_rows());
        assert!(ts.stride() >= rows / max as u64, "k = {}", ts.stride());
        let t = ts.samples("t").unwrap();
        assert_eq!(t.first(), Some(&0.0));
        assert_eq!(t.last(), Some(&((rows - 1) as f64 * 1e-3)), "the last row");
        assert!(t.windows(2).all(|w| w[0] < w[1]));
        for (i, t) in t[..t.len() - 1].iter().enumerate() {
            assert_eq!(*t, (i as u64 * ts.stride()) as f64 * 1e-3, "every k-th row");
        }
        let x = ts.column("x").unwrap();
        assert!(x.v.len() <= 2 * max + 2, "{} envelope points", x.v.len());
        assert!(x.t.windows(2).all(|w| w[0] < w[1]), "in time order");
        assert_eq!((x.t[0], x.v[0]), (0.0, 0.0), "the first row");
        let end = (rows - 1) as f64 * 1e-3;
        assert_eq!(
            (*x.t.last().unwrap(), *x.v.last().unwrap()),
            (end, end.sin())
        );
        let at = |v: f64| x.v.iter().position(|&y| y == v).map(|i| x.t[i]);
        assert_eq!(at(50.0), Some(77_777.0 * 1e-3), "the spike up, at its time");
        assert_eq!(
            at(-40.0),
            Some(12_345.0 * 1e-3),
            "the spike down, at its time"
        );
        let y = ts.column("y").unwrap();
        assert_eq!(y.v.iter().fold(f64::INFINITY, |a, &b| a.min(b)), 0.0);
        assert_eq!(y.v.iter().fold(0.0f64, |a, &b| a.max(b)), 6.0);
    }

    #[test]
    fn the_bound_holds_at_every_length() {
        // a bucket count just over, at and under a power of two of the bound
        for rows in [0, 1, 2, 15, 16, 17, 31, 33, 1000] {
            let path = long_file(&format!("len-{rows}.csv"), rows, u64::MAX, u64::MAX);
            let ts = Timeseries::read_bounded(&path, 8).unwrap();
            std::fs::remove_file(&path).unwrap();
            assert_eq!(ts.rows(), rows);
            assert!(ts.kept_rows() <= 9, "{rows} rows: {}", ts.kept_rows());
            assert_eq!(ts.kept_rows() == rows as usize, rows <= 8, "{rows} rows");
            let t = ts.samples("t").unwrap();
            if rows > 0 {
                assert_eq!(t.last(), Some(&((rows - 1) as f64 * 1e-3)), "{rows} rows");
                assert!(ts.column("x").unwrap().t.len() <= 2 * 8 + 2, "{rows} rows");
            }
        }
    }
}
