//! Rounding for text rendering (`check`'s, `evaluate`'s and `sweep`'s text): only text
//! rounds; JSON carries full precision.

/// Significant digits of every probability and risk value the reports print (`check`'s
/// and `evaluate`'s), so that numeric noise below them does not churn snapshots.
pub const DIGITS: usize = 9;

/// `x` rounded to [`DIGITS`] significant digits (so noise below the precision does not
/// churn snapshots).
pub fn round_sig(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{:.*e}", DIGITS - 1, x).parse().unwrap_or(x)
}

/// An error bound rounded to 2 significant digits, for printing.
pub fn round2(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.1e}").parse().unwrap_or(x)
}

/// A probability as text: [`round_sig`], except that a value below 1 which rounds to 1
/// prints as `1 − d` with d = 1 − x to 2 significant digits (`1 − 6.2e-13`), so that a
/// probability short of 1 never reads as 1.
pub fn prob_text(x: f64) -> String {
    let r = round_sig(x);
    if x < 1.0 && r >= 1.0 {
        format!("1 − {:e}", round2(1.0 - x))
    } else {
        format!("{r}")
    }
}

/// A small probability as text: [`round_sig`] in plain notation from 1e-4 up, in
/// scientific notation below (`2.01948392e-28`, not 28 zeros).
pub fn small_text(x: f64) -> String {
    let r = round_sig(x);
    if r != 0.0 && r.abs() < 1e-4 {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}

#[cfg(test)]
mod tests {
    use super::{prob_text, small_text};

    #[test]
    fn small_values_print_in_scientific_notation() {
        assert_eq!(small_text(0.00032), "0.00032");
        assert_eq!(small_text(2.5e-5), "2.5e-5");
        assert_eq!(small_text(0.5), "0.5");
    }

    #[test]
    fn probabilities_short_of_one_never_print_as_one() {
        assert_eq!(prob_text(1.0), "1");
        assert_eq!(prob_text(0.97265625), "0.97265625");
        // 1 − 2⁻⁴⁰ is exact in binary; 2⁻⁴⁰ = 9.094947e-13.
        assert_eq!(prob_text(1.0 - 2f64.powi(-40)), "1 − 9.1e-13");
        assert_eq!(prob_text(0.9999999999), "1 − 1e-10");
        assert_eq!(prob_text(0.0), "0");
    }
}
