//! The run's figures, as the paper's Figures 5–21 show a run: the 3-D and plane paths
//! (actual solid, reference dashed), the positions and angles against their references (φ*,
//! θ* are the online ones of eq. 8), the inputs u, τ of eq. (26) and the rotor speeds, the
//! gain-map parameters the networks compute (eqs. 27, 34, 45), and the disturbances applied
//! (eqs. 32, 35–40, 46, 48–49). Every time axis shades the windows of the run's faults.
//!
//! They draw from a [`Timeseries`], which holds a bounded summary of `timeseries.csv`
//! whatever the run's length: the time panels draw each column's envelope (its lows and
//! highs, so no spike is lost), the paths its samples (real rows, every k-th).

use crate::draw::{self, err, Figure, Line, Mark, Panel, TimePanels, ACTUAL, PALETTE, REFERENCE};
use crate::run_files::{Series, Timeseries};
use logger::report::Report;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The file stems of the figures [`draw_run`] writes, each as `.png` and `.svg`.
pub const RUN_FIGURES: [&str; 7] = [
    "path_3d",
    "path_plane",
    "position",
    "attitude",
    "inputs",
    "gains",
    "disturbances",
];

/// The fault windows of a report, for every time axis.
pub fn marks(report: &Report) -> Vec<Mark> {
    report
        .faults
        .iter()
        .map(|f| Mark {
            start: f.at_s,
            end: f.end_s,
            label: f.kind.clone(),
        })
        .collect()
}

/// Draws every figure of [`RUN_FIGURES`] (and `rotors` when the run has rotor speeds) into
/// `out`; returns the files written.
pub fn draw_run(ts: &Timeseries, report: &Report, out: &Path) -> Result<Vec<PathBuf>, String> {
    let marks = marks(report);
    let title = |what: &str| {
        format!(
            "{}: {what} ({} {})",
            report.scenario, report.mode, report.gains
        )
    };
    let mut files = Vec::new();

    files.extend(draw::save(
        &Path3d::new(ts, &title("path"))?,
        out,
        "path_3d",
    )?);
    files.extend(draw::save(
        &PathPlane::new(ts, &title("plane path"))?,
        out,
        "path_plane",
    )?);

    // (symbol, column, reference column, unit)
    let tracked = |axes: &[(&str, &str, &str, &str)]| -> Result<Vec<Panel>, String> {
        axes.iter()
            .map(|(name, column, reference, unit)| {
                Ok(Panel {
                    y_label: format!("{name} [{unit}]"),
                    lines: vec![
                        line(name.to_string(), ts.column(column)?, ACTUAL, false),
                        line(format!("{name}*"), ts.column(reference)?, REFERENCE, true),
                    ],
                })
            })
            .collect()
    };
    let figures = [
        (
            "position",
            "position",
            tracked(&[
                ("x", "x", "x_ref", "m"),
                ("y", "y", "y_ref", "m"),
                ("z", "z", "z_ref", "m"),
            ])?,
        ),
        (
            "attitude",
            "attitude (φ*, θ* online, eq. 8)",
            tracked(&[
                ("φ", "phi", "phi_ref", "rad"),
                ("θ", "theta", "theta_ref", "rad"),
                ("ψ", "psi", "psi_ref", "rad"),
            ])?,
        ),
        ("inputs", "control inputs (eq. 26)", inputs(ts)?),
        ("gains", "gain-map parameters", gains(ts)),
        ("disturbances", "disturbances applied", disturbances(ts)?),
    ];
    for (name, what, panels) in figures {
        let figure = TimePanels {
            title: title(what),
            panels,
            marks: &marks,
        };
        files.extend(draw::save(&figure, out, name)?);
    }
    if let Some(rotors) = rotors(ts) {
        let figure = TimePanels {
            title: title("rotor speeds"),
            panels: vec![rotors],
            marks: &marks,
        };
        files.extend(draw::save(&figure, out, "rotors")?);
    }
    Ok(files)
}

/// A line of a time panel drawing `series`.
fn line(label: String, series: &Series, color: RGBColor, dashed: bool) -> Line<'_> {
    Line {
        label,
        t: &series.t,
        y: &series.v,
        color,
        dashed,
    }
}

fn single<'a>(label: &str, unit: &str, series: &'a Series) -> Panel<'a> {
    Panel {
        y_label: format!("{label} [{unit}]"),
        lines: vec![line(label.to_string(), series, ACTUAL, false)],
    }
}

fn inputs(ts: &Timeseries) -> Result<Vec<Panel<'_>>, String> {
    Ok(vec![
        single("u", "N", ts.column("u")?),
        single("τ_φ", "N m", ts.column("tau_phi")?),
        single("τ_θ", "N m", ts.column("tau_theta")?),
        single("τ_ψ", "N m", ts.column("tau_psi")?),
    ])
}

/// Rotor speeds, actual solid and commanded dashed; `None` when the run has none. A column
/// counts when any value is non-zero: its envelope holds its lowest and highest values, so
/// it has one exactly when the file has one.
fn rotors(ts: &Timeseries) -> Option<Panel<'_>> {
    let mut lines = Vec::new();
    let flies = |s: &&Series| s.v.iter().any(|v| *v != 0.0);
    for i in 1..=bus::NUM_ROTORS {
        let color = PALETTE[i - 1];
        if let Some(s) = ts.get(&format!("rotor{i}")).filter(flies) {
            lines.push(line(format!("ω{i}"), s, color, false));
        }
        if let Some(s) = ts.get(&format!("rotor{i}_cmd")).filter(flies) {
            lines.push(line(format!("ω{i} commanded"), s, color, true));
        }
    }
    (!lines.is_empty()).then(|| Panel {
        y_label: "rotor speed [rad/s]".into(),
        lines,
    })
}

/// One panel per axis with its map's parameters (γ, or ζ_c, ω_c, P_c of eq. 45).
fn gains(ts: &Timeseries) -> Vec<Panel<'_>> {
    let params = [
        ("gamma", "γ [1/s]"),
        ("zeta", "ζ_c [-]"),
        ("omega", "ω_c [rad/s]"),
        ("pole", "P_c [1/s]"),
    ];
    bus::AXES
        .iter()
        .filter_map(|axis| {
            let lines: Vec<Line> = params
                .iter()
                .filter_map(|(key, symbol)| {
                    ts.get(&format!("{key}_{}", axis.name()))
                        .map(|s| (symbol, s))
                })
                .enumerate()
                .map(|(i, (symbol, s))| line(symbol.to_string(), s, PALETTE[i], false))
                .collect();
            (!lines.is_empty()).then(|| Panel {
                y_label: format!("{} axis", symbol(*axis)),
                lines,
            })
        })
        .collect()
}

/// The axis as the paper writes it.
fn symbol(axis: bus::Axis) -> &'static str {
    match axis {
        bus::Axis::X => "x",
        bus::Axis::Y => "y",
        bus::Axis::Z => "z",
        bus::Axis::Phi => "φ",
        bus::Axis::Theta => "θ",
        bus::Axis::Psi => "ψ",
    }
}

fn disturbances(ts: &Timeseries) -> Result<Vec<Panel<'_>>, String> {
    let group = |unit: &str, names: &[(&str, &str)]| -> Result<Panel<'_>, String> {
        Ok(Panel {
            y_label: unit.to_string(),
            lines: names
                .iter()
                .enumerate()
                .map(|(i, (column, label))| {
                    Ok(line(
                        label.to_string(),
                        ts.column(column)?,
                        PALETTE[i],
                        false,
                    ))
                })
                .collect::<Result<_, String>>()?,
        })
    };
    let mut panels = vec![
        group(
            "force [N]",
            &[("dist_fx", "ξ_x"), ("dist_fy", "ξ_y"), ("dist_fz", "ξ_z")],
        )?,
        group("ground effect [N]", &[("ground_effect", "ground effect")])?,
        group(
            "torque [N m]",
            &[
                ("dist_tau_phi", "d_φ"),
                ("dist_tau_theta", "d_θ"),
                ("dist_tau_psi", "d_ψ"),
            ],
        )?,
    ];
    // the envelope holds the lowest and highest mass: it varies when they differ
    let mass = &ts.column("mass")?.v;
    if mass.iter().any(|m| (m - mass[0]).abs() > 1e-12) {
        panels.push(group("mass [kg]", &[("mass", "m (eqs. 48–49)")])?);
    }
    Ok(panels)
}

/// The actual and reference paths of a run, (x, y, z) each.
struct Paths {
    title: String,
    actual: Vec<(f64, f64, f64)>,
    reference: Vec<(f64, f64, f64)>,
}

impl Paths {
    /// From the samples: a point of a path is x, y and z of one tick.
    fn new(ts: &Timeseries, title: &str) -> Result<Self, String> {
        let pick = |x: &str, y: &str, z: &str| -> Result<Vec<(f64, f64, f64)>, String> {
            let (x, y, z) = (ts.samples(x)?, ts.samples(y)?, ts.samples(z)?);
            let step = (x.len() / draw::MAX_POINTS).max(1);
            Ok((0..x.len())
                .step_by(step)
                .chain(x.len().checked_sub(1))
                .map(|i| (x[i], y[i], z[i]))
                .filter(|p| p.0.is_finite() && p.1.is_finite() && p.2.is_finite())
                .collect())
        };
        Ok(Self {
            title: title.to_string(),
            actual: pick("x", "y", "z")?,
            reference: pick("x_ref", "y_ref", "z_ref")?,
        })
    }

    /// Ranges of x, y (one span for both, so the plane path keeps its shape) and z (from the
    /// ground or below, to the highest point).
    fn ranges(&self) -> [(f64, f64); 3] {
        let mut r = [(f64::INFINITY, f64::NEG_INFINITY); 3];
        for p in self.actual.iter().chain(&self.reference) {
            for (i, v) in [p.0, p.1, p.2].into_iter().enumerate() {
                r[i] = (r[i].0.min(v), r[i].1.max(v));
            }
        }
        if !r[0].0.is_finite() {
            return [(-1.0, 1.0), (-1.0, 1.0), (0.0, 1.0)];
        }
        let half = ((r[0].1 - r[0].0).max(r[1].1 - r[1].0) / 2.0).max(0.5) * 1.1;
        let centred = |(lo, hi): (f64, f64)| ((lo + hi) / 2.0 - half, (lo + hi) / 2.0 + half);
        let (z_lo, z_hi) = r[2];
        let z_pad = 0.1 * (z_hi - z_lo).max(0.5);
        [
            centred(r[0]),
            centred(r[1]),
            (z_lo.min(0.0) - z_pad * 0.2, z_hi + z_pad),
        ]
    }
}

/// The 3-D path (x, y on the ground plane, z up).
struct Path3d(Paths);

impl Path3d {
    fn new(ts: &Timeseries, title: &str) -> Result<Self, String> {
        Paths::new(ts, title).map(Self)
    }
}

impl Figure for Path3d {
    fn size(&self) -> (u32, u32) {
        (1000, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let p = &self.0;
        let [x, y, z] = p.ranges();
        // plotters' 3-D y axis is the vertical one: (x, z, y) in the chart's coordinates
        let mut chart = ChartBuilder::on(root)
            .caption(&p.title, (draw::FONT, 26))
            .margin(20)
            .build_cartesian_3d(x.0..x.1, z.0..z.1, y.0..y.1)
            .map_err(err)?;
        chart.with_projection(|mut pb| {
            pb.yaw = 0.6;
            pb.pitch = 0.35;
            pb.scale = 0.85;
            pb.into_matrix()
        });
        chart
            .configure_axes()
            .label_style((draw::FONT, 14))
            .light_grid_style(BLACK.mix(0.08))
            .max_light_lines(3)
            .draw()
            .map_err(err)?;
        let to_chart = |v: &Vec<(f64, f64, f64)>| -> Vec<(f64, f64, f64)> {
            v.iter().map(|(a, b, c)| (*a, *c, *b)).collect()
        };
        draw::actual_and_reference(&mut chart, to_chart(&p.actual), to_chart(&p.reference))?;
        let axis_label = |text: &str, at: (f64, f64, f64)| {
            Text::new(
                text.to_string(),
                at,
                (draw::FONT, 18).into_font().color(&BLACK),
            )
        };
        // the x ticks run along the front edge y = y.1, the y ticks along x = x.1
        let out = 0.3 * (x.1 - x.0);
        chart
            .draw_series([
                axis_label("x [m]", ((x.0 + x.1) / 2.0, z.0, y.1 + out)),
                axis_label("y [m]", (x.1 + out, z.0, (y.0 + y.1) / 2.0)),
                axis_label("z [m]", (x.0, z.1, y.1)),
            ])
            .map_err(err)?;
        draw::legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

/// The path on the ground plane (x, y), equal scales.
struct PathPlane(Paths);

impl PathPlane {
    fn new(ts: &Timeseries, title: &str) -> Result<Self, String> {
        Paths::new(ts, title).map(Self)
    }
}

impl Figure for PathPlane {
    fn size(&self) -> (u32, u32) {
        (900, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let p = &self.0;
        let [x, y, _] = p.ranges();
        let mut chart = ChartBuilder::on(root)
            .caption(&p.title, (draw::FONT, 26))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .label_style((draw::FONT, 15))
            .axis_desc_style((draw::FONT, 18))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        let plane = |v: &Vec<(f64, f64, f64)>| -> Vec<(f64, f64)> {
            v.iter().map(|(a, b, _)| (*a, *b)).collect()
        };
        draw::actual_and_reference(&mut chart, plane(&p.actual), plane(&p.reference))?;
        draw::legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}
