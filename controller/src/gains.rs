//! Gain maps: from the parameters of a Hurwitz polynomial to the compensator gains β_k.
//!
//! - eqs. (16)–(17): (s + γ)^(r+4), β_k = C(r+4, k) γ^(r+4−k); eq. (34) is r = 1
//!   (with eq. 33 read as (s + γ)^5, docs/paper-notes.md 4);
//! - eq. (45): the degree-5 polynomial (s² + 2ζ_c ω_c s + ω_c²)² (s + P_c), whose gains
//!   eq. (45) prints (eq. 44 is printed with degree 3, docs/paper-notes.md 7).
//!
//! References: Yañez-Badillo et al., Mathematics 2021, 9(19), 2367, Section 3.

use scenario::Polynomial;

/// Most compensator gains: r + 4 for r ≤ 4.
pub const MAX_GAINS: usize = 8;

/// C(r + 4, k) for r = 1 … 4, k = 0 … r + 3: the binomial coefficients of eq. (17).
const BINOMIAL: [[f64; MAX_GAINS]; 4] = [
    [1.0, 5.0, 10.0, 10.0, 5.0, 0.0, 0.0, 0.0],
    [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 0.0, 0.0],
    [1.0, 7.0, 21.0, 35.0, 35.0, 21.0, 7.0, 0.0],
    [1.0, 8.0, 28.0, 56.0, 70.0, 56.0, 28.0, 8.0],
];

/// Eq. (17): β_k = (r+4)! / (k! (r+4−k)!) γ^(r+4−k), k = 0 … r+3, into `beta[..r+4]`.
#[inline]
pub fn binomial_gains(gamma: f64, order: usize, beta: &mut [f64; MAX_GAINS]) {
    let n = order + 4;
    let binomial = &BINOMIAL[order - 1];
    let mut power = gamma;
    for k in (0..n).rev() {
        beta[k] = binomial[k] * power;
        power *= gamma;
    }
}

/// Eq. (45): β₀ … β₄ of (s² + 2ζω s + ω²)² (s + P).
pub fn pair_gains(zeta: f64, omega: f64, pole: f64, beta: &mut [f64; MAX_GAINS]) {
    let (z, w, p) = (zeta, omega, pole);
    beta[4] = 4.0 * z * w + p;
    beta[3] = 2.0 * w * w + 4.0 * z * z * w * w + 4.0 * p * z * w;
    beta[2] = 4.0 * w.powi(3) * z + 2.0 * p * w * w + 4.0 * p * z * z * w * w;
    beta[1] = 4.0 * p * w.powi(3) * z + w.powi(4);
    beta[0] = p * w.powi(4);
}

/// The gains of `polynomial` for `params`; r must be 1 for `Pair` (checked by the scenario).
pub fn gains(polynomial: Polynomial, params: &[f64; 3], order: usize, beta: &mut [f64; MAX_GAINS]) {
    match polynomial {
        Polynomial::Binomial => binomial_gains(params[0], order, beta),
        Polynomial::Pair => pair_gains(params[0], params[1], params[2], beta),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coefficients of Π (s + root) for real roots, lowest degree first.
    fn expand(roots: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for r in roots {
            let mut next = vec![0.0; c.len() + 1];
            for (i, ci) in c.iter().enumerate() {
                next[i] += ci * r;
                next[i + 1] += ci;
            }
            c = next;
        }
        c
    }

    #[test]
    fn binomial_gains_expand_the_binomial() {
        for order in 1..=4 {
            let mut beta = [0.0; MAX_GAINS];
            binomial_gains(2.5, order, &mut beta);
            let c = expand(&vec![2.5; order + 4]);
            for k in 0..order + 4 {
                assert!(
                    (beta[k] - c[k]).abs() < 1e-9 * c[k],
                    "r {order} k {k}: {} vs {}",
                    beta[k],
                    c[k]
                );
            }
        }
        // eq. (34): 5γ, 10γ², 10γ³, 5γ⁴, γ⁵
        let mut beta = [0.0; MAX_GAINS];
        binomial_gains(3.0, 1, &mut beta);
        assert_eq!(&beta[..5], &[243.0, 405.0, 270.0, 90.0, 15.0]);
    }

    #[test]
    fn pair_gains_expand_eq_44_squared() {
        // ζ = 1 makes s² + 2ω s + ω² = (s + ω)²: the polynomial is (s + ω)^4 (s + P).
        let mut beta = [0.0; MAX_GAINS];
        pair_gains(1.0, 2.0, 3.0, &mut beta);
        let c = expand(&[2.0, 2.0, 2.0, 2.0, 3.0]);
        for k in 0..5 {
            assert!(
                (beta[k] - c[k]).abs() < 1e-12,
                "k {k}: {} vs {}",
                beta[k],
                c[k]
            );
        }
    }
}
