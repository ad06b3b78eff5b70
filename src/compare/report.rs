//! Aggregating the runs of a validation: medians and extremes over runs, the mean/min/max
//! Ind^k curve, as serde data with stable names (rendered by the report stage, `report::validate`).

use super::RunMetrics;
use crate::exact::analysis::Analysis;
use crate::learn::{LearnerKind, ProductKind};
use serde::Serialize;

/// Median and maximum over runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MedianMax {
    /// The median (mean of the two middle values for an even count).
    pub median: Option<f64>,
    /// The maximum.
    pub max: Option<f64>,
}

/// The satisfaction probability at the initial state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SatProb {
    /// Pr_max(s_I ⊨ φ_B), exact.
    pub optimal: f64,
    /// The smallest over runs of Pr(φ_B) under π̃*, exact.
    pub learned_min: f64,
    /// Its median over runs.
    pub learned_median: f64,
    /// Runs whose π̃* attains the optimum within 1e-6.
    pub optimal_runs: u32,
}

/// The risk of π̃_win against V*.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RiskGap {
    /// Median over runs of the mean relative gap (V^π̃ − V*)/V* on reachable W states.
    pub gap_median: f64,
    /// Maximum over runs of the same.
    pub gap_max: f64,
    /// Median over runs of the share of reachable W states with a risk-optimal action.
    pub optimal_action_share_median: f64,
    /// Minimum over runs of that share.
    pub optimal_action_share_min: f64,
}

/// Posterior errors on W_p.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PosteriorError {
    /// Median over runs of the mean over W_p of max_s' |T̃ − T|.
    pub t_error_median: f64,
    /// Maximum over runs and W_p of max_s' |T̃ − T|.
    pub t_error_max: f64,
    /// Median over runs of the mean relative error of the dwell means.
    pub dwell_mean_error_median: f64,
    /// Maximum over runs and W_p of that relative error.
    pub dwell_mean_error_max: f64,
}

/// The Ind^k curve over runs (a finished run keeps its last value).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct IndCurve {
    /// Mean over runs per episode.
    pub mean: Vec<f64>,
    /// Minimum over runs per episode.
    pub min: Vec<f64>,
    /// Maximum over runs per episode.
    pub max: Vec<f64>,
}

/// The validation report; serialised with stable names.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Number of runs R.
    pub runs: u32,
    /// Runs that reached W_p^k = W_p.
    pub converged_runs: u32,
    /// First episode with W_p^k = W_p, over converged runs.
    pub episodes_to_converge: MedianMax,
    /// Phase-1 steps until then, over converged runs.
    pub transitions_to_converge: MedianMax,
    /// The satisfaction probability.
    pub sat_prob: SatProb,
    /// The risk gap.
    pub risk: RiskGap,
    /// Posterior errors.
    pub posterior: PosteriorError,
    /// Phase-1 episodes run, over runs.
    pub episodes: MedianMax,
    /// All simulated steps (phase 1 and π_tr), over runs.
    pub transitions: MedianMax,
    /// First episode at which the mean Ind^k reaches 0.99.
    pub ind_099_episode: Option<u32>,
    /// Mean over runs of Ind^k after the last episode.
    pub ind_final_mean: f64,
    /// The model's name.
    pub model: String,
    /// The learner.
    pub learner: LearnerKind,
    /// The product.
    pub product: ProductKind,
    /// The seed.
    pub seed: u64,
    /// Product states.
    pub product_states: usize,
    /// |W|.
    pub w_size: u32,
    /// |W_p|.
    pub wp_size: u32,
    /// The model's initial states; the runs learn from the first, and `sat_prob` is
    /// taken there (docs/learning.md, "Several initial states").
    pub initial_states: usize,
    /// The induced chain's rule for states a learned policy leaves undefined.
    pub undefined_states: &'static str,
    /// The induced chain's rule for rejecting states.
    pub rejecting_states: &'static str,
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

fn median_max(mut v: Vec<f64>) -> MedianMax {
    let max = v.iter().cloned().reduce(f64::max);
    MedianMax {
        median: median(&mut v),
        max,
    }
}

/// The Ind^k curve over `runs`.
pub(crate) fn ind_curve(runs: &[RunMetrics]) -> IndCurve {
    let len = runs.iter().map(|r| r.ind.len()).max().unwrap_or(0);
    let mut c = IndCurve {
        mean: Vec::with_capacity(len),
        min: Vec::with_capacity(len),
        max: Vec::with_capacity(len),
    };
    for k in 0..len {
        let vals = runs
            .iter()
            .map(|r| r.ind.get(k).or(r.ind.last()).copied().unwrap_or(0.0));
        let (mut s, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        for v in vals {
            s += v;
            lo = lo.min(v);
            hi = hi.max(v);
        }
        c.mean.push(s / runs.len() as f64);
        c.min.push(lo);
        c.max.push(hi);
    }
    c
}

/// What the report takes from the exact analysis (a part file carries it).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct TruthFigures {
    /// Pr_max(φ_B) at the initial state.
    #[serde(with = "super::shard::nonfinite")]
    pub sat_opt: f64,
    /// The product analysed.
    pub product: ProductKind,
    /// Its states.
    pub product_states: usize,
    /// |W|.
    pub w_size: u32,
    /// |W_p|.
    pub wp_size: u32,
    /// The model's initial states; learning and `sat_opt` use the first
    /// (docs/learning.md, "Several initial states").
    #[serde(default = "one")]
    pub initial_states: usize,
}

/// The default of [`TruthFigures::initial_states`] (part files written before it).
fn one() -> usize {
    1
}

impl TruthFigures {
    /// The figures of `truth`.
    pub fn of(truth: &Analysis) -> TruthFigures {
        TruthFigures {
            sat_opt: truth.sat_opt(),
            product: truth.kind,
            product_states: truth.product.num_states(),
            w_size: truth.w_size(),
            wp_size: truth.wp_size(),
            initial_states: truth.product.initial_states.len(),
        }
    }
}

impl Report {
    /// Aggregates `runs`.
    pub fn new(
        model: &str,
        learner: LearnerKind,
        truth: &Analysis,
        runs: &[RunMetrics],
        seed: u64,
    ) -> Report {
        Report::aggregate(model, learner, &TruthFigures::of(truth), runs, seed)
    }

    /// Aggregates `runs` (in run order) against the figures of the truth.
    pub fn aggregate(
        model: &str,
        learner: LearnerKind,
        truth: &TruthFigures,
        runs: &[RunMetrics],
        seed: u64,
    ) -> Report {
        let conv: Vec<&RunMetrics> = runs.iter().filter(|r| r.first_exact.is_some()).collect();
        let opt = truth.sat_opt;
        let sats: Vec<f64> = runs.iter().map(|r| r.sat_prob).collect();
        let f = |g: fn(&RunMetrics) -> f64| runs.iter().map(g).collect::<Vec<f64>>();
        let curve = ind_curve(runs);
        Report {
            runs: runs.len() as u32,
            converged_runs: conv.len() as u32,
            episodes_to_converge: median_max(
                conv.iter()
                    .map(|r| r.first_exact.unwrap_or(0) as f64)
                    .collect(),
            ),
            transitions_to_converge: median_max(
                conv.iter()
                    .map(|r| r.transitions_to_exact.unwrap_or(0) as f64)
                    .collect(),
            ),
            sat_prob: SatProb {
                optimal: opt,
                learned_min: sats.iter().cloned().fold(f64::INFINITY, f64::min),
                learned_median: median(&mut sats.clone()).unwrap_or(f64::NAN),
                optimal_runs: sats.iter().filter(|&&s| (s - opt).abs() <= 1e-6).count() as u32,
            },
            risk: RiskGap {
                gap_median: median(&mut f(|r| r.risk_gap)).unwrap_or(f64::NAN),
                gap_max: f(|r| r.risk_gap)
                    .into_iter()
                    .fold(f64::NEG_INFINITY, f64::max),
                optimal_action_share_median: median(&mut f(|r| r.optimal_share))
                    .unwrap_or(f64::NAN),
                optimal_action_share_min: f(|r| r.optimal_share)
                    .into_iter()
                    .fold(f64::INFINITY, f64::min),
            },
            posterior: PosteriorError {
                t_error_median: median(&mut f(|r| r.t_error_mean)).unwrap_or(f64::NAN),
                t_error_max: f(|r| r.t_error_max).into_iter().fold(0.0, f64::max),
                dwell_mean_error_median: median(&mut f(|r| r.dwell_error_mean)).unwrap_or(f64::NAN),
                dwell_mean_error_max: f(|r| r.dwell_error_max).into_iter().fold(0.0, f64::max),
            },
            episodes: median_max(f(|r| r.episodes as f64)),
            transitions: median_max(f(|r| (r.transitions + r.tr_transitions) as f64)),
            ind_099_episode: curve.mean.iter().position(|&m| m >= 0.99).map(|k| k as u32),
            ind_final_mean: curve.mean.last().copied().unwrap_or(f64::NAN),
            model: model.to_string(),
            learner,
            product: truth.product,
            seed,
            product_states: truth.product_states,
            w_size: truth.w_size,
            wp_size: truth.wp_size,
            initial_states: truth.initial_states,
            undefined_states: super::metrics::LEARNED_UNDEFINED.name(),
            rejecting_states: super::metrics::LEARNED_REJECTING.name(),
        }
    }
}
