//! π_tr settled by evidence (issue 21): the shared learner samples the transient part
//! (the product states outside W^∞ that the learned model reaches from the initial one)
//! until the choice of the best action there is settled by its own confidence bounds, or
//! a budget derived from the model runs out.
//!
//! Each round builds the interval MDP of the transient part from the counts
//! (Clopper–Pearson intervals per seen successor, W^∞ value 1, Acc⊗ value 0), computes
//! sound bounds on the max-reach values with end components collapsed
//! ([`interval::reach_bounds`]) and from them bounds [qlo, qhi] on every action value.
//! An action is *possibly optimal* at s if qhi ≥ max_b qlo(b); s is *settled* when only
//! one is. The states that matter are those reached from the initial state through
//! possibly-optimal actions; the pairs sampled are the possibly-optimal ones at the
//! unsettled states that matter and at every state those reach through possibly-optimal
//! actions (their values decide the open choices). A round doubles their sample count.
//! It stops when every state that matters is settled, when the next round would pass
//! the per-pair cap n_cap = ⌈ln(2M/δ) (K+1)² / (2 p̂_min²)⌉ (M model pairs, p̂_min the
//! least estimated successor probability, K of det(B, K)) — the Hoeffding count that
//! estimates every transition probability to within p̂_min/(K+1) with probability
//! 1 − δ, K+1 steps being the horizon over which such errors add up before a counter
//! resets or the run fails — or when the steps reach `certify_budget`, the cap on
//! simulation effort that certification uses too.
//! The states left unsettled are reported with the value bound (hi − lo) they leave.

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

/// One round's verdict: per free state the possibly-optimal pairs of the FreeMdp.
struct Verdict {
    lo: Vec<f64>,
    hi: Vec<f64>,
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
        open,
    }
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

/// Samples the transient part until settled or out of budget (module documentation);
/// the observations go into `counts`.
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
    let mut steps = 0u64;
    let mut rounds = 0u32;
    let mut target = n0;
    loop {
        rounds += 1;
        // Every pair of a reachable transient state gets n0 samples first.
        let free = loop {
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
                break free;
            }
        };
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
        let matter = if init < nfree {
            reach_open(&f, &v, &[init], nfree)
        } else {
            vec![false; nfree]
        };
        // Open: more than one possibly-optimal action and a value not pinned down (a
        // state whose bounds meet loses nothing by either choice).
        let unsettled: Vec<usize> = (0..nfree)
            .filter(|&i| matter[i] && v.open[i].len() > 1 && v.hi[i] - v.lo[i] > SAME_VALUE)
            .collect();
        let next = target.saturating_mul(2);
        if unsettled.is_empty() || next > cap || steps >= cfg.certify_budget {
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
            return Settlement {
                settled: unsettled.is_empty(),
                rounds,
                steps,
                delta,
                pmin_estimate: pmin,
                pair_cap: cap,
                max_pair_samples,
                initial_lo,
                initial_hi,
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
                        }
                    })
                    .collect(),
            };
        }
        target = next;
        let decide = reach_open(&f, &v, &unsettled, nfree);
        let mut wanted: Vec<ModelPair> = (0..nfree)
            .filter(|&i| decide[i])
            .flat_map(|i| v.open[i].iter().map(|&p| f.pair_mp[p]))
            .filter(|&mp| counts.succs(mp).len() > 1)
            .collect();
        wanted.sort_unstable();
        wanted.dedup();
        for mp in wanted {
            steps += counts.top_up(sim, space, mp, target);
        }
    }
}
