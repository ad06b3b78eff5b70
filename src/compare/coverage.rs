//! Coverage of the PAC guarantees (issue 12) against the exact truth: over R seeded
//! runs, how often the stated W_p^k equals W_p and the intervals on T, on Pr(φ) of the
//! learned policy and on Pr_max contain the exact values; mean widths and the episodes
//! and steps spent. Runs are independent and seeded from (seed, run) as in `validate`.

use super::RunMetrics;
use super::metrics::{compare, evaluate_learned, product_policy};
use super::optimality::{NotStated, Optimality};
use super::report::Quartiles;
use crate::automata::AutState;
use crate::automata::dkcba::Dkcba;
use crate::exact::analysis::Analysis;
use crate::learn::pac::{self, Certificate, StopReason};
use crate::learn::{LearnConfig, LearnResult};
use crate::smdp::{Smdp, StateId};
use serde::Serialize;

/// Slack when comparing an exact value with an interval (the exact values are computed
/// to ~1e-12).
pub(crate) const TOLERANCE: f64 = 1e-9;

/// One certified run compared with the truth.
#[derive(Clone, Debug, PartialEq)]
pub struct CoverageRun {
    /// The learner's run metrics (W_p^k = W_p is `first_exact.is_some()`).
    pub metrics: RunMetrics,
    /// The certificate.
    pub cert: Certificate,
    /// Every interval on T contains the true probability and every true successor of
    /// a pair used was seen.
    pub t_covered: bool,
    /// Every state of the risk certificate is in the true W and its exact V^π̃ lies in
    /// its interval (None: no risk certificate).
    pub risk_covered: Option<bool>,
    /// Every dwell distribution of the true model is exponential.
    pub exponential_dwell: bool,
    /// What the certificate says of the learned policy's optimality.
    pub optimality: Optimality,
}

impl CoverageRun {
    /// W_p^k = W_p.
    pub(crate) fn wp_equal(&self) -> bool {
        self.metrics.first_exact.is_some()
    }
    /// The exact Pr(φ) of the learned policy lies in the stated interval.
    pub(crate) fn sat_covered(&self) -> bool {
        self.cert.sat.contains(self.metrics.sat_prob, TOLERANCE)
    }
    /// The learned policy is within `epsilon` of the exact optimum `pr_max`.
    fn truly_within(&self, pr_max: f64, epsilon: f64) -> bool {
        pr_max - self.metrics.sat_prob <= epsilon + TOLERANCE
    }
}

/// The ε-optimality statements of a coverage measurement (`--epsilon`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EpsilonStatements {
    /// ε.
    pub epsilon: f64,
    /// Runs whose interval on Pr(φ) of the learned policy is at most ε wide.
    pub sat_width_within_runs: u32,
    /// Runs whose intervals on Pr(φ) and on Pr_max are both at most ε wide.
    pub widths_within_runs: u32,
    /// Runs stating "ε-optimal with probability ≥ 1 − δ".
    pub stated_runs: u32,
    /// Of those, the runs whose learned policy is ε-optimal exactly (the statement holds).
    pub stated_true_runs: u32,
    /// Runs whose learned policy is ε-optimal exactly, stated or not.
    pub true_runs: u32,
    /// Runs not stated because W_p^k = W_p was not certified.
    pub not_stated_support: u32,
    /// Runs not stated because the budget ran out.
    pub not_stated_budget: u32,
    /// Runs not stated although the widths came within ε.
    pub not_stated_gap: u32,
}

/// The coverage report (serialised with stable names; the CLI renders it).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoverageReport {
    /// The model's name.
    pub model: String,
    /// Runs R.
    pub runs: u32,
    /// The stated confidence 1 − δ.
    pub confidence: f64,
    /// p_min given.
    pub pmin: Option<f64>,
    /// ε given.
    pub epsilon: Option<f64>,
    /// The interval scale (1 = the sound bounds; < 1 only to test this check).
    pub shrink: f64,
    /// Runs with W_p^k = W_p.
    pub wp_equal_runs: u32,
    /// Runs whose intervals on T all contain the truth.
    pub t_covered_runs: u32,
    /// Runs whose interval on Pr(φ) of the learned policy contains the exact value.
    pub sat_covered_runs: u32,
    /// Runs whose interval on Pr_max contains the exact value.
    pub pr_max_covered_runs: u32,
    /// Runs whose risk intervals on W all contain the exact V^π̃ (None: no risk bounds).
    pub risk_covered_runs: Option<u32>,
    /// Mean over runs of the largest relative width of the risk intervals.
    pub risk_rel_width_max_mean: Option<f64>,
    /// Runs where every statement holds: W_p^k = W_p, T in its intervals, Pr(φ) and
    /// Pr_max in theirs, and (where its assumption holds) the risk in its intervals.
    pub covered_runs: u32,
    /// covered_runs / runs; the guarantee asks ≥ confidence.
    pub coverage: f64,
    /// Mean width of the interval on Pr(φ) of the learned policy.
    pub sat_width_mean: f64,
    /// Mean width of the interval on Pr_max.
    pub pr_max_width_mean: f64,
    /// Mean phase-1 episodes.
    pub episodes_mean: f64,
    /// Mean simulated steps of learning (all phases).
    pub learn_steps_mean: f64,
    /// Mean simulated steps of certification.
    pub certify_steps_mean: f64,
    /// Runs that stopped on hi − lo ≤ ε.
    pub stopped_by_epsilon: u32,
    /// Runs that stopped on the budget.
    pub stopped_by_budget: u32,
    /// The certified gap hi(Pr_max) − lo(Pr(φ) of the learned policy) over runs.
    pub gap_bound: Quartiles,
    /// The ε-optimality statements (None without ε).
    pub epsilon_statements: Option<EpsilonStatements>,
    /// The exact Pr_max at the initial state.
    pub pr_max_exact: f64,
    /// Every dwell distribution of the model is exponential (the risk bounds' assumption;
    /// only then do they count in `covered_runs`).
    pub risk_assumption_holds: bool,
}

fn truth_dwell_is_exponential(runs: &[CoverageRun]) -> bool {
    runs.first().is_some_and(|r| r.exponential_dwell)
}

/// Whether the intervals of `cert` contain T of `smdp` and every true successor was seen.
pub(crate) fn t_covered(smdp: &Smdp, cert: &Certificate) -> bool {
    cert.intervals.iter().all(|pi| {
        let Some(choice) = smdp.choices[pi.state as usize]
            .iter()
            .find(|c| c.action.0 == pi.action)
        else {
            return false;
        };
        choice.outcomes.iter().all(|o| {
            pi.succ
                .iter()
                .find(|x| x.0 == o.target.0)
                .is_some_and(|&(_, lo, hi)| lo - TOLERANCE <= o.prob && o.prob <= hi + TOLERANCE)
        })
    })
}

/// One learning + certification run with seeds derived from (`seed`, `run`).
pub(crate) fn certified_run(
    smdp: &Smdp,
    aut: &Dkcba,
    truth: &Analysis,
    cfg: &LearnConfig,
    (seed, run): (u64, u64),
    shrink: f64,
) -> Option<(LearnResult, Certificate)> {
    let (res, mut sim) = super::truth_run(smdp, aut, truth, cfg, (seed, run));
    let cert = pac::certify(&mut sim, &res, cfg, shrink)?;
    Some((res, cert))
}

/// R certified runs in parallel, each compared with `truth` (None without a confidence
/// in `cfg`).
pub fn coverage_runs(
    smdp: &Smdp,
    aut: &Dkcba,
    truth: &Analysis,
    cfg: &LearnConfig,
    runs: u32,
    seed: u64,
    shrink: f64,
) -> Option<Vec<CoverageRun>> {
    cfg.confidence?;
    Some(super::par_runs(&(0..runs).collect::<Vec<u32>>(), |r| {
        let (res, cert) = certified_run(smdp, aut, truth, cfg, (seed, r as u64), shrink)
            .expect("a confidence is set");
        let metrics = compare(smdp, aut, truth, &res);
        let risk_covered = cert.risk.as_ref().map(|rc| {
            let v = evaluate_learned(truth, &product_policy(truth, &res)).risk;
            rc.states.iter().all(|&(s, q, lo, hi)| {
                truth.state_of(StateId(s), AutState(q)).is_some_and(|i| {
                    let x = v[i.index()];
                    let tol = TOLERANCE * x.abs().max(1.0);
                    truth.winning.states.contains(i.index()) && lo - tol <= x && x <= hi + tol
                })
            })
        });
        CoverageRun {
            optimality: Optimality::of(&cert, cfg.epsilon),
            risk_covered,
            exponential_dwell: smdp.choices.iter().flatten().all(|c| {
                c.outcomes
                    .iter()
                    .all(|o| matches!(o.dwell, crate::smdp::Dwell::Exponential { .. }))
            }),
            t_covered: t_covered(smdp, &cert),
            metrics,
            cert,
        }
    }))
}

impl CoverageReport {
    /// Aggregates `runs` of a coverage measurement.
    pub fn new(
        model: &str,
        cfg: &LearnConfig,
        truth: &Analysis,
        runs: &[CoverageRun],
        shrink: f64,
    ) -> CoverageReport {
        let n = runs.len().max(1) as f64;
        let count = |f: &dyn Fn(&CoverageRun) -> bool| runs.iter().filter(|r| f(r)).count() as u32;
        let mean = |f: &dyn Fn(&CoverageRun) -> f64| runs.iter().map(f).sum::<f64>() / n;
        let exact = truth.sat_opt();
        let pm = |r: &CoverageRun| r.cert.pr_max.contains(exact, TOLERANCE);
        // The risk bounds assume exponential dwell times; they count where that holds.
        let exp_dwell = truth_dwell_is_exponential(runs);
        let covered = count(&|r| {
            r.wp_equal()
                && r.t_covered
                && r.sat_covered()
                && pm(r)
                && (!exp_dwell || r.risk_covered != Some(false))
        });
        CoverageReport {
            model: model.to_string(),
            runs: runs.len() as u32,
            confidence: cfg.confidence.unwrap_or(f64::NAN),
            pmin: cfg.pmin,
            epsilon: cfg.epsilon,
            shrink,
            wp_equal_runs: count(&|r| r.wp_equal()),
            t_covered_runs: count(&|r| r.t_covered),
            sat_covered_runs: count(&|r| r.sat_covered()),
            pr_max_covered_runs: count(&pm),
            risk_covered_runs: runs
                .iter()
                .all(|r| r.risk_covered.is_some())
                .then(|| count(&|r| r.risk_covered == Some(true))),
            risk_rel_width_max_mean: runs
                .iter()
                .map(|r| r.cert.risk.as_ref().map(|x| x.rel_width_max))
                .sum::<Option<f64>>()
                .map(|x| x / n),
            covered_runs: covered,
            coverage: f64::from(covered) / n,
            sat_width_mean: mean(&|r| r.cert.sat.width()),
            pr_max_width_mean: mean(&|r| r.cert.pr_max.width()),
            episodes_mean: mean(&|r| f64::from(r.metrics.episodes)),
            learn_steps_mean: mean(&|r| (r.metrics.transitions + r.metrics.tr_transitions) as f64),
            certify_steps_mean: mean(&|r| r.cert.steps as f64),
            stopped_by_epsilon: count(&|r| r.cert.stop == StopReason::Epsilon),
            stopped_by_budget: count(&|r| r.cert.stop == StopReason::Budget),
            gap_bound: Quartiles::of(
                &runs
                    .iter()
                    .map(|r| r.optimality.gap_bound)
                    .collect::<Vec<f64>>(),
            ),
            epsilon_statements: cfg.epsilon.map(|e| epsilon_statements(runs, exact, e)),
            pr_max_exact: exact,
            risk_assumption_holds: exp_dwell,
        }
    }
}

/// The ε-optimality statements of `runs` against the exact optimum `pr_max`.
fn epsilon_statements(runs: &[CoverageRun], pr_max: f64, epsilon: f64) -> EpsilonStatements {
    let count = |f: &dyn Fn(&CoverageRun) -> bool| runs.iter().filter(|r| f(r)).count() as u32;
    let not = |why: NotStated| count(&|r| r.optimality.not_stated == Some(why));
    EpsilonStatements {
        epsilon,
        sat_width_within_runs: count(&|r| r.cert.sat.width() <= epsilon),
        widths_within_runs: count(&|r| r.cert.sat.width().max(r.cert.pr_max.width()) <= epsilon),
        stated_runs: count(&|r| r.optimality.epsilon_optimal),
        stated_true_runs: count(&|r| {
            r.optimality.epsilon_optimal && r.truly_within(pr_max, epsilon)
        }),
        true_runs: count(&|r| r.truly_within(pr_max, epsilon)),
        not_stated_support: not(NotStated::Support),
        not_stated_budget: not(NotStated::Budget),
        not_stated_gap: not(NotStated::Gap),
    }
}
