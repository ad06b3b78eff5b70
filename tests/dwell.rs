//! Dwell distributions and risk measures checked against independent computations:
//! numeric integration of textbook densities (normalised numerically, so no gamma
//! function is shared with the code under test), Monte-Carlo with a seeded RNG and
//! tolerances derived from the sample size, and closed forms.

use kobuchi::smdp::{Dwell, RiskMeasure};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A law written as an unnormalised weight `w(x)` on `[lo, hi]` and a map `t(x)` to the
/// dwell time (`t_inv` its inverse), so E[g(τ)] = ∫ g(t(x)) w(x) dx / ∫ w(x) dx.
struct Numeric {
    lo: f64,
    hi: f64,
    w: Box<dyn Fn(f64) -> f64>,
    t: fn(f64) -> f64,
    t_inv: fn(f64) -> f64,
    /// ∫ w, computed once.
    z: std::cell::OnceCell<f64>,
}

fn square(x: f64) -> f64 {
    x * x
}
fn sqrt(t: f64) -> f64 {
    t.max(0.0).sqrt()
}
fn exp(x: f64) -> f64 {
    x.exp()
}
fn ln(t: f64) -> f64 {
    t.ln()
}

/// Composite Simpson rule with `n` (even) intervals.
fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    if b <= a {
        return 0.0;
    }
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        let x = a + h * i as f64;
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(x);
    }
    s * h / 3.0
}

const N: usize = 200_000;

impl Numeric {
    /// Textbook densities; identity-support laws use t = x² (Jacobian 2x) to smooth
    /// the behaviour at 0.
    fn of(d: &Dwell) -> Numeric {
        match *d {
            Dwell::Exponential { mean } => {
                Numeric::on_square(60.0 * mean, move |t| (-t / mean).exp())
            }
            Dwell::Gamma { shape, scale } => {
                let top = 60.0 * (shape * scale + shape.sqrt() * scale + scale);
                Numeric::on_square(top, move |t| t.powf(shape - 1.0) * (-t / scale).exp())
            }
            Dwell::Erlang { k, rate } => {
                let top = 60.0 * (f64::from(k) + f64::from(k).sqrt() + 1.0) / rate;
                Numeric::on_square(top, move |t| t.powi(k as i32 - 1) * (-rate * t).exp())
            }
            Dwell::Weibull { shape, scale } => {
                let top = scale * 80f64.powf(1.0 / shape);
                Numeric::on_square(top, move |t| {
                    t.powf(shape - 1.0) * (-(t / scale).powf(shape)).exp()
                })
            }
            Dwell::Uniform { low, high } => Numeric {
                lo: low,
                hi: high,
                w: Box::new(|_| 1.0),
                t: |x| x,
                t_inv: |t| t,
                z: Default::default(),
            },
            Dwell::LogNormal { mu, sigma } => Numeric {
                lo: mu - 14.0 * sigma,
                hi: mu + 14.0 * sigma,
                w: Box::new(move |x| (-(x - mu) * (x - mu) / (2.0 * sigma * sigma)).exp()),
                t: exp,
                t_inv: ln,
                z: Default::default(),
            },
            Dwell::Deterministic { .. } => unreachable!("no density"),
        }
    }

    fn on_square(top: f64, dens: impl Fn(f64) -> f64 + 'static) -> Numeric {
        Numeric {
            lo: 0.0,
            hi: top.sqrt(),
            w: Box::new(move |x| if x <= 0.0 { 0.0 } else { dens(x * x) * 2.0 * x }),
            t: square,
            t_inv: sqrt,
            z: Default::default(),
        }
    }

    fn integral(&self, g: &dyn Fn(f64) -> f64, from_t: f64) -> f64 {
        let a = (self.t_inv)(from_t).max(self.lo);
        let z = *self
            .z
            .get_or_init(|| simpson(&|x| (self.w)(x), self.lo, self.hi, N));
        simpson(&|x| g((self.t)(x)) * (self.w)(x), a, self.hi, N) / z
    }
    fn mean(&self) -> f64 {
        self.integral(&|t| t, f64::NEG_INFINITY)
    }
    fn variance(&self) -> f64 {
        let m = self.mean();
        self.integral(&|t| (t - m) * (t - m), f64::NEG_INFINITY)
    }
    fn survival(&self, s: f64) -> f64 {
        self.integral(&|_| 1.0, s)
    }
    /// inf{t | P(τ > t) < α} by bisection on the numeric survival function.
    fn var(&self, alpha: f64) -> f64 {
        let (mut lo, mut hi) = ((self.t)(self.lo).max(0.0), (self.t)(self.hi));
        for _ in 0..45 {
            let mid = 0.5 * (lo + hi);
            if self.survival(mid) < alpha {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }
    fn cvar(&self, alpha: f64) -> f64 {
        let v = self.var(alpha);
        self.integral(&|t| t, v) / alpha
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-12)
}

fn families() -> Vec<Dwell> {
    vec![
        Dwell::Exponential { mean: 3.0 },
        Dwell::Exponential { mean: 0.25 },
        Dwell::Gamma {
            shape: 2.5,
            scale: 2.0,
        },
        Dwell::Gamma {
            shape: 1.0,
            scale: 0.5,
        },
        Dwell::Erlang { k: 3, rate: 1.5 },
        Dwell::Erlang { k: 1, rate: 4.0 },
        Dwell::Uniform {
            low: 1.0,
            high: 4.0,
        },
        Dwell::LogNormal {
            mu: 0.5,
            sigma: 0.75,
        },
        Dwell::Weibull {
            shape: 1.5,
            scale: 2.0,
        },
        Dwell::Weibull {
            shape: 3.0,
            scale: 10.0,
        },
    ]
}

#[test]
fn moments_match_numeric_integration() {
    for d in families() {
        let n = Numeric::of(&d);
        assert!(
            close(d.mean(), n.mean(), 1e-7),
            "{d}: mean {} vs {}",
            d.mean(),
            n.mean()
        );
        assert!(
            close(d.variance(), n.variance(), 1e-6),
            "{d}: variance {} vs {}",
            d.variance(),
            n.variance()
        );
        assert!(close(d.std(), n.variance().sqrt(), 1e-6));
        let mean_std = RiskMeasure::MeanStd { lambda: 1.0 }.apply(&d);
        assert!(close(mean_std, n.mean() + n.variance().sqrt(), 1e-6));
    }
}

#[test]
fn survival_matches_numeric_integration() {
    for d in families() {
        let n = Numeric::of(&d);
        for frac in [0.1, 0.5, 1.0, 2.0, 4.0] {
            let t = frac * d.mean();
            let (ours, num) = (d.survival(t), n.survival(t));
            assert!((ours - num).abs() < 1e-8, "{d}: S({t}) {ours} vs {num}");
            assert!((d.cdf(t) + ours - 1.0).abs() < 1e-15);
        }
        assert_eq!(d.survival(-1.0), 1.0);
    }
}

#[test]
fn quantile_and_cvar_match_numeric_integration() {
    for d in families() {
        let n = Numeric::of(&d);
        for alpha in [0.5, 0.1, 0.05, 0.01] {
            let var = RiskMeasure::Quantile { alpha }.apply(&d);
            let num_var = n.var(alpha);
            assert!(
                close(var, num_var, 1e-7),
                "{d}: VaR_{alpha} {var} vs {num_var}"
            );
            assert!(close(d.quantile(1.0 - alpha), num_var, 1e-7));
            let cvar = RiskMeasure::Cvar { alpha }.apply(&d);
            let num_cvar = n.cvar(alpha);
            assert!(
                close(cvar, num_cvar, 1e-6),
                "{d}: CVaR_{alpha} {cvar} vs {num_cvar}"
            );
        }
        assert!(close(
            RiskMeasure::Cvar { alpha: 1.0 }.apply(&d),
            n.mean(),
            1e-7
        ));
    }
}

/// CVaR as (1/α)∫_{1−α}^1 q(u) du by the midpoint rule over the quantile function: a
/// second algorithm (tail integral of the quantile, not of the density).
#[test]
fn cvar_is_mean_of_upper_quantiles() {
    for d in families() {
        for alpha in [0.2, 0.05] {
            let m = 200_000;
            let h = alpha / m as f64;
            let s: f64 = (0..m)
                .map(|i| d.upper_quantile(alpha - h * (i as f64 + 0.5)))
                .sum();
            let by_quantiles = s * h / alpha;
            let cvar = RiskMeasure::Cvar { alpha }.apply(&d);
            // The midpoint rule misses part of the (log-)singular top end: 1e-3 relative.
            assert!(
                close(cvar, by_quantiles, 1e-3),
                "{d}: {cvar} vs {by_quantiles}"
            );
        }
    }
}

#[test]
fn closed_forms() {
    let m = 7.0;
    let e = Dwell::Exponential { mean: m };
    // Paper's risk μ + σ of an exponential is twice its mean.
    assert!(close(RiskMeasure::PAPER.apply(&e), 2.0 * m, 1e-15));
    for alpha in [0.5f64, 0.05, 1e-6] {
        assert!(close(
            RiskMeasure::Quantile { alpha }.apply(&e),
            m * (1.0 / alpha).ln(),
            1e-14
        ));
        assert!(close(
            RiskMeasure::Cvar { alpha }.apply(&e),
            m * (1.0 + (1.0 / alpha).ln()),
            1e-14
        ));
    }
    let u = Dwell::Uniform {
        low: 2.0,
        high: 6.0,
    };
    assert!(close(
        RiskMeasure::Quantile { alpha: 0.25 }.apply(&u),
        5.0,
        1e-15
    ));
    assert!(close(
        RiskMeasure::Cvar { alpha: 0.25 }.apply(&u),
        5.5,
        1e-15
    ));
    assert!(close(
        RiskMeasure::MeanStd { lambda: 2.0 }.apply(&u),
        4.0 + 2.0 * 4.0 / 12f64.sqrt(),
        1e-15
    ));
    // A point mass at v: f_α = inf{t | P(τ > t) < α} = v for every α, CVaR v, σ = 0.
    let p = Dwell::Deterministic { value: 4.5 };
    for alpha in [0.01, 0.5, 0.99] {
        assert_eq!(RiskMeasure::Quantile { alpha }.apply(&p), 4.5);
        assert_eq!(RiskMeasure::Cvar { alpha }.apply(&p), 4.5);
    }
    assert_eq!(RiskMeasure::MeanStd { lambda: 3.0 }.apply(&p), 4.5);
    assert_eq!(p.survival(4.4999), 1.0);
    assert_eq!(p.survival(4.5), 0.0);
    // Erlang(1, r) is exponential with mean 1/r.
    let one = Dwell::Erlang { k: 1, rate: 0.5 };
    let exp2 = Dwell::Exponential { mean: 2.0 };
    for r in [
        RiskMeasure::PAPER,
        RiskMeasure::Quantile { alpha: 0.05 },
        RiskMeasure::Cvar { alpha: 0.05 },
    ] {
        assert!(close(r.apply(&one), r.apply(&exp2), 1e-9), "{r}");
    }
    // Weibull with shape 1 is exponential with mean = scale.
    let w1 = Dwell::Weibull {
        shape: 1.0,
        scale: 2.0,
    };
    for r in [
        RiskMeasure::PAPER,
        RiskMeasure::Quantile { alpha: 0.05 },
        RiskMeasure::Cvar { alpha: 0.05 },
    ] {
        assert!(close(r.apply(&w1), r.apply(&exp2), 1e-9), "{r}");
    }
}

/// Monte-Carlo: sample mean within 5 standard errors (σ/√n), the empirical tail mass
/// at VaR_α within 5·√(α(1−α)/n), and the empirical mean of the tail beyond VaR within
/// 5 standard errors of the tail (σ_tail/√(nα)).
#[test]
fn sampling_matches_moments_and_tails() {
    let n = 200_000usize;
    let mut all = families();
    all.push(Dwell::Gamma {
        shape: 0.4,
        scale: 3.0,
    });
    all.push(Dwell::Weibull {
        shape: 0.6,
        scale: 1.0,
    });
    all.push(Dwell::Deterministic { value: 2.0 });
    for (i, d) in all.iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + i as u64);
        let xs: Vec<f64> = (0..n).map(|_| d.sample(&mut rng)).collect();
        assert!(xs.iter().all(|&x| x >= 0.0 && x.is_finite()));
        let mean = xs.iter().sum::<f64>() / n as f64;
        let se = d.std() / (n as f64).sqrt();
        assert!(
            (mean - d.mean()).abs() <= 5.0 * se + 1e-12,
            "{d}: {mean} vs {}",
            d.mean()
        );
        if d.std() == 0.0 {
            continue;
        }
        let alpha = 0.05;
        let var = RiskMeasure::Quantile { alpha }.apply(d);
        let tail: Vec<f64> = xs.iter().copied().filter(|&x| x > var).collect();
        let frac = tail.len() as f64 / n as f64;
        let tol = 5.0 * (alpha * (1.0 - alpha) / n as f64).sqrt();
        assert!((frac - alpha).abs() <= tol, "{d}: tail {frac} vs {alpha}");
        let tail_mean = tail.iter().sum::<f64>() / tail.len() as f64;
        let tail_sd =
            (tail.iter().map(|x| (x - tail_mean).powi(2)).sum::<f64>() / tail.len() as f64).sqrt();
        let cvar = RiskMeasure::Cvar { alpha }.apply(d);
        let tol = 5.0 * tail_sd / (tail.len() as f64).sqrt() + 0.01 * cvar * tol / alpha;
        assert!(
            (tail_mean - cvar).abs() <= tol,
            "{d}: tail mean {tail_mean} vs CVaR {cvar}"
        );
    }
}

#[test]
fn sampling_is_deterministic_per_seed() {
    for d in families() {
        let draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..50)
                .map(|_| d.sample(&mut rng).to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(draw(7), draw(7));
        assert_ne!(draw(7), draw(8));
    }
}

#[test]
fn invalid_parameters_are_rejected_without_panic() {
    let bad = [
        (Dwell::Exponential { mean: 0.0 }, "mean"),
        (Dwell::Exponential { mean: -1.0 }, "mean"),
        (Dwell::Exponential { mean: f64::NAN }, "mean"),
        (
            Dwell::Gamma {
                shape: 0.0,
                scale: 1.0,
            },
            "shape",
        ),
        (
            Dwell::Gamma {
                shape: 1.0,
                scale: -1.0,
            },
            "scale",
        ),
        (Dwell::Erlang { k: 0, rate: 1.0 }, "k"),
        (Dwell::Erlang { k: 2, rate: 0.0 }, "rate"),
        (Dwell::Deterministic { value: -0.5 }, "value"),
        (
            Dwell::Uniform {
                low: -1.0,
                high: 1.0,
            },
            "low",
        ),
        (
            Dwell::Uniform {
                low: 2.0,
                high: 2.0,
            },
            "high",
        ),
        (
            Dwell::LogNormal {
                mu: f64::INFINITY,
                sigma: 1.0,
            },
            "mu",
        ),
        (
            Dwell::LogNormal {
                mu: 0.0,
                sigma: 0.0,
            },
            "sigma",
        ),
        (
            Dwell::Weibull {
                shape: 1.0,
                scale: 0.0,
            },
            "scale",
        ),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for (d, param) in bad {
        assert_eq!(d.check_params().unwrap_err().0, param, "{d:?}");
        assert!(d.validate().is_err());
        assert!(d.mean().is_nan() && d.sample(&mut rng).is_nan() && d.survival(1.0).is_nan());
        assert!(RiskMeasure::PAPER.apply(&d).is_nan());
    }
    assert!(Dwell::Deterministic { value: 0.0 }.validate().is_ok());
    assert!(RiskMeasure::Quantile { alpha: 1.0 }.check_params().is_err());
    assert!(RiskMeasure::Cvar { alpha: 0.0 }.check_params().is_err());
    assert!(
        RiskMeasure::MeanStd { lambda: -1.0 }
            .check_params()
            .is_err()
    );
}

/// Deep tails: P(τ > f_α) = α to 1e-9 relative even for tiny α (survival computed by
/// statrs' incomplete gamma / erfc, independently of the quantile code).
#[test]
fn deep_tail_quantiles_keep_precision() {
    for d in families() {
        for alpha in [1e-4, 1e-8, 1e-12] {
            let q = RiskMeasure::Quantile { alpha }.apply(&d);
            let s = d.survival(q);
            if matches!(d, Dwell::Uniform { .. }) {
                assert!(close(s, alpha, 1e-3), "{d}: S(q) = {s} vs {alpha}");
            } else {
                assert!(close(s, alpha, 1e-9), "{d}: S(q) = {s} vs {alpha}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// Random gamma/Weibull laws with shape ≥ 1: closed-form moments and tails equal
    /// numeric integration of the density.
    #[test]
    fn random_laws_match_numeric(shape in 1.0f64..6.0, scale in 0.1f64..20.0, weibull: bool, alpha in 0.01f64..0.5) {
        let d = if weibull { Dwell::Weibull { shape, scale } } else { Dwell::Gamma { shape, scale } };
        let n = Numeric::of(&d);
        prop_assert!(close(d.mean(), n.mean(), 1e-7));
        prop_assert!(close(d.std(), n.variance().sqrt(), 1e-6));
        let v = n.var(alpha);
        let (q, c) = (RiskMeasure::Quantile { alpha }.apply(&d), RiskMeasure::Cvar { alpha }.apply(&d));
        prop_assert!(close(q, v, 1e-7), "VaR {} vs {}", q, v);
        let nc = n.cvar(alpha);
        prop_assert!(close(c, nc, 1e-6), "CVaR {} vs {}", c, nc);
    }

    /// Quantile and survival are inverse to each other.
    #[test]
    fn quantile_inverts_survival(mean in 0.01f64..100.0, k in 1u32..8, mu in -2.0f64..3.0, sigma in 0.05f64..2.0, p in 0.001f64..0.999) {
        for d in [Dwell::Exponential { mean }, Dwell::Erlang { k, rate: 1.0 / mean }, Dwell::LogNormal { mu, sigma }] {
            let q = d.quantile(p);
            prop_assert!((d.cdf(q) - p).abs() < 1e-9, "{} at {}: cdf(q) = {}", d, p, d.cdf(q));
        }
    }
}
