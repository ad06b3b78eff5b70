//! PAC guarantees for a learned result (issue 12): a support certificate for W_p^k and
//! sound confidence bounds on the satisfaction probability of the learned policy and on
//! Pr_max, with an ε stopping rule.
//!
//! The error budget δ = 1 − confidence is split in halves. **Support** (δ/2): a pair with
//! n i.i.d. samples whose successors all have probability ≥ p_min misses one of them
//! with probability ≤ ⌊1/p_min⌋(1 − p_min)^n; every model pair gets δ/(2M) (M = all model
//! pairs, a number fixed before learning, so the union bound holds for whichever pairs
//! W_p^k turns out to rely on). **Values** (δ/2): intervals per seen successor of every
//! pair the bounds use at level δ/(4M·m) (m successors), valid at whatever sample count
//! adaptive sampling stops with: Clopper–Pearson at δ/(4M·m)/(n(n+1)) (the factor
//! 1/(n(n+1)) sums to 1 over n; `BoundKind::Union`, the default) or the anytime-valid
//! mixture confidence sequence (`BoundKind::Mixture`). T gets δ/4 of it, the exponential dwell
//! means (for the risk of the learned policy on W) the other δ/4. See docs/learning.md, "Guarantees".

use super::LearnResult;
use super::config::LearnConfig;
use super::interval::{Bounds, reach_bounds};
use super::settle::{Counts, free_index, free_mdp, free_states};
use super::space::{ModelPair, Ps};
use crate::ids::IdVec;
use crate::smdp::StateId;
use crate::smdp::sim::Simulator;
use serde::Serialize;

/// Probability that a pair with `n` samples has an unseen successor, if every successor
/// has probability ≥ `pmin`: ⌊1/p_min⌋(1 − p_min)^n (a union over at most ⌊1/p_min⌋
/// successors, each missed with probability (1 − p)^n ≤ (1 − p_min)^n).
pub fn miss_bound(n: u32, pmin: f64) -> f64 {
    ((1.0 / pmin).floor() * (1.0 - pmin).powf(f64::from(n))).min(1.0)
}

/// The fewest samples with [`miss_bound`] ≤ `delta_pair`.
pub fn support_samples(pmin: f64, delta_pair: f64) -> u32 {
    let m = (1.0 / pmin).floor();
    if m <= 1.0 || pmin >= 1.0 {
        return 1; // a single successor: one sample shows it
    }
    let n = ((delta_pair / m).ln() / (1.0 - pmin).ln()).ceil().max(1.0);
    let mut n = n.min(f64::from(u32::MAX)) as u32;
    while n > 1 && miss_bound(n - 1, pmin) <= delta_pair {
        n -= 1;
    }
    while miss_bound(n, pmin) > delta_pair {
        n += 1;
    }
    n
}

/// The smallest p such that, after `n` samples, a successor of probability ≥ p is
/// missed with probability ≤ `delta_pair` (the p_min that `n` samples certify): the root
/// of (1/p)(1 − p)^n = δ, an upper bound on ⌊1/p⌋(1 − p)^n that decreases in p.
pub fn implied_pmin(n: u32, delta_pair: f64) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let g = |p: f64| (1.0 / p) * (1.0 - p).powf(f64::from(n));
    let (mut a, mut b) = (1e-300f64, 1.0f64);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if g(m) > delta_pair {
            a = m;
        } else {
            b = m;
        }
    }
    b
}

/// A Good–Turing upper bound on the missing mass (the total probability of the
/// successors not seen) after `n` samples of which `singletons` successors were seen
/// exactly once, holding with probability ≥ 1 − `delta`: M ≤ G + √(2 ln(2/δ)/n) +
/// √(ln(2/δ)/n), G = singletons/n. E[M] ≤ E[G]; M exceeds E[M] + t with probability
/// ≤ e^(−nt²) (McAllester & Ortiz, JMLR 2003) and G falls below E[G] − t with
/// probability ≤ e^(−nt²/2) (McDiarmid: one sample moves G by ≤ 2/n).
pub fn missing_mass_bound(singletons: u32, n: u32, delta: f64) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let nf = f64::from(n);
    let l = (2.0 / delta).ln();
    (f64::from(singletons) / nf + (2.0 * l / nf).sqrt() + (l / nf).sqrt()).min(1.0)
}

/// δ = 1 − confidence, or None when no confidence is asked for.
pub fn delta_of(cfg: &LearnConfig) -> Option<f64> {
    cfg.confidence
        .map(|c| (1.0 - c).clamp(f64::MIN_POSITIVE, 1.0))
}

/// The stopping rule of phase 1 (the hook the learners call): the samples every pair
/// W_p^k relies on needs before the phase may end. With a confidence and p_min it is
/// the support threshold for δ/(2M); otherwise `cfg.min_pair_samples` (unchanged default).
pub fn phase1_samples(cfg: &LearnConfig, num_model_pairs: usize) -> u32 {
    match (delta_of(cfg), cfg.pmin) {
        (Some(d), Some(p)) => support_samples(p, d / 2.0 / num_model_pairs.max(1) as f64),
        _ => cfg.min_pair_samples,
    }
}

/// Why the certification stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StopReason {
    /// hi − lo ≤ ε.
    Epsilon,
    /// The sampling budget was spent first.
    Budget,
    /// No ε was given: one round at the support threshold.
    Single,
}

impl StopReason {
    /// Why the sampling stopped, in words.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Epsilon => "stopped when the bounds came within epsilon",
            StopReason::Budget => "stopped when the sampling budget ran out",
            StopReason::Single => "stopped after one round (no epsilon given)",
        }
    }
}

/// The Clopper–Pearson intervals of one model pair, as used by the bounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairIntervals {
    /// The model state s.
    pub state: u32,
    /// The action a (index into the model's action names).
    pub action: u32,
    /// Samples n.
    pub samples: u32,
    /// Per seen successor: (model state, lower, upper).
    pub succ: Vec<(u32, f64, f64)>,
}

/// A sound interval [lo, hi].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Interval {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Interval {
    /// hi − lo.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
    /// Whether `x` lies in [lo − tol, hi + tol].
    pub fn contains(&self, x: f64, tol: f64) -> bool {
        self.lo - tol <= x && x <= self.hi + tol
    }
}

/// What a learned result is guaranteed to satisfy, with probability ≥ `confidence`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Certificate {
    /// 1 − δ.
    pub confidence: f64,
    /// The p_min given by the user (None: not given).
    pub pmin: Option<f64>,
    /// The p_min the bounds use: the given one, or without one the p_min the samples
    /// certify ([`implied_pmin`]); then the statements assume no smaller probability.
    pub pmin_used: f64,
    /// Samples per pair the support statement needs (with p_min) or had (min over pairs).
    pub support_samples: u32,
    /// Model pairs W_p^k relies on (alive at a usable state).
    pub relied_pairs: u32,
    /// δ spent on the support: Σ over the pairs used of ⌊1/p⌋(1 − p)^n (≤ δ/2).
    pub support_delta_spent: f64,
    /// Every pair used has enough samples and W_p^k is closed under the seen successors
    /// (then W_p^k = W_p with the stated probability).
    pub support_ok: bool,
    /// The largest Good–Turing missing-mass bound over the pairs used (at δ/(2M) each).
    pub missing_mass_max: f64,
    /// Pr(φ) of the learned policy at the initial state.
    pub sat: Interval,
    /// Pr_max(φ) at the initial state.
    pub pr_max: Interval,
    /// The risk of the learned policy on W^∞ (exponential dwell family only).
    pub risk: Option<RiskCert>,
    /// Why sampling stopped.
    pub stop: StopReason,
    /// Rounds of sampling (the sample target doubles each round).
    pub rounds: u32,
    /// Simulated steps of the certification (on top of learning).
    pub steps: u64,
    /// Phase-1 episodes of the learner.
    pub episodes: u32,
    /// The intervals on T behind the bounds.
    #[serde(skip)]
    pub intervals: Vec<PairIntervals>,
}

impl Certificate {
    /// The one-line statement of issue 12.
    pub fn statement(&self) -> String {
        let cond = if self.pmin.is_some() {
            String::new()
        } else {
            format!(
                " (assuming no transition probability below {:.3e})",
                self.pmin_used
            )
        };
        let wp = if self.support_ok {
            format!("W_p^k = W_p with probability ≥ {}", self.confidence)
        } else {
            "W_p^k = W_p is not certified (too few samples or an unseen successor found)"
                .to_string()
        };
        format!(
            "{wp}; Pr(φ) of the learned policy ∈ [{:.6}, {:.6}]{cond}",
            self.sat.lo, self.sat.hi
        )
    }
}

/// Bounds on the discounted risk V^π̃(s) of the learned policy on the states of W^∞.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RiskCert {
    /// Per usable state of W^∞: (model state, automaton state, lower, upper).
    #[serde(skip)]
    pub states: Vec<(u32, u32, f64, f64)>,
    /// Mean over those states of the lower bounds.
    pub lo_mean: f64,
    /// Mean of the upper bounds.
    pub hi_mean: f64,
    /// Largest relative width (hi − lo)/hi over the states.
    pub rel_width_max: f64,
}

/// Certifies `res` with [`delta_of`]`(cfg)` (None without a confidence): tops up the
/// samples of the pairs the bounds use by resetting `sim` to their state (a generative
/// simulator), computes the bounds, and doubles the sample target until hi − lo ≤ ε
/// or `cfg.certify_budget` steps are spent. `shrink` scales every interval about its
/// estimate (1 = the sound bounds; 0.5 = deliberately wrong, for testing the coverage
/// check).
pub fn certify(
    sim: &mut impl Simulator,
    res: &LearnResult,
    cfg: &LearnConfig,
    shrink: f64,
) -> Option<Certificate> {
    let delta = delta_of(cfg)?;
    let space = &res.space;
    let region = &res.phase1.region;
    let m_pairs = space.num_model_pairs().max(1) as f64;
    let d_pair_s = delta / 2.0 / m_pairs;
    let d_pair_v = delta / 4.0 / m_pairs;
    let d_pair_d = delta / 4.0 / m_pairs;
    let mut counts = Counts::of_phase1(space, &res.phase1);
    // The pairs W_p^k relies on: model pairs alive at a usable state.
    let mut relied: IdVec<ModelPair, bool> = IdVec::filled(false, space.num_model_pairs());
    for ps in space.allowed.iter() {
        if !region.alive_state(ps) {
            continue;
        }
        let (s, q) = space.split(ps);
        for mp in space.model_pairs(s) {
            if region.alive_pair(space.pp(mp, q)) {
                relied[mp] = true;
            }
        }
    }
    let n_support = cfg.pmin.map(|p| support_samples(p, d_pair_s));
    let mut steps = 0u64;
    if let Some(n) = n_support {
        for mp in space.all_model_pairs() {
            if relied[mp] {
                steps += counts.top_up(sim, space, mp, n);
            }
        }
    }
    let mut target = n_support.unwrap_or(cfg.min_pair_samples).max(1);
    let mut rounds = 0;
    loop {
        rounds += 1;
        // The free states: outside W^∞, reachable from the initial state through seen
        // successors; all their pairs are sampled to `target` (until no new state).
        let free = loop {
            let free = free_states(space, region, &counts);
            let mut more = false;
            for &ps in &free {
                let (s, _) = space.split(ps);
                for mp in space.model_pairs(s) {
                    if counts.samples(mp) < target {
                        steps += counts.top_up(sim, space, mp, target);
                        more = true;
                    }
                }
            }
            if !more {
                break free;
            }
        };
        let (cert_pairs, sat, pr_max) = bounds(res, &counts, &free, cfg, d_pair_v, shrink);
        let width = sat.width().max(pr_max.width());
        let stop = match cfg.epsilon {
            None => Some(StopReason::Single),
            Some(e) if width <= e => Some(StopReason::Epsilon),
            Some(_) if steps >= cfg.certify_budget => Some(StopReason::Budget),
            Some(_) => None,
        };
        if let Some(stop) = stop {
            let used: Vec<ModelPair> = space
                .all_model_pairs()
                .filter(|&mp| relied[mp] || cert_pairs.contains(&mp))
                .collect();
            let min_used = used.iter().map(|&mp| counts.samples(mp)).min().unwrap_or(0);
            let pmin_used = cfg.pmin.unwrap_or_else(|| implied_pmin(min_used, d_pair_s));
            let support_delta_spent = used
                .iter()
                .map(|&mp| miss_bound(counts.samples(mp), pmin_used))
                .sum::<f64>();
            let missing_mass_max = used
                .iter()
                .map(|&mp| {
                    let l = counts.succs(mp);
                    let ones = l.iter().filter(|x| x.1 == 1).count() as u32;
                    let n = counts.samples(mp);
                    missing_mass_bound(ones, n, d_pair_s / (f64::from(n) * f64::from(n + 1)))
                })
                .fold(0.0, f64::max);
            let enough = used
                .iter()
                .all(|&mp| miss_bound(counts.samples(mp), pmin_used) <= d_pair_s * 1.000_001);
            let intervals = cert_pairs
                .iter()
                .map(|&mp| pair_intervals(res, &counts, mp, cfg, d_pair_v, shrink))
                .collect();
            let risk = risk_bounds(res, &counts, cfg, d_pair_v, d_pair_d, shrink);
            return Some(Certificate {
                confidence: 1.0 - delta,
                pmin: cfg.pmin,
                pmin_used,
                support_samples: n_support.unwrap_or(min_used),
                relied_pairs: relied.iter().filter(|&&r| r).count() as u32,
                support_delta_spent,
                support_ok: enough && closed(res, &counts),
                missing_mass_max,
                sat,
                pr_max,
                risk,
                stop,
                rounds,
                steps,
                episodes: res.phase1.episodes,
                intervals,
            });
        }
        target = target.saturating_mul(2);
    }
}

/// Whether every alive pair's seen successors (in `counts`) stay in W^∞.
fn closed(res: &LearnResult, counts: &Counts) -> bool {
    let space = &res.space;
    let region = &res.phase1.region;
    space.allowed.iter().all(|ps| {
        let (s, q) = space.split(ps);
        !region.alive_state(ps)
            || space.model_pairs(s).all(|mp| {
                !region.alive_pair(space.pp(mp, q))
                    || counts
                        .succs(mp)
                        .iter()
                        .all(|&(t, _, _)| region.alive_state(space.succ(q, t)))
            })
    })
}

/// The (shrunk) Clopper–Pearson intervals of model pair `mp`, lower ends raised to p_min.
fn pair_intervals(
    res: &LearnResult,
    counts: &Counts,
    mp: ModelPair,
    cfg: &LearnConfig,
    d_pair_v: f64,
    shrink: f64,
) -> PairIntervals {
    PairIntervals {
        state: res.space.mp_state[mp].0,
        action: res.space.mp_action[mp].0,
        samples: counts.samples(mp),
        succ: succ_intervals(counts, mp, cfg, d_pair_v, shrink)
            .into_iter()
            .map(|(t, lo, hi)| (t.0, lo, hi))
            .collect(),
    }
}

/// The (shrunk) intervals of the successors of model pair `mp`, lower ends raised to p_min.
fn succ_intervals(
    counts: &Counts,
    mp: ModelPair,
    cfg: &LearnConfig,
    d_pair_v: f64,
    shrink: f64,
) -> Vec<(StateId, f64, f64)> {
    counts.intervals(mp, cfg.bound, d_pair_v, cfg.pmin.unwrap_or(0.0), shrink)
}

/// The bounds on Pr(φ) of the learned policy and on Pr_max at the initial state, and
/// the model pairs they use.
fn bounds(
    res: &LearnResult,
    counts: &Counts,
    free: &[Ps],
    cfg: &LearnConfig,
    d_pair_v: f64,
    shrink: f64,
) -> (Vec<ModelPair>, Interval, Interval) {
    let space = &res.space;
    let region = &res.phase1.region;
    let whole = Interval { lo: 1.0, hi: 1.0 };
    if free.is_empty() {
        // The initial state is in W^∞ (or Acc⊗): the policy stays in W^∞ forever.
        let v = if space.rejecting(space.initial) {
            0.0
        } else {
            1.0
        };
        let iv = Interval { lo: v, hi: v };
        return (Vec::new(), if v == 1.0 { whole } else { iv }, iv);
    }
    let mut pairs: Vec<ModelPair> = free
        .iter()
        .flat_map(|&ps| space.model_pairs(space.split(ps).0))
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    let build = |policy_only: bool| {
        free_mdp(
            space,
            region,
            free,
            |ps, mp| !policy_only || Some(space.mp_action[mp]) == res.policy[ps],
            |mp| succ_intervals(counts, mp, cfg, d_pair_v, shrink),
            |_| true,
        )
        .mdp
    };
    let at0 = |b: &Bounds| {
        let i = free_index(space, region, free, space.initial) as usize;
        Interval {
            lo: b.lo[i],
            hi: b.hi[i],
        }
    };
    let sat = at0(&reach_bounds(&build(true), 1e-12, 100_000));
    let pr_max = at0(&reach_bounds(&build(false), 1e-12, 100_000));
    (pairs, sat, pr_max)
}

/// The risk bounds on W^∞ under π̃: T from the Clopper–Pearson intervals, the dwell
/// mean of each seen (s, a, s') from the exact exponential-mean interval at level
/// δ/(4M·m)/(k(k+1)) (k its samples), the risk f(Exp(μ)) monotone in μ. None unless the
/// learner assumes exponential dwell times.
fn risk_bounds(
    res: &LearnResult,
    counts: &Counts,
    cfg: &LearnConfig,
    d_pair_v: f64,
    d_pair_d: f64,
    shrink: f64,
) -> Option<RiskCert> {
    use super::bayes::DwellFamily;
    use super::interval::{CostEdge, discounted_bounds, exponential_mean_interval};
    use crate::smdp::Dwell;
    if cfg.d_prior.family != DwellFamily::Exponential {
        return None;
    }
    let space = &res.space;
    let region = &res.phase1.region;
    let w: Vec<Ps> = space
        .allowed
        .iter()
        .filter(|&p| region.alive_state(p))
        .collect();
    if w.is_empty() {
        return None;
    }
    let outside = w.len() as u32; // value 0, as in phase 2
    let index = |ps: Ps| w.binary_search(&ps).map_or(outside, |i| i as u32);
    let risk_of = |mean: f64| cfg.risk.apply(&Dwell::Exponential { mean });
    // Per model pair (computed once, shared by its automaton states): the successors
    // with their probability and risk bounds.
    let mut per_pair: std::collections::HashMap<ModelPair, Vec<CostEdge>> =
        std::collections::HashMap::new();
    let mut succ: Vec<Vec<CostEdge>> = Vec::with_capacity(w.len() + 1);
    for &ps in &w {
        let (s, q) = space.split(ps);
        let mp =
            res.policy[ps].and_then(|a| space.model_pairs(s).find(|&mp| space.mp_action[mp] == a));
        let Some(mp) = mp else {
            succ.push(Vec::new());
            continue;
        };
        let bounds = per_pair.entry(mp).or_insert_with(|| {
            let iv = succ_intervals(counts, mp, cfg, d_pair_v, shrink);
            let l = counts.succs(mp);
            let m = l.len().max(1) as f64;
            iv.iter()
                .zip(l)
                .map(|(&(t, lo, hi), &(_, k, sum))| {
                    let kf = f64::from(k);
                    let level = d_pair_d / m / (kf * (kf + 1.0));
                    let (mlo, mhi) = exponential_mean_interval(u64::from(k), sum, level);
                    let est = sum / kf;
                    let (mlo, mhi) = (est - shrink * (est - mlo), est + shrink * (mhi - est));
                    // `target` holds the model state here; the product state below.
                    CostEdge {
                        target: t.0,
                        lo,
                        hi,
                        cost_lo: risk_of(mlo),
                        cost_hi: risk_of(mhi),
                    }
                })
                .collect()
        });
        succ.push(
            bounds
                .iter()
                .map(|e| CostEdge {
                    target: index(space.succ(q, StateId(e.target))),
                    ..*e
                })
                .collect(),
        );
    }
    succ.push(Vec::new());
    let (lo, hi) = discounted_bounds(&succ, cfg.gamma_r, 1e-12);
    let n = w.len() as f64;
    let states: Vec<(u32, u32, f64, f64)> = w
        .iter()
        .enumerate()
        .map(|(i, &ps)| {
            let (s, q) = space.split(ps);
            (s.0, q, lo[i], hi[i])
        })
        .collect();
    Some(RiskCert {
        lo_mean: lo[..w.len()].iter().sum::<f64>() / n,
        hi_mean: hi[..w.len()].iter().sum::<f64>() / n,
        rel_width_max: states
            .iter()
            .map(|x| if x.3 > 0.0 { (x.3 - x.2) / x.3 } else { 0.0 })
            .fold(0.0, f64::max),
        states,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn support_samples_is_the_least_n_meeting_the_bound() {
        for &(p, d) in &[(0.5, 1e-4), (0.1, 1e-3), (1.0 / 64.0, 1e-6), (0.3, 0.05)] {
            let n = support_samples(p, d);
            assert!(miss_bound(n, p) <= d);
            assert!(n == 1 || miss_bound(n - 1, p) > d);
        }
        assert_eq!(support_samples(1.0, 1e-9), 1);
        // p_min = 0.5: ⌊2⌋·0.5^n ≤ 1e-4 ⇔ 2^(n−1) ≥ 10^4 ⇔ n ≥ 15.
        assert_eq!(support_samples(0.5, 1e-4), 15);
    }

    #[test]
    fn miss_bound_dominates_the_exact_miss_probability() {
        // Exact P(some successor unseen) for distributions with all p ≥ p_min, by
        // inclusion–exclusion, against the bound.
        let cases: [&[f64]; 4] = [&[0.5, 0.5], &[0.25, 0.25, 0.5], &[0.2; 5], &[0.3, 0.3, 0.4]];
        for ps in cases {
            let pmin = ps.iter().cloned().fold(1.0, f64::min);
            for n in [1u32, 3, 10, 30] {
                let k = ps.len();
                let mut exact = 0.0;
                for mask in 1u32..(1 << k) {
                    let miss: f64 = (0..k).filter(|i| mask & (1 << i) != 0).map(|i| ps[i]).sum();
                    let sign = if mask.count_ones() % 2 == 1 {
                        1.0
                    } else {
                        -1.0
                    };
                    exact += sign * (1.0 - miss).max(0.0).powf(f64::from(n));
                }
                assert!(exact <= miss_bound(n, pmin) + 1e-15, "{ps:?} n {n}");
            }
        }
    }

    #[test]
    fn implied_pmin_inverts_the_bound() {
        for n in [10u32, 100, 1000] {
            let d = 1e-5;
            let p = implied_pmin(n, d);
            assert!(miss_bound(n, p) <= d * (1.0 + 1e-9));
            assert!((1.0 / (p * 0.999)) * (1.0 - p * 0.999).powf(f64::from(n)) > d);
        }
    }
}
