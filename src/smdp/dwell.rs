//! Dwell-time distributions D(·|s,a,s') (statrs underneath): moments, quantiles,
//! tail probabilities and seeded sampling. Owner: models.

use std::fmt;

use statrs::distribution::{
    Continuous, ContinuousCDF, Exp, Gamma, LogNormal, Normal, Uniform, Weibull,
};
use statrs::function::gamma::gamma;

/// Smallest accepted time-valued parameter (exponential mean, gamma/Weibull scale)
/// and rate (Erlang): below it 1/x overflows or statrs loses the law.
pub const MIN_TIME: f64 = 1e-100;
/// Largest accepted time-valued parameter or rate: keeps means, standard deviations
/// and risk values (with moderate λ or α) far from overflow.
pub const MAX_TIME: f64 = 1e100;
/// Smallest gamma shape: the quantile's small-t expansion stays representable.
pub const MIN_GAMMA_SHAPE: f64 = 1e-2;
/// Largest gamma shape and Erlang `k`: statrs' cdf inversion slows down and loses
/// accuracy for huge shapes (shape 1e15 takes 1.3 s, 1e20 does not finish).
pub const MAX_GAMMA_SHAPE: f64 = 1e6;
/// Smallest Weibull shape: Γ(1 + 2/shape) (in the variance) stays finite.
pub const MIN_WEIBULL_SHAPE: f64 = 0.1;
/// Largest Weibull shape (the law is then a point mass to double precision).
pub const MAX_WEIBULL_SHAPE: f64 = 1e3;
/// Bound on |mu| of a lognormal: e^230 ≈ 1e100 (see [`MAX_TIME`]).
pub const MAX_LOGNORMAL_MU: f64 = 230.0;
/// Bound on sigma of a lognormal: e^(sigma²) stays finite with room to spare.
pub const MAX_LOGNORMAL_SIGMA: f64 = 10.0;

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

/// The statrs object behind a [`Dwell`] (none for the point mass, which statrs lacks
/// as a continuous law).
enum Law {
    Point(f64),
    Exp(Exp),
    Gamma(Gamma),
    Uniform(Uniform),
    LogNormal(LogNormal),
    Weibull(Weibull),
}

impl Dwell {
    /// The family name as written in model files (`dist = "..."`).
    pub fn family(&self) -> &'static str {
        match self {
            Dwell::Exponential { .. } => "exponential",
            Dwell::Gamma { .. } => "gamma",
            Dwell::Erlang { .. } => "erlang",
            Dwell::Deterministic { .. } => "deterministic",
            Dwell::Uniform { .. } => "uniform",
            Dwell::LogNormal { .. } => "lognormal",
            Dwell::Weibull { .. } => "weibull",
        }
    }

    /// The parameters as (key, value) pairs, in the order model files write them.
    pub fn params(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Dwell::Exponential { mean } => vec![("mean", mean)],
            Dwell::Gamma { shape, scale } => vec![("shape", shape), ("scale", scale)],
            Dwell::Erlang { k, rate } => vec![("k", f64::from(k)), ("rate", rate)],
            Dwell::Deterministic { value } => vec![("value", value)],
            Dwell::Uniform { low, high } => vec![("low", low), ("high", high)],
            Dwell::LogNormal { mu, sigma } => vec![("mu", mu), ("sigma", sigma)],
            Dwell::Weibull { shape, scale } => vec![("shape", shape), ("scale", scale)],
        }
    }

    /// Checks the parameters; on failure names the offending parameter and says why.
    /// All must be finite; scales, rates, shapes and means > 0, `k` ≥ 1, a
    /// deterministic value and the lower end of a uniform ≥ 0, `high` > `low`. Each
    /// parameter must also lie in the range where the maths here is reliable and fast
    /// (times and rates in [[`MIN_TIME`], [`MAX_TIME`]], shapes bounded, see
    /// docs/models.md); inside these ranges mean and standard deviation are finite.
    pub fn check_params(&self) -> Result<(), (&'static str, String)> {
        type Check = Result<(), (&'static str, String)>;
        fn positive(name: &'static str, v: f64) -> Check {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((
                    name,
                    format!("`{name}` must be a finite number > 0, found {v}"),
                ))
            }
        }
        fn non_negative(name: &'static str, v: f64) -> Check {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err((
                    name,
                    format!("`{name}` must be a finite number >= 0, found {v}"),
                ))
            }
        }
        /// `v` (already known finite) within [lo, hi].
        fn within(name: &'static str, v: f64, lo: f64, hi: f64) -> Check {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err((
                    name,
                    format!(
                        "`{name}` must lie in [{}, {}], the supported range, found {}",
                        short(lo),
                        short(hi),
                        short(v)
                    ),
                ))
            }
        }
        fn time(name: &'static str, v: f64) -> Check {
            positive(name, v)?;
            within(name, v, MIN_TIME, MAX_TIME)
        }
        match *self {
            Dwell::Exponential { mean } => time("mean", mean),
            Dwell::Gamma { shape, scale } => {
                positive("shape", shape)?;
                within("shape", shape, MIN_GAMMA_SHAPE, MAX_GAMMA_SHAPE)?;
                time("scale", scale)
            }
            Dwell::Weibull { shape, scale } => {
                positive("shape", shape)?;
                within("shape", shape, MIN_WEIBULL_SHAPE, MAX_WEIBULL_SHAPE)?;
                time("scale", scale)
            }
            Dwell::Erlang { k, rate } => {
                if k == 0 {
                    return Err(("k", "`k` must be an integer >= 1, found 0".to_string()));
                }
                if f64::from(k) > MAX_GAMMA_SHAPE {
                    return Err((
                        "k",
                        format!(
                            "`k` must lie in [1, {}], the supported range, found {k}",
                            short(MAX_GAMMA_SHAPE)
                        ),
                    ));
                }
                time("rate", rate)
            }
            Dwell::Deterministic { value } => {
                non_negative("value", value)?;
                within("value", value, 0.0, MAX_TIME)
            }
            Dwell::Uniform { low, high } => {
                non_negative("low", low)?;
                if !high.is_finite() || high <= low {
                    return Err((
                        "high",
                        format!("`high` must be a finite number > low = {low}, found {high}"),
                    ));
                }
                within("high", high, 0.0, MAX_TIME)
            }
            Dwell::LogNormal { mu, sigma } => {
                if !mu.is_finite() {
                    return Err(("mu", format!("`mu` must be a finite number, found {mu}")));
                }
                within("mu", mu, -MAX_LOGNORMAL_MU, MAX_LOGNORMAL_MU)?;
                positive("sigma", sigma)?;
                within("sigma", sigma, 0.0, MAX_LOGNORMAL_SIGMA)
            }
        }
    }

    /// Checks the parameters (see [`Dwell::check_params`]).
    pub fn validate(&self) -> Result<(), String> {
        self.check_params().map_err(|(_, msg)| msg)
    }

    fn law(&self) -> Option<Law> {
        self.check_params().ok()?;
        Some(match *self {
            Dwell::Exponential { mean } => Law::Exp(Exp::new(1.0 / mean).ok()?),
            Dwell::Gamma { shape, scale } => Law::Gamma(Gamma::new(shape, 1.0 / scale).ok()?),
            Dwell::Erlang { k, rate } => Law::Gamma(Gamma::new(f64::from(k), rate).ok()?),
            Dwell::Deterministic { value } => Law::Point(value),
            Dwell::Uniform { low, high } => Law::Uniform(Uniform::new(low, high).ok()?),
            Dwell::LogNormal { mu, sigma } => Law::LogNormal(LogNormal::new(mu, sigma).ok()?),
            Dwell::Weibull { shape, scale } => Law::Weibull(Weibull::new(shape, scale).ok()?),
        })
    }

    /// E[τ] (closed form; NaN if the parameters are invalid).
    pub fn mean(&self) -> f64 {
        if self.check_params().is_err() {
            return f64::NAN;
        }
        match *self {
            Dwell::Exponential { mean } => mean,
            Dwell::Gamma { shape, scale } => shape * scale,
            Dwell::Erlang { k, rate } => f64::from(k) / rate,
            Dwell::Deterministic { value } => value,
            Dwell::Uniform { low, high } => 0.5 * (low + high),
            Dwell::LogNormal { mu, sigma } => (mu + 0.5 * sigma * sigma).exp(),
            Dwell::Weibull { shape, scale } => scale * gamma(1.0 + 1.0 / shape),
        }
    }

    /// Var[τ] (closed form; NaN if the parameters are invalid).
    pub fn variance(&self) -> f64 {
        if self.check_params().is_err() {
            return f64::NAN;
        }
        match *self {
            Dwell::Exponential { mean } => mean * mean,
            Dwell::Gamma { shape, scale } => shape * scale * scale,
            Dwell::Erlang { k, rate } => f64::from(k) / (rate * rate),
            Dwell::Deterministic { .. } => 0.0,
            Dwell::Uniform { low, high } => (high - low).powi(2) / 12.0,
            Dwell::LogNormal { mu, sigma } => {
                let s2 = sigma * sigma;
                s2.exp_m1() * (2.0 * mu + s2).exp()
            }
            Dwell::Weibull { shape, scale } => {
                let g1 = gamma(1.0 + 1.0 / shape);
                let g2 = gamma(1.0 + 2.0 / shape);
                (scale * scale * (g2 - g1 * g1)).max(0.0)
            }
        }
    }

    /// Standard deviation σ = √Var[τ].
    pub fn std(&self) -> f64 {
        self.variance().sqrt()
    }

    /// The survival function P(τ > t) (1 for t < 0).
    pub fn survival(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        if t < 0.0 {
            return 1.0;
        }
        match self.law() {
            None => f64::NAN,
            Some(Law::Point(v)) => {
                if t < v {
                    1.0
                } else {
                    0.0
                }
            }
            Some(Law::Exp(d)) => d.sf(t),
            Some(Law::Gamma(d)) => d.sf(t),
            Some(Law::Uniform(d)) => d.sf(t),
            Some(Law::LogNormal(d)) => d.sf(t),
            Some(Law::Weibull(d)) => d.sf(t),
        }
    }

    /// The distribution function P(τ ≤ t) = 1 − survival(t).
    pub fn cdf(&self, t: f64) -> f64 {
        1.0 - self.survival(t)
    }

    /// The density at `t` (None for the point mass, which has none).
    pub fn pdf(&self, t: f64) -> Option<f64> {
        if t < 0.0 {
            return Some(0.0);
        }
        match self.law()? {
            Law::Point(_) => None,
            Law::Exp(d) => Some(d.pdf(t)),
            Law::Gamma(d) => Some(d.pdf(t)),
            Law::Uniform(d) => Some(d.pdf(t)),
            Law::LogNormal(d) => Some(d.pdf(t)),
            Law::Weibull(d) => Some(d.pdf(t)),
        }
    }

    /// The quantile q(p) = inf{t ≥ 0 | P(τ ≤ t) ≥ p} for p ∈ [0, 1]; q(0) is the left
    /// end of the support, q(1) its right end (∞ for unbounded laws). NaN for p outside
    /// [0, 1] or invalid parameters.
    pub fn quantile(&self, p: f64) -> f64 {
        if !(0.0..=1.0).contains(&p) || self.check_params().is_err() {
            return f64::NAN;
        }
        match *self {
            Dwell::Deterministic { value } => value,
            Dwell::Uniform { low, high } => low + p * (high - low),
            _ if p == 0.0 => 0.0,
            _ if p == 1.0 => f64::INFINITY,
            _ => self.upper_quantile(1.0 - p),
        }
    }

    /// inf{t | P(τ > t) ≤ α} for α ∈ [0, 1]: the quantile at 1 − α, computed from α so
    /// that small tails keep their precision (closed forms except for gamma/Erlang,
    /// where statrs' inversion of the cdf is refined by Newton steps on the survival).
    pub fn upper_quantile(&self, alpha: f64) -> f64 {
        if !(0.0..=1.0).contains(&alpha) || self.check_params().is_err() {
            return f64::NAN;
        }
        if alpha == 0.0 || alpha == 1.0 {
            return self.quantile(1.0 - alpha);
        }
        match *self {
            Dwell::Deterministic { value } => value,
            Dwell::Exponential { mean } => -mean * alpha.ln(),
            Dwell::Uniform { low, high } => high - alpha * (high - low),
            Dwell::Weibull { shape, scale } => scale * (-alpha.ln()).powf(1.0 / shape),
            Dwell::LogNormal { mu, sigma } => {
                let z = -Normal::standard().inverse_cdf(alpha);
                (mu + sigma * z).exp()
            }
            Dwell::Gamma { shape, scale } => gamma_upper_quantile(shape, scale, alpha),
            Dwell::Erlang { k, rate } => gamma_upper_quantile(f64::from(k), 1.0 / rate, alpha),
        }
    }

    /// One dwell time drawn with `rng` (statrs' samplers; the point mass draws nothing).
    /// Deterministic for a seeded RNG. NaN if the parameters are invalid.
    pub fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        use rand::distr::Distribution;
        match self.law() {
            None => f64::NAN,
            Some(Law::Point(v)) => v,
            Some(Law::Exp(d)) => d.sample(rng),
            Some(Law::Gamma(d)) => d.sample(rng),
            Some(Law::Uniform(d)) => d.sample(rng),
            Some(Law::LogNormal(d)) => d.sample(rng),
            Some(Law::Weibull(d)) => d.sample(rng),
        }
    }
}

/// inf{t | P(τ > t) ≤ α} of a gamma law with the given shape and scale, computed on
/// the standard law (scale 1; statrs' inversion has an absolute floor near 1e-9) and
/// scaled. Where statrs' answer is tiny the small-t expansion P(G ≤ t) ≈ t^k/Γ(k+1)
/// (relative error ≈ t) replaces it; Newton steps on the survival function (which
/// statrs computes to full relative precision in the tail) refine the result.
fn gamma_upper_quantile(shape: f64, scale: f64, alpha: f64) -> f64 {
    let Ok(d) = Gamma::new(shape, 1.0) else {
        return f64::NAN;
    };
    let mut t = d.inverse_cdf(1.0 - alpha);
    if t < 1e-8 {
        let p = 1.0 - alpha;
        t = (p * gamma(shape + 1.0)).powf(1.0 / shape);
    }
    for _ in 0..8 {
        let dens = d.pdf(t);
        if !(dens > 0.0 && t.is_finite()) {
            break;
        }
        let next = t + (d.sf(t) - alpha) / dens;
        if !(next > 0.0 && next.is_finite()) {
            break;
        }
        let done = (next - t).abs() <= 1e-15 * t;
        t = next;
        if done {
            break;
        }
    }
    t * scale
}

/// A number for messages: plain when moderate, in e-notation when tiny or huge.
fn short(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Writes the distribution as a TOML inline table, as model files spell it.
impl fmt::Display for Dwell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{{ dist = \"{}\"", self.family())?;
        for (key, value) in self.params() {
            if key == "k" {
                write!(f, ", {key} = {value}")?;
            } else {
                write!(f, ", {key} = {value:?}")?;
            }
        }
        write!(f, " }}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use statrs::distribution::{ContinuousCDF, Gamma};

    /// Gamma with shape 1 is the exponential law: its upper quantile is −θ ln α in
    /// closed form, at any scale in the supported range (statrs' inversion alone has
    /// an absolute floor near 1e-9 and gave 9.3e-10 for scale 1e-100).
    #[test]
    fn gamma_quantile_is_scale_free() {
        for scale in [MIN_TIME, 1e-30, 1e-9, 1.0, 1e30, MAX_TIME] {
            for alpha in [0.999, 0.5, 0.1, 1e-6, 1e-12] {
                let q = Dwell::Gamma { shape: 1.0, scale }.upper_quantile(alpha);
                let exact = -scale * f64::ln(alpha);
                assert!(
                    ((q - exact) / exact).abs() < 1e-12,
                    "scale {scale:e} alpha {alpha}: {q:e} vs {exact:e}"
                );
            }
        }
    }

    /// For small shapes the quantile near 0 comes from the small-t expansion; the
    /// lower-tail cdf (statrs' regularised gamma, computed directly) checks it.
    #[test]
    fn gamma_quantile_small_shape_matches_cdf() {
        for shape in [MIN_GAMMA_SHAPE, 0.05, 0.1, 0.5] {
            for alpha in [0.999, 0.9, 0.5] {
                let q = Dwell::Gamma { shape, scale: 1.0 }.upper_quantile(alpha);
                let p = Gamma::new(shape, 1.0).unwrap().cdf(q);
                assert!(
                    ((p - (1.0 - alpha)) / (1.0 - alpha)).abs() < 1e-6,
                    "shape {shape} alpha {alpha}: q {q:e}, cdf {p:e}"
                );
            }
        }
    }

    /// Out-of-range parameters name the parameter (the inputs of the robustness bugs).
    #[test]
    fn out_of_range_parameters_are_named() {
        let cases = [
            (
                Dwell::Gamma {
                    shape: 1e20,
                    scale: 1.0,
                },
                "shape",
            ),
            (
                Dwell::Gamma {
                    shape: 1e-3,
                    scale: 1.0,
                },
                "shape",
            ),
            (
                Dwell::Gamma {
                    shape: 2.0,
                    scale: 1e-320,
                },
                "scale",
            ),
            (Dwell::Erlang { k: 3, rate: 1e-320 }, "rate"),
            (
                Dwell::Erlang {
                    k: 2_000_000,
                    rate: 1.0,
                },
                "k",
            ),
            (
                Dwell::LogNormal {
                    mu: 1e20,
                    sigma: 0.4,
                },
                "mu",
            ),
            (
                Dwell::LogNormal {
                    mu: 0.0,
                    sigma: 11.0,
                },
                "sigma",
            ),
            (Dwell::Exponential { mean: 1e308 }, "mean"),
            (
                Dwell::Weibull {
                    shape: 1e-300,
                    scale: 8.0,
                },
                "shape",
            ),
            (
                Dwell::Weibull {
                    shape: 1e4,
                    scale: 8.0,
                },
                "shape",
            ),
            (
                Dwell::Uniform {
                    low: 0.0,
                    high: 1e200,
                },
                "high",
            ),
            (Dwell::Deterministic { value: 1e200 }, "value"),
        ];
        for (d, key) in cases {
            assert_eq!(d.check_params().map_err(|e| e.0), Err(key), "{d}");
        }
    }

    /// A parameter drawn log-uniformly from [lo, hi].
    fn log_range(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
        (0.0..=1.0f64).prop_map(move |u| (lo.ln() + u * (hi.ln() - lo.ln())).exp().clamp(lo, hi))
    }

    fn any_law() -> impl Strategy<Value = Dwell> {
        let time = || log_range(MIN_TIME, MAX_TIME);
        prop_oneof![
            time().prop_map(|mean| Dwell::Exponential { mean }),
            (log_range(MIN_GAMMA_SHAPE, MAX_GAMMA_SHAPE), time())
                .prop_map(|(shape, scale)| Dwell::Gamma { shape, scale }),
            (1..=MAX_GAMMA_SHAPE as u32, time()).prop_map(|(k, rate)| Dwell::Erlang { k, rate }),
            (log_range(MIN_WEIBULL_SHAPE, MAX_WEIBULL_SHAPE), time())
                .prop_map(|(shape, scale)| Dwell::Weibull { shape, scale }),
            (
                -MAX_LOGNORMAL_MU..=MAX_LOGNORMAL_MU,
                log_range(1e-300, MAX_LOGNORMAL_SIGMA)
            )
                .prop_map(|(mu, sigma)| Dwell::LogNormal { mu, sigma }),
            time().prop_map(|value| Dwell::Deterministic { value }),
            (time(), 0.0..1.0f64).prop_map(|(high, f)| Dwell::Uniform {
                low: f * high,
                high
            }),
        ]
    }

    proptest! {
        /// Every law accepted by `check_params` has a finite mean and standard
        /// deviation, and finite risk values for moderate λ and α (so the load-time
        /// risk check only rejects extreme risk parameters).
        #[test]
        fn accepted_laws_have_finite_moments_and_risk(d in any_law(), lambda in 0.0..100.0f64,
                                                      alpha in 1e-6..0.999f64) {
            prop_assert!(d.check_params().is_ok(), "{}", d);
            prop_assert!(d.mean().is_finite() && d.std().is_finite(), "{}", d);
            for r in [
                crate::smdp::RiskMeasure::MeanStd { lambda },
                crate::smdp::RiskMeasure::Quantile { alpha },
                crate::smdp::RiskMeasure::Cvar { alpha },
            ] {
                let v = r.apply(&d);
                prop_assert!(v.is_finite() && v >= 0.0, "{} under {}: {}", d, r, v);
            }
        }
    }
}
