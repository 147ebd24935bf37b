//! The dynamic compensator of one axis with its integral reconstructor.
//!
//! The error dynamics are simplified to ë_μ = v_μ + ξ_μ(t) (eq. 9), ξ_μ a Taylor polynomial of
//! order r (eq. 10). The integral reconstructor (eq. 11) ê_μ = ∫ v_μ dt estimates the rate of
//! e_μ up to a polynomial of degree r + 1 (eq. 12, which relates ê to ė: docs/paper-notes.md 8). The
//! controller of eqs. (13)–(14),
//!
//!   v = −β_{r+3} ê − β_{r+2} e − δ_{r+1},
//!   δ̇₀ = β₀ e,  δ̇_j = δ_{j−1} + β_j e (j = 1 … r+1),
//!
//! gives the closed loop e^(r+4) + Σ β_n e^(n) = 0 (eq. 15). For r = 1 this is the transfer
//! function of eqs. (20)–(22); this realisation keeps the gains inside the integrators, so a
//! gain that changes over time (the adaptive networks) moves no state abruptly.
//!
//! Discrete form: explicit Euler at the tick, dt = 1 ms, states updated after the output.
//!
//! Anti-windup: the reconstructor integrates the virtual control that was realised after
//! saturation (the acceleration really asked of the vehicle), and while the output is
//! saturated the integrators δ hold (conditional integration), so a saturated loop does
//! not wind up its disturbance model.
//!
//! Gain scheduling: a change of the lead gain β_{r+3} is taken up by δ_{r+1}
//! ([`Compensator::retune_lead`]), since β_{r+3} multiplies ê, which ramps under a constant
//! disturbance; the other gains multiply e and the δ's inputs, which stay bounded.
//!
//! Bumpless engagement: an axis that was held at rest (on the ground) and starts again
//! sets δ_{r+1} = −β_{r+2} e, so that v starts from 0 instead of jumping to −β_{r+2} e; the
//! closed loop is the same linear system from other initial states, and the error still
//! decays as eq. (15) predicts.
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, Section 3.1.

use crate::gains::MAX_GAINS;

/// Most integrators δ: r + 2 for r ≤ 4.
const MAX_DELTAS: usize = MAX_GAINS - 2;

/// The states of one axis's compensator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compensator {
    order: usize,
    dt: f64,
    /// [m/s or rad/s] integral reconstructor ê, eq. (11).
    reconstructed_rate: f64,
    /// δ₀ … δ_{r+1}, eq. (14).
    delta: [f64; MAX_DELTAS],
}

impl Compensator {
    /// Its states, for a checkpoint ([`crate::checkpoint`]).
    pub(crate) fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.put(self.reconstructed_rate);
        w.put_all(&self.delta);
    }

    pub(crate) fn load_state(&mut self, r: &mut crate::checkpoint::StateReader) {
        self.reconstructed_rate = r.take();
        r.take_all(&mut self.delta);
    }

    /// A compensator of Taylor order r (1 ≤ r ≤ 4) at rest, stepped every `dt` seconds.
    pub fn new(order: usize, dt: f64) -> Self {
        assert!(
            (1..=4).contains(&order),
            "Taylor order {order} outside 1..=4"
        );
        Self {
            order,
            dt,
            reconstructed_rate: 0.0,
            delta: [0.0; MAX_DELTAS],
        }
    }

    /// ê, the integral reconstructor of eq. (11).
    pub fn reconstructed_rate(&self) -> f64 {
        self.reconstructed_rate
    }

    /// Eq. (13): the virtual control v for error e and gains β₀ … β_{r+3}.
    #[inline]
    pub fn output(&self, error: f64, beta: &[f64; MAX_GAINS]) -> f64 {
        let r = self.order;
        -beta[r + 3] * self.reconstructed_rate - beta[r + 2] * error - self.delta[r + 1]
    }

    /// Advances eqs. (11) and (14) by one tick; `realised` is the virtual control that
    /// was applied, `saturated` says it differs from the asked v (the δ then hold).
    #[inline]
    pub fn update(&mut self, error: f64, beta: &[f64; MAX_GAINS], realised: f64, saturated: bool) {
        let dt = self.dt;
        self.reconstructed_rate += realised * dt;
        if saturated {
            return;
        }
        for j in (1..=self.order + 1).rev() {
            self.delta[j] += (self.delta[j - 1] + beta[j] * error) * dt;
        }
        self.delta[0] += beta[0] * error * dt;
    }

    /// Gain-scheduling bumplessly: the lead gain β_{r+3} of eq. (13) changes from `old` to
    /// `new`, and δ_{r+1} takes up the difference, so that the term β_{r+3} ê keeps the
    /// value it had. Under a constant disturbance ê ramps without bound (eq. 12: it differs
    /// from ė by a polynomial of degree r + 1, absorbed by δ_{r+1}), so without this every
    /// change Δβ_{r+3} moves v by Δβ_{r+3} ê, a kick that grows with the time flown
    /// (docs/paper-notes.md, "Gain scheduling"). With constant gains it does nothing, and the
    /// frozen-time closed loop of eq. (15) is the same.
    #[inline]
    pub fn retune_lead(&mut self, old: f64, new: f64) {
        let r = self.order;
        self.delta[r + 1] -= (new - old) * self.reconstructed_rate;
    }

    /// Starts from rest so that v = 0 for this error (bumpless engagement).
    pub fn engage(&mut self, error: f64, beta: &[f64; MAX_GAINS]) {
        self.reset();
        self.delta[self.order + 1] = -beta[self.order + 2] * error;
    }

    /// Back to rest: the vehicle sits on the ground and nothing may wind up.
    pub fn reset(&mut self) {
        self.reconstructed_rate = 0.0;
        self.delta = [0.0; MAX_DELTAS];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gains::binomial_gains;

    /// Runs the compensator on a double integrator ë = v + a + b t (a constant-plus-ramp
    /// disturbance) from e(0) = e0, returns (t, e) samples.
    fn double_integrator(
        gamma: f64,
        order: usize,
        a: f64,
        b: f64,
        e0: f64,
        dt: f64,
        seconds: f64,
    ) -> Vec<(f64, f64)> {
        let mut beta = [0.0; MAX_GAINS];
        binomial_gains(gamma, order, &mut beta);
        let mut c = Compensator::new(order, dt);
        let (mut e, mut rate) = (e0, 0.0);
        let n = (seconds / dt) as usize;
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let t = k as f64 * dt;
            out.push((t, e));
            let v = c.output(e, &beta);
            c.update(e, &beta, v, false);
            // exact integration of ë = v + a + b t over the step, v held
            let acc0 = v + a + b * t;
            e += rate * dt + 0.5 * acc0 * dt * dt + b * dt * dt * dt / 6.0;
            rate += acc0 * dt + 0.5 * b * dt * dt;
        }
        out
    }

    /// Eq. (22) with (s + γ)^5: e(t) = p(t) e^(−γt), p of degree ≤ 4. Fit p by least squares
    /// on the samples and check the fit explains e(t): the error decays exactly as the
    /// chosen Hurwitz polynomial predicts, despite the ramp disturbance.
    #[test]
    fn rejects_constant_plus_ramp_disturbance_as_eq_22_predicts() {
        let gamma = 4.0;
        let samples = double_integrator(gamma, 1, 2.0, 0.5, 0.3, 1e-4, 6.0);
        let rows = samples.len();
        let mut a = nalgebra::DMatrix::<f64>::zeros(rows, 5);
        let mut y = nalgebra::DVector::<f64>::zeros(rows);
        for (i, (t, e)) in samples.iter().enumerate() {
            for j in 0..5 {
                a[(i, j)] = t.powi(j as i32) * (-gamma * t).exp();
            }
            y[i] = *e;
        }
        let fit = a.clone().svd(true, true).solve(&y, 1e-14).unwrap();
        let residual = (&a * &fit - &y).abs().max();
        let peak = y.abs().max();
        assert!(residual < 2e-3 * peak, "residual {residual} vs peak {peak}");
        // a wrong decay rate does not fit as well
        let mut wrong = a.clone();
        for (i, (t, _)) in samples.iter().enumerate() {
            for j in 0..5 {
                wrong[(i, j)] = t.powi(j as i32) * (-1.5 * gamma * t).exp();
            }
        }
        let fit_wrong = wrong.clone().svd(true, true).solve(&y, 1e-14).unwrap();
        let residual_wrong = (&wrong * &fit_wrong - &y).abs().max();
        assert!(
            residual_wrong > 10.0 * residual,
            "{residual_wrong} vs {residual}"
        );
        // and the error is gone at the end, ramp or not
        assert!(samples.last().unwrap().1.abs() < 1e-4 * 0.3);
    }

    /// Under a constant disturbance ê ramps (here to 50 m/s); a change of γ then moves v
    /// only through the error terms, not by Δβ₄ ê.
    #[test]
    fn a_new_lead_gain_leaves_the_output_where_it_was() {
        let (mut old, mut new) = ([0.0; MAX_GAINS], [0.0; MAX_GAINS]);
        binomial_gains(6.0, 1, &mut old);
        binomial_gains(6.5, 1, &mut new);
        let mut c = Compensator::new(1, 1e-3);
        for _ in 0..10_000 {
            c.update(0.0, &old, 5.0, false);
        }
        assert!((c.reconstructed_rate() - 50.0).abs() < 1e-9);
        let before = c.output(0.0, &old);
        c.retune_lead(old[4], new[4]);
        assert!((c.output(0.0, &new) - before).abs() < 1e-9);
        // without the transfer the same change would move v by Δβ₄ ê = 2.5 · 50
        assert!(((new[4] - old[4]) * c.reconstructed_rate() - 125.0).abs() < 1e-9);
    }

    #[test]
    fn higher_taylor_orders_reject_a_parabola() {
        // ξ = 1 + t + t² is a polynomial of degree 2: r = 2 rejects it, r = 1 does not.
        let run = |order: usize| {
            let mut beta = [0.0; MAX_GAINS];
            binomial_gains(5.0, order, &mut beta);
            let dt = 1e-4;
            let mut c = Compensator::new(order, dt);
            let (mut e, mut rate) = (0.0_f64, 0.0_f64);
            for k in 0..(12.0 / dt) as usize {
                let t = k as f64 * dt;
                let v = c.output(e, &beta);
                c.update(e, &beta, v, false);
                let acc = v + 1.0 + t + t * t;
                e += rate * dt + 0.5 * acc * dt * dt;
                rate += acc * dt;
            }
            e.abs()
        };
        let (r1, r2) = (run(1), run(2));
        assert!(r2 < 1e-3, "r = 2 leaves {r2}");
        assert!(r1 > 10.0 * r2, "r = 1 leaves {r1}, r = 2 {r2}");
    }
}
