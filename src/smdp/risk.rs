//! Risk measures f(D) of a dwell distribution (SEMANTICS.md): mean + λ·std, the
//! α-quantile f_α(d) = inf{t | d(τ > t) < α}, and CVaR_α. Owner: models.

/// A risk measure applied to each D(·|s,a,s').
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RiskMeasure {
    /// f_λ(d) = μ + λσ.
    MeanStd {
        /// Weight λ of the standard deviation.
        lambda: f64,
    },
    /// f_α(d) = inf{t | d(τ > t) < α}.
    Quantile {
        /// Tail probability α ∈ (0, 1).
        alpha: f64,
    },
    /// Conditional value at risk: E[τ | τ ≥ f_α(d)] (mean of the worst α tail).
    Cvar {
        /// Tail probability α ∈ (0, 1].
        alpha: f64,
    },
}
