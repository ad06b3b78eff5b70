//! Qualitative graph analysis for reachability: the states that can reach a target
//! at all (Prob0E's complement) and those that reach it almost surely under some
//! policy (Prob1E, the standard nested fixpoint), with an almost-surely-reaching
//! choice per Prob1E state.

use crate::product::{ChoiceSet, Predecessors, ProdChoice, ProdState, Product, StateVec};
use fixedbitset::FixedBitSet;

/// States from which `target` is reachable with positive probability under some
/// policy: backward reachability over every choice.
pub(crate) fn can_reach(pred: &Predecessors, target: &FixedBitSet) -> FixedBitSet {
    let owner = &pred.owner;
    let mut seen = target.clone();
    seen.grow(pred.start.len() - 1);
    let mut stack: Vec<ProdState> = target.ones().map(ProdState::new).collect();
    while let Some(t) = stack.pop() {
        for &c in pred.of(t) {
            let s = owner[c];
            if !seen.put(s.index()) {
                stack.push(s);
            }
        }
    }
    seen
}

/// The almost-sure reachability region of `target` (Prob1E) and, for each of its
/// states outside `target`, a choice that keeps the play inside the region and has a
/// successor strictly closer to `target` (an attractor rank), so that following these
/// choices reaches `target` with probability 1.
pub(crate) struct Prob1 {
    /// States reaching `target` almost surely under some policy (includes `target`).
    pub states: FixedBitSet,
    /// The ranked choice of each state in `states \ target`; `None` elsewhere.
    pub choice: StateVec<Option<ProdChoice>>,
}

/// Prob1E by the nested fixpoint νU. μR. target ∪ {s ∈ U | ∃c: succ(c) ⊆ U, succ(c) ∩ R ≠ ∅},
/// starting from U = `can` (the states that can reach `target`, [`can_reach`]); each
/// inner least fixpoint is a backward search, linear in the product: a choice reached
/// through several of its successors has its successors scanned once per round (a
/// choice leaving U stays so for the round; one staying in U puts its state into R).
pub(crate) fn prob1e(
    p: &Product,
    pred: &Predecessors,
    target: &FixedBitSet,
    can: &FixedBitSet,
) -> Prob1 {
    let owner = &pred.owner;
    let n = p.num_states();
    let mut u = can.clone();
    loop {
        let mut r = target.clone();
        r.grow(n);
        let mut leaves = ChoiceSet::with_capacity(p.num_choices());
        let mut choice: StateVec<Option<ProdChoice>> = StateVec::filled(None, n);
        let mut stack: Vec<ProdState> = target.ones().map(ProdState::new).collect();
        // BFS order (queue) gives shortest attractor ranks; a stack would also be sound.
        let mut head = 0;
        while head < stack.len() {
            let t = stack[head];
            head += 1;
            for &c in pred.of(t) {
                let s = owner[c];
                if r.contains(s.index()) || !u.contains(s.index()) || leaves.contains(c) {
                    continue;
                }
                let stays = p.succ_target[p.succs(c)]
                    .iter()
                    .all(|t| u.contains(t.index()));
                if stays {
                    r.insert(s.index());
                    choice[s] = Some(c);
                    stack.push(s);
                } else {
                    leaves.insert(c);
                }
            }
        }
        if r == u {
            return Prob1 { states: u, choice };
        }
        u = r;
    }
}
