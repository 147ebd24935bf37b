//! Sums of many small terms kept exact to a few ulps (Neumaier's compensated summation), for
//! the integral metrics of eqs. (41)–(43), whose runs add 10⁵–10⁷ terms a sum.

use serde::{Deserialize, Serialize};

/// N sums side by side, each with Neumaier's compensation: the rounding error of each
/// addition is kept apart and added back at the end, so a sum of 10⁷ terms stays exact to a
/// few ulps. The error is Knuth's TwoSum, exact in either order of magnitude and without a
/// branch, so that the N lanes go through the vector unit together.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(try_from = "SumsAsLists")]
pub struct CompensatedSums<const N: usize> {
    sum: [f64; N],
    compensation: [f64; N],
}

/// [`CompensatedSums`] as serde writes it, two sequences (serde has no arrays of any
/// length N); written from borrowed slices, so a logger's state save copies nothing.
#[derive(Serialize)]
struct SumsAsSlices<'a> {
    sum: &'a [f64],
    compensation: &'a [f64],
}

/// The same two sequences, read back.
#[derive(Deserialize)]
struct SumsAsLists {
    sum: Vec<f64>,
    compensation: Vec<f64>,
}

impl<const N: usize> Serialize for CompensatedSums<N> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        SumsAsSlices {
            sum: &self.sum,
            compensation: &self.compensation,
        }
        .serialize(serializer)
    }
}

impl<const N: usize> TryFrom<SumsAsLists> for CompensatedSums<N> {
    type Error = String;

    fn try_from(lists: SumsAsLists) -> Result<Self, String> {
        let length = |v: Vec<f64>| {
            let n = v.len();
            <[f64; N]>::try_from(v).map_err(|_| format!("{n} sums where {N} belong"))
        };
        Ok(Self {
            sum: length(lists.sum)?,
            compensation: length(lists.compensation)?,
        })
    }
}

impl<const N: usize> CompensatedSums<N> {
    pub const ZERO: Self = Self {
        sum: [0.0; N],
        compensation: [0.0; N],
    };

    /// Adds `x[i]` to sum i.
    #[inline]
    pub fn add(&mut self, x: [f64; N]) {
        for ((sum, compensation), x) in self.sum.iter_mut().zip(&mut self.compensation).zip(x) {
            let t = *sum + x;
            let x_part = t - *sum;
            let sum_part = t - x_part;
            let error = (*sum - sum_part) + (x - x_part);
            // an infinity or NaN stays as it is: its error (∞ − ∞) is not kept
            *compensation += if t.is_finite() { error } else { 0.0 };
            *sum = t;
        }
    }

    #[inline]
    pub fn values(&self) -> [f64; N] {
        std::array::from_fn(|i| self.sum[i] + self.compensation[i])
    }
}
