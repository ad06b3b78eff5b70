//! The paper's Algorithm 1 (phase 1): Q on the product initialised to −1 on Acc⊗ and 0
//! elsewhere; W^k = states with a pair of Q = 0, W_p^k = pairs with Q = 0, with a sticky
//! dead flag (a negative Q halved towards 0 would round to −0.0 == 0 and come back);
//! π_ex = π_W⊥ on ∂W^k and π_ent elsewhere; episodes start in ∂W^k computed on the
//! estimated support (the successors seen), or while ∂W^k is empty in a state of W^k
//! with an alive pair never tried (else anywhere in W^k); an episode
//! ends on leaving W^k or after `max_steps`; data of pairs leaving W_p^k is dropped;
//! posteriors (here: the exploration scores) are updated every ℓ episodes. The posterior
//! is per product pair, as in the paper.

use super::Phase1;
use super::config::LearnConfig;
use super::data::Observations;
use super::explore::softmax_pick;
use super::region::Region;
use super::space::{IndexSet, PairKey, ProdPair, Ps, Space};
use crate::ids::IdVec;
use crate::progress::{Detail, Handle};
use crate::smdp::sim::Simulator;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

struct State<'a> {
    space: &'a Space,
    region: Region,
    q: IdVec<ProdPair, f64>,
    obs: Observations<PairKey>,
    /// Per product state, the product pairs that have it as a seen successor.
    rev: IdVec<Ps, Vec<ProdPair>>,
    /// Per product state, the number of (alive pair, seen successor outside W^k).
    bnd: IdVec<Ps, u32>,
    boundary: IndexSet<Ps>,
    alive: IndexSet<Ps>,
    /// Per product state, alive pairs never tried.
    untried: IdVec<Ps, u32>,
    /// Usable states of W^k with an alive pair never tried.
    fresh: IndexSet<Ps>,
}

impl State<'_> {
    fn usable(&self, ps: Ps) -> bool {
        self.space.allowed.contains(ps) && self.region.alive_state(ps)
    }
    fn kill(&mut self, pp: ProdPair) {
        let sp = self.space;
        let ps = sp.pair_state(pp);
        let (_, q) = sp.split(ps);
        let out = self
            .obs
            .succs(pp.into())
            .iter()
            .filter(|s| !self.region.alive_state(sp.succ(q, s.target)))
            .count() as u32;
        self.bnd[ps] -= out;
        if self.bnd[ps] == 0 {
            self.boundary.remove(ps);
        }
        self.obs.clear(pp.into());
        if self.region.kill(sp, pp) {
            self.alive.remove(ps);
            self.fresh.remove(ps);
            self.boundary.remove(ps);
            for i in 0..self.rev[ps].len() {
                let p = self.rev[ps][i];
                if self.region.alive_pair(p) {
                    let pred = sp.pair_state(p);
                    self.bnd[pred] += 1;
                    if self.usable(pred) {
                        self.boundary.insert(pred);
                    }
                }
            }
        }
    }
    /// Σ over seen successors outside W^k of T̃(s'|s,a).
    fn mass_out(&self, pp: ProdPair, q: u32) -> f64 {
        let t = self.obs.t_tilde(pp.into());
        t.iter()
            .filter(|(s2, _)| !self.region.alive_state(self.space.succ(q, *s2)))
            .map(|(_, p)| p)
            .sum()
    }
}

/// Phase 1 with the paper's learner.
pub fn run(
    sim: &mut impl Simulator,
    space: &Space,
    cfg: &LearnConfig,
    rng: &mut ChaCha8Rng,
    progress: &Handle,
) -> Phase1 {
    let region = Region::new(space);
    let mut q = IdVec::filled(0.0, space.num_pairs());
    for pp in region.dead.iter() {
        q[pp] = -1.0;
    }
    let mut alive = IndexSet::new(space.num_states());
    for ps in space.allowed.iter() {
        if region.alive_state(ps) {
            alive.insert(ps);
        }
    }
    let mut fresh = IndexSet::new(space.num_states());
    for &ps in alive.items() {
        fresh.insert(ps);
    }
    let untried = region.alive_count.clone();
    let mut st = State {
        space,
        region,
        q,
        obs: Observations::new(space.num_pairs(), cfg.t_prior, cfg.d_prior),
        rev: IdVec::filled(Vec::new(), space.num_states()),
        bnd: IdVec::filled(0, space.num_states()),
        boundary: IndexSet::new(space.num_states()),
        alive,
        untried,
        fresh,
    };
    let mut curve = vec![st.region.wp_count];
    let mut steps_at = vec![0u64];
    let (mut transitions, mut episodes) = (0u64, 0u32);
    let (mut acts, mut scores) = (Vec::new(), Vec::new());
    let r_acc = (1.0 - cfg.gamma_acc) * cfg.r_n;
    while episodes < cfg.episodes {
        let pool = if !st.boundary.is_empty() {
            &st.boundary
        } else if !st.fresh.is_empty() {
            &st.fresh
        } else {
            &st.alive
        };
        if pool.is_empty() {
            break;
        }
        let mut cur = pool.items()[rng.random_range(0..pool.len())];
        sim.reset(space.split(cur).0);
        let mut last: Option<(ProdPair, Ps)> = None;
        for _ in 0..cfg.max_steps {
            let (s, qa) = space.split(cur);
            let on_boundary = st.boundary.contains(cur);
            acts.clear();
            scores.clear();
            for mp in space.model_pairs(s) {
                let pp = space.pp(mp, qa);
                if st.region.alive_pair(pp) {
                    acts.push(pp);
                    scores.push(if on_boundary {
                        st.mass_out(pp, qa)
                    } else {
                        st.obs.score(pp.into())
                    });
                }
            }
            let beta = if on_boundary {
                cfg.beta_out
            } else {
                cfg.beta_ent
            };
            let pp = acts[softmax_pick(&scores, beta, rng)];
            let (mp, _) = space.split_pair(pp);
            let (s2, tau) = sim.step(space.mp_action[mp]);
            transitions += 1;
            let next = space.succ(qa, s2);
            if st.obs.total(pp.into()) == 0 {
                st.untried[cur] -= 1;
                if st.untried[cur] == 0 {
                    st.fresh.remove(cur);
                }
            }
            if st.obs.record(pp.into(), s2, tau) {
                st.rev[next].push(pp);
                if !st.region.alive_state(next) {
                    st.bnd[cur] += 1;
                }
            }
            if !st.region.alive_state(next) {
                last = Some((pp, next));
                break;
            }
            cur = next;
        }
        // Function 2 on the episode's transitions: inside W^k the target
        // r + max Q(s') is 0 = Q, so only the transition leaving W^k changes Q.
        if let Some((pp, next)) = last {
            let r = if space.rejecting(next) { r_acc } else { 0.0 };
            let (s2, q2) = space.split(next);
            let max_next = space
                .model_pairs(s2)
                .map(|mp| st.q[space.pp(mp, q2)])
                .fold(f64::NEG_INFINITY, f64::max);
            let qi = &mut st.q[pp];
            *qi = (1.0 - cfg.alpha_q) * *qi + cfg.alpha_q * (r + max_next);
            if *qi < 0.0 {
                st.kill(pp);
            }
        }
        episodes += 1;
        if episodes.is_multiple_of(cfg.ell.max(1)) {
            st.obs.update_posteriors();
        }
        curve.push(st.region.wp_count);
        steps_at.push(transitions);
        progress.set(
            u64::from(episodes),
            Some(Detail::WpSize(u64::from(st.region.wp_count))),
        );
    }
    st.obs.update_posteriors();
    Phase1 {
        region: st.region,
        obs: st.obs,
        per_model_pair: false,
        curve,
        steps_at,
        episodes,
        transitions,
    }
}
