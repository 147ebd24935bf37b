//! Numbers in messages: the shortest text that reads back to the same f64.

use std::fmt;

/// Displays an f64 as the shorter of its plain form (`{}`: `0.5`, `86400`) and its exponent
/// form (`{:e}`: `1e308`, `1e-9`), the plain one on a tie. Both are Rust's shortest
/// round-trip forms, so the text parses back to the same value; NaN and infinities print as
/// `NaN`, `inf`, `-inf`. For error messages: `duration = 1e308` is reported as `1e308`, not
/// as 309 digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let plain = self.0.to_string();
        let exponent = format!("{:e}", self.0);
        f.write_str(if exponent.len() < plain.len() {
            &exponent
        } else {
            &plain
        })
    }
}

/// `value` within the closed `[lo, hi]` and finite, or the message every range check of the
/// scenario, fault plan and weights files gives: `1e308 is out of range [0.001, 86400]`.
pub fn check_range(value: f64, lo: f64, hi: f64) -> Result<(), String> {
    if !value.is_finite() || value < lo || value > hi {
        return Err(format!(
            "{} is out of range [{}, {}]",
            Short(value),
            Short(lo),
            Short(hi)
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shorter_form_wins_and_reads_back() {
        for (value, text) in [
            (1e308, "1e308"),
            (1e9, "1e9"),
            (1e-9, "1e-9"),
            (0.001, "1e-3"),
            (0.01, "0.01"),
            (86_400.0, "86400"),
            (0.5, "0.5"),
            (-1.5e-7, "-1.5e-7"),
            (0.0, "0"),
            (123_456.0, "123456"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            let shown = Short(value).to_string();
            assert_eq!(shown, text);
            if value.is_finite() {
                assert_eq!(shown.parse::<f64>().unwrap().to_bits(), value.to_bits());
            }
        }
        for value in [
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            1.0 / 3.0,
            6.02214076e23,
        ] {
            let shown = Short(value).to_string();
            assert_eq!(
                shown.parse::<f64>().unwrap().to_bits(),
                value.to_bits(),
                "{shown}"
            );
            assert!(shown.len() <= 24, "{shown}");
        }
    }
}
