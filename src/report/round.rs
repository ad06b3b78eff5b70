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
