//! LEARNING stage: the paper's Algorithm 1 and the shared-support learner, seeing the
//! model only through a simulator. Depends on `product`, `automata`, `smdp::sim`.
//! Owner: learning.
//!
//! [`learn`] runs the three phases: phase 1 learns W_p (with [`shared`] or [`paper`])
//! together with the posteriors of T and D, then π_tr is learned outside W^∞
//! ([`transient`]); phase 2 plans the risk on the learned model ([`plan`]); phase 3
//! combines both into π̃*. No function here takes an `Smdp`.

pub mod bayes;
pub mod config;
pub mod data;
pub mod explore;
pub mod interval;
pub mod pac;
pub mod paper;
pub mod plan;
pub mod region;
pub mod settle;
pub mod shared;
pub mod space;
pub mod transient;

pub use config::{LearnConfig, LearnerKind, ProductKind};

use crate::automata::dkcba::Dkcba;
use crate::ids::IdVec;
use crate::smdp::sim::Simulator;
use crate::smdp::{ActionId, StateId};
use data::Observations;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use region::Region;
use space::{ModelPair, PairKey, Ps, Space};

/// The outcome of phase 1.
pub struct Phase1 {
    /// W^∞ and W_p^∞.
    pub region: Region,
    /// The data kept, with its posteriors.
    pub obs: Observations<PairKey>,
    /// Whether `obs` is keyed by model pair (shared) or product pair (paper).
    pub per_model_pair: bool,
    /// |W_p^k| for k = 0, 1, ..., episodes.
    pub curve: Vec<u32>,
    /// Phase-1 steps simulated by the end of episode k, k = 0, 1, ..., episodes.
    pub steps_at: Vec<u64>,
    /// Episodes run.
    pub episodes: u32,
    /// Simulated steps in phase 1.
    pub transitions: u64,
}

/// Everything learned: region, posteriors, the combined policy π̃*.
pub struct LearnResult {
    /// The learner's product index.
    pub space: Space,
    /// Phase 1.
    pub phase1: Phase1,
    /// π̃*(s⊗) per product state index of `space` (None on Acc⊗ and unusable states).
    pub policy: IdVec<Ps, Option<ActionId>>,
    /// Ṽ of phase 2 on W^∞ (NaN elsewhere).
    pub risk_value: IdVec<Ps, f64>,
    /// Simulated steps of π_tr's Q-learning.
    pub tr_transitions: u64,
    /// π_tr's learned Q (per product pair of `space`) and update counts.
    pub tr: transient::Transient,
}

impl LearnResult {
    /// |W_p^∞| over the usable states.
    pub fn wp_size(&self) -> u32 {
        self.phase1.region.wp_count
    }
    /// Whether (s, q) is in the learned W^∞.
    pub fn in_w(&self, s: u32, q: u32) -> bool {
        self.phase1.region.alive_state(self.space.ps(StateId(s), q))
    }
    /// The model pair of action `a` at model state `s`.
    fn model_pair(&self, s: u32, a: ActionId) -> Option<ModelPair> {
        self.space
            .model_pairs(StateId(s))
            .find(|&mp| self.space.mp_action[mp] == a)
    }
    /// Whether ((s, q), a) is in the learned W_p^∞.
    pub fn in_wp(&self, s: u32, q: u32, a: ActionId) -> bool {
        self.model_pair(s, a)
            .is_some_and(|mp| self.phase1.region.alive_pair(self.space.pp(mp, q)))
    }
    /// π̃*((s, q)).
    pub fn action(&self, s: u32, q: u32) -> Option<ActionId> {
        self.policy[self.space.ps(StateId(s), q)]
    }
    fn key(&self, s: u32, q: u32, a: ActionId) -> Option<PairKey> {
        let mp = self.model_pair(s, a)?;
        Some(self.space.key(self.phase1.per_model_pair, mp, q))
    }
    /// T̃(·|(s, q), a) over the successors seen (model states).
    pub fn t_tilde(&self, s: u32, q: u32, a: ActionId) -> Vec<(u32, f64)> {
        self.key(s, q, a)
            .map_or_else(Vec::new, |k| self.phase1.obs.t_tilde(k))
            .into_iter()
            .map(|(t, p)| (t.0, p))
            .collect()
    }
    /// The mean of D̃(·|(s, q), a, s2), if (s2) was seen.
    pub fn dwell_mean(&self, s: u32, q: u32, a: ActionId, s2: u32) -> Option<f64> {
        let k = self.key(s, q, a)?;
        self.phase1.obs.d_tilde(k, StateId(s2)).map(|d| d.mean())
    }
    /// The product states (of `space`) at which the learner holds a sample of some
    /// action: the shared learner's data is per model pair (phase 1's, or π_tr's at any
    /// automaton state), so it marks every automaton state of a sampled model state; the
    /// paper learner's is per product pair (phase 1's data still kept, or π_tr's updates).
    pub fn sampled_states(&self) -> fixedbitset::FixedBitSet {
        let sp = &self.space;
        let mut out = fixedbitset::FixedBitSet::with_capacity(sp.num_states());
        let pairs = || crate::ids::indices::<space::ProdPair>(sp.num_pairs());
        let tried = pairs().filter(|&pp| self.tr.n[pp] > 0);
        if self.phase1.per_model_pair {
            let mut states = crate::ids::IdSet::<StateId>::with_capacity(sp.ns as usize);
            let phase1 = sp
                .all_model_pairs()
                .filter(|&mp| self.phase1.obs.total(mp.into()) > 0);
            for mp in phase1.chain(tried.map(|pp| sp.split_pair(pp).0)) {
                states.insert(sp.mp_state[mp]);
            }
            for s in states.iter() {
                for q in 0..sp.nq {
                    out.insert(sp.ps(s, q).index());
                }
            }
        } else {
            let phase1 = pairs().filter(|&pp| self.phase1.obs.total(pp.into()) > 0);
            for pp in phase1.chain(tried) {
                out.insert(sp.pair_state(pp).index());
            }
        }
        out
    }
    /// Total simulated steps.
    pub fn transitions(&self) -> u64 {
        self.phase1.transitions + self.tr_transitions
    }
}

/// Runs phases 1–3 against `sim` for the automaton `aut`. `usable(s, q)` restricts the
/// product states (e.g. to the reachable part; `None` = all of S × F).
pub fn learn(
    sim: &mut impl Simulator,
    aut: &Dkcba,
    usable: Option<&dyn Fn(u32, u32) -> bool>,
    cfg: &LearnConfig,
) -> LearnResult {
    let mut space = Space::new(sim, aut);
    if let Some(f) = usable {
        space.restrict(f);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let progress =
        crate::progress::start(crate::progress::Task::Learn, Some(u64::from(cfg.episodes)));
    let phase1 = match cfg.learner {
        LearnerKind::Shared => shared::run(sim, &space, cfg, &mut rng, &progress),
        LearnerKind::Paper => paper::run(sim, &space, cfg, &mut rng, &progress),
    };
    drop(progress);
    let tr = transient::learn(sim, &space, &phase1, cfg, &mut rng);
    let pl = plan::plan(
        &space,
        &phase1.region,
        &phase1.obs,
        phase1.per_model_pair,
        cfg.risk,
        cfg.gamma_r,
    );
    let mut policy = IdVec::filled(None, space.num_states());
    for ps in space.allowed.iter() {
        if space.rejecting(ps) {
            continue;
        }
        let mp = if phase1.region.alive_state(ps) {
            pl.choice[ps]
        } else {
            Some(transient::policy(&space, &tr, ps))
        };
        policy[ps] = mp.map(|m| space.mp_action[m]);
    }
    LearnResult {
        space,
        phase1,
        policy,
        risk_value: pl.value,
        tr_transitions: tr.transitions,
        tr,
    }
}

#[cfg(test)]
pub(crate) mod testkit;

#[cfg(test)]
mod tests {
    use super::testkit::{counting_dkcba, exact_wp, robot};
    use super::*;
    use crate::smdp::sim::ModelSimulator;

    fn run(n: u32, k: u32, kind: LearnerKind, seed: u64) -> (LearnResult, Vec<Vec<bool>>) {
        let m = robot(n);
        let aut = counting_dkcba(k);
        let wp = exact_wp(&m, &aut);
        let mut sim = ModelSimulator::new(m, seed ^ 0x5eed);
        let mut cfg = LearnConfig::new(kind);
        cfg.seed = seed;
        let r = learn(&mut sim, &aut, None, &cfg);
        (r, wp)
    }

    fn same_wp(r: &LearnResult, wp: &[Vec<bool>]) -> bool {
        let nq = r.space.nq;
        r.space.all_model_pairs().zip(wp).all(|(mp, row)| {
            (0..nq)
                .zip(row)
                .all(|(q, &want)| want == r.phase1.region.alive_pair(r.space.pp(mp, q)))
        })
    }

    #[test]
    fn shared_learner_finds_exact_wp_on_robot5() {
        for seed in 0..3 {
            let (r, wp) = run(5, 20, LearnerKind::Shared, seed);
            assert!(same_wp(&r, &wp), "seed {seed}");
            let want: u32 = wp.iter().flatten().filter(|&&b| b).count() as u32;
            let first = r.phase1.curve.iter().position(|&c| c == want).unwrap();
            eprintln!(
                "seed {seed}: |W_p| = {want}, first episode {first}, episodes {}, transitions {}",
                r.phase1.episodes, r.phase1.transitions
            );
        }
    }

    #[test]
    fn paper_learner_finds_exact_wp_on_a_small_robot() {
        let (r, wp) = run(3, 3, LearnerKind::Paper, 1);
        let want: u32 = wp.iter().flatten().filter(|&&b| b).count() as u32;
        eprintln!(
            "|W_p| = {want}, learned {}, episodes {}",
            r.wp_size(),
            r.phase1.episodes
        );
        assert!(same_wp(&r, &wp));
    }
}
