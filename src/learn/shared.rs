//! The default W_p learner (beyond the paper). The learner knows its automaton, and the
//! posterior of T is kept per model pair (s,a), so one observed (s,a,s') holds for every
//! automaton state at once. W_p^k is the safety fixpoint on the product built from the
//! successors seen so far (optimistic: an unseen successor is assumed not to exist),
//! maintained incrementally: a new successor can only remove pairs, and removals
//! propagate backwards through the seen transitions.

use super::Phase1;
use super::config::LearnConfig;
use super::data::Observations;
use super::region::Region;
use super::space::{ModelPair, PairKey, ProdPair, Ps, Space};
use crate::ids::{IdVec, indices};
use crate::progress::{Detail, Handle};
use crate::smdp::StateId;
use crate::smdp::sim::Simulator;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

struct Fixpoint<'a> {
    space: &'a Space,
    region: Region,
    /// Per model state s', the model pairs that have s' as a seen successor.
    rev: IdVec<StateId, Vec<ModelPair>>,
    work: Vec<Ps>,
    /// Per model pair, its alive product pairs at usable states.
    live: IdVec<ModelPair, u32>,
}

impl Fixpoint<'_> {
    /// Removes the alive pair `p` from W_p^k, keeping `live` current; true if its state
    /// thereby left W^k.
    fn kill_one(&mut self, p: ProdPair) -> bool {
        let ps = self.space.pair_state(p);
        if self.region.alive_pair(p) && self.space.allowed.contains(ps) {
            self.live[self.space.split_pair(p).0] -= 1;
        }
        self.region.kill(self.space, p)
    }
    /// Kills `pp` and everything that depends on it.
    fn kill(&mut self, pp: ProdPair) {
        if self.kill_one(pp) {
            self.work.push(self.space.pair_state(pp));
        }
        while let Some(dead) = self.work.pop() {
            let (s2, q2) = self.space.split(dead);
            for i in 0..self.rev[s2].len() {
                let mp = self.rev[s2][i];
                for &q in self.space.pre(s2, q2) {
                    let p = self.space.pp(mp, q);
                    if self.region.alive_pair(p) && self.kill_one(p) {
                        self.work.push(self.space.pair_state(p));
                    }
                }
            }
        }
    }
    /// A new seen successor s2 of model pair `mp`: every product pair (mp, q) whose
    /// successor (s2, δ(q, L(s2))) is outside W^k leaves W_p^k.
    fn add_edge(&mut self, mp: ModelPair, s2: StateId) {
        self.rev[s2].push(mp);
        for q in 0..self.space.nq {
            let p = self.space.pp(mp, q);
            if self.region.alive_pair(p) && !self.region.alive_state(self.space.succ(q, s2)) {
                self.kill(p);
            }
        }
    }
    /// A fixpoint on `space` with nothing seen yet (W_p^0 = every non-rejecting pair).
    fn new(space: &Space) -> Fixpoint<'_> {
        let region = Region::new(space);
        let live = space
            .all_model_pairs()
            .map(|mp| {
                let s = space.mp_state[mp];
                (0..space.nq)
                    .filter(|&q| {
                        space.allowed.contains(space.ps(s, q)) && region.alive_pair(space.pp(mp, q))
                    })
                    .count() as u32
            })
            .collect();
        Fixpoint {
            space,
            region,
            rev: IdVec::filled(Vec::new(), space.ns as usize),
            work: Vec::new(),
            live,
        }
    }
    /// Model-state distances (in seen transitions) to the nearest model state with a
    /// live model pair of at most `thr` observations (u32::MAX: none reachable).
    fn needy_distances(&self, obs: &Observations<PairKey>, thr: u32, dist: &mut Distances) {
        let space = self.space;
        dist.raw_mut().clear();
        dist.raw_mut().resize(space.ns as usize, u32::MAX);
        let mut queue = std::collections::VecDeque::new();
        for s in indices::<StateId>(space.ns as usize) {
            if space
                .model_pairs(s)
                .any(|mp| self.live[mp] > 0 && obs.total(mp.into()) <= thr)
            {
                dist[s] = 0;
                queue.push_back(s);
            }
        }
        while let Some(s2) = queue.pop_front() {
            let d = dist[s2] + 1;
            for &mp in &self.rev[s2] {
                let s = space.mp_state[mp];
                if dist[s] == u32::MAX {
                    dist[s] = d;
                    queue.push_back(s);
                }
            }
        }
    }
}

/// Per model state, the number of seen steps to a model state with a needy pair.
type Distances = IdVec<StateId, u32>;

/// A live model pair counts as still uncertain ("needy") while it has at most this many
/// observations more than the least observed one.
const NEEDY_SLACK: u32 = 0;

/// An episode ends after this many steps without a needy pair or a way towards one (a fresh start
/// costs no transition).
const MAX_IDLE: u32 = 20;

/// Why [`choose`] took a pair.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Step {
    /// It is needy itself.
    Needy,
    /// Its seen successors lead closer to a needy model state.
    Travel,
    /// Neither: the least observed alive pair, no seen way closer.
    Stuck,
}

/// The next model pair at (s, q): the alive pair with the fewest observations if that
/// is needy (ties at random); otherwise the alive pair whose seen successors come
/// closest to a needy model state (travelling on the estimated model; ties at random,
/// distances refreshed once a needy state is reached and found satisfied). None if no
/// pair is alive; with it which kind of step this is.
#[allow(clippy::too_many_arguments)]
fn choose(
    fx: &Fixpoint<'_>,
    obs: &Observations<PairKey>,
    dist: &mut Distances,
    s: StateId,
    q: u32,
    thr: u32,
    rng: &mut ChaCha8Rng,
    acts: &mut Vec<ModelPair>,
) -> Option<(ModelPair, Step)> {
    let space = fx.space;
    let alive = |mp: ModelPair| fx.region.alive_pair(space.pp(mp, q));
    let total = |mp: ModelPair| obs.total(mp.into());
    let least = space
        .model_pairs(s)
        .filter(|&mp| alive(mp))
        .map(total)
        .min()?;
    acts.clear();
    if least <= thr {
        acts.extend(
            space
                .model_pairs(s)
                .filter(|&mp| alive(mp) && total(mp) == least),
        );
    } else {
        if dist[s] == 0 {
            fx.needy_distances(obs, thr, dist);
        }
        let reach = |mp: ModelPair| {
            obs.succs(mp.into())
                .iter()
                .map(|x| dist[x.target])
                .min()
                .unwrap_or(u32::MAX)
        };
        let best = space
            .model_pairs(s)
            .filter(|&mp| alive(mp))
            .map(reach)
            .min()?;
        if best == u32::MAX || best >= dist[s] {
            // No seen way closer (the needy pair may be dead at this automaton state):
            // the least observed alive pair.
            acts.extend(
                space
                    .model_pairs(s)
                    .filter(|&mp| alive(mp) && total(mp) == least),
            );
            return Some((acts[rng.random_range(0..acts.len())], Step::Stuck));
        }
        acts.extend(
            space
                .model_pairs(s)
                .filter(|&mp| alive(mp) && reach(mp) == best),
        );
        return Some((acts[rng.random_range(0..acts.len())], Step::Travel));
    }
    Some((acts[rng.random_range(0..acts.len())], Step::Needy))
}

/// Phase 1 with the shared learner.
pub fn run(
    sim: &mut impl Simulator,
    space: &Space,
    cfg: &LearnConfig,
    rng: &mut ChaCha8Rng,
    progress: &Handle,
) -> Phase1 {
    let mut fx = Fixpoint::new(space);
    let mut obs = Observations::<PairKey>::new(space.num_model_pairs(), cfg.t_prior, cfg.d_prior);
    let mut curve = vec![fx.region.wp_count];
    let mut steps_at = vec![0u64];
    let mut transitions = 0u64;
    let mut episodes = 0u32;
    let mut cands: Vec<ModelPair> = Vec::new();
    let mut acts: Vec<ModelPair> = Vec::new();
    let mut dist = Distances::default();
    // The stopping rule: samples every pair W_p^k relies on needs (issue 12's support
    // threshold with a confidence and p_min, else `min_pair_samples`).
    let need = super::pac::phase1_samples(cfg, space.num_model_pairs());
    while episodes < cfg.episodes {
        // The live model pairs with the fewest observations; the phase ends once that
        // is `min_pair_samples` (or nothing is live).
        cands.clear();
        let mut fewest = u32::MAX;
        for mp in space.all_model_pairs() {
            if fx.live[mp] == 0 {
                continue;
            }
            let n = obs.total(mp.into());
            if n < fewest {
                fewest = n;
                cands.clear();
            }
            if n == fewest {
                cands.push(mp);
            }
        }
        if cands.is_empty() || fewest >= need {
            break;
        }
        // Start at one of them, at a usable automaton state where it is alive.
        let first = cands[rng.random_range(0..cands.len())];
        let s0 = space.mp_state[first];
        let starts: Vec<u32> = (0..space.nq)
            .filter(|&q| {
                space.allowed.contains(space.ps(s0, q)) && fx.region.alive_pair(space.pp(first, q))
            })
            .collect();
        let mut cur = space.ps(s0, starts[rng.random_range(0..starts.len())]);
        let mut forced = Some(first);
        let thr = fewest + NEEDY_SLACK;
        fx.needy_distances(&obs, thr, &mut dist);
        sim.reset(s0);
        let mut idle = 0;
        for _ in 0..cfg.max_steps {
            let (s, q) = space.split(cur);
            let mp = match forced.take() {
                Some(mp) => mp,
                None => match choose(&fx, &obs, &mut dist, s, q, thr, rng, &mut acts) {
                    Some((mp, Step::Needy)) => {
                        idle = 0;
                        mp
                    }
                    Some((mp, Step::Travel)) => mp,
                    Some((mp, Step::Stuck)) if idle < MAX_IDLE => {
                        idle += 1;
                        mp
                    }
                    _ => break,
                },
            };
            let (s2, tau) = sim.step(space.mp_action[mp]);
            transitions += 1;
            if obs.record(mp.into(), s2, tau) {
                fx.add_edge(mp, s2);
            }
            let next = space.succ(q, s2);
            if !fx.region.alive_state(next) {
                break;
            }
            cur = next;
        }
        episodes += 1;
        if episodes.is_multiple_of(cfg.ell.max(1)) {
            obs.update_posteriors();
        }
        curve.push(fx.region.wp_count);
        steps_at.push(transitions);
        progress.set(
            u64::from(episodes),
            Some(Detail::WpSize(u64::from(fx.region.wp_count))),
        );
    }
    obs.update_posteriors();
    Phase1 {
        region: fx.region,
        obs,
        per_model_pair: true,
        curve,
        steps_at,
        episodes,
        transitions,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::testkit::{counting_dkcba, exact_wp};
    use crate::smdp::sim::ModelSimulator;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand::seq::SliceRandom;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The incrementally maintained W_p^k equals the greatest fixpoint computed from
        /// scratch (`exact_wp` on the model cut down to the successors seen) after every
        /// new seen successor, on random models and random orders of observation; the
        /// per-model-pair live counts match the alive pairs.
        #[test]
        fn incremental_fixpoint_equals_the_one_from_scratch(
            seed in 0u64..1_000_000,
            n in 1usize..7,
            k in 0u32..4,
        ) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut m = crate::smdp::random::random_smdp(&mut rng, n, 3, 3);
            for l in m.labels.iter_mut() {
                for x in l.iter_mut() {
                    *x = ["a", "b", "c"][x[1..].parse::<usize>().unwrap()].to_string();
                }
            }
            let aut = counting_dkcba(k);
            let sim = ModelSimulator::new(m.clone(), 0);
            let space = Space::new(&sim, &aut);
            let mut fx = Fixpoint::new(&space);
            let mut edges: Vec<(ModelPair, usize, usize)> = Vec::new();
            let mut mp = ModelPair(0);
            for (s, cs) in m.choices.iter().enumerate() {
                for (ci, c) in cs.iter().enumerate() {
                    for oi in 0..c.outcomes.len() {
                        edges.push((mp, s, ci * 8 + oi));
                    }
                    mp.0 += 1;
                }
            }
            edges.shuffle(&mut rng);
            let mut seen = m.clone();
            for cs in seen.choices.iter_mut() {
                for c in cs.iter_mut() {
                    c.outcomes.clear();
                }
            }
            for &(mp, s, code) in &edges {
                let (ci, oi) = (code / 8, code % 8);
                let o = m.choices[s][ci].outcomes[oi].clone();
                let t = o.target;
                seen.choices[s][ci].outcomes.push(o);
                fx.add_edge(mp, t);
                let want = exact_wp(&seen, &aut);
                for (p, row) in space.all_model_pairs().zip(&want) {
                    let mut alive = 0;
                    for (q, &expected) in (0..space.nq).zip(row) {
                        let got = fx.region.alive_pair(space.pp(p, q));
                        prop_assert_eq!(got, expected, "pair {} q {}", p, q);
                        alive += got as u32;
                    }
                    prop_assert_eq!(fx.live[p], alive);
                }
            }
        }
    }
}
