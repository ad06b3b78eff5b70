//! Dwell-time distributions D(·|s,a,s') (statrs underneath): moments, quantiles,
//! tail probabilities and seeded sampling. Owner: models.

/// A dwell-time distribution on [0, ∞). Parameters are validated on load (all > 0).
#[derive(Clone, Debug, PartialEq)]
pub enum Dwell {
    /// Exponential with the given mean (rate = 1/mean).
    Exponential {
        /// Mean 1/λ.
        mean: f64,
    },
    /// Gamma with shape k and scale θ (mean kθ).
    Gamma {
        /// Shape k.
        shape: f64,
        /// Scale θ.
        scale: f64,
    },
    /// Erlang: Gamma with integer shape `k` and rate λ.
    Erlang {
        /// Number of phases.
        k: u32,
        /// Rate of each phase.
        rate: f64,
    },
    /// A point mass at `value` (≥ 0).
    Deterministic {
        /// The dwell time.
        value: f64,
    },
    /// Uniform on [low, high].
    Uniform {
        /// Lower end (≥ 0).
        low: f64,
        /// Upper end (> low).
        high: f64,
    },
    /// exp(N(mu, sigma²)).
    LogNormal {
        /// Mean of log τ.
        mu: f64,
        /// Standard deviation of log τ.
        sigma: f64,
    },
    /// Weibull with shape k and scale λ.
    Weibull {
        /// Shape k.
        shape: f64,
        /// Scale λ.
        scale: f64,
    },
}
