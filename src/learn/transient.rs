//! π_tr: Q-learning outside the learned W^∞ with the paper's reward R and discount Γ
//! (R = (1 − γ_acc) r_n and Γ = γ_acc on Acc⊗, R = 0 and Γ = γ elsewhere), ε-greedy
//! behaviour, Robbins–Monro steps α_i = 1/n_i^ω, episodes starting in the initial
//! product state (every other one, if it is outside W^∞) or uniformly outside W^∞ and ending on entering W^∞
//! (value 0: R is 0 there forever), on entering Acc⊗ (absorbing, value r_n in closed
//! form), or after `tr_max_steps`.

use super::Phase1;
use super::config::LearnConfig;
use super::settle::{self, Counts};
use super::space::{ModelPair, ProdPair, Ps, Space};
use crate::ids::{IdGroups, IdSet, IdVec};
use crate::smdp::sim::Simulator;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A value per product pair.
pub type PairValues = IdVec<ProdPair, f64>;
/// A count per product pair.
pub type PairCounts = IdVec<ProdPair, u32>;

crate::ids::id_type!(
    /// The replayed transitions of one pair (a group of the replay's CSR).
    Run
);

/// The learned Q of π_tr (per product pair; 0 where never updated) and its step count.
pub struct Transient {
    /// Q(s⊗, a) per product pair.
    pub q: PairValues,
    /// Updates per product pair.
    pub n: PairCounts,
    /// Simulated steps spent.
    pub transitions: u64,
    /// How the shared learner's evidence-driven sampling ended (None for the paper's
    /// learner and when no state lies outside W^∞).
    pub settlement: Option<settle::Settlement>,
}

fn greedy(space: &Space, q: &PairValues, ps: Ps, rng: Option<&mut ChaCha8Rng>) -> ModelPair {
    let (s, qa) = space.split(ps);
    let pairs = space.model_pairs(s);
    let best = pairs
        .clone()
        .map(|mp| q[space.pp(mp, qa)])
        .fold(f64::NEG_INFINITY, f64::max);
    let ties: Vec<ModelPair> = pairs.filter(|&mp| q[space.pp(mp, qa)] == best).collect();
    match rng {
        Some(r) if ties.len() > 1 => ties[r.random_range(0..ties.len())],
        _ => ties[0],
    }
}

/// max_a Q(s⊗, a) over the actions tried at s⊗ (0, the initial Q, if none was): an
/// untried action's Q = 0 is no estimate and would make every target optimistic.
fn value(space: &Space, q: &PairValues, n: &PairCounts, ps: Ps) -> f64 {
    let (s, qa) = space.split(ps);
    space
        .model_pairs(s)
        .map(|mp| space.pp(mp, qa))
        .filter(|&pp| n[pp] > 0)
        .map(|pp| q[pp])
        .reduce(f64::max)
        .unwrap_or(0.0)
}

/// The Q-learning target of a step into `next`: 0 inside W^∞ (R = 0 there forever);
/// on Acc⊗, R + Γ·V(Acc⊗) with V(Acc⊗) = Σ_t γ_acc^t (1 − γ_acc) r_n = r_n in closed
/// form (absorbing); elsewhere γ · max over the tried actions of Q(next, ·).
fn target(
    space: &Space,
    region: &super::region::Region,
    cfg: &LearnConfig,
    q: &PairValues,
    n: &PairCounts,
    next: Ps,
) -> f64 {
    if region.alive_state(next) {
        0.0
    } else if space.rejecting(next) {
        (1.0 - cfg.gamma_acc) * cfg.r_n + cfg.gamma_acc * cfg.r_n
    } else {
        cfg.gamma * value(space, q, n, next)
    }
}

/// Learns π_tr on the usable states outside W^∞.
pub fn learn(
    sim: &mut impl Simulator,
    space: &Space,
    phase1: &Phase1,
    cfg: &LearnConfig,
    rng: &mut ChaCha8Rng,
) -> Transient {
    let region = &phase1.region;
    let mut q = PairValues::filled(0.0, space.num_pairs());
    let mut n = PairCounts::filled(0, space.num_pairs());
    let outside: Vec<Ps> = space
        .allowed
        .iter()
        .filter(|&p| !space.rejecting(p) && !region.alive_state(p))
        .collect();
    let mut transitions = 0;
    if outside.is_empty() {
        return Transient {
            q,
            n,
            transitions,
            settlement: None,
        };
    }
    // Exploring starts: three episodes in four start uniformly in the states outside
    // W^∞ that the learned model (the successors seen in phase 1) reaches from the
    // initial state, where π_tr decides the satisfaction probability; the fourth
    // uniformly outside W^∞, so π_tr is trained everywhere.
    let near = reachable_outside(space, phase1);
    let mut traj: Vec<(ProdPair, Ps)> = Vec::new();
    let mut replay: Vec<(ProdPair, Ps)> = Vec::new();
    if phase1.per_model_pair {
        let mut counts = Counts::of_phase1(space, phase1);
        let st = settle::settle(sim, space, phase1, cfg, rng, &mut counts);
        shared_fixpoint(space, phase1, cfg, &mut q, &mut n, &counts);
        return Transient {
            q,
            n,
            transitions: st.steps,
            settlement: Some(st),
        };
    }
    for ep in 0..cfg.tr_episodes {
        let pool = if !near.is_empty() && ep % 4 != 3 {
            &near
        } else {
            &outside
        };
        let mut cur = pool[rng.random_range(0..pool.len())];
        sim.reset(space.split(cur).0);
        traj.clear();
        for _ in 0..cfg.tr_max_steps {
            let (s, qa) = space.split(cur);
            let mp = if rng.random::<f64>() < cfg.tr_epsilon {
                let r = space.model_pairs(s);
                r.nth_index(rng.random_range(0..r.len() as u32))
            } else {
                greedy(space, &q, cur, Some(rng))
            };
            let (s2, _) = sim.step(space.mp_action[mp]);
            transitions += 1;
            let next = space.succ(qa, s2);
            traj.push((space.pp(mp, qa), next));
            if region.alive_state(next) || space.rejecting(next) {
                break;
            }
            cur = next;
        }
        // The episode's Q-learning updates, applied last transition first (backward
        // replay), so a terminal value travels back along the whole episode at once.
        replay.extend_from_slice(&traj);
        for &(pp, next) in traj.iter().rev() {
            let target = target(space, region, cfg, &q, &n, next);
            n[pp] += 1;
            let alpha = (n[pp] as f64).powf(-cfg.tr_omega);
            q[pp] += alpha * (target - q[pp]);
        }
    }
    replay_to_fixpoint(space, region, cfg, &mut q, &n, replay);
    Transient {
        q,
        n,
        transitions,
        settlement: None,
    }
}

/// The shared learner's replay limit: its experience is per model pair, so every
/// observed (s,a,s') — of phase 1 and of π_tr's sampling, in `counts` — is replayed at
/// every automaton state: Q((s,q),a) = Σ_s' N(s,a,s')/N(s,a) · (R + Γ max_a' Q((s', δ(q,L(s'))), a'))
/// on the usable states outside W^∞, over the model pairs with data.
fn shared_fixpoint(
    space: &Space,
    phase1: &Phase1,
    cfg: &LearnConfig,
    q: &mut PairValues,
    n: &mut PairCounts,
    counts: &Counts,
) {
    let dist: IdVec<ModelPair, Vec<(crate::smdp::StateId, f64)>> = counts
        .succ
        .iter()
        .zip(&counts.total)
        .map(|(l, &t)| {
            l.iter()
                .map(|&(s2, c, _)| (s2, f64::from(c) / f64::from(t)))
                .collect()
        })
        .collect();
    let region = &phase1.region;
    let mut pairs: Vec<(ProdPair, ModelPair, u32)> = Vec::new(); // (pp, mp, q)
    for ps in space.allowed.iter() {
        if space.rejecting(ps) || region.alive_state(ps) {
            continue;
        }
        let (s, qa) = space.split(ps);
        for mp in space.model_pairs(s) {
            if !dist[mp].is_empty() {
                let pp = space.pp(mp, qa);
                n[pp] = n[pp].max(1);
                pairs.push((pp, mp, qa));
            }
        }
    }
    // Sweep from the highest automaton state down: counters grow along a path, so this
    // order follows most transitions backwards.
    pairs.sort_unstable_by_key(|&(pp, _, qa)| (std::cmp::Reverse(qa), pp));
    for _ in 0..100_000 {
        let mut delta: f64 = 0.0;
        for &(pp, mp, qa) in &pairs {
            let mut v = 0.0;
            for &(s2, p) in &dist[mp] {
                let next = space.succ(qa, s2);
                v += p * target(space, region, cfg, q, n, next);
            }
            delta = delta.max((v - q[pp]).abs());
            q[pp] = v;
        }
        if delta <= 1e-12 {
            break;
        }
    }
}

/// Experience replay run to its limit: Q-learning that replays the collected transitions
/// again and again with Robbins–Monro steps converges to the Q of the empirical model,
/// Q(s⊗,a) = Σ_s⊗' N(s⊗,a,s⊗')/N(s⊗,a) · (R(s⊗') + Γ(s⊗') max_a' Q(s⊗',a')); we compute
/// that limit directly by Gauss–Seidel sweeps (relative change ≤ 1e-12, at most 10⁵ sweeps).
fn replay_to_fixpoint(
    space: &Space,
    region: &super::region::Region,
    cfg: &LearnConfig,
    q: &mut PairValues,
    n: &PairCounts,
    mut replay: Vec<(ProdPair, Ps)>,
) {
    replay.sort_unstable();
    // CSR over pairs: (next, count) runs.
    let mut pairs: Vec<ProdPair> = Vec::new();
    let mut edges: IdGroups<Run, (Ps, f64)> = IdGroups::default();
    let mut i = 0;
    while i < replay.len() {
        let pp = replay[i].0;
        let mut j = i;
        while j < replay.len() && replay[j].0 == pp {
            j += 1;
        }
        let total = (j - i) as f64;
        let mut k = i;
        while k < j {
            let next = replay[k].1;
            let mut l = k;
            while l < j && replay[l].1 == next {
                l += 1;
            }
            edges.push((next, (l - k) as f64 / total));
            k = l;
        }
        pairs.push(pp);
        edges.close();
        i = j;
    }
    for _ in 0..100_000 {
        let mut delta: f64 = 0.0;
        for (x, &pp) in edges.indices().zip(&pairs) {
            let mut v = 0.0;
            for &(next, p) in &edges[x] {
                v += p * target(space, region, cfg, q, n, next);
            }
            delta = delta.max((v - q[pp]).abs());
            q[pp] = v;
        }
        if delta <= 1e-12 {
            break;
        }
    }
}

/// The usable states outside W^∞ reachable from the initial state through seen successors.
fn reachable_outside(space: &Space, phase1: &Phase1) -> Vec<Ps> {
    let mut seen = IdSet::with_capacity(space.num_states());
    let mut stack = vec![space.initial];
    seen.insert(space.initial);
    let mut out = Vec::new();
    while let Some(ps) = stack.pop() {
        if space.rejecting(ps) || phase1.region.alive_state(ps) {
            continue;
        }
        if space.allowed.contains(ps) {
            out.push(ps);
        }
        let (s, q) = space.split(ps);
        for mp in space.model_pairs(s) {
            for sc in phase1.obs.succs(space.key(phase1.per_model_pair, mp, q)) {
                let next = space.succ(q, sc.target);
                if !seen.put(next) {
                    stack.push(next);
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// π_tr(s⊗): an argmax of the learned Q over the actions tried there (all actions if
/// none was; lowest action on ties). An untried action keeps its initial Q = 0, the best
/// possible value, and would otherwise win every argmax.
pub fn policy(space: &Space, tr: &Transient, ps: Ps) -> ModelPair {
    let (s, qa) = space.split(ps);
    let tried = |mp: ModelPair| tr.n[space.pp(mp, qa)] > 0;
    if !space.model_pairs(s).any(tried) {
        return greedy(space, &tr.q, ps, None);
    }
    let mut best = None;
    for mp in space.model_pairs(s).filter(|&mp| tried(mp)) {
        let v = tr.q[space.pp(mp, qa)];
        if best.is_none_or(|(_, b)| v > b) {
            best = Some((mp, v));
        }
    }
    best.map(|(mp, _)| mp)
        .unwrap_or(space.model_pairs(s).first())
}
