//! Bézier building blocks of section 4.1: the transition polynomial of eq. (30), as
//! corrected in `docs/paper-notes.md` item 1, with its analytic derivatives, and the cubic
//! Bézier curve on the plane of eq. (31).
//!
//! - (30): B(τ) = τ⁵ (252 − 1050 τ + 1800 τ² − 1575 τ³ + 700 τ⁴ − 126 τ⁵), τ clamped to
//!   [0, 1] ([`transition`]); d^n B/dτ^n ([`transition_derivative`]);
//! - (31): the cubic Bézier point for a parameter 𝒯 ∈ [0, 1] ([`bezier_point`]);
//! - the normalised time τ = (t − T_i)/(T_f − T_i) clamped to [0, 1] that both use
//!   ([`unit_parameter`]).
//!
//! B is not symmetric about τ = ½: B′(τ) = 1260 τ⁴ (1 − τ)⁵, so B(½) = 319/512 ≈ 0.623 and
//! B crosses ½ near τ ≈ 0.452. Its first four derivatives vanish at both ends, the fifth
//! only at τ = 1.
//!
//! # References
//!
//! Yañez-Badillo et al., "Adaptive Robust Motion Control of Quadrotor Systems Using
//! Artificial Neural Networks and Particle Swarm Optimization", Mathematics 2021, 9(19),
//! 2367, section 4.1, eqs. (30)–(31).

/// Coefficients c_k of B(τ) = Σ c_k τ^k for k = 5..=10 (index 0 is k = 5).
const COEFFICIENTS: [f64; 6] = [252.0, -1050.0, 1800.0, -1575.0, 700.0, -126.0];

/// Lowest power of τ in B.
const LOWEST_POWER: u32 = 5;

/// Highest power of τ in B (its degree).
const DEGREE: u32 = 10;

/// [-] τ = (t − t1)/(t2 − t1) clamped to [0, 1]: 0 before `t1`, 1 from `t2` on.
///
/// `t2 > t1` is required (`Scenario::validate` checks it).
#[inline]
pub fn unit_parameter(t: f64, t1: f64, t2: f64) -> f64 {
    ((t - t1) / (t2 - t1)).clamp(0.0, 1.0)
}

/// Eq. (30), in the form `docs/paper-notes.md` item 1 corrects it to (the paper prints
/// Σ r_k τ^k, which does not go from 0 to 1):
/// B(τ) = τ⁵ (252 − 1050 τ + 1800 τ² − 1575 τ³ + 700 τ⁴ − 126 τ⁵), τ clamped to [0, 1].
///
/// [-] Goes monotonically from B(0) = 0 to B(1) = 1 with its first four derivatives zero
/// at both ends.
///
/// Evaluated in the equal Bernstein form B(τ) = Σ_{j=5}^{10} C(10, j) τ^j (1 − τ)^(10−j),
/// whose terms are all positive, and for τ > ½ as 1 − (1 − τ)⁶ Σ_{j=0}^{4} C(10, j) τ^j
/// (1 − τ)^(4−j). The monomial form above cancels to about 1e-13 near τ = 1, overshoots 1
/// and is not monotone there in f64; this form stays in [0, 1] and is monotone.
#[inline]
pub fn transition(tau: f64) -> f64 {
    let s = tau.clamp(0.0, 1.0);
    let u = 1.0 - s;
    if s <= 0.5 {
        let (s2, u2) = (s * s, u * u);
        let (s4, u4) = (s2 * s2, u2 * u2);
        let tail = 252.0 * u4 * u
            + 210.0 * s * u4
            + 120.0 * s2 * u2 * u
            + 45.0 * s2 * s * u2
            + 10.0 * s4 * u
            + s4 * s;
        s4 * s * tail
    } else {
        let (s2, u2) = (s * s, u * u);
        let (s4, u4) = (s2 * s2, u2 * u2);
        let head = u4 + 10.0 * s * u2 * u + 45.0 * s2 * u2 + 120.0 * s2 * s * u + 210.0 * s4;
        1.0 - u4 * u2 * head
    }
}

/// [-] d^n B/dτ^n of the transition [`transition`], analytic, for any `order` n
/// (n = 0 gives B itself).
///
/// B is held constant outside [0, 1] (τ is clamped), so for n ≥ 1 the derivative is 0
/// there. A derivative with respect to time t follows by the chain rule:
/// d^n B/dt^n = B^(n)(τ) / (T_f − T_i)^n.
pub fn transition_derivative(tau: f64, order: u32) -> f64 {
    if order == 0 {
        return transition(tau);
    }
    if !(0.0..=1.0).contains(&tau) || order > DEGREE {
        return 0.0;
    }
    // d^n/dτ^n τ^k = k!/(k − n)! τ^(k − n); terms with k < n vanish.
    let lowest = LOWEST_POWER.max(order);
    let mut acc = 0.0;
    for k in (lowest..=DEGREE).rev() {
        let coefficient = COEFFICIENTS[(k - LOWEST_POWER) as usize];
        acc = acc * tau + coefficient * falling_factorial(k, order);
    }
    acc * tau.powi((lowest - order) as i32)
}

/// [-] ∫₀^τ B(s) ds of the transition [`transition`], τ clamped to [0, 1]; 6/11 at τ = 1
/// (B′ is the Beta(5, 6) density, whose mean is 5/11). Used by [`crate::path_clock`].
pub fn transition_integral(tau: f64) -> f64 {
    let s = tau.clamp(0.0, 1.0);
    // Σ c_k s^(k+1) / (k+1), Horner from the highest power
    let mut acc = 0.0;
    for k in (LOWEST_POWER..=DEGREE).rev() {
        acc = acc * s + COEFFICIENTS[(k - LOWEST_POWER) as usize] / f64::from(k + 1);
    }
    acc * s.powi(LOWEST_POWER as i32 + 1)
}

/// k (k − 1) … (k − n + 1), exact in f64 for the small k and n used here.
fn falling_factorial(k: u32, n: u32) -> f64 {
    (k + 1 - n..=k).map(f64::from).product()
}

/// Eq. (31): the cubic Bézier point
/// (1 − 𝒯)³ P₁ + 3 (1 − 𝒯)² 𝒯 P₂ + 3 (1 − 𝒯) 𝒯² P₃ + 𝒯³ P₄ for `points` = [P₁, P₂, P₃, P₄]
/// (end point, two control points, end point) \[m\], with 𝒯 clamped to [0, 1].
///
/// \[m\] Returns (x*, y*); 𝒯 = 0 gives P₁ and 𝒯 = 1 gives P₄ exactly.
#[inline]
pub fn bezier_point(points: &[[f64; 2]; 4], tau: f64) -> [f64; 2] {
    let s = tau.clamp(0.0, 1.0);
    let r = 1.0 - s;
    let w = [r * r * r, 3.0 * r * r * s, 3.0 * r * s * s, s * s * s];
    let mut p = [0.0; 2];
    for (axis, value) in p.iter_mut().enumerate() {
        *value = w[0] * points[0][axis]
            + w[1] * points[1][axis]
            + w[2] * points[2][axis]
            + w[3] * points[3][axis];
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Interior points used by several tests.
    const INTERIOR: [f64; 7] = [0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95];

    /// The integral against the trapezoidal rule, and its value at 1.
    #[test]
    fn transition_integral_integrates_the_transition() {
        assert_eq!(transition_integral(0.0), 0.0);
        assert!((transition_integral(1.0) - 6.0 / 11.0).abs() < 1e-13);
        assert_eq!(transition_integral(2.0), transition_integral(1.0));
        let n = 100_000;
        let mut sum = 0.0;
        for i in 0..n {
            let (a, b) = (f64::from(i) / f64::from(n), f64::from(i + 1) / f64::from(n));
            sum += 0.5 * (transition(a) + transition(b)) * (b - a);
            if (i + 1) % 10_000 == 0 {
                let got = transition_integral(b);
                assert!((got - sum).abs() < 1e-9, "τ = {b}: {got} vs {sum}");
            }
        }
    }

    #[test]
    fn transition_goes_from_zero_to_one() {
        assert_eq!(transition(0.0), 0.0);
        assert_eq!(transition(1.0), 1.0);
    }

    /// The Bernstein evaluation is the polynomial of docs/paper-notes.md item 1.
    #[test]
    fn transition_equals_corrected_monomial_form() {
        for i in 0..=1000 {
            let tau = f64::from(i) / 1000.0;
            let monomial = tau.powi(5)
                * (252.0 - 1050.0 * tau + 1800.0 * tau.powi(2) - 1575.0 * tau.powi(3)
                    + 700.0 * tau.powi(4)
                    - 126.0 * tau.powi(5));
            let got = transition(tau);
            assert!(
                (got - monomial).abs() < 1e-12,
                "tau = {tau}: {got} vs {monomial}"
            );
        }
    }

    #[test]
    fn transition_stays_in_unit_interval() {
        for i in 0..=100_000 {
            let value = transition(f64::from(i) / 100_000.0);
            assert!((0.0..=1.0).contains(&value), "step {i}: {value}");
        }
    }

    #[test]
    fn transition_is_clamped_outside_unit_interval() {
        for tau in [-10.0, -1.0, -1e-9] {
            assert_eq!(transition(tau), 0.0, "tau = {tau}");
        }
        for tau in [1.0 + 1e-9, 2.0, 10.0] {
            assert_eq!(transition(tau), 1.0, "tau = {tau}");
        }
    }

    /// The corrected eq. (30) is not the symmetric "smootherstep": B(½) = 319/512 exactly
    /// (all arithmetic is exact at τ = ½), and B(τ) + B(1 − τ) ≠ 1.
    #[test]
    fn transition_midpoint_is_319_over_512() {
        assert_eq!(transition(0.5), 319.0 / 512.0);
        for tau in [0.2, 0.35, 0.5] {
            let sum = transition(tau) + transition(1.0 - tau);
            assert!(sum > 1.0 + 1e-3, "tau = {tau}: B(τ) + B(1 − τ) = {sum}");
        }
    }

    #[test]
    fn transition_is_monotone() {
        let n = 10_000;
        let mut previous = transition(0.0);
        for i in 1..=n {
            let value = transition(f64::from(i) / f64::from(n));
            assert!(
                value >= previous,
                "B decreases at step {i}: {previous} -> {value}"
            );
            previous = value;
        }
    }

    #[test]
    fn derivatives_vanish_at_both_ends() {
        for order in 1..=4 {
            assert_eq!(transition_derivative(0.0, order), 0.0, "order {order} at 0");
            assert_eq!(transition_derivative(1.0, order), 0.0, "order {order} at 1");
        }
        // The fifth vanishes at the end only: 5! · 252 at τ = 0.
        assert_eq!(transition_derivative(0.0, 5), 30_240.0);
        assert_eq!(transition_derivative(1.0, 5), 0.0);
    }

    #[test]
    fn first_derivative_matches_closed_form() {
        for tau in INTERIOR {
            let expected = 1260.0 * tau.powi(4) * (1.0 - tau).powi(5);
            let got = transition_derivative(tau, 1);
            assert!(
                (got - expected).abs() < 1e-12,
                "tau = {tau}: {got} vs {expected}"
            );
        }
    }

    #[test]
    fn first_derivative_matches_central_difference() {
        let h = 1e-5;
        for tau in INTERIOR {
            let fd = (transition(tau + h) - transition(tau - h)) / (2.0 * h);
            let got = transition_derivative(tau, 1);
            assert!((got - fd).abs() < 1e-7, "tau = {tau}: {got} vs {fd}");
        }
    }

    /// Each order n = 2..=4 is the central difference of order n − 1.
    #[test]
    fn higher_derivatives_match_central_difference() {
        let h = 1e-6;
        for order in 2..=4 {
            for tau in INTERIOR {
                let fd = (transition_derivative(tau + h, order - 1)
                    - transition_derivative(tau - h, order - 1))
                    / (2.0 * h);
                let got = transition_derivative(tau, order);
                let tolerance = 1e-5 * (1.0 + got.abs());
                assert!(
                    (got - fd).abs() < tolerance,
                    "order {order}, tau = {tau}: {got} vs {fd}"
                );
            }
        }
    }

    #[test]
    fn derivatives_are_zero_outside_and_beyond_degree() {
        for order in 1..=4 {
            assert_eq!(transition_derivative(-0.5, order), 0.0);
            assert_eq!(transition_derivative(1.5, order), 0.0);
        }
        assert_eq!(transition_derivative(0.3, 11), 0.0);
        // The tenth derivative is the constant 10! · (−126).
        assert_eq!(transition_derivative(0.3, 10), -126.0 * 3_628_800.0);
        assert_eq!(transition_derivative(0.3, 0), transition(0.3));
    }

    #[test]
    fn bezier_point_hits_end_points_and_midpoint() {
        let points = [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [2.0, 2.0]];
        assert_eq!(bezier_point(&points, 0.0), [0.0, 0.0]);
        assert_eq!(bezier_point(&points, 1.0), [2.0, 2.0]);
        assert_eq!(bezier_point(&points, -1.0), [0.0, 0.0]);
        assert_eq!(bezier_point(&points, 2.0), [2.0, 2.0]);
        // 𝒯 = ½: weights 1/8, 3/8, 3/8, 1/8.
        assert_eq!(bezier_point(&points, 0.5), [1.0, 1.0]);
    }

    #[test]
    fn unit_parameter_clamps() {
        assert_eq!(unit_parameter(0.5, 1.0, 3.0), 0.0);
        assert_eq!(unit_parameter(2.0, 1.0, 3.0), 0.5);
        assert_eq!(unit_parameter(3.0, 1.0, 3.0), 1.0);
        assert_eq!(unit_parameter(30.0, 1.0, 3.0), 1.0);
    }
}
