//! What a finished run directory shows people and other tools, drawn from the files the run
//! wrote (`report.json`, `timeseries.csv`, `latency/*.hgrm`, `events.log`), so that `quadloop
//! report` can redraw any run, old or new, and `sim`/`run` draw theirs once `report.json`
//! has completed the directory (a run's record never waits on its figures).
//!
//! This is a crate of its own, not a part of `logger`: the logger measures while the loop
//! runs, this renders afterwards, and its dependencies (plotting, fonts, MCAP) stay out of
//! the measuring code.
//!
//! - [`run_files`]: reading `report.json`, `timeseries.csv`, `latency/*.hgrm`;
//! - [`timeseries`]: `timeseries.csv` read in one streaming pass into a bounded summary, so a
//!   day-long run draws in the memory of a minute-long one;
//! - [`draw`]: the embedded font, colours, PNG + SVG output, time panels with fault windows;
//! - [`plots`]: the run's figures (paths, states, inputs, gains, disturbances);
//! - [`latency`]: the latency percentile plot, runs overlaid;
//! - [`histogram`]: a figure's distribution over a campaign's cases (`quadloop test`);
//! - [`html`]: the page `report.html` (and a campaign's `summary.html`);
//! - [`mcap_log`]: `timeseries.csv` as `timeseries.mcap`, for Foxglove and PlotJuggler.

pub mod draw;
pub mod histogram;
pub mod html;
pub mod latency;
pub mod mcap_log;
pub mod plots;
pub mod run_files;
pub mod timeseries;

use html::Image;
use latency::RunLatency;
use logger::report::Report;
use std::path::{Path, PathBuf};

/// Captions of the figures on a run's page, by file stem.
const CAPTIONS: [(&str, &str); 9] = [
    ("path_3d", "The path in 3-D: actual solid, reference dashed."),
    ("path_plane", "The path on the ground plane (x, y): actual solid, reference dashed."),
    ("position", "x, y, z against time with their references (dashed); shaded: fault windows."),
    ("attitude", "φ, θ, ψ against time with their references; φ*, θ* are computed online by eq. (8)."),
    ("inputs", "The control inputs u, τ_φ, τ_θ, τ_ψ of eq. (26)."),
    ("rotors", "Rotor speeds: actual solid, commanded dashed."),
    ("gains", "The gain-map parameters the networks compute (γ of eq. 34, or ζ_c, ω_c, P_c of eq. 45)."),
    ("disturbances", "The disturbances the plant applied: forces, ground effect, torques (and the mass, when it varies)."),
    ("latency", "Latency percentiles (HdrHistogram's \"1 in N\" axis): sense-to-actuate, per hop, controller compute, tick jitter."),
];

/// Draws a run's figures (unless `plots` is false) and writes its `report.html` and
/// `timeseries.mcap` into `out`, from the run's files in `dir` and its `report`. `sim` and
/// `run` call this after `report.json` is written, so that a failure here, or an end to the
/// process, costs figures and never the record. Memory stays bounded whatever the run's
/// length: `timeseries.csv` is read once into [`timeseries::Timeseries`], and converted to
/// MCAP row by row. Returns the files written.
pub fn render_run(
    dir: &Path,
    report: &Report,
    out: &Path,
    plots: bool,
) -> Result<Vec<PathBuf>, String> {
    let mut files = Vec::new();
    // `--record none` writes no time series: no flight figures, no MCAP
    let csv = dir.join("timeseries.csv");
    let has_timeseries = csv.exists();
    if plots && has_timeseries {
        let ts = run_files::Timeseries::read(&csv)?;
        files.extend(plots::draw_run(&ts, report, out)?);
    }
    if plots && report.latency.is_some() {
        let run = RunLatency {
            label: settings_label(report),
            figures: run_files::read_latency(dir)?,
        };
        files.extend(latency::draw_latency(
            std::slice::from_ref(&run),
            &format!("{}: latency ({})", report.scenario, settings_label(report)),
            out,
            "latency",
        )?);
    }
    let images: Vec<Image> = CAPTIONS
        .iter()
        .filter_map(|(stem, caption)| {
            let png = out.join(format!("{stem}.png"));
            files.contains(&png).then(|| Image {
                png,
                caption: caption.to_string(),
            })
        })
        .collect();
    let title = format!("quadloop: {}", report.scenario);
    files.push(html::write_page(
        out,
        &title,
        &report.to_markdown(),
        &images,
    )?);
    if has_timeseries {
        let mcap = out.join("timeseries.mcap");
        mcap_log::write_mcap(&csv, &mcap)?;
        files.push(mcap);
    }
    Ok(files)
}

/// Several runs side by side into `out`: `latency.png|svg` with every run overlaid and a
/// `report.html` with a table of each run's settings and figures. Returns the files written.
pub fn compare_runs(dirs: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>, String> {
    let mut runs = Vec::new();
    let mut table = String::from(
        "# quadloop: runs compared\n\n| run | scenario | clock | transport | wait | rt | sense-to-actuate p50 / p99 / p99.9 / max µs | tick jitter p99 µs | misses | lost | outcome |\n| --- | --- | --- | --- | --- | --- | --- | ---: | ---: | ---: | --- |\n",
    );
    let mut tracking = String::from(
        "\n## Tracking and effort\n\n| run | controller | RMS error x / y / z m | max error x / y / z m | ITAE x / y / z | ISCI u N² s | max tilt rad | f_o |\n| --- | --- | --- | --- | --- | ---: | ---: | ---: |\n",
    );
    for dir in dirs {
        let report = run_files::read_report(dir)?;
        let label = dir.file_name().map_or_else(
            || dir.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        tracking_row(&mut tracking, &label, &report);
        let (transport, wait, rt) = report.settings.as_ref().map_or(
            ("–".to_string(), "–".to_string(), "–".to_string()),
            |s| (s.transport.clone(), s.wait.clone(), s.rt.clone()),
        );
        let latency = report.latency.as_ref().map_or("–".to_string(), |l| {
            let s = &l.sense_to_actuate;
            format!(
                "{:.1} / {:.1} / {:.1} / {:.1}",
                s.p50_ns as f64 / 1e3,
                s.p99_ns as f64 / 1e3,
                s.p999_ns as f64 / 1e3,
                s.max_ns as f64 / 1e3
            )
        });
        let jitter = report.latency.as_ref().map_or("–".to_string(), |l| {
            format!("{:.1}", l.tick_jitter.p99_ns as f64 / 1e3)
        });
        let _ = std::fmt::Write::write_fmt(
            &mut table,
            format_args!(
                "| {label} | {} | {} | {transport} | {wait} | {rt} | {latency} | {jitter} | {} | {} | {} |\n",
                report.scenario,
                report.clock,
                report.deadline_misses.map_or("–".into(), |m| m.to_string()),
                report
                    .lost_samples
                    .map_or("–".into(), |l| l.total().to_string()),
                report.outcome.name()
            ),
        );
        runs.push(RunLatency {
            label,
            figures: run_files::read_latency(dir)?,
        });
    }
    table.push_str(&tracking);
    let files = latency::draw_latency(&runs, "latency, runs overlaid", out, "latency")?;
    let images: Vec<Image> = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .map(|png| Image {
            png: png.clone(),
            caption: CAPTIONS[8].1.to_string(),
        })
        .collect();
    let mut written = files.clone();
    written.push(html::write_page(
        out,
        "quadloop: runs compared",
        &table,
        &images,
    )?);
    Ok(written)
}

/// One run's row of the tracking table of [`compare_runs`]: who flew, how close, at what
/// effort (eqs. 41–43).
fn tracking_row(table: &mut String, label: &str, report: &Report) {
    let m = &report.metrics;
    let three = |a: &logger::metrics::AxisFigures, digits: usize| {
        format!("{:.digits$} / {:.digits$} / {:.digits$}", a.x, a.y, a.z)
    };
    let controller = report
        .settings
        .as_ref()
        .map_or("built-in (sim)", |s| s.controller.as_str());
    let _ = std::fmt::Write::write_fmt(
        table,
        format_args!(
            "| {label} | {controller} | {} | {} | {} | {:.1} | {:.3} | {:.3} |\n",
            three(&m.rms_error, 4),
            three(&m.max_error, 3),
            three(&m.itae, 4),
            m.isci.u,
            m.max_tilt,
            m.f_o
        ),
    );
}

/// "hybrid wait, fifo" for a run, "sim" for a sim.
fn settings_label(report: &Report) -> String {
    report.settings.as_ref().map_or_else(
        || report.clock.clone(),
        |s| format!("{} clock, {} wait, {}", report.clock, s.wait, s.rt),
    )
}
