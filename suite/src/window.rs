//! A metric over a window of simulated time (`window = [t1, t2]` of an expectation): the
//! same accumulators as the report's `metrics` ([`logger::metrics::Metrics`]), fed only the
//! ticks k with t1 ≤ k·Δt ≤ t2.
//!
//! In-process (`sim`) the ticks come from the loop itself ([`WindowObserver`]); from a run,
//! they come from its `timeseries.csv` ([`from_timeseries`]), whose numbers round-trip, so
//! that a lockstep run and its `sim` twin give the same window figures bit for bit.

use bus::{CommandSample, ReferenceSample, TruthSample};
use logger::metrics::{Metrics, MetricsSummary};
use scenario::Objective;
use sim::closed_loop::{Tick, TickObserver};
use std::path::Path;

/// The first and last tick of a window [t1, t2] in seconds, both inclusive.
pub fn tick_range([t1, t2]: [f64; 2]) -> (u64, u64) {
    // a tick on the bound is in: t = k·Δt is not exact in binary
    let first = (t1 / bus::DT - 1e-6).ceil().max(0.0) as u64;
    let last = (t2 / bus::DT + 1e-6).floor().max(0.0) as u64;
    (first, last)
}

/// One accumulator per distinct window.
pub struct Windows {
    windows: Vec<((u64, u64), [f64; 2], Metrics)>,
}

impl Windows {
    pub fn new(windows: &[[f64; 2]], objective: Objective) -> Self {
        let mut list: Vec<((u64, u64), [f64; 2], Metrics)> = Vec::new();
        for w in windows {
            if !list.iter().any(|(_, seen, _)| seen == w) {
                list.push((tick_range(*w), *w, Metrics::new(objective)));
            }
        }
        Self { windows: list }
    }

    pub fn is_empty(&self) -> bool {
        self.windows.is_empty()
    }

    #[inline]
    fn record(
        &mut self,
        k: u64,
        truth: &TruthSample,
        reference: &ReferenceSample,
        command: &CommandSample,
    ) {
        for ((first, last), _, metrics) in &mut self.windows {
            if (*first..=*last).contains(&k) {
                metrics.record(k, truth, reference, command);
            }
        }
    }

    /// The figures of window `w`, as the report's `metrics` object; None when no tick of
    /// the flight fell in it (the flight ended before t1).
    pub fn summary(&self, w: [f64; 2]) -> Option<MetricsSummary> {
        self.windows
            .iter()
            .find(|(_, seen, m)| *seen == w && m.ticks() > 0)
            .map(|(_, _, m)| m.summary())
    }
}

/// The windows fed by the loop, which it stops when `go_on` says so (a timeout, Ctrl-C).
pub struct WindowObserver<'a, F: FnMut() -> bool> {
    pub windows: &'a mut Windows,
    pub go_on: F,
}

impl<F: FnMut() -> bool> TickObserver for WindowObserver<'_, F> {
    #[inline]
    fn record(&mut self, t: &Tick<'_>) -> bool {
        self.windows.record(t.k, t.truth, t.reference, t.command);
        // checked every 1024 ticks: a clock read per tick would cost the loop
        t.k % 1024 != 0 || (self.go_on)()
    }
}

/// The columns read back, in this order: t, the references, true q, u and τ.
const COLUMNS: [&str; 17] = [
    "t",
    "x_ref",
    "y_ref",
    "z_ref",
    "psi_ref",
    "phi_ref",
    "theta_ref",
    "x",
    "y",
    "z",
    "phi",
    "theta",
    "psi",
    "u",
    "tau_phi",
    "tau_theta",
    "tau_psi",
];

/// Feeds `windows` from a run's `timeseries.csv` (every tick recorded: `--record all`).
pub fn from_timeseries(windows: &mut Windows, path: &Path) -> Result<(), String> {
    let name = path.display();
    let mut reader = csv::Reader::from_path(path).map_err(|e| format!("{name}: {e}"))?;
    let header = reader
        .headers()
        .map_err(|e| format!("{name}: {e}"))?
        .clone();
    let mut at = [0usize; COLUMNS.len()];
    for (slot, column) in at.iter_mut().zip(COLUMNS) {
        *slot = header
            .iter()
            .position(|h| h == column)
            .ok_or_else(|| format!("{name}: no column {column}"))?;
    }
    let mut record = csv::StringRecord::new();
    let mut v = [0.0f64; COLUMNS.len()];
    while reader
        .read_record(&mut record)
        .map_err(|e| format!("{name}: {e}"))?
    {
        for (value, &i) in v.iter_mut().zip(&at) {
            let text = record.get(i).unwrap_or("");
            *value = text.parse().map_err(|_| {
                format!(
                    "{name}: line {}: {text:?} is not a number",
                    record.position().map_or(0, |p| p.line())
                )
            })?;
        }
        let (truth, reference, command) = samples(&v);
        windows.record(
            (v[0] / bus::DT).round() as u64,
            &truth,
            &reference,
            &command,
        );
    }
    Ok(())
}

/// One row of [`COLUMNS`] as the samples [`Metrics::record`] reads.
fn samples(v: &[f64; COLUMNS.len()]) -> (TruthSample, ReferenceSample, CommandSample) {
    let truth = TruthSample {
        position: [v[7], v[8], v[9], v[10], v[11], v[12]],
        ..Default::default()
    };
    let reference = ReferenceSample {
        position: [v[1], v[2], v[3]],
        yaw: v[4],
        ..Default::default()
    };
    let command = CommandSample {
        attitude_ref: [v[5], v[6]],
        thrust: v[13],
        torque: [v[14], v[15], v[16]],
        ..Default::default()
    };
    (truth, reference, command)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_bounds_are_inclusive_at_both_ends() {
        assert_eq!(tick_range([12.0, 30.0]), (12_000, 30_000));
        assert_eq!(tick_range([0.0, 0.0]), (0, 0));
        assert_eq!(tick_range([0.0015, 0.0025]), (2, 2));
    }

    /// The window fed by the loop and the window read back from the time series of the same
    /// flight agree bit for bit, and the window over the whole run is the report's metrics.
    #[test]
    fn a_window_from_the_time_series_is_the_window_from_the_loop() {
        let mut scenario = sim::scenarios::built_in("exp1").unwrap().unwrap();
        scenario.duration = 3.0;
        let whole = [0.0, 3.0];
        let part = [1.0, 2.5];
        let mut live = Windows::new(&[whole, part], scenario.objective);
        let report = sim::evaluate_with(
            &scenario,
            &mut WindowObserver {
                windows: &mut live,
                go_on: || true,
            },
        );
        assert_eq!(live.summary(whole).unwrap(), report.metrics);
        let dir = std::env::temp_dir().join(format!("quadloop-window-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        sim::simulate_to_dir(&scenario, dir.clone(), false, Default::default()).unwrap();
        let mut read = Windows::new(&[part], scenario.objective);
        from_timeseries(&mut read, &dir.join("timeseries.csv")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let (a, b) = (live.summary(part).unwrap(), read.summary(part).unwrap());
        assert_eq!(a, b);
        assert!(a.itae.z < report.metrics.itae.z && a.itae.z > 0.0);
    }
}
