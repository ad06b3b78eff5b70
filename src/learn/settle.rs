//! π_tr settled by evidence (issue 21), as far as the value at stake asks (issue 20):
//! the shared learner samples the transient part (the product states outside W^∞ that
//! the learned model reaches from the initial one) until every open choice there is
//! settled by its own confidence bounds or worth less than a tolerance, or a budget
//! derived from the model runs out.
//!
//! Each round builds the interval MDP of the transient part from the counts
//! (Clopper–Pearson intervals per seen successor, W^∞ value 1, Acc⊗ value 0), computes
//! sound bounds on the max-reach values with end components collapsed
//! ([`interval::reach_bounds`]) and from them bounds [qlo, qhi] on every action value.
//! An action is *possibly optimal* at s if qhi ≥ max_b qlo(b); s is *settled* when only
//! one is. A state's *stake* is ρ(s) · (hi(s) − min over its open actions of qlo): ρ an
//! upper bound on the probability of reaching s from the initial state under
//! possibly-optimal play and any law within the intervals ([`reach_bound`]), the second
//! factor what an open choice at s can lose there. An unsettled state is *pressing* when
//! its stake exceeds the tolerance τ (`--epsilon`; without it τ = 0). A round
//! doubles the sample count of the possibly-optimal pairs at the pressing states and at
//! every state those reach through possibly-optimal actions (their values decide the
//! open choices), largest stake first when τ is given.
//! It stops when no state is pressing, when the next round would pass the per-pair cap
//! n_cap = ⌈ln(2M/δ) (K+1)² / (2 p̂_min²)⌉ (M model pairs, p̂_min the least estimated
//! successor probability, K of det(B, K)) — the Hoeffding count that estimates every
//! transition probability to within p̂_min/(K+1) with probability 1 − δ, K+1 steps being
//! the horizon over which such errors add up before a counter resets or the run fails —
//! or when the steps reach the budget: with τ, n_cap · (possibly-optimal actions at the
//! sampled states whose own stake exceeds τ), what bringing every choice worth τ to
//! the cap costs, or `certify_budget` if lower; without τ, `certify_budget`.
//! The states left unsettled are reported with the value bound (hi − lo) and the stake
//! they leave.

use super::Phase1;
use super::config::LearnConfig;
use super::interval::{self, BoundKind, IEdge, IntervalMdp};
use super::region::Region;
use super::space::{ModelPair, Ps, Space};
use crate::ids::{IdSet, IdVec};
use crate::smdp::StateId;
use crate::smdp::sim::Simulator;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// The error level of the learner's own bounds when no `--confidence` is given: a
/// conventional 1 %, not a tuned value (it only decides when sampling stops).
pub const DEFAULT_SETTLE_DELTA: f64 = 0.01;

/// Bounds closer than this are one value (floating-point noise of the iteration).
const SAME_VALUE: f64 = 1e-9;

/// Per model pair, the successors seen, their counts and dwell sums (sorted by target).
#[derive(Clone, Debug)]
pub struct Counts {
    /// (successor, count, Σ dwell time).
    pub succ: IdVec<ModelPair, Vec<(StateId, u32, f64)>>,
    /// Samples per model pair.
    pub total: IdVec<ModelPair, u32>,
    /// The intervals already computed ([`Counts::intervals`] asks for the same ones in
    /// every round).
    memo: interval::IntervalMemo,
}

impl Counts {
    /// The counts of phase 1 (empty for the paper's learner, whose data is per product pair).
    pub fn of_phase1(space: &Space, phase1: &Phase1) -> Counts {
        let nm = space.num_model_pairs();
        let mut c = Counts {
            succ: IdVec::filled(Vec::new(), nm),
            total: IdVec::filled(0, nm),
            memo: Default::default(),
        };
        if phase1.per_model_pair {
            for mp in space.all_model_pairs() {
                for sc in phase1.obs.succs(mp.into()) {
                    c.succ[mp].push((sc.target, sc.count, sc.dwell.sum));
                }
                c.total[mp] = phase1.obs.total(mp.into());
            }
        }
        c
    }
    /// The seen successors of `mp`: (model state, count, Σ dwell time).
    pub fn succs(&self, mp: ModelPair) -> &[(StateId, u32, f64)] {
        &self.succ[mp]
    }
    /// The samples of `mp`.
    pub fn samples(&self, mp: ModelPair) -> u32 {
        self.total[mp]
    }
    /// Records one observation (mp, s', τ).
    pub fn add(&mut self, mp: ModelPair, t: StateId, tau: f64) {
        let l = &mut self.succ[mp];
        match l.binary_search_by_key(&t, |x| x.0) {
            Ok(i) => {
                l[i].1 += 1;
                l[i].2 += tau;
            }
            Err(i) => l.insert(i, (t, 1, tau)),
        }
        self.total[mp] += 1;
    }
    /// Samples model pair `mp` from its state until it has `target` observations (a
    /// generative simulator: reset, one step); returns the steps spent.
    pub fn top_up(
        &mut self,
        sim: &mut impl Simulator,
        space: &Space,
        mp: ModelPair,
        target: u32,
    ) -> u64 {
        let (s, a) = (space.mp_state[mp], space.mp_action[mp]);
        let mut steps = 0;
        while self.samples(mp) < target {
            sim.reset(s);
            let (s2, tau) = sim.step(a);
            self.add(mp, s2, tau);
            steps += 1;
        }
        steps
    }
    /// Intervals of `mp`'s seen successors at level `d_pair`/m (m successors) valid at
    /// whatever count adaptive sampling stops with (`kind`: Clopper–Pearson with a union
    /// over n, or the mixture confidence sequence), scaled by `shrink` about the estimate
    /// and with lower ends raised to `floor`: (model state, lo, hi).
    pub fn intervals(
        &self,
        mp: ModelPair,
        kind: BoundKind,
        d_pair: f64,
        floor: f64,
        shrink: f64,
    ) -> Vec<(StateId, f64, f64)> {
        let (l, n) = (self.succs(mp), self.samples(mp));
        let level = d_pair / l.len().max(1) as f64;
        l.iter()
            .map(|&(t, k, _)| {
                let (lo, hi) = self.memo.interval(kind, k, n, level);
                let est = f64::from(k) / f64::from(n);
                let (lo, hi) = (est - shrink * (est - lo), est + shrink * (hi - est));
                (t, lo.max(floor).min(hi), hi)
            })
            .collect()
    }
}

/// Product states outside W^∞ and Acc⊗ reachable from the initial one through the
/// successors in `counts` (any action), sorted.
pub fn free_states(space: &Space, region: &Region, counts: &Counts) -> Vec<Ps> {
    let mut seen = IdSet::with_capacity(space.num_states());
    let mut stack = vec![space.initial];
    seen.insert(space.initial);
    let mut out = Vec::new();
    while let Some(ps) = stack.pop() {
        if space.rejecting(ps) || region.alive_state(ps) {
            continue;
        }
        out.push(ps);
        let (s, q) = space.split(ps);
        for mp in space.model_pairs(s) {
            for &(t, _, _) in counts.succs(mp) {
                let next = space.succ(q, t);
                if !seen.put(next) {
                    stack.push(next);
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// The interval MDP of the transient part: the states of `free` in order, then one
/// state of value 1 (W^∞) and one of value 0 (Acc⊗ and states outside `free`).
pub struct FreeMdp {
    /// The interval MDP.
    pub mdp: IntervalMdp,
    /// Per interval-MDP pair, its model pair.
    pub pair_mp: Vec<ModelPair>,
}

/// The index of product state `ps` in a [`FreeMdp`] over `free`.
pub fn free_index(space: &Space, region: &Region, free: &[Ps], ps: Ps) -> u32 {
    if region.alive_state(ps) {
        free.len() as u32
    } else if space.rejecting(ps) {
        free.len() as u32 + 1
    } else {
        free.binary_search(&ps)
            .map_or(free.len() as u32 + 1, |i| i as u32)
    }
}

/// Builds the [`FreeMdp`] over `free` with the model pairs that `keep(ps, mp)` admits,
/// each with the intervals `iv(mp)` (model state, lo, hi) and trusted if `trusted(mp)`.
pub fn free_mdp(
    space: &Space,
    region: &Region,
    free: &[Ps],
    keep: impl Fn(Ps, ModelPair) -> bool,
    iv: impl Fn(ModelPair) -> Vec<(StateId, f64, f64)>,
    trusted: impl Fn(ModelPair) -> bool,
) -> FreeMdp {
    let mut mdp = IntervalMdp::default();
    let mut pair_mp = Vec::new();
    let mut cache: std::collections::HashMap<ModelPair, Vec<(StateId, f64, f64)>> =
        Default::default();
    for &ps in free {
        let (s, q) = space.split(ps);
        let mps: Vec<ModelPair> = space.model_pairs(s).filter(|&mp| keep(ps, mp)).collect();
        let pairs: Vec<Vec<IEdge>> = mps
            .iter()
            .map(|&mp| {
                cache
                    .entry(mp)
                    .or_insert_with(|| iv(mp))
                    .iter()
                    .map(|&(t, lo, hi)| IEdge {
                        target: free_index(space, region, free, space.succ(q, t)),
                        lo,
                        hi,
                    })
                    .collect()
            })
            .collect();
        let trust: Vec<bool> = mps.iter().map(|&mp| trusted(mp)).collect();
        mdp.push_state_trusted(None, &pairs, &trust);
        pair_mp.extend(mps);
    }
    mdp.push_state(Some(1.0), &[]);
    mdp.push_state(Some(0.0), &[]);
    FreeMdp { mdp, pair_mp }
}

/// A product state whose best action the evidence did not settle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unsettled {
    /// The model state.
    pub state: u32,
    /// The automaton state.
    pub aut: u32,
    /// The actions still possibly optimal there (indices into the model's action names).
    pub actions: Vec<u32>,
    /// Lower bound on its max-reach value.
    pub lo: f64,
    /// Upper bound on its max-reach value (hi − lo bounds what the open choice can cost
    /// at this state).
    pub hi: f64,
    /// Its stake: an upper bound on the probability of reaching it from the initial
    /// state under possibly-optimal play times hi − the least lower bound of its open
    /// actions' values (what an open choice there can cost the initial state).
    pub stake: f64,
}

/// How π_tr's sampling ended; field names and order are the stable JSON interface.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Settlement {
    /// Every state that matters has a single possibly-optimal action.
    pub settled: bool,
    /// Rounds of sampling.
    pub rounds: u32,
    /// Simulated steps spent.
    pub steps: u64,
    /// The error level of the bounds used.
    pub delta: f64,
    /// The least estimated successor probability over the transient pairs.
    pub pmin_estimate: f64,
    /// The per-pair sample cap n_cap of the budget.
    pub pair_cap: u32,
    /// The largest sample count a transient pair reached.
    pub max_pair_samples: u32,
    /// Bounds on Pr_max at the initial state from the final data.
    pub initial_lo: f64,
    /// Upper bound on Pr_max at the initial state.
    pub initial_hi: f64,
    /// The stake below which an open choice is not sampled (`--epsilon`; None: every
    /// open choice that matters is).
    pub tolerance: Option<f64>,
    /// States that matter whose choice stayed open (empty when settled).
    pub unsettled: Vec<Unsettled>,
}

/// The per-pair cap n_cap = ⌈ln(2M/δ) (K+1)² / (2 p̂_min²)⌉ (module documentation).
pub fn pair_cap(num_model_pairs: usize, delta: f64, k: u32, pmin: f64) -> u32 {
    let m = num_model_pairs.max(1) as f64;
    let kk = f64::from(k) + 1.0;
    let p = pmin.max(f64::MIN_POSITIVE);
    let n = (2.0 * m / delta).ln() * kk * kk / (2.0 * p * p);
    n.ceil().clamp(1.0, f64::from(u32::MAX / 4)) as u32
}

/// Sweeps of [`reach_bound`]'s iteration (a path longer than this or a cycle slower
/// than it leaves the bound at 1, which only makes sampling more thorough).
const REACH_SWEEPS: usize = 2_000;

/// One round's verdict: per free state the possibly-optimal pairs of the FreeMdp.
struct Verdict {
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Lower bound on every pair's value.
    qlo: Vec<f64>,
    open: Vec<Vec<usize>>,
}

fn verdict(f: &FreeMdp, nfree: usize) -> Verdict {
    let b = interval::reach_bounds(&f.mdp, 1e-10, 100_000);
    let qlo = interval::pair_values(&f.mdp, &b.lo, false);
    let qhi = interval::pair_values(&f.mdp, &b.hi, true);
    let open = (0..nfree)
        .map(|i| {
            let pairs = f.mdp.pairs(i);
            let best = pairs
                .clone()
                .map(|p| qlo[interval::IPair::new(p)])
                .fold(f64::NEG_INFINITY, f64::max);
            pairs
                .filter(|&p| qhi[interval::IPair::new(p)] >= best - 1e-12)
                .collect()
        })
        .collect();
    Verdict {
        lo: b.lo,
        hi: b.hi,
        qlo: qlo.iter().copied().collect(),
        open,
    }
}

/// Per free state, an upper bound on the probability of reaching it from `init` when
/// every state plays possibly-optimal pairs: the least fixpoint of
/// v = 1_init + Σ_u v(u) · max_{p open at u} hi(p → ·), a bound on the expected visits
/// under any such play and any transition law within the intervals (so on the reach
/// probability), iterated from 0 until no value below 1 changes by more than 1e-9, then
/// capped at 1. States still changing after [`REACH_SWEEPS`] sweeps (a slow cycle) get 1.
fn reach_bound(f: &FreeMdp, v: &Verdict, init: usize, nfree: usize) -> Vec<f64> {
    let mut x = vec![0.0; nfree];
    if init >= nfree {
        return x;
    }
    // Per free state its out-weights: (target, max over open pairs of hi).
    let out: Vec<Vec<(usize, f64)>> = (0..nfree)
        .map(|u| {
            let mut w: Vec<(usize, f64)> = v.open[u]
                .iter()
                .flat_map(|&p| f.mdp.succ_of(p).iter())
                .filter(|e| (e.target as usize) < nfree)
                .map(|e| (e.target as usize, e.hi))
                .collect();
            w.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)));
            w.dedup_by_key(|e| e.0);
            w
        })
        .collect();
    let mut changed = vec![true; nfree];
    for _ in 0..REACH_SWEEPS {
        let mut next = vec![0.0; nfree];
        next[init] = 1.0;
        for (u, w) in out.iter().enumerate() {
            if x[u] > 0.0 {
                for &(t, h) in w {
                    next[t] += x[u] * h;
                }
            }
        }
        let mut any = false;
        for i in 0..nfree {
            // A value already at 1 or above is capped: its change does not count.
            changed[i] = (next[i] - x[i]).abs() > 1e-9 && x[i] < 1.0;
            any |= changed[i];
        }
        x = next;
        if !any {
            break;
        }
    }
    x.iter()
        .zip(&changed)
        .map(|(&r, &c)| if c { 1.0 } else { r.min(1.0) })
        .collect()
}

/// Per free state its stake: the reach bound times what a possibly-optimal choice can
/// lose there, hi − min over its open pairs of qlo (hi − lo where one pair is open).
fn stakes(v: &Verdict, reach: &[f64]) -> Vec<f64> {
    reach
        .iter()
        .enumerate()
        .map(|(i, &r)| {
            let qlo = v.open[i].iter().map(|&p| v.qlo[p]).fold(v.lo[i], f64::min);
            if r > 0.0 {
                r * (v.hi[i] - qlo).max(0.0)
            } else {
                0.0
            }
        })
        .collect()
}

/// The free-state indices reachable from `from` through the possibly-optimal pairs.
fn reach_open(f: &FreeMdp, v: &Verdict, from: &[usize], nfree: usize) -> Vec<bool> {
    let mut seen = vec![false; nfree];
    let mut stack: Vec<usize> = from.to_vec();
    for &s in from {
        seen[s] = true;
    }
    while let Some(s) = stack.pop() {
        for &p in &v.open[s] {
            for e in f.mdp.succ_of(p) {
                let t = e.target as usize;
                if t < nfree && !seen[t] {
                    seen[t] = true;
                    stack.push(t);
                }
            }
        }
    }
    seen
}

/// Samples every pair of a transient state reachable on the seen successors to `n0`;
/// returns the free states and the steps spent.
fn cover_free(
    sim: &mut impl Simulator,
    space: &Space,
    region: &Region,
    counts: &mut Counts,
    n0: u32,
) -> (Vec<Ps>, u64) {
    let mut steps = 0;
    loop {
        let free = free_states(space, region, counts);
        let mut more = false;
        for &ps in &free {
            for mp in space.model_pairs(space.split(ps).0) {
                if counts.samples(mp) < n0 {
                    steps += counts.top_up(sim, space, mp, n0);
                    more = true;
                }
            }
        }
        if !more {
            return (free, steps);
        }
    }
}

/// The pairs a round samples, largest stake first: the possibly-optimal pairs (with
/// more than one seen successor) at the states of `decide` (those the pressing states
/// reach through possibly-optimal pairs, the pressing ones included; their values
/// decide the open choices).
fn wanted_pairs(
    f: &FreeMdp,
    v: &Verdict,
    counts: &Counts,
    stake: &[f64],
    decide: &[bool],
) -> Vec<ModelPair> {
    let nfree = stake.len();
    let mut wanted: Vec<(f64, ModelPair)> = Vec::new();
    for i in (0..nfree).filter(|&i| decide[i]) {
        for &p in &v.open[i] {
            let mp = f.pair_mp[p];
            if counts.succs(mp).len() > 1 {
                wanted.push((stake[i], mp));
            }
        }
    }
    // Largest stake first; a pair shared by several states counts with its largest.
    wanted.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut seen = std::collections::HashSet::new();
    wanted
        .into_iter()
        .filter(|&(_, mp)| seen.insert(mp))
        .map(|(_, mp)| mp)
        .collect()
}

/// The steps settling may spend: n_cap samples for every possibly-optimal pair of the
/// states in `decide` whose own stake exceeds `tol` — what it takes to know every
/// choice worth the tolerance to the cap (module documentation).
fn stake_budget(cap: u32, v: &Verdict, stake: &[f64], decide: &[bool], tol: f64) -> u64 {
    let pairs: usize = (0..stake.len())
        .filter(|&i| decide[i] && stake[i] > tol)
        .map(|i| v.open[i].len())
        .sum();
    u64::from(cap).saturating_mul(pairs as u64)
}

/// The settlement of the last round (module documentation).
#[allow(clippy::too_many_arguments)]
fn settlement(
    space: &Space,
    free: &[Ps],
    f: &FreeMdp,
    v: &Verdict,
    counts: &Counts,
    stake: &[f64],
    unsettled: &[usize],
    init: usize,
    round: (u32, u64),
    bounds: (f64, f64, u32, Option<f64>),
) -> Settlement {
    let nfree = free.len();
    let (delta, pmin, cap, tolerance) = bounds;
    let max_pair_samples = f
        .pair_mp
        .iter()
        .map(|&mp| counts.samples(mp))
        .max()
        .unwrap_or(0);
    let (initial_lo, initial_hi) = if init < nfree {
        (v.lo[init], v.hi[init])
    } else {
        let x = if init == nfree { 1.0 } else { 0.0 };
        (x, x)
    };
    Settlement {
        settled: unsettled.is_empty(),
        rounds: round.0,
        steps: round.1,
        delta,
        pmin_estimate: pmin,
        pair_cap: cap,
        max_pair_samples,
        initial_lo,
        initial_hi,
        tolerance,
        unsettled: unsettled
            .iter()
            .map(|&i| {
                let (s, q) = space.split(free[i]);
                Unsettled {
                    state: s.0,
                    aut: q,
                    actions: v.open[i]
                        .iter()
                        .map(|&p| space.mp_action[f.pair_mp[p]].0)
                        .collect(),
                    lo: v.lo[i],
                    hi: v.hi[i],
                    stake: stake[i],
                }
            })
            .collect(),
    }
}

/// Samples the transient part until nothing open is at stake or out of budget (module
/// documentation); the observations go into `counts`.
pub fn settle(
    sim: &mut impl Simulator,
    space: &Space,
    phase1: &Phase1,
    cfg: &LearnConfig,
    _rng: &mut ChaCha8Rng,
    counts: &mut Counts,
) -> Settlement {
    let region = &phase1.region;
    let delta = super::pac::delta_of(cfg).unwrap_or(DEFAULT_SETTLE_DELTA);
    let nm = space.num_model_pairs();
    let d_pair = delta / nm.max(1) as f64;
    let floor = cfg.pmin.unwrap_or(0.0);
    let n0 = cfg.min_pair_samples.max(1);
    // The tolerance on the stake: `--epsilon` when given; without it every open choice
    // that matters is sampled (tolerance 0) under the flat `certify_budget`.
    let tol = cfg.epsilon;
    let mut steps = 0u64;
    let mut rounds = 0u32;
    let mut target = n0;
    loop {
        rounds += 1;
        let (free, s) = cover_free(sim, space, region, counts, n0);
        steps += s;
        let nfree = free.len();
        let f = free_mdp(
            space,
            region,
            &free,
            |_, _| true,
            |mp| counts.intervals(mp, cfg.bound, d_pair, floor, 1.0),
            |_| true,
        );
        let v = verdict(&f, nfree);
        let init = free_index(space, region, &free, space.initial) as usize;
        let pmin = f
            .pair_mp
            .iter()
            .flat_map(|&mp| {
                let n = f64::from(counts.samples(mp));
                counts.succs(mp).iter().map(move |x| f64::from(x.1) / n)
            })
            .fold(1.0, f64::min);
        let cap = pair_cap(nm, delta, space.k, pmin);
        let reach = reach_bound(&f, &v, init, nfree);
        let stake = stakes(&v, &reach);
        // Open: reached, more than one possibly-optimal action and a value not pinned
        // down (a state whose bounds meet loses nothing by either choice); pressing:
        // open with a stake above the tolerance.
        let unsettled: Vec<usize> = (0..nfree)
            .filter(|&i| reach[i] > 0.0 && v.open[i].len() > 1 && v.hi[i] - v.lo[i] > SAME_VALUE)
            .collect();
        let pressing: Vec<usize> = unsettled
            .iter()
            .copied()
            .filter(|&i| stake[i] > tol.unwrap_or(0.0))
            .collect();
        let next = target.saturating_mul(2);
        let decide = reach_open(&f, &v, &pressing, nfree);
        let budget = tol.map_or(cfg.certify_budget, |t| {
            stake_budget(cap, &v, &stake, &decide, t).min(cfg.certify_budget)
        });
        if pressing.is_empty() || next > cap || steps >= budget {
            return settlement(
                space,
                &free,
                &f,
                &v,
                counts,
                &stake,
                &unsettled,
                init,
                (rounds, steps),
                (delta, pmin, cap, tol),
            );
        }
        target = next;
        let mut wanted = wanted_pairs(&f, &v, counts, &stake, &decide);
        if tol.is_none() {
            // Without a tolerance a round is not cut, and its order is the pairs'.
            wanted.sort_unstable();
        }
        for mp in wanted {
            if tol.is_some() && steps >= budget {
                break;
            }
            steps += counts.top_up(sim, space, mp, target);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(target: u32, p: f64) -> IEdge {
        IEdge {
            target,
            lo: p,
            hi: p,
        }
    }

    /// A FreeMdp over `states` free states (then W^∞ = index n, the zero state n + 1),
    /// each with the given pairs, every pair possibly optimal.
    fn mdp(states: &[Vec<Vec<IEdge>>]) -> (FreeMdp, Verdict) {
        let mut m = IntervalMdp::default();
        for pairs in states {
            m.push_state(None, pairs);
        }
        m.push_state(Some(1.0), &[]);
        m.push_state(Some(0.0), &[]);
        let n = states.len();
        let open = (0..n).map(|i| m.pairs(i).collect()).collect();
        let np = m.trusted.len();
        let v = Verdict {
            lo: vec![0.0; n],
            hi: vec![1.0; n],
            qlo: vec![0.0; np],
            open,
        };
        let f = FreeMdp {
            mdp: m,
            pair_mp: vec![ModelPair(0); np],
        };
        (f, v)
    }

    /// With exact probabilities (lo = hi) and one pair per state on an acyclic chain,
    /// the bound is the reach probability summed over the paths by hand.
    #[test]
    fn reach_bound_is_the_path_sum_on_a_chain() {
        // 0 → 1 (0.3), 2 (0.7); 1 → 2 (0.5), W (0.5); 2 → W (0.4), zero (0.6).
        let (f, v) = mdp(&[
            vec![vec![edge(1, 0.3), edge(2, 0.7)]],
            vec![vec![edge(2, 0.5), edge(3, 0.5)]],
            vec![vec![edge(3, 0.4), edge(4, 0.6)]],
        ]);
        let r = reach_bound(&f, &v, 0, 3);
        assert_eq!(r[0], 1.0);
        assert_eq!(r[1], 0.3);
        assert!((r[2] - (0.7 + 0.3 * 0.5)).abs() < 1e-15, "{r:?}");
    }

    /// A self-loop: state 1 is reached with probability 1 (0.1 per try, forever), a
    /// value that a reach bound capped at 1 while propagating (0.1) would miss.
    #[test]
    fn reach_bound_covers_repeated_tries() {
        let (f, v) = mdp(&[
            vec![vec![edge(0, 0.9), edge(1, 0.1)]],
            vec![vec![edge(3, 1.0)]],
        ]);
        let r = reach_bound(&f, &v, 0, 2);
        assert_eq!(r[0], 1.0);
        // The iteration stops once a sweep moves no value by more than 1e-9; the
        // geometric tail left then is at most 1e-9 · 0.9/(1 − 0.9) = 9e-9.
        assert!(r[1] >= 1.0 - 9e-9 - 1e-12 && r[1] <= 1.0, "{r:?}");
    }

    /// Two actions at the initial state: the bound takes the larger upper end per edge
    /// (one action to 1 with 0.2, the other with 0.6: the bound is 0.6, the max-reach).
    #[test]
    fn reach_bound_takes_the_best_open_action() {
        let (f, v) = mdp(&[
            vec![
                vec![edge(1, 0.2), edge(3, 0.8)],
                vec![edge(1, 0.6), edge(4, 0.4)],
            ],
            vec![vec![edge(3, 1.0)]],
        ]);
        assert_eq!(reach_bound(&f, &v, 0, 2), vec![1.0, 0.6]);
    }
}
