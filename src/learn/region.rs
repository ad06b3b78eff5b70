//! The estimated winning region during phase 1: W_p^k as a set of alive product pairs
//! (dead is sticky: a pair once removed never returns), W^k as the non-rejecting states
//! with an alive pair, and |W_p^k| counted over the usable states.

use super::space::{ProdPair, Ps, Space};
use crate::ids::{IdSet, IdVec, indices};
use crate::smdp::StateId;

/// W^k and W_p^k.
#[derive(Clone, Debug)]
pub struct Region {
    /// Dead product pairs (the sticky dead flag).
    pub dead: IdSet<ProdPair>,
    /// Alive pairs per product state (0 for Acc⊗).
    pub alive_count: IdVec<Ps, u32>,
    /// |W_p^k| over the usable product states.
    pub wp_count: u32,
}

impl Region {
    /// W^0 = S⊗ \ Acc⊗, W_p^0 = every pair of it (the paper's Q⁰ = 0 there).
    pub fn new(space: &Space) -> Region {
        let mut dead = IdSet::with_capacity(space.num_pairs());
        let mut alive_count = IdVec::filled(0u32, space.num_states());
        let mut wp_count = 0;
        for s in indices::<StateId>(space.ns as usize) {
            for q in 0..space.nq {
                let ps = space.ps(s, q);
                let n = space.model_pairs(s).len() as u32;
                if q == space.sink {
                    for mp in space.model_pairs(s) {
                        dead.insert(space.pp(mp, q));
                    }
                } else {
                    alive_count[ps] = n;
                    if space.allowed.contains(ps) {
                        wp_count += n;
                    }
                }
            }
        }
        Region {
            dead,
            alive_count,
            wp_count,
        }
    }
    /// Whether product pair `pp` is in W_p^k.
    #[inline]
    pub fn alive_pair(&self, pp: ProdPair) -> bool {
        !self.dead.contains(pp)
    }
    /// Whether product state `ps` is in W^k.
    #[inline]
    pub fn alive_state(&self, ps: Ps) -> bool {
        self.alive_count[ps] > 0
    }
    /// Removes `pp` from W_p^k; true if its state thereby left W^k.
    pub fn kill(&mut self, space: &Space, pp: ProdPair) -> bool {
        if self.dead.put(pp) {
            return false;
        }
        let ps = space.pair_state(pp);
        if space.allowed.contains(ps) {
            self.wp_count -= 1;
        }
        self.alive_count[ps] -= 1;
        self.alive_count[ps] == 0
    }
}
