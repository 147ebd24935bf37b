//! Drawing on any plotters backend, saved as PNG and SVG: the embedded font, the colours,
//! and the pieces every figure uses (time panels with fault windows, decimated lines).
//!
//! The font is DejaVu Sans from the `dejavu` crate, registered with plotters' ab_glyph text
//! renderer: no system font or library is looked up, so a fresh machine draws the same PNG.
//! SVG text names the family `sans-serif` and is rendered by the viewer.

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font family every text uses.
pub const FONT: &str = "sans-serif";

/// The measured (actual) value: solid.
pub const ACTUAL: RGBColor = RGBColor(31, 119, 180);
/// The reference: dashed, as the paper draws it.
pub const REFERENCE: RGBColor = RGBColor(214, 39, 40);
/// Further lines of one panel, in order.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];
/// A fault's window on a time axis.
pub const FAULT: RGBColor = RGBColor(255, 152, 0);

/// At most this many points a line: a 45 s run has 45 000 ticks, which would make every SVG
/// megabytes; min/max per bucket keeps every peak.
pub const MAX_POINTS: usize = 3000;

/// Registers the embedded font once.
pub fn init_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "the embedded DejaVu Sans font did not load".to_string())
    })
    .clone()
}

/// A figure that draws itself on any backend.
pub trait Figure {
    /// Pixel size of the PNG (and the SVG's size in px).
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Draws `figure` into `<dir>/<name>.png` and `<dir>/<name>.svg`; returns both paths.
pub fn save(figure: &impl Figure, dir: &Path, name: &str) -> Result<[PathBuf; 2], String> {
    init_font()?;
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    let io = |p: &Path, e: &dyn std::fmt::Debug| format!("{}: {e:?}", p.display());
    {
        let root = BitMapBackend::new(&png, figure.size()).into_drawing_area();
        root.fill(&WHITE).map_err(|e| io(&png, &e))?;
        figure
            .draw(&root)
            .map_err(|e| format!("{}: {e}", png.display()))?;
        root.present().map_err(|e| io(&png, &e))?;
    }
    {
        let root = SVGBackend::new(&svg, figure.size()).into_drawing_area();
        root.fill(&WHITE).map_err(|e| io(&svg, &e))?;
        figure
            .draw(&root)
            .map_err(|e| format!("{}: {e}", svg.display()))?;
        root.present().map_err(|e| io(&svg, &e))?;
    }
    Ok([png, svg])
}

/// Draws `actual` solid and `reference` dashed (the paper's convention), with legend entries.
pub fn actual_and_reference<DB, CT, P>(
    chart: &mut ChartContext<'_, DB, CT>,
    actual: Vec<P>,
    reference: Vec<P>,
) -> Result<(), String>
where
    DB: DrawingBackend,
    CT: CoordTranslate<From = P>,
    P: Clone + 'static,
{
    chart
        .draw_series(LineSeries::new(actual, ACTUAL.stroke_width(2)))
        .map_err(err)?
        .label("actual")
        .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], ACTUAL.stroke_width(2)));
    chart
        .draw_series(DashedLineSeries::new(
            reference,
            8,
            5,
            REFERENCE.stroke_width(2),
        ))
        .map_err(err)?
        .label("reference")
        .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 8, b)], REFERENCE.stroke_width(2)));
    Ok(())
}

/// The legend box every figure uses, at `position`.
pub fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()
        .map_err(err)
}

/// A plotters error as text.
pub fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing failed: {e:?}")
}

/// The finite points of (x, y), about `MAX_POINTS` of them: the first and last point and,
/// per bucket, the lowest and highest y in time order.
pub fn decimate(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let points: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    if points.len() <= MAX_POINTS {
        return points;
    }
    let buckets = MAX_POINTS / 2;
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    out.push(points[0]);
    for chunk in points.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        for p in [chunk[a], chunk[b]] {
            if out.last().is_none_or(|l: &(f64, f64)| l.0 < p.0) {
                out.push(p);
            }
        }
    }
    if out.last() != points.last() {
        out.push(*points.last().expect("more than MAX_POINTS points"));
    }
    out
}

/// [lo, hi] of the finite values of `ys`, padded by 5 % (a flat line gets a visible band).
pub fn range(ys: &[&[(f64, f64)]]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for y in ys.iter().flat_map(|s| s.iter().map(|p| p.1)) {
        lo = lo.min(y);
        hi = hi.max(y);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let size = hi.abs().max(lo.abs());
    let pad = if span > 1e-9 * size.max(1e-12) {
        0.05 * span
    } else if size > 1e-9 {
        0.1 * size // a constant: ±10 % around it
    } else {
        1.0 // zero all along: a band of ±1 unit, not a zoom into rounding
    };
    (lo - pad, hi + pad)
}

/// A fault's window [start, end] on the time axis, with its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub start: f64,
    /// The window's end; a fault without one is drawn as a line at `start`.
    pub end: Option<f64>,
    pub label: String,
}

/// One line of a time panel.
pub struct Line<'a> {
    pub label: String,
    pub t: &'a [f64],
    pub y: &'a [f64],
    pub color: RGBColor,
    pub dashed: bool,
}

/// One panel of a [`TimePanels`] figure: a y axis and its lines.
pub struct Panel<'a> {
    /// The y axis's label with its unit, e.g. "x [m]".
    pub y_label: String,
    pub lines: Vec<Line<'a>>,
}

/// Panels stacked over one shared time axis, fault windows shaded on every one.
pub struct TimePanels<'a> {
    pub title: String,
    pub panels: Vec<Panel<'a>>,
    pub marks: &'a [Mark],
}

impl Figure for TimePanels<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 120 + 260 * self.panels.len() as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled(&self.title, (FONT, 26)).map_err(err)?;
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        let (t0, t1) = self
            .panels
            .iter()
            .flat_map(|p| p.lines.iter())
            .flat_map(|l| l.t.iter().copied().filter(|t| t.is_finite()))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                (a.min(t), b.max(t))
            });
        let (t0, t1) = if t0 < t1 { (t0, t1) } else { (0.0, 1.0) };
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            let lines: Vec<(&Line, Vec<(f64, f64)>)> = panel
                .lines
                .iter()
                .map(|l| (l, decimate(l.t, l.y)))
                .collect();
            let all: Vec<&[(f64, f64)]> = lines.iter().map(|(_, p)| p.as_slice()).collect();
            let (lo, hi) = range(&all);
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .margin_right(24)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(t0..t1, lo..hi)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .y_desc(panel.y_label.as_str())
                .label_style((FONT, 15))
                .axis_desc_style((FONT, 17))
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(err)?;
            for m in self.marks {
                let end = m.end.unwrap_or(m.start).max(m.start + (t1 - t0) * 2e-3);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(m.start, lo), (end, hi)],
                        FAULT.mix(0.25).filled(),
                    )))
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        m.label.clone(),
                        (m.start, hi),
                        (FONT, 13).into_font().color(&BLACK),
                    )))
                    .map_err(err)?;
            }
            for (line, points) in &lines {
                let style = line.color.stroke_width(2);
                let color = line.color;
                if line.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(points.clone(), 8, 5, style))
                        .map_err(err)?
                        .label(line.label.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 8, y)], color.stroke_width(2))
                        });
                } else {
                    chart
                        .draw_series(LineSeries::new(points.clone(), style))
                        .map_err(err)?
                        .label(line.label.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                        });
                }
            }
            legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_peaks_and_the_ends_of_a_long_line() {
        let t: Vec<f64> = (0..45_000).map(|k| k as f64 * 1e-3).collect();
        let mut y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        y[12_345] = 9.0;
        y[30_000] = -7.0;
        y[100] = f64::NAN;
        let d = decimate(&t, &y);
        assert!(d.len() <= MAX_POINTS + 2, "{}", d.len());
        assert!(d.contains(&(t[12_345], 9.0)) && d.contains(&(t[30_000], -7.0)));
        assert_eq!(d.first(), Some(&(0.0, 0.0)));
        assert_eq!(d.last(), Some(&(t[44_999], y[44_999])));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "time order kept");
        let short = decimate(&t[..10], &y[..10]);
        assert_eq!(short.len(), 10);
    }

    #[test]
    fn ranges_pad_and_a_flat_line_gets_a_band() {
        let a = [(0.0, 1.0), (1.0, 3.0)];
        assert_eq!(range(&[&a]), (0.9, 3.1));
        let flat = [(0.0, 2.0), (1.0, 2.0)];
        assert_eq!(range(&[&flat]), (1.8, 2.2));
        let zero = [(0.0, 0.0), (1.0, 0.0)];
        assert_eq!(range(&[&zero]), (-1.0, 1.0));
        assert_eq!(range(&[&[]]), (-1.0, 1.0));
    }
}
