//! Conjugate Bayesian inference for the unknown dynamics: Dirichlet–categorical for
//! T(·|s,a), Gamma–exponential for an exponential dwell rate, and Normal–Gamma on log τ
//! for lognormal dwell times. Closed-form posteriors, predictive estimates, entropies.

use crate::smdp::RiskMeasure;
use statrs::distribution::{ContinuousCDF, Normal};
use statrs::function::gamma::{digamma, ln_gamma};

/// Dirichlet prior on T(·|s,a): `alpha_seen` pseudo-counts per observed successor, and
/// `alpha_new` mass on one extra category "a successor not seen yet".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirichletPrior {
    /// Pseudo-count added to each observed successor (> 0).
    pub alpha_seen: f64,
    /// Prior mass on unseen successors (≥ 0; 0 drops the extra category).
    pub alpha_new: f64,
}

impl Default for DirichletPrior {
    fn default() -> Self {
        DirichletPrior {
            alpha_seen: 1.0,
            alpha_new: 1.0,
        }
    }
}

/// Entropy of Dirichlet(α): ln B(α) + (α₀ − K) ψ(α₀) − Σ (α_j − 1) ψ(α_j).
pub fn dirichlet_entropy(alpha: &[f64]) -> f64 {
    let a0: f64 = alpha.iter().sum();
    let k = alpha.len() as f64;
    let ln_b: f64 = alpha.iter().map(|&a| ln_gamma(a)).sum::<f64>() - ln_gamma(a0);
    ln_b + (a0 - k) * digamma(a0) - alpha.iter().map(|&a| (a - 1.0) * digamma(a)).sum::<f64>()
}

impl DirichletPrior {
    /// Posterior concentrations for successor counts `counts` (the unseen category last,
    /// if `alpha_new > 0`).
    pub fn posterior(&self, counts: &[u32]) -> Vec<f64> {
        let mut a: Vec<f64> = counts.iter().map(|&c| c as f64 + self.alpha_seen).collect();
        if self.alpha_new > 0.0 {
            a.push(self.alpha_new);
        }
        a
    }
    /// Entropy of the posterior given `counts`.
    pub fn entropy(&self, counts: &[u32]) -> f64 {
        dirichlet_entropy(&self.posterior(counts))
    }
    /// Posterior predictive T̃ over the observed successors, renormalised without the
    /// unseen mass (the planner has nowhere to send it).
    pub fn predictive(&self, counts: &[u32]) -> Vec<f64> {
        let total: f64 = counts.iter().map(|&c| c as f64 + self.alpha_seen).sum();
        counts
            .iter()
            .map(|&c| (c as f64 + self.alpha_seen) / total)
            .collect()
    }
    /// Posterior predictive probability of a successor not seen yet.
    pub fn unseen_mass(&self, counts: &[u32]) -> f64 {
        let total: f64 = counts
            .iter()
            .map(|&c| c as f64 + self.alpha_seen)
            .sum::<f64>()
            + self.alpha_new;
        if total > 0.0 {
            self.alpha_new / total
        } else {
            0.0
        }
    }
}

/// Gamma(shape, rate) on the rate λ of an exponential dwell time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GammaRate {
    /// Shape a (> 0).
    pub shape: f64,
    /// Rate b (> 0).
    pub rate: f64,
}

impl Default for GammaRate {
    fn default() -> Self {
        GammaRate {
            shape: 1.0,
            rate: 1.0,
        }
    }
}

impl GammaRate {
    /// The posterior after `n` dwell times summing to `sum`: Gamma(a + n, b + Σ τ).
    pub fn update(&self, n: u64, sum: f64) -> GammaRate {
        GammaRate {
            shape: self.shape + n as f64,
            rate: self.rate + sum,
        }
    }
    /// Differential entropy a − ln b + ln Γ(a) + (1 − a) ψ(a).
    pub fn entropy(&self) -> f64 {
        let a = self.shape;
        a - self.rate.ln() + ln_gamma(a) + (1.0 - a) * digamma(a)
    }
    /// Posterior mean of the rate, a / b.
    pub fn mean_rate(&self) -> f64 {
        self.shape / self.rate
    }
    /// The posterior predictive of τ: Lomax(shape a, scale b).
    pub fn predictive(&self) -> Lomax {
        Lomax {
            shape: self.shape,
            scale: self.rate,
        }
    }
}

/// Lomax (Pareto II) with density a/b · (1 + x/b)^−(a+1): the predictive of an
/// exponential dwell time under a Gamma posterior on its rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lomax {
    /// Shape a.
    pub shape: f64,
    /// Scale b.
    pub scale: f64,
}

impl Lomax {
    /// Mean b / (a − 1) (infinite for a ≤ 1).
    pub fn mean(&self) -> f64 {
        if self.shape > 1.0 {
            self.scale / (self.shape - 1.0)
        } else {
            f64::INFINITY
        }
    }
    /// Standard deviation b/(a−1) · sqrt(a/(a−2)) (infinite for a ≤ 2).
    pub fn std(&self) -> f64 {
        let a = self.shape;
        if a > 2.0 {
            self.scale / (a - 1.0) * (a / (a - 2.0)).sqrt()
        } else {
            f64::INFINITY
        }
    }
    /// inf{t | P(τ > t) < α} = b (α^(−1/a) − 1).
    pub fn quantile(&self, alpha: f64) -> f64 {
        self.scale * (alpha.powf(-1.0 / self.shape) - 1.0)
    }
    /// E[τ | τ ≥ t_α] = t_α + (b + t_α)/(a − 1) (mean excess of a Lomax).
    pub fn cvar(&self, alpha: f64) -> f64 {
        let t = self.quantile(alpha);
        t + (self.scale + t) / (self.shape - 1.0)
    }
}

/// Normal–Gamma prior on (μ, precision λ) of log τ, for lognormal dwell times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalGamma {
    /// Location μ₀.
    pub mu: f64,
    /// Pseudo-observations κ₀ of the location (> 0).
    pub kappa: f64,
    /// Shape α₀ of the precision (> 0).
    pub alpha: f64,
    /// Rate β₀ of the precision (> 0).
    pub beta: f64,
}

impl Default for NormalGamma {
    fn default() -> Self {
        NormalGamma {
            mu: 0.0,
            kappa: 1.0,
            alpha: 1.0,
            beta: 1.0,
        }
    }
}

impl NormalGamma {
    /// The posterior after `n` values x = ln τ with Σx = `sum`, Σx² = `sum_sq`.
    pub fn update(&self, n: u64, sum: f64, sum_sq: f64) -> NormalGamma {
        if n == 0 {
            return *self;
        }
        let nf = n as f64;
        let mean = sum / nf;
        let ss = (sum_sq - nf * mean * mean).max(0.0);
        let kappa = self.kappa + nf;
        NormalGamma {
            mu: (self.kappa * self.mu + sum) / kappa,
            kappa,
            alpha: self.alpha + nf / 2.0,
            beta: self.beta + 0.5 * ss + self.kappa * nf * (mean - self.mu).powi(2) / (2.0 * kappa),
        }
    }
    /// Entropy of the joint density of (μ, λ): H[Gamma(α, β)] + E[H[N(μ, 1/(κλ))]].
    pub fn entropy(&self) -> f64 {
        let h_gamma = GammaRate {
            shape: self.alpha,
            rate: self.beta,
        }
        .entropy();
        let e_ln_lambda = digamma(self.alpha) - self.beta.ln();
        h_gamma + 0.5 * (1.0 + (2.0 * std::f64::consts::PI).ln() - self.kappa.ln() - e_ln_lambda)
    }
    /// Plug-in lognormal: μ = posterior mean, σ² = E[1/λ] = β/(α − 1) (β/α for α ≤ 1).
    pub fn plug_in(&self) -> (f64, f64) {
        let var = if self.alpha > 1.0 {
            self.beta / (self.alpha - 1.0)
        } else {
            self.beta / self.alpha
        };
        (self.mu, var.sqrt())
    }
}

/// Sufficient statistics of the dwell times observed on one (s, a, s').
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DwellStats {
    /// Number of observations.
    pub n: u64,
    /// Σ τ.
    pub sum: f64,
    /// Σ ln τ.
    pub sum_log: f64,
    /// Σ (ln τ)².
    pub sum_log_sq: f64,
}

impl DwellStats {
    /// Adds one observed dwell time.
    pub fn push(&mut self, tau: f64) {
        let l = tau.max(1e-300).ln();
        self.n += 1;
        self.sum += tau;
        self.sum_log += l;
        self.sum_log_sq += l * l;
    }
}

/// The parametric family assumed for D(·|s,a,s').
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DwellFamily {
    /// Exponential with a Gamma prior on the rate (the paper's running example).
    Exponential,
    /// Lognormal with a Normal–Gamma prior on (μ, 1/σ²) of log τ.
    Lognormal,
}

/// Priors of the dwell model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DwellPrior {
    /// The family assumed.
    pub family: DwellFamily,
    /// Prior on the exponential rate.
    pub gamma: GammaRate,
    /// Prior on (μ, λ) of log τ.
    pub normal_gamma: NormalGamma,
}

impl Default for DwellPrior {
    fn default() -> Self {
        DwellPrior {
            family: DwellFamily::Exponential,
            gamma: GammaRate::default(),
            normal_gamma: NormalGamma::default(),
        }
    }
}

/// The estimate D̃ of one dwell distribution, from which risk and mean are read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DwellEstimate {
    /// Posterior predictive of the exponential model (enough data for its moments).
    Lomax(Lomax),
    /// Plug-in exponential with the posterior mean rate (too little data for a Lomax
    /// with finite variance).
    Exponential {
        /// The rate.
        rate: f64,
    },
    /// Plug-in lognormal.
    Lognormal {
        /// Mean of log τ.
        mu: f64,
        /// Standard deviation of log τ.
        sigma: f64,
    },
}

impl DwellPrior {
    /// Entropy of the posterior of this dwell model given `st`.
    pub fn entropy(&self, st: &DwellStats) -> f64 {
        match self.family {
            DwellFamily::Exponential => self.gamma.update(st.n, st.sum).entropy(),
            DwellFamily::Lognormal => self
                .normal_gamma
                .update(st.n, st.sum_log, st.sum_log_sq)
                .entropy(),
        }
    }
    /// D̃ given `st`: for the exponential family the predictive Lomax once its shape
    /// exceeds 2 (finite σ), else the plug-in rate; for lognormal the plug-in.
    pub fn estimate(&self, st: &DwellStats) -> DwellEstimate {
        match self.family {
            DwellFamily::Exponential => {
                let post = self.gamma.update(st.n, st.sum);
                if post.shape > 2.0 {
                    DwellEstimate::Lomax(post.predictive())
                } else {
                    DwellEstimate::Exponential {
                        rate: post.mean_rate(),
                    }
                }
            }
            DwellFamily::Lognormal => {
                let (mu, sigma) = self
                    .normal_gamma
                    .update(st.n, st.sum_log, st.sum_log_sq)
                    .plug_in();
                DwellEstimate::Lognormal { mu, sigma }
            }
        }
    }
}

fn std_normal_upper(alpha: f64) -> f64 {
    Normal::standard().inverse_cdf(1.0 - alpha)
}

impl DwellEstimate {
    /// Mean of D̃.
    pub fn mean(&self) -> f64 {
        match *self {
            DwellEstimate::Lomax(l) => l.mean(),
            DwellEstimate::Exponential { rate } => 1.0 / rate,
            DwellEstimate::Lognormal { mu, sigma } => (mu + 0.5 * sigma * sigma).exp(),
        }
    }
    /// Standard deviation of D̃.
    pub fn std(&self) -> f64 {
        match *self {
            DwellEstimate::Lomax(l) => l.std(),
            DwellEstimate::Exponential { rate } => 1.0 / rate,
            DwellEstimate::Lognormal { mu, sigma } => {
                let s2 = sigma * sigma;
                ((s2.exp() - 1.0) * (2.0 * mu + s2).exp()).sqrt()
            }
        }
    }
    /// The risk f(D̃) under `measure`.
    pub fn risk(&self, measure: RiskMeasure) -> f64 {
        match measure {
            RiskMeasure::MeanStd { lambda } => self.mean() + lambda * self.std(),
            RiskMeasure::Quantile { alpha } => match *self {
                DwellEstimate::Lomax(l) => l.quantile(alpha),
                DwellEstimate::Exponential { rate } => -alpha.ln() / rate,
                DwellEstimate::Lognormal { mu, sigma } => {
                    (mu + sigma * std_normal_upper(alpha)).exp()
                }
            },
            RiskMeasure::Cvar { alpha } => match *self {
                DwellEstimate::Lomax(l) => l.cvar(alpha),
                DwellEstimate::Exponential { rate } => (1.0 - alpha.ln()) / rate,
                DwellEstimate::Lognormal { mu, sigma } => {
                    let z = std_normal_upper(alpha);
                    (mu + 0.5 * sigma * sigma).exp() * Normal::standard().cdf(sigma - z) / alpha
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use statrs::distribution::{Beta, Continuous, Gamma};
    use statrs::statistics::Distribution;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn dirichlet_entropy_of_two_categories_is_the_beta_entropy() {
        for &(a, b) in &[(1.0, 1.0), (3.0, 1.5), (20.0, 7.0), (0.5, 0.5)] {
            let want = Beta::new(a, b).unwrap().entropy().unwrap();
            assert!(close(dirichlet_entropy(&[a, b]), want, 1e-9), "{a} {b}");
        }
    }

    #[test]
    fn dirichlet_entropy_of_three_categories_by_numeric_integration() {
        // H = −∫ p ln p over the simplex, midpoint rule on a fine grid.
        let alpha = [2.0, 3.0, 1.5];
        let ln_b: f64 = alpha.iter().map(|&a| ln_gamma(a)).sum::<f64>() - ln_gamma(6.5);
        let n = 1200;
        let h = 1.0 / n as f64;
        let mut acc = 0.0;
        for i in 0..n {
            for j in 0..n - i {
                let x = (i as f64 + 1.0 / 3.0) * h;
                let y = (j as f64 + 1.0 / 3.0) * h;
                let z = 1.0 - x - y;
                if z <= 0.0 {
                    continue;
                }
                let lp = (alpha[0] - 1.0) * x.ln()
                    + (alpha[1] - 1.0) * y.ln()
                    + (alpha[2] - 1.0) * z.ln()
                    - ln_b;
                acc -= lp.exp() * lp * h * h;
            }
        }
        assert!(close(dirichlet_entropy(&alpha), acc, 5e-3), "{acc}");
    }

    #[test]
    fn dirichlet_predictive_is_the_posterior_mean() {
        let p = DirichletPrior {
            alpha_seen: 1.0,
            alpha_new: 2.0,
        };
        let counts = [3, 5];
        // Posterior Dir(4, 6, 2): means 4/12, 6/12, 2/12.
        assert!(close(p.unseen_mass(&counts), 2.0 / 12.0, 1e-12));
        let t = p.predictive(&counts);
        assert!(close(t[0], 0.4, 1e-12) && close(t[1], 0.6, 1e-12));
    }

    #[test]
    fn gamma_entropy_matches_statrs() {
        for &(a, b) in &[(1.0, 1.0), (21.0, 421.0), (3.5, 0.2)] {
            let g = GammaRate { shape: a, rate: b };
            let want = Gamma::new(a, b).unwrap().entropy().unwrap();
            assert!(close(g.entropy(), want, 1e-9));
        }
    }

    #[test]
    fn lomax_moments_and_tail_by_monte_carlo() {
        // τ | λ ~ Exp(λ), λ ~ Gamma(a, b): the marginal of τ is Lomax(a, b).
        let post = GammaRate {
            shape: 9.0,
            rate: 40.0,
        };
        let lomax = post.predictive();
        let gamma = Gamma::new(post.shape, post.rate).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let n = 400_000;
        let (mut s, mut s2, mut tail) = (0.0, 0.0, 0u32);
        let q = lomax.quantile(0.1);
        for _ in 0..n {
            let lam: f64 = rand::distr::Distribution::sample(&gamma, &mut rng);
            let u: f64 = rng.random();
            let tau = -(1.0 - u).ln() / lam;
            s += tau;
            s2 += tau * tau;
            if tau > q {
                tail += 1;
            }
        }
        let mean = s / n as f64;
        let std = (s2 / n as f64 - mean * mean).sqrt();
        assert!(close(mean, lomax.mean(), 0.01), "{mean} {}", lomax.mean());
        assert!(close(std, lomax.std(), 0.03), "{std} {}", lomax.std());
        assert!(close(tail as f64 / n as f64, 0.1, 0.03));
    }

    #[test]
    fn lomax_cvar_by_numeric_integration() {
        let l = Lomax {
            shape: 6.0,
            scale: 10.0,
        };
        let alpha = 0.2;
        let t = l.quantile(alpha);
        // E[τ | τ ≥ t] = t + ∫_t^∞ S(x) dx / S(t), S(x) = (1 + x/b)^−a.
        let surv = |x: f64| (1.0 + x / l.scale).powf(-l.shape);
        let (mut acc, h) = (0.0, 1e-3);
        let mut x = t;
        while x < t + 2000.0 {
            acc += surv(x + h / 2.0) * h;
            x += h;
        }
        assert!(close(l.cvar(alpha), t + acc / surv(t), 1e-4));
    }

    #[test]
    fn normal_gamma_posterior_by_numeric_integration() {
        // Posterior of μ (marginal) ∝ ∫ N(x|μ,1/λ) prior(μ,λ) dλ: compare the posterior
        // mean of μ and of 1/λ with a 2-D grid integration of the unnormalised posterior.
        let prior = NormalGamma {
            mu: 0.5,
            kappa: 2.0,
            alpha: 2.0,
            beta: 1.0,
        };
        let xs = [0.3, 1.2, 0.9, 2.0, 1.4];
        let n = xs.len() as u64;
        let sum: f64 = xs.iter().sum();
        let sum_sq: f64 = xs.iter().map(|x| x * x).sum();
        let post = prior.update(n, sum, sum_sq);
        let log_joint = |mu: f64, lam: f64| {
            let lp = (prior.alpha - 0.5) * lam.ln()
                - prior.beta * lam
                - 0.5 * prior.kappa * lam * (mu - prior.mu).powi(2);
            let ll: f64 = xs
                .iter()
                .map(|x| 0.5 * lam.ln() - 0.5 * lam * (x - mu).powi(2))
                .sum();
            lp + ll
        };
        let (mut z, mut emu, mut evar) = (0.0, 0.0, 0.0);
        let (nm, nl) = (600, 600);
        for i in 0..nm {
            let mu = -2.0 + 6.0 * (i as f64 + 0.5) / nm as f64;
            for j in 0..nl {
                let lam = 12.0 * (j as f64 + 0.5) / nl as f64;
                let w = log_joint(mu, lam).exp();
                z += w;
                emu += w * mu;
                evar += w / lam;
            }
        }
        assert!(close(post.mu, emu / z, 1e-3), "{} {}", post.mu, emu / z);
        let (_, sigma) = post.plug_in();
        assert!(
            close(sigma * sigma, evar / z, 2e-2),
            "{} {}",
            sigma * sigma,
            evar / z
        );
    }

    #[test]
    fn normal_gamma_entropy_by_monte_carlo() {
        // H = −E[ln p(μ, λ)] with samples drawn from the Normal–Gamma itself.
        let ng = NormalGamma {
            mu: 1.0,
            kappa: 3.0,
            alpha: 4.0,
            beta: 2.0,
        };
        let gamma = Gamma::new(ng.alpha, ng.beta).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let n = 200_000;
        let mut acc = 0.0;
        for _ in 0..n {
            let lam: f64 = rand::distr::Distribution::sample(&gamma, &mut rng);
            let sd = (1.0 / (ng.kappa * lam)).sqrt();
            let normal = Normal::new(ng.mu, sd).unwrap();
            let mu: f64 = rand::distr::Distribution::sample(&normal, &mut rng);
            acc -= gamma.ln_pdf(lam) + normal.ln_pdf(mu);
        }
        assert!(close(ng.entropy(), acc / n as f64, 5e-3));
    }

    #[test]
    fn lognormal_risks_match_closed_forms_by_monte_carlo() {
        let est = DwellEstimate::Lognormal {
            mu: 0.7,
            sigma: 0.5,
        };
        let normal = Normal::new(0.7, 0.5).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let n = 300_000;
        let mut v: Vec<f64> = (0..n)
            .map(|_| rand::distr::Distribution::<f64>::sample(&normal, &mut rng).exp())
            .collect();
        v.sort_by(f64::total_cmp);
        let mean = v.iter().sum::<f64>() / n as f64;
        let q = v[(0.9 * n as f64) as usize];
        let tail = &v[(0.9 * n as f64) as usize..];
        let cvar = tail.iter().sum::<f64>() / tail.len() as f64;
        assert!(close(est.mean(), mean, 5e-3));
        assert!(close(
            est.risk(RiskMeasure::Quantile { alpha: 0.1 }),
            q,
            1e-2
        ));
        assert!(close(
            est.risk(RiskMeasure::Cvar { alpha: 0.1 }),
            cvar,
            1e-2
        ));
        assert!(est.std() > 0.0 && Distribution::mean(&normal).unwrap() == 0.7);
    }
}
