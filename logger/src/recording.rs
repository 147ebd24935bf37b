//! What a run writes of its time series: `--record all|every=N|none` (docs/design.md,
//! "Recording"). The metrics, latency histograms, faults' figures and counters see every
//! tick whatever is recorded; only `timeseries.csv` and what is drawn or converted from it
//! (the figures of the flight, `timeseries.mcap`) depend on the choice.

use std::fmt;
use std::str::FromStr;

/// [bytes] An upper bound of one `timeseries.csv` cell with its comma: numbers are written
/// in their shortest round-trip form, at most 24 characters (`-2.2250738585072014e-308`)
/// but rarely more than 15 in a flight (exp1: 15.2 on average, exp2: 7.7).
pub const CSV_BYTES_PER_CELL: u64 = 16;

/// [bytes] The same for `timeseries.mcap`, JSON messages in compressed chunks, per CSV cell:
/// the `/state` channel adds 13 derived fields a row (exp1: 9.3).
pub const MCAP_BYTES_PER_CELL: u64 = 10;

/// [bytes] What a run writes besides the time series: figures, `report.html` with its
/// images, latency distributions, the reports (a few MB).
pub const FIXED_BYTES: u64 = 16 << 20;

/// The largest N of `every=N`.
pub const MAX_EVERY: u64 = 1_000_000;

/// Which ticks go into `timeseries.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Recording {
    /// Every tick, and the figures and `timeseries.mcap` drawn from them.
    #[default]
    All,
    /// Ticks k with k mod N = 0: the same files, N times smaller.
    Every(u64),
    /// No time series: the report, the latency figures, the misses and the events only.
    None,
}

impl Recording {
    /// Whether tick k is written.
    #[inline]
    pub fn keeps(self, k: u64) -> bool {
        match self {
            Recording::All => true,
            Recording::Every(n) => k % n == 0,
            Recording::None => false,
        }
    }

    /// Whether a time series is written at all.
    pub fn has_timeseries(self) -> bool {
        self != Recording::None
    }

    /// Rows of `ticks` ticks that are written.
    pub fn rows(self, ticks: u64) -> u64 {
        match self {
            Recording::All => ticks,
            Recording::Every(n) => ticks.div_ceil(n),
            Recording::None => 0,
        }
    }

    /// [bytes] An upper estimate of a run directory of `ticks` ticks with `columns` time
    /// series columns: the time series in CSV and MCAP, and [`FIXED_BYTES`].
    pub fn expected_bytes(self, ticks: u64, columns: usize) -> u64 {
        let cells = self.rows(ticks) * columns as u64;
        cells * (CSV_BYTES_PER_CELL + MCAP_BYTES_PER_CELL) + FIXED_BYTES
    }
}

impl fmt::Display for Recording {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Recording::All => write!(f, "all"),
            Recording::Every(n) => write!(f, "every={n}"),
            Recording::None => write!(f, "none"),
        }
    }
}

impl FromStr for Recording {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("{s:?}: expected all, none or every=N with N an integer in [1, {MAX_EVERY}]")
        };
        match s {
            "all" => Ok(Recording::All),
            "none" => Ok(Recording::None),
            _ => {
                let n: u64 = s
                    .strip_prefix("every=")
                    .and_then(|n| n.parse().ok())
                    .ok_or_else(bad)?;
                match n {
                    1 => Ok(Recording::All),
                    2..=MAX_EVERY => Ok(Recording::Every(n)),
                    _ => Err(bad()),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_what_it_prints_and_refuses_the_rest() {
        for r in [Recording::All, Recording::Every(10), Recording::None] {
            assert_eq!(r.to_string().parse::<Recording>(), Ok(r));
        }
        assert_eq!("every=1".parse::<Recording>(), Ok(Recording::All));
        for bad in [
            "",
            "some",
            "every=",
            "every=0",
            "every=-3",
            "every=1000001",
            "ALL",
        ] {
            let e = bad.parse::<Recording>().unwrap_err();
            assert!(
                e.starts_with(&format!("{bad:?}: expected all, none")),
                "{e}"
            );
        }
    }

    #[test]
    fn keeps_every_nth_tick_from_the_first() {
        let kept: Vec<u64> = (0..25).filter(|k| Recording::Every(10).keeps(*k)).collect();
        assert_eq!(kept, [0, 10, 20]);
        assert_eq!(Recording::Every(10).rows(25), 3);
        assert_eq!(Recording::All.rows(25), 25);
        assert!(!Recording::None.keeps(0));
        assert_eq!(Recording::None.rows(25), 0);
    }

    /// The estimate bounds what exp1 wrote (45 s, 73 columns: 50.1 MB of CSV, 30.5 MB of
    /// MCAP with its five channels), without being far above it.
    #[test]
    fn the_estimate_is_an_upper_bound_of_a_measured_run() {
        let estimate = Recording::All.expected_bytes(45_000, 73);
        assert!((80_700_000..110_000_000).contains(&estimate), "{estimate}");
        assert_eq!(Recording::None.expected_bytes(45_000, 73), FIXED_BYTES);
    }
}
