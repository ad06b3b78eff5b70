//! Learner options: which learner, which product, budgets, priors and the parameters of
//! the paper (γ, γ_acc, r_n, ℓ).

use super::bayes::{DirichletPrior, DwellPrior};
use crate::smdp::RiskMeasure;

/// Which W_p learner runs phase 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LearnerKind {
    /// Per-(s,a) posterior shared by all automaton states, W_p^k as a safety fixpoint.
    Shared,
    /// The paper's Algorithm 1 (Q-learning of W_p on the product).
    Paper,
}

impl LearnerKind {
    /// The name the options and the reports use: `shared`, `paper`.
    pub fn name(self) -> &'static str {
        match self {
            LearnerKind::Shared => "shared",
            LearnerKind::Paper => "paper",
        }
    }
}

pub use crate::product::ProductKind;

/// All options of a learning run.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnConfig {
    /// The phase-1 learner.
    pub learner: LearnerKind,
    /// Seed of the learner's own choices (the simulator has its own).
    pub seed: u64,
    /// Episode budget of phase 1.
    pub episodes: u32,
    /// Steps after which an episode that never leaves W^k ends.
    pub max_steps: u32,
    /// Shared learner: phase 1 ends early once every model pair used by W_p^k has this
    /// many observations.
    pub min_pair_samples: u32,
    /// Posterior update period ℓ (episodes).
    pub ell: u32,
    /// Inverse temperature of π_ent (softmax of the posterior entropy).
    pub beta_ent: f64,
    /// Inverse temperature of π_W⊥ (softmax of the estimated mass leaving W^k).
    pub beta_out: f64,
    /// Constant learning rate α of the paper's phase-1 Q update.
    pub alpha_q: f64,
    /// Discount γ of π_tr's Q-learning.
    pub gamma: f64,
    /// Discount γ_acc on Acc⊗.
    pub gamma_acc: f64,
    /// Negative reward r_n.
    pub r_n: f64,
    /// Episodes of π_tr's Q-learning.
    pub tr_episodes: u32,
    /// Steps after which a π_tr episode ends.
    pub tr_max_steps: u32,
    /// Exploration rate ε of π_tr's ε-greedy behaviour.
    pub tr_epsilon: f64,
    /// Robbins–Monro exponent ω: α_i = 1/(1 + n(s,a))^ω, ω ∈ (1/2, 1].
    pub tr_omega: f64,
    /// Dirichlet prior on T.
    pub t_prior: DirichletPrior,
    /// Dwell family and its prior.
    pub d_prior: DwellPrior,
    /// Risk measure f of phase 2.
    pub risk: RiskMeasure,
    /// Discount γ_r of phase 2.
    pub gamma_r: f64,
    /// Confidence 1 − δ of the PAC guarantees (None: fixed budget, no guarantee).
    pub confidence: Option<f64>,
    /// A known lower bound on every non-zero transition probability.
    pub pmin: Option<f64>,
    /// Width hi − lo at which certification stops (None: one round).
    pub epsilon: Option<f64>,
    /// Simulated steps certification may spend before it stops without reaching ε (also
    /// the cap of π_tr's settling rounds).
    pub certify_budget: u64,
    /// The confidence bounds on T of the certificate and of π_tr's settling.
    pub bound: super::interval::BoundKind,
}

impl LearnConfig {
    /// The defaults for `learner` with the risk measure and discount of `settings`.
    pub fn for_settings(learner: LearnerKind, settings: &crate::problem::Settings) -> Self {
        LearnConfig {
            risk: settings.risk,
            gamma_r: settings.gamma_r,
            ..LearnConfig::new(learner)
        }
    }
    /// The defaults for `learner` (paper parameters; budgets sized for robot5).
    pub fn new(learner: LearnerKind) -> Self {
        LearnConfig {
            learner,
            seed: 0,
            episodes: match learner {
                LearnerKind::Shared => 2_000,
                LearnerKind::Paper => 20_000,
            },
            max_steps: 100,
            min_pair_samples: 300,
            ell: 1,
            beta_ent: 2.0,
            beta_out: 20.0,
            alpha_q: 0.5,
            gamma: 0.9999,
            gamma_acc: 0.9,
            r_n: -1.0,
            tr_episodes: 5_000,
            tr_max_steps: 200,
            tr_epsilon: 0.5,
            tr_omega: 0.7,
            t_prior: DirichletPrior::default(),
            d_prior: DwellPrior::default(),
            risk: RiskMeasure::PAPER,
            gamma_r: crate::smdp::risk::PAPER_GAMMA_R,
            confidence: None,
            pmin: None,
            epsilon: None,
            certify_budget: 4_000_000,
            bound: super::interval::BoundKind::Union,
        }
    }
}
