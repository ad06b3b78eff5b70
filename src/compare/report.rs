//! Aggregating the runs of a validation: medians and extremes over runs, the runs
//! optimal within several ε and the quartiles of the value gap, the decision states
//! reached but never sampled, the mean/min/max Ind^k curve, as serde data with stable
//! names (rendered by the report stage, `report::validate`).

use super::RunMetrics;
use super::metrics::{NamedState, UNSAMPLED_EXAMPLES};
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
    /// Runs whose π̃* attains the optimum within ε, for each ε of [`OPTIMAL_EPSILONS`].
    pub optimal_within: Vec<WithinEpsilon>,
    /// The value gap Pr_max − Pr(φ_B) of π̃* over runs.
    pub gap: Quartiles,
}

/// The tolerances of [`SatProb::optimal_within`].
pub const OPTIMAL_EPSILONS: [f64; 3] = [1e-6, 1e-3, 1e-2];

/// Runs within ε of the optimum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WithinEpsilon {
    /// ε.
    pub epsilon: f64,
    /// Runs with |Pr_max − Pr(φ_B) of π̃*| ≤ ε.
    pub runs: u32,
}

/// The distribution of a figure over runs: extremes and quartiles (linear interpolation
/// between order statistics: the p-quantile of x_0 ≤ … ≤ x_(n−1) is x at (n − 1)p).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Quartiles {
    /// The smallest.
    pub min: f64,
    /// The first quartile.
    pub q1: f64,
    /// The median.
    pub median: f64,
    /// The third quartile.
    pub q3: f64,
    /// The largest.
    pub max: f64,
}

impl Quartiles {
    /// The quartiles of `v` (NaN for none).
    pub fn of(v: &[f64]) -> Quartiles {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        let at = |p: f64| {
            if v.is_empty() {
                return f64::NAN;
            }
            let h = (v.len() - 1) as f64 * p;
            let (lo, frac) = (h.floor() as usize, h - h.floor());
            let hi = (lo + 1).min(v.len() - 1);
            if frac == 0.0 {
                v[lo]
            } else {
                v[lo] + frac * (v[hi] - v[lo])
            }
        };
        Quartiles {
            min: at(0.0),
            q1: at(0.25),
            median: at(0.5),
            q3: at(0.75),
            max: at(1.0),
        }
    }
}

/// The decision states π̃* reaches on the true product at which the learner holds no
/// sample (`RunMetrics::unsampled_decisions`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unsampled {
    /// Runs with at least one.
    pub runs: u32,
    /// Their number per run, over all runs.
    pub per_run: MedianMax,
    /// Up to five of them, distinct, from the runs in run order.
    pub examples: Vec<NamedState>,
}

impl Unsampled {
    fn of(runs: &[RunMetrics]) -> Unsampled {
        let mut examples: Vec<NamedState> = Vec::new();
        for e in runs.iter().flat_map(|r| &r.unsampled_examples) {
            if examples.len() < UNSAMPLED_EXAMPLES && !examples.contains(e) {
                examples.push(e.clone());
            }
        }
        Unsampled {
            runs: runs.iter().filter(|r| r.unsampled_decisions > 0).count() as u32,
            per_run: median_max(
                runs.iter()
                    .map(|r| f64::from(r.unsampled_decisions))
                    .collect(),
            ),
            examples,
        }
    }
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
    /// Decision states reached under π̃* that the learner never sampled.
    pub unsampled_decisions: Unsampled,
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
                optimal_within: OPTIMAL_EPSILONS
                    .iter()
                    .map(|&epsilon| WithinEpsilon {
                        epsilon,
                        runs: sats.iter().filter(|&&s| (s - opt).abs() <= epsilon).count() as u32,
                    })
                    .collect(),
                gap: Quartiles::of(&sats.iter().map(|&s| opt - s).collect::<Vec<f64>>()),
            },
            unsampled_decisions: Unsampled::of(runs),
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

#[cfg(test)]
mod tests {
    use super::Quartiles;

    #[test]
    fn quartiles_interpolate_between_order_statistics() {
        // Sorted 0, 1, 2, 10 (n = 4): q1 at 0.75 → 0.75, median at 1.5 → 1.5, q3 at
        // 2.25 → 2 + 0.25·8 = 4.
        let q = Quartiles::of(&[10.0, 0.0, 2.0, 1.0]);
        assert_eq!(
            (q.min, q.q1, q.median, q.q3, q.max),
            (0.0, 0.75, 1.5, 4.0, 10.0)
        );
        // One value: every quartile is that value; none: NaN.
        let one = Quartiles::of(&[0.25]);
        assert_eq!((one.min, one.median, one.max), (0.25, 0.25, 0.25));
        assert!(Quartiles::of(&[]).median.is_nan());
    }
}
