//! PAC guarantees for a learned result (issue 12): a support certificate for W_p^k and
//! sound confidence bounds on the satisfaction probability of the learned policy and on
//! Pr_max, with an ε stopping rule.
//!
//! The error budget δ = 1 − confidence is split in halves. **Support** (δ/2): a pair with
//! n i.i.d. samples whose successors all have probability ≥ p_min misses one of them
//! with probability ≤ ⌊1/p_min⌋(1 − p_min)^n; every model pair gets δ/(2M) (M = all model
//! pairs, a number fixed before learning, so the union bound holds for whichever pairs
//! W_p^k turns out to rely on). **Values** (δ/2): T gets δ/4, one confidence set per pair
//! the bounds use for its whole successor distribution at δ/(4M), valid at every sample
//! count at once ([`distribution_intervals`]: two successors one sequence and its mirror,
//! more a union over them; each sequence Clopper–Pearson with a union over n,
//! `BoundKind::Union`, the default, or the anytime-valid mixture, `BoundKind::Mixture`);
//! the exponential dwell means (for the risk of the learned policy on W) the other δ/4.
//! With ε, refinement rounds sample only the pairs with a share of the width at the
//! initial state, in proportion to it, and never pass `certify_budget` ([`plan`]).
//! See docs/learning.md, "Guarantees".

use super::LearnResult;
use super::config::LearnConfig;
use super::interval::{
    Bounds, IPair, IntervalMemo, distribution_intervals, pair_values, reach_bounds,
};
use super::settle::{Counts, FreeMdp, free_index, free_mdp, free_states};
use super::space::{ModelPair, Ps, Space};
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
/// simulator), computes the bounds, and refines until hi − lo ≤ ε or `cfg.certify_budget`
/// steps are spent. Every pair of a free state first gets the support threshold (or
/// `min_pair_samples`); each later round samples only the pairs whose intervals add to
/// the width at the initial state, in proportion to their share ([`plan`]), capped at the
/// budget. `shrink` scales every interval about its estimate (1 = the sound bounds; 0.5
/// = deliberately wrong, for testing the coverage check).
pub fn certify(
    sim: &mut impl Simulator,
    res: &LearnResult,
    cfg: &LearnConfig,
    shrink: f64,
) -> Option<Certificate> {
    let delta = delta_of(cfg)?;
    let space = &res.space;
    let m_pairs = space.num_model_pairs().max(1) as f64;
    let lv = Levels {
        support: delta / 2.0 / m_pairs,
        values: delta / 4.0 / m_pairs,
        dwell: delta / 4.0 / m_pairs,
    };
    let mut counts = Counts::of_phase1(space, &res.phase1);
    let memo = IntervalMemo::default();
    let relied = relied_pairs(res);
    let n_support = cfg.pmin.map(|p| support_samples(p, lv.support));
    let mut steps = 0u64;
    if let Some(n) = n_support {
        for mp in space.all_model_pairs() {
            if relied[mp] {
                steps += counts.top_up(sim, space, mp, n);
            }
        }
    }
    let n0 = n_support.unwrap_or(cfg.min_pair_samples).max(1);
    let mut rounds = 0;
    // The last round was scaled down to the budget's remainder.
    let mut capped = false;
    loop {
        rounds += 1;
        let free = discover(sim, res, &mut counts, n0, &mut steps);
        let round = bounds(res, &counts, &free, cfg, lv.values, shrink, &memo);
        let stop = match cfg.epsilon {
            None => Some(StopReason::Single),
            Some(e) if round.sat.width().max(round.pr_max.width()) <= e => {
                Some(StopReason::Epsilon)
            }
            Some(_) if capped || steps >= cfg.certify_budget => Some(StopReason::Budget),
            Some(e) => {
                let wanted = plan(&round.shares(e), &counts, &free, space);
                let spent;
                (spent, capped) = sample_capped(sim, space, &mut counts, &wanted, &mut steps, cfg);
                (spent == 0).then_some(StopReason::Budget)
            }
        };
        if let Some(stop) = stop {
            let ctx = Finish {
                res,
                counts: &counts,
                cfg,
                lv,
                shrink,
                memo: &memo,
                relied: &relied,
                n_support,
            };
            return Some(ctx.certificate(round, stop, rounds, steps));
        }
    }
}

/// The error levels per model pair: support δ/(2M), values δ/(4M), dwell means δ/(4M).
#[derive(Clone, Copy, Debug)]
struct Levels {
    support: f64,
    values: f64,
    dwell: f64,
}

/// The model pairs W_p^k relies on: alive at a usable state.
fn relied_pairs(res: &LearnResult) -> IdVec<ModelPair, bool> {
    let space = &res.space;
    let region = &res.phase1.region;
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
    relied
}

/// The free states — outside W^∞ and Acc⊗, reachable from the initial state through seen
/// successors — with every pair of each sampled to `n0` (repeated until no new state
/// appears; not capped by the budget: without it there are no bounds at all).
fn discover(
    sim: &mut impl Simulator,
    res: &LearnResult,
    counts: &mut Counts,
    n0: u32,
    steps: &mut u64,
) -> Vec<Ps> {
    let space = &res.space;
    loop {
        let free = free_states(space, &res.phase1.region, counts);
        let mut more = false;
        for &ps in &free {
            for mp in space.model_pairs(space.split(ps).0) {
                if counts.samples(mp) < n0 {
                    *steps += counts.top_up(sim, space, mp, n0);
                    more = true;
                }
            }
        }
        if !more {
            return free;
        }
    }
}

/// The sample targets of the next round. A pair with share c (of the width at the
/// initial state, [`Round::shares`]) and n samples would have share a/√n' at n' samples,
/// a = c√n (intervals narrow as 1/√n); n' ∝ a^(2/3) minimises Σ a/√n' at a given total
/// (Lagrange), and the total is twice the current samples of the pairs with a share, so
/// every round adds at least as many samples as those pairs had. Without any share
/// (the width sits where no interval narrows it) every pair of a free state with more
/// than one successor is doubled, as before issue 21.
fn plan(
    shares: &[(ModelPair, f64)],
    counts: &Counts,
    free: &[Ps],
    space: &Space,
) -> Vec<(ModelPair, u32)> {
    let coeff: Vec<(ModelPair, f64)> = shares
        .iter()
        .filter(|x| x.1 > 0.0)
        .map(|&(mp, c)| {
            (
                mp,
                (c * f64::from(counts.samples(mp)).sqrt()).powf(2.0 / 3.0),
            )
        })
        .collect();
    let sum: f64 = coeff.iter().map(|x| x.1).sum();
    if coeff.is_empty() || !sum.is_finite() || sum <= 0.0 {
        let mut all: Vec<ModelPair> = free
            .iter()
            .flat_map(|&ps| space.model_pairs(space.split(ps).0))
            .filter(|&mp| counts.succs(mp).len() > 1)
            .collect();
        all.sort_unstable();
        all.dedup();
        return all
            .into_iter()
            .map(|mp| (mp, counts.samples(mp).saturating_mul(2)))
            .collect();
    }
    let total = 2.0
        * coeff
            .iter()
            .map(|x| f64::from(counts.samples(x.0)))
            .sum::<f64>();
    coeff
        .into_iter()
        .map(|(mp, w)| {
            let t = (total * w / sum).ceil().min(f64::from(u32::MAX / 2)) as u32;
            (mp, t.max(counts.samples(mp)))
        })
        .filter(|&(mp, t)| t > counts.samples(mp))
        .collect()
}

/// Samples each `(mp, target)` towards its target, scaled down in proportion when the
/// additions would pass `cfg.certify_budget` (so the budget is never overshot by a
/// round); returns the steps spent and whether the round was scaled down.
fn sample_capped(
    sim: &mut impl Simulator,
    space: &Space,
    counts: &mut Counts,
    wanted: &[(ModelPair, u32)],
    steps: &mut u64,
    cfg: &LearnConfig,
) -> (u64, bool) {
    let left = cfg.certify_budget.saturating_sub(*steps);
    let add: u64 = wanted
        .iter()
        .map(|&(mp, t)| u64::from(t.saturating_sub(counts.samples(mp))))
        .sum();
    let scale = if add > left {
        left as f64 / add as f64
    } else {
        1.0
    };
    let before = *steps;
    for &(mp, t) in wanted {
        let n = counts.samples(mp);
        let extra = (f64::from(t - n) * scale).floor() as u32;
        let target = n + extra;
        *steps += counts.top_up(sim, space, mp, target);
    }
    (*steps - before, scale < 1.0)
}

/// What the final round hands to the certificate.
struct Finish<'a> {
    res: &'a LearnResult,
    counts: &'a Counts,
    cfg: &'a LearnConfig,
    lv: Levels,
    shrink: f64,
    memo: &'a IntervalMemo,
    relied: &'a IdVec<ModelPair, bool>,
    n_support: Option<u32>,
}

impl Finish<'_> {
    /// The certificate of the last round.
    fn certificate(&self, round: Round, stop: StopReason, rounds: u32, steps: u64) -> Certificate {
        let (res, counts, cfg, lv) = (self.res, self.counts, self.cfg, self.lv);
        let space = &res.space;
        let used: Vec<ModelPair> = space
            .all_model_pairs()
            .filter(|&mp| self.relied[mp] || round.pairs.contains(&mp))
            .collect();
        let min_used = used.iter().map(|&mp| counts.samples(mp)).min().unwrap_or(0);
        let pmin_used = cfg
            .pmin
            .unwrap_or_else(|| implied_pmin(min_used, lv.support));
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
                missing_mass_bound(ones, n, lv.support / (f64::from(n) * f64::from(n + 1)))
            })
            .fold(0.0, f64::max);
        let enough = used
            .iter()
            .all(|&mp| miss_bound(counts.samples(mp), pmin_used) <= lv.support * 1.000_001);
        let intervals = round
            .pairs
            .iter()
            .map(|&mp| pair_intervals(res, counts, mp, cfg, lv.values, self.shrink, self.memo))
            .collect();
        let risk = risk_bounds(res, counts, cfg, lv, self.shrink, self.memo);
        Certificate {
            confidence: 1.0 - delta_of(cfg).unwrap_or(1.0),
            pmin: cfg.pmin,
            pmin_used,
            support_samples: self.n_support.unwrap_or(min_used),
            relied_pairs: self.relied.iter().filter(|&&r| r).count() as u32,
            support_delta_spent,
            support_ok: enough && closed(res, counts),
            missing_mass_max,
            sat: round.sat,
            pr_max: round.pr_max,
            risk,
            stop,
            rounds,
            steps,
            episodes: res.phase1.episodes,
            intervals,
        }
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

/// The (shrunk) intervals of model pair `mp`, lower ends raised to p_min.
fn pair_intervals(
    res: &LearnResult,
    counts: &Counts,
    mp: ModelPair,
    cfg: &LearnConfig,
    d_pair_v: f64,
    shrink: f64,
    memo: &IntervalMemo,
) -> PairIntervals {
    PairIntervals {
        state: res.space.mp_state[mp].0,
        action: res.space.mp_action[mp].0,
        samples: counts.samples(mp),
        succ: succ_intervals(counts, mp, cfg, d_pair_v, shrink, memo)
            .into_iter()
            .map(|(t, lo, hi)| (t.0, lo, hi))
            .collect(),
    }
}

/// The (shrunk) intervals of the successors of model pair `mp` at level `d_pair_v` for
/// the pair's whole distribution ([`distribution_intervals`]), lower ends raised to p_min:
/// (model state, lo, hi) in the order of `counts.succs(mp)`.
fn succ_intervals(
    counts: &Counts,
    mp: ModelPair,
    cfg: &LearnConfig,
    d_pair_v: f64,
    shrink: f64,
    memo: &IntervalMemo,
) -> Vec<(StateId, f64, f64)> {
    let (l, n) = (counts.succs(mp), counts.samples(mp));
    let ks: Vec<u32> = l.iter().map(|x| x.1).collect();
    let floor = cfg.pmin.unwrap_or(0.0);
    distribution_intervals(cfg.bound, &ks, n, d_pair_v, memo)
        .into_iter()
        .zip(l)
        .map(|((lo, hi), &(t, k, _))| {
            let est = f64::from(k) / f64::from(n);
            let (lo, hi) = (est - shrink * (est - lo), est + shrink * (hi - est));
            (t, lo.max(floor).min(hi), hi)
        })
        .collect()
}

/// One round's bounds at the initial state, the model pairs they use, and per model
/// pair its share of each width ([`width_shares`]).
struct Round {
    pairs: Vec<ModelPair>,
    sat: Interval,
    pr_max: Interval,
    share_sat: Vec<(ModelPair, f64)>,
    share_max: Vec<(ModelPair, f64)>,
}

impl Round {
    /// The shares of the widths still above `eps`, summed per model pair.
    fn shares(&self, eps: f64) -> Vec<(ModelPair, f64)> {
        let mut all: Vec<(ModelPair, f64)> = Vec::new();
        if self.sat.width() > eps {
            all.extend_from_slice(&self.share_sat);
        }
        if self.pr_max.width() > eps {
            all.extend_from_slice(&self.share_max);
        }
        all.sort_unstable_by_key(|x| x.0);
        let mut out: Vec<(ModelPair, f64)> = Vec::new();
        for (mp, c) in all {
            match out.last_mut() {
                Some(last) if last.0 == mp => last.1 += c,
                _ => out.push((mp, c)),
            }
        }
        out
    }
}

/// Expected-visit sweeps of [`width_shares`] (the shares only steer sampling, so a
/// truncated sum is harmless).
const VISIT_SWEEPS: u32 = 2_000;

/// Per model pair, its share of the width D = hi − lo at the initial state of `f`. At a
/// free state s take the pair p of largest upper value U (for the policy's MDP its one
/// pair): hi(s) = U(p) and lo(s) ≥ L(p), so D(s) ≤ g(p) + Σ_t p̂(t) D(t) with g(p) =
/// U(p) − L(p) − Σ_t p̂(t) D(t) the width p's own intervals add (p̂ the estimate).
/// Unrolled from the initial state, D(s₀) ≤ Σ_s x(s) g(p_s) with x the expected visits
/// under p̂ along those pairs; a model pair's share is the sum of x(s) g(p_s) over the
/// product states whose pair it is. Only the sampling rule uses the shares.
fn width_shares(
    f: &FreeMdp,
    b: &Bounds,
    counts: &Counts,
    nfree: usize,
    init: usize,
) -> Vec<(ModelPair, f64)> {
    let m = &f.mdp;
    let upper = pair_values(m, &b.hi, true);
    let lower = pair_values(m, &b.lo, false);
    let d = |t: u32| b.hi[t as usize] - b.lo[t as usize];
    let phat = |p: usize| {
        let mp = f.pair_mp[p];
        let n = f64::from(counts.samples(mp).max(1));
        counts.succs(mp).iter().map(move |x| f64::from(x.1) / n)
    };
    let choice: Vec<Option<usize>> = (0..nfree)
        .map(|s| {
            m.pairs(s)
                .max_by(|&a, &c| upper[IPair::new(a)].total_cmp(&upper[IPair::new(c)]))
        })
        .collect();
    let mut visits = vec![0.0; nfree];
    let mut cur = vec![0.0; nfree];
    cur[init] = 1.0;
    for _ in 0..VISIT_SWEEPS {
        if cur.iter().sum::<f64>() < 1e-9 {
            break;
        }
        let mut next = vec![0.0; nfree];
        for s in 0..nfree {
            visits[s] += cur[s];
            let Some(p) = choice[s].filter(|_| cur[s] > 0.0) else {
                continue;
            };
            for (e, q) in m.succ_of(p).iter().zip(phat(p)) {
                if (e.target as usize) < nfree {
                    next[e.target as usize] += cur[s] * q;
                }
            }
        }
        cur = next;
    }
    let mut out: Vec<(ModelPair, f64)> = (0..nfree)
        .filter_map(|s| {
            let p = choice[s]?;
            let ip = IPair::new(p);
            let spread: f64 = m
                .succ_of(p)
                .iter()
                .zip(phat(p))
                .map(|(e, q)| q * d(e.target))
                .sum();
            let g = (upper[ip] - lower[ip] - spread).max(0.0);
            (visits[s] * g > 0.0).then(|| (f.pair_mp[p], visits[s] * g))
        })
        .collect();
    out.sort_unstable_by_key(|x| x.0);
    out
}

/// The bounds on Pr(φ) of the learned policy and on Pr_max at the initial state, the
/// model pairs they use and their shares of the widths.
fn bounds(
    res: &LearnResult,
    counts: &Counts,
    free: &[Ps],
    cfg: &LearnConfig,
    d_pair_v: f64,
    shrink: f64,
    memo: &IntervalMemo,
) -> Round {
    let space = &res.space;
    let region = &res.phase1.region;
    if free.is_empty() {
        // The initial state is in W^∞ (or Acc⊗): the policy stays in W^∞ forever.
        let v = if space.rejecting(space.initial) {
            0.0
        } else {
            1.0
        };
        let iv = Interval { lo: v, hi: v };
        return Round {
            pairs: Vec::new(),
            sat: iv,
            pr_max: iv,
            share_sat: Vec::new(),
            share_max: Vec::new(),
        };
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
            |mp| succ_intervals(counts, mp, cfg, d_pair_v, shrink, memo),
            |_| true,
        )
    };
    let init = free_index(space, region, free, space.initial) as usize;
    let at0 = |b: &Bounds| Interval {
        lo: b.lo[init],
        hi: b.hi[init],
    };
    let (fs, fm) = (build(true), build(false));
    let (bs, bm) = (
        reach_bounds(&fs.mdp, 1e-12, 100_000),
        reach_bounds(&fm.mdp, 1e-12, 100_000),
    );
    let nfree = free.len();
    Round {
        pairs,
        sat: at0(&bs),
        pr_max: at0(&bm),
        share_sat: width_shares(&fs, &bs, counts, nfree, init),
        share_max: width_shares(&fm, &bm, counts, nfree, init),
    }
}

/// The risk bounds on W^∞ under π̃: T from the Clopper–Pearson intervals, the dwell
/// mean of each seen (s, a, s') from the exact exponential-mean interval at level
/// δ/(4M·m)/(k(k+1)) (k its samples), the risk f(Exp(μ)) monotone in μ. None unless the
/// learner assumes exponential dwell times.
fn risk_bounds(
    res: &LearnResult,
    counts: &Counts,
    cfg: &LearnConfig,
    lv: Levels,
    shrink: f64,
    memo: &IntervalMemo,
) -> Option<RiskCert> {
    let (d_pair_v, d_pair_d) = (lv.values, lv.dwell);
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
            let iv = succ_intervals(counts, mp, cfg, d_pair_v, shrink, memo);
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
