//! The distribution of one figure over the cases of a matrix (`quadloop test`'s summary):
//! a histogram of the values, the bound drawn as dashed vertical lines.

use crate::draw::{self, err, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Bars of the histogram.
const BINS: usize = 20;

/// One figure over many cases.
pub struct Histogram<'a> {
    pub title: &'a str,
    /// The figure's name on the x axis.
    pub label: &'a str,
    /// Its values, one a case (non-finite ones are left out).
    pub values: &'a [f64],
    /// The bound: min and max, either absent.
    pub bounds: [Option<f64>; 2],
}

impl Histogram<'_> {
    /// Draws `<dir>/<name>.png` and `.svg`.
    pub fn save(&self, dir: &Path, name: &str) -> Result<[PathBuf; 2], String> {
        draw::save(self, dir, name)
    }

    /// The x range: the values and the bounds, widened a little.
    fn x_range(&self) -> (f64, f64) {
        let all = self
            .values
            .iter()
            .copied()
            .chain(self.bounds.iter().flatten().copied())
            .filter(|v| v.is_finite());
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if !lo.is_finite() {
            return (0.0, 1.0);
        }
        let pad = ((hi - lo) * 0.05).max(lo.abs().max(1e-12) * 1e-3);
        (lo - pad, hi + pad)
    }

    /// Counts per bin over `range`.
    fn counts(&self, (lo, hi): (f64, f64)) -> [usize; BINS] {
        let mut counts = [0; BINS];
        let width = (hi - lo) / BINS as f64;
        for v in self.values.iter().filter(|v| v.is_finite()) {
            let bin = (((v - lo) / width) as usize).min(BINS - 1);
            counts[bin] += 1;
        }
        counts
    }
}

impl Figure for Histogram<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 420)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let range = self.x_range();
        let counts = self.counts(range);
        let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.15;
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, (draw::FONT, 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(range.0..range.1, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(self.label)
            .y_desc("cases")
            .label_style((draw::FONT, 14))
            .draw()
            .map_err(err)?;
        let width = (range.1 - range.0) / BINS as f64;
        chart
            .draw_series(
                counts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| **c > 0)
                    .map(|(i, c)| {
                        let x0 = range.0 + i as f64 * width;
                        Rectangle::new(
                            [(x0, 0.0), (x0 + width * 0.92, *c as f64)],
                            draw::ACTUAL.mix(0.8).filled(),
                        )
                    }),
            )
            .map_err(err)?;
        for bound in self.bounds.iter().flatten() {
            chart
                .draw_series(DashedLineSeries::new(
                    [(*bound, 0.0), (*bound, top)],
                    8,
                    5,
                    draw::REFERENCE.stroke_width(2),
                ))
                .map_err(err)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_fall_in_bins_that_add_up_and_the_range_holds_the_bounds() {
        let values = [1.0, 1.1, 1.2, 2.0, f64::NAN];
        let h = Histogram {
            title: "t",
            label: "x",
            values: &values,
            bounds: [None, Some(3.0)],
        };
        let range = h.x_range();
        assert!(range.0 < 1.0 && range.1 > 3.0);
        let counts = h.counts(range);
        assert_eq!(counts.iter().sum::<usize>(), 4);
        assert_eq!(counts[0], 1);
    }
}
