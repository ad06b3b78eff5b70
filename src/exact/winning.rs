//! The winning region W and the winning pairs W_p of the safety objective G ¬Acc⊗
//! (docs/semantics.md): the greatest fixpoint W = {s ∉ Acc⊗ | ∃ choice with every successor
//! in W}, computed by predecessor counting in time linear in the product's size.

use crate::product::{Predecessors, ProdChoice, ProdState, Product, StateVec};
use fixedbitset::FixedBitSet;

/// The winning region and pairs of a product.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Winning {
    /// W, over product states.
    pub states: FixedBitSet,
    /// W_p, over product choices: the choice's state is in W and all its successors are.
    pub pairs: FixedBitSet,
}

impl Winning {
    /// Whether choice `c` is in W_p (a member of A_φ of its state).
    #[inline]
    pub fn allows(&self, c: ProdChoice) -> bool {
        self.pairs.contains(c.index())
    }
}

/// States removed from W between two progress reports (about).
const PROGRESS_EVERY: u64 = 1 << 16;

/// W and W_p by predecessor counting: a choice dies the first time one of its
/// successors leaves W; a state leaves W when its last live choice dies.
pub fn winning(p: &Product) -> Winning {
    let pred = Predecessors::new(p);
    winning_with(p, &pred)
}

/// [`winning`] with a precomputed predecessor relation.
pub(crate) fn winning_with(p: &Product, pred: &Predecessors) -> Winning {
    let n = p.num_states();
    let owner = &pred.owner;
    let mut live: StateVec<u32> = p.states().map(|s| p.choices(s).len() as u32).collect();
    let mut in_w = FixedBitSet::with_capacity(n);
    in_w.insert_range(..);
    let mut dead = FixedBitSet::with_capacity(p.num_choices());
    let mut queue: Vec<ProdState> = Vec::new();
    let progress = crate::progress::start(crate::progress::Task::Winning, None);
    let (mut removed, mut report_at) = (0u64, PROGRESS_EVERY);
    for s in p.states() {
        if p.is_rejecting(s) || live[s] == 0 {
            in_w.set(s.index(), false);
            queue.push(s);
        }
    }
    removed += queue.len() as u64;
    while let Some(t) = queue.pop() {
        if removed >= report_at {
            progress.set(removed, None);
            report_at = removed + PROGRESS_EVERY;
        }
        for &c in pred.of(t) {
            if dead.put(c.index()) {
                continue;
            }
            let s = owner[c];
            live[s] -= 1;
            if live[s] == 0 && in_w.contains(s.index()) {
                in_w.set(s.index(), false);
                queue.push(s);
                removed += 1;
            }
        }
    }
    progress.finish(removed, None);
    let mut pairs = FixedBitSet::with_capacity(p.num_choices());
    for (c, &s) in owner.iter().enumerate() {
        if !dead.contains(c) && in_w.contains(s.index()) {
            pairs.insert(c);
        }
    }
    Winning {
        states: in_w,
        pairs,
    }
}
