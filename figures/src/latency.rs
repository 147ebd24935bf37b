//! The latency percentile plot, as HdrHistogram's plotter draws one: latency against "1 in N"
//! (N = 1 / (1 − percentile)) on a log axis labelled in percentiles, so the tail from p90 to
//! p99.99 gets as much room as the median. One panel per figure the logger measures
//! (sense-to-actuate, the sensor and command hops, controller compute, tick jitter); several
//! runs overlay in every panel, so two wait strategies, transports or machines compare.
//! The reference hop is left out: the reference runs ticks ahead by design, so its "latency"
//! is the lead, not a delay.

use crate::draw::{self, err, Figure, PALETTE};
use crate::run_files::Distribution;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The figures drawn, in panel order: (file stem, title).
pub const PANELS: [(&str, &str); 5] = [
    ("sense_to_actuate", "sense-to-actuate"),
    ("hop_sensor", "hop: sensor (plant → controller)"),
    ("hop_command", "hop: command (controller → plant)"),
    ("controller_compute", "controller compute"),
    ("tick_jitter", "tick jitter (plant wake-up)"),
];

/// One run's distributions, with the label its lines get.
pub struct RunLatency {
    pub label: String,
    pub figures: Vec<Distribution>,
}

/// The percentile plot of `runs` (one or more).
pub struct LatencyPlot<'a> {
    pub title: String,
    pub runs: &'a [RunLatency],
}

impl LatencyPlot<'_> {
    /// The panels any run has a distribution for.
    fn panels(&self) -> Vec<(&'static str, &'static str)> {
        PANELS
            .iter()
            .copied()
            .filter(|(stem, _)| {
                self.runs
                    .iter()
                    .any(|r| r.figures.iter().any(|f| f.figure == *stem))
            })
            .collect()
    }
}

/// "1 in N" as a percentile: 10 → "90%", 1000 → "99.9%".
pub fn percentile_label(one_in_n: f64) -> String {
    if one_in_n <= 1.0 {
        return "0%".into();
    }
    let p = 100.0 * (1.0 - 1.0 / one_in_n);
    let text = format!("{p:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text}%")
}

impl Figure for LatencyPlot<'_> {
    fn size(&self) -> (u32, u32) {
        let rows = self.panels().len().div_ceil(2).max(1) as u32;
        (1400, 100 + 420 * rows)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled(&self.title, (draw::FONT, 26)).map_err(err)?;
        let panels = self.panels();
        let areas = root.split_evenly((panels.len().div_ceil(2).max(1), 2));
        for ((stem, title), area) in panels.iter().zip(areas.iter()) {
            let lines: Vec<(&str, Vec<(f64, f64)>)> = self
                .runs
                .iter()
                .filter_map(|r| {
                    let d = r.figures.iter().find(|f| f.figure == *stem)?;
                    let points: Vec<(f64, f64)> = d
                        .rows
                        .iter()
                        .filter(|p| p.one_in_n().is_finite() && p.value_us > 0.0)
                        .map(|p| (p.one_in_n(), p.value_us))
                        .collect();
                    Some((r.label.as_str(), points))
                })
                .collect();
            let n_max = lines
                .iter()
                .flat_map(|(_, p)| p.iter().map(|q| q.0))
                .fold(10.0, f64::max);
            let (lo, hi) = lines
                .iter()
                .flat_map(|(_, p)| p.iter().map(|q| q.1))
                .fold((f64::INFINITY, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
            let (lo, hi) = if lo.is_finite() {
                (lo / 1.5, hi * 1.5)
            } else {
                (0.1, 10.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(*title, (draw::FONT, 20))
                .margin(10)
                .margin_right(24)
                .x_label_area_size(45)
                .y_label_area_size(80)
                .build_cartesian_2d((1.0..n_max * 1.2).log_scale(), (lo..hi).log_scale())
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("percentile (1 in N, log)")
                .y_desc("latency [µs]")
                .x_label_formatter(&|n| percentile_label(*n))
                .y_label_formatter(&|v| format!("{v}"))
                .label_style((draw::FONT, 14))
                .axis_desc_style((draw::FONT, 16))
                .draw()
                .map_err(err)?;
            for (i, (label, points)) in lines.into_iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(2)))
                    .map_err(err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
            draw::legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        }
        Ok(())
    }
}

/// Draws the percentile plot of `runs` into `<out>/<name>.png|svg`; nothing when no run has
/// latency figures (a `sim` run). Returns the files written.
pub fn draw_latency(
    runs: &[RunLatency],
    title: &str,
    out: &Path,
    name: &str,
) -> Result<Vec<PathBuf>, String> {
    let plot = LatencyPlot {
        title: title.to_string(),
        runs,
    };
    if plot.panels().is_empty() {
        return Ok(Vec::new());
    }
    Ok(draw::save(&plot, out, name)?.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_in_n_reads_as_a_percentile() {
        assert_eq!(percentile_label(1.0), "0%");
        assert_eq!(percentile_label(2.0), "50%");
        assert_eq!(percentile_label(10.0), "90%");
        assert_eq!(percentile_label(100.0), "99%");
        assert_eq!(percentile_label(10_000.0), "99.99%");
    }
}
