//! The B-spline artificial neural network (Bs-ANN) that computes one gain-map parameter,
//! eqs. (27)–(28), with the design decisions the paper leaves open (docs/paper-notes.md, "Bs-ANN").
//!
//! **Inputs.** The magnitude of the tracking error |e| and of its rate |ė̂|. The rate is
//! the integral reconstructor ê of eq. (11) passed through a washout of order r + 2,
//! s^(r+2) / (s + a)^(r+2): by eq. (12) ê differs from ė by a polynomial of degree r + 1,
//! which that washout removes exactly in steady state, so a constant disturbance (whose
//! reconstructor ramps without bound) does not pin the network at its range limit.
//!
//! **Basis (the hidden layer).** "Four third-order basis functions: two for the error and
//! two for its derivative." Each input is scaled to s = min(|x| / R, 1) with R its
//! `input_range`; its two functions are the order-3 (quadratic) cardinal B-spline N
//! (knots at unit spacing) centred at s = 0 and s = 1, normalised to a partition of unity:
//! a₁ = N(s) / (N(s) + N(s − 1)), a₂ = N(s − 1) / (N(s) + N(s − 1)). The two inputs are
//! univariate and their outputs add, so eq. (27) reads
//! y = a₁(|e|) w₁ + a₂(|e|) w₂ + a₃(|ė̂|) w₃ + a₄(|ė̂|) w₄: w₁ and w₃ act near zero error,
//! w₂ and w₄ at large error, and y stays between the sums of the smaller and the larger
//! weight of each pair (Table 3's w_z = (30, 20, 3, 3) gives γ_z ∈ [23, 33]).
//!
//! **Output.** `identity`: p = clamp(y, lo, hi); `logistic`: p = lo + (hi − lo)/(1 + e^(−y))
//! (for PSO weights in [−5, 5], Exp. 3). The bounds keep each closed-loop polynomial
//! Hurwitz (ζ, ω, P, γ > 0) and the scenario check keeps the attitude γ at least three
//! times the position γ (docs/paper-notes.md, cascade).
//!
//! **Smoothing.** The parameter reaches the gain map through a first-order low-pass of
//! time constant `smoothing`: gains that follow |e| instantly modulate the loop at its own
//! frequencies and destabilise it (observed in Exp. 4 with attitude γ ≈ 30, stable when
//! fixed at any value in [16, 48]); a slowly varying gain keeps the frozen-time analysis of
//! eq. (15) valid.
//!
//! **Learning signal** e_i(t) of eq. (28), the "instantaneous output error": the gain
//! should rise while the tracking error is large and relax to its trained value when it is
//! small, so e_i = |e| / E − σ (y − y₀), with E the `error_scale`, σ the `leak` and y₀ the
//! output the initial (trained) weights give at the same inputs. The update is then eq. (28)
//! exactly, normalised least mean squares: w ← w + ℓ e_i a / ‖a‖², which moves y by ℓ e_i
//! per tick. While the output sits on a bound and the signal pushes further, nothing is
//! learned (projection), so weights do not wind up.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, Section 3.2;
//! M. Brown and C. Harris, Neurofuzzy Adaptive Modelling and Control, Prentice Hall 1994
//! (B-spline networks, normalised LMS).

use scenario::{NetworkSpec, OutputMap};

/// Number of weights h of eq. (27).
pub const NUM_WEIGHTS: usize = 4;

/// The order-3 (quadratic) cardinal B-spline centred at 0, support [−1.5, 1.5].
#[inline]
fn quadratic_bspline(x: f64) -> f64 {
    let a = x.abs();
    if a <= 0.5 {
        0.75 - a * a
    } else if a < 1.5 {
        0.5 * (1.5 - a) * (1.5 - a)
    } else {
        0.0
    }
}

/// The two normalised basis functions of one input magnitude scaled by its range, given
/// as 1 / range, so that the tick multiplies where it would divide.
#[inline]
fn input_pair(magnitude: f64, per_range: f64) -> [f64; 2] {
    let s = (magnitude * per_range).min(1.0);
    let s = if s.is_nan() { 1.0 } else { s };
    let low = quadratic_bspline(s);
    let high = quadratic_bspline(s - 1.0);
    let per_sum = 1.0 / (low + high);
    [low * per_sum, high * per_sum]
}

/// Eq. (27)'s basis vector a for error magnitude |e| and rate magnitude |ė̂|, with the
/// inputs' ranges given as their reciprocals.
#[inline]
pub fn basis(error: f64, rate: f64, per_range: &[f64; 2]) -> [f64; NUM_WEIGHTS] {
    let [a1, a2] = input_pair(error.abs(), per_range[0]);
    let [a3, a4] = input_pair(rate.abs(), per_range[1]);
    [a1, a2, a3, a4]
}

/// One network: its weights, learning settings and the initial weights it relaxes to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BsplineNetwork {
    weights: [f64; NUM_WEIGHTS],
    initial: [f64; NUM_WEIGHTS],
    learning_rate: f64,
    /// 1 / `input_range` of each input.
    per_range: [f64; 2],
    /// 1 / `error_scale` (E of e_i).
    per_error_scale: f64,
    leak: f64,
    bounds: [f64; 2],
    map: OutputMap,
    /// dt / smoothing, 1 for no smoothing.
    smoothing_gain: f64,
    /// The smoothed parameter; NaN before the first tick.
    smoothed: f64,
}

impl BsplineNetwork {
    /// Its weights and smoothed output, for a checkpoint ([`crate::checkpoint`]).
    pub(crate) fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.put_all(&self.weights);
        w.put(self.smoothed);
    }

    pub(crate) fn load_state(&mut self, r: &mut crate::checkpoint::StateReader) {
        r.take_all(&mut self.weights);
        self.smoothed = r.take();
    }

    /// A network with the spec's initial weights; `learning` false freezes it.
    pub fn new(spec: &NetworkSpec, learning: bool) -> Self {
        Self {
            weights: spec.weights,
            initial: spec.weights,
            learning_rate: if learning { spec.learning_rate } else { 0.0 },
            per_range: spec.input_range.map(|r| 1.0 / r),
            per_error_scale: 1.0 / spec.error_scale,
            leak: spec.leak,
            bounds: spec.bounds,
            map: spec.map,
            smoothing_gain: if spec.smoothing > bus::DT {
                bus::DT / spec.smoothing
            } else {
                1.0
            },
            smoothed: f64::NAN,
        }
    }

    /// The current weights.
    pub fn weights(&self) -> &[f64; NUM_WEIGHTS] {
        &self.weights
    }

    /// Eq. (27): y = a w.
    #[inline]
    fn raw_output(weights: &[f64; NUM_WEIGHTS], a: &[f64; NUM_WEIGHTS]) -> f64 {
        a.iter().zip(weights).map(|(ai, wi)| ai * wi).sum()
    }

    /// The parameter for output y.
    #[inline]
    fn map_output(&self, y: f64) -> f64 {
        let [lo, hi] = self.bounds;
        match self.map {
            OutputMap::Identity => y.clamp(lo, hi),
            OutputMap::Logistic => lo + (hi - lo) / (1.0 + (-y).exp()),
        }
    }

    /// The parameter for these inputs, without learning, through the smoothing low-pass.
    #[inline]
    pub fn evaluate(&mut self, error: f64, rate: f64) -> f64 {
        let a = basis(error, rate, &self.per_range);
        let p = self.map_output(Self::raw_output(&self.weights, &a));
        self.smooth(p)
    }

    #[inline]
    fn smooth(&mut self, p: f64) -> f64 {
        self.smoothed = if self.smoothed.is_nan() {
            p
        } else {
            self.smoothed + (p - self.smoothed) * self.smoothing_gain
        };
        self.smoothed
    }

    /// The parameter for this tick's inputs, then one learning step of eq. (28).
    #[inline]
    pub fn step(&mut self, error: f64, rate: f64) -> f64 {
        let a = basis(error, rate, &self.per_range);
        let y = Self::raw_output(&self.weights, &a);
        let parameter = self.smooth(self.map_output(y));
        if self.learning_rate > 0.0 && error.is_finite() {
            let y0 = Self::raw_output(&self.initial, &a);
            let signal = error.abs() * self.per_error_scale - self.leak * (y - y0);
            let pinned = self.map == OutputMap::Identity
                && ((y >= self.bounds[1] && signal > 0.0) || (y <= self.bounds[0] && signal < 0.0));
            if !pinned {
                let norm2: f64 = a.iter().map(|ai| ai * ai).sum();
                let step = self.learning_rate * signal / norm2;
                for (w, ai) in self.weights.iter_mut().zip(&a) {
                    *w += step * ai;
                }
            }
        }
        parameter
    }
}

/// The washout s^n / (s + a)^n of the networks' rate input, n = r + 2 ≤ 6 first-order
/// high-pass stages y' = x' − a y, stepped by explicit Euler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Washout {
    stages: usize,
    corner_dt: f64,
    last_input: [f64; 6],
    output: [f64; 6],
}

impl Washout {
    /// Its stages, for a checkpoint ([`crate::checkpoint`]).
    pub(crate) fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.put_all(&self.last_input);
        w.put_all(&self.output);
    }

    pub(crate) fn load_state(&mut self, r: &mut crate::checkpoint::StateReader) {
        r.take_all(&mut self.last_input);
        r.take_all(&mut self.output);
    }

    pub fn new(stages: usize, corner: f64, dt: f64) -> Self {
        assert!((1..=6).contains(&stages));
        Self {
            stages,
            corner_dt: corner * dt,
            last_input: [0.0; 6],
            output: [0.0; 6],
        }
    }

    /// Feeds x, returns the washed-out value.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        let mut input = x;
        for i in 0..self.stages {
            let y = self.output[i] + (input - self.last_input[i]) - self.corner_dt * self.output[i];
            self.last_input[i] = input;
            self.output[i] = y;
            input = y;
        }
        input
    }

    pub fn reset(&mut self) {
        self.last_input = [0.0; 6];
        self.output = [0.0; 6];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(weights: [f64; 4]) -> NetworkSpec {
        NetworkSpec {
            weights,
            learning_rate: 5e-4,
            input_range: [1.0, 1.0],
            error_scale: 0.1,
            leak: 0.5,
            bounds: [1.0, 100.0],
            map: OutputMap::Identity,
            smoothing: 0.0,
        }
    }

    #[test]
    fn basis_is_a_partition_of_unity_per_input() {
        for &(e, r) in &[(0.0, 0.0), (0.3, 2.0), (-0.7, -0.1), (5.0, 0.5)] {
            let a = basis(e, r, &[1.0, 1.0]);
            assert!(
                (a[0] + a[1] - 1.0).abs() < 1e-15 && (a[2] + a[3] - 1.0).abs() < 1e-15,
                "{a:?}"
            );
            assert!(a.iter().all(|x| *x > 0.0));
        }
        // more error, more weight on the "large" function
        assert!(basis(0.8, 0.0, &[1.0, 1.0])[1] > basis(0.2, 0.0, &[1.0, 1.0])[1]);
    }

    #[test]
    fn table_3_weights_bound_the_gain() {
        let mut net = BsplineNetwork::new(&spec([30.0, 20.0, 3.0, 3.0]), false);
        let small = net.step(0.0, 0.0);
        let large = net.step(10.0, 10.0);
        assert!(
            small > 23.0 && small < 33.0 && large > 23.0 && large < 33.0,
            "{small} {large}"
        );
        assert!(small > large, "w₁ = 30 dominates at small error");
    }

    #[test]
    fn gain_rises_under_error_and_relaxes_after() {
        let mut net = BsplineNetwork::new(&spec([2.0; 4]), true);
        let start = net.step(0.0, 0.0);
        let mut raised = start;
        for _ in 0..2000 {
            raised = net.step(0.5, 0.0);
        }
        assert!(raised > start + 0.5, "{start} → {raised}");
        let mut relaxed = raised;
        for _ in 0..20000 {
            relaxed = net.step(0.0, 0.0);
        }
        assert!(
            (relaxed - start).abs() < 0.05,
            "{start} → {raised} → {relaxed}"
        );
    }

    #[test]
    fn frozen_network_does_not_learn() {
        let mut net = BsplineNetwork::new(&spec([2.0; 4]), false);
        for _ in 0..1000 {
            net.step(1.0, 1.0);
        }
        assert_eq!(net.weights(), &[2.0; 4]);
    }

    #[test]
    fn bounds_hold_and_weights_do_not_wind_up() {
        let mut s = spec([2.0; 4]);
        s.bounds = [1.0, 3.0];
        s.leak = 0.0;
        let mut net = BsplineNetwork::new(&s, true);
        for _ in 0..100_000 {
            assert!(net.step(1.0, 0.0) <= 3.0);
        }
        assert!(
            net.weights().iter().all(|w| *w < 4.0),
            "{:?}",
            net.weights()
        );
    }

    #[test]
    fn washout_removes_polynomials_of_its_order() {
        // three stages remove a parabola: ê = 1 + 2t + 3t² washes out to ≈ 0
        let dt = 1e-3;
        let mut w = Washout::new(3, 1.0, dt);
        let mut out = 0.0;
        for k in 0..20_000 {
            let t = k as f64 * dt;
            out = w.step(1.0 + 2.0 * t + 3.0 * t * t);
        }
        assert!(out.abs() < 1e-2, "{out}");
        // but a fast oscillation passes
        let mut w = Washout::new(3, 1.0, dt);
        let mut peak: f64 = 0.0;
        for k in 0..20_000 {
            let t = k as f64 * dt;
            let y = w.step((20.0 * t).sin());
            if t > 10.0 {
                peak = peak.max(y.abs());
            }
        }
        assert!(peak > 0.95, "{peak}");
    }
}
