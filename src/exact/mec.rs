//! Maximal end components of a product restricted to a set of states: the classic
//! refinement (SCCs of the graph of choices staying in the set, drop choices leaving
//! their SCC, drop states left without a choice, repeat). Interval iteration for
//! maximal reachability collapses them, so that its upper bound converges.

use crate::graph::{Csr, tarjan};
use crate::product::{ChoiceSet, ProdState, Product, StateVec};
use fixedbitset::FixedBitSet;

/// Maximal end components inside a state set.
#[derive(Clone, Debug)]
pub struct Mecs {
    /// MEC number of each product state (`u32::MAX` if in none), numbered by their
    /// smallest state.
    pub id: StateVec<u32>,
    /// Choices internal to their state's MEC (all successors inside it).
    pub internal: ChoiceSet,
    /// Number of MECs.
    pub count: u32,
}

/// The MECs of the sub-MDP on `within` (a choice belongs to it if its state and all
/// its successors are in `within`).
pub fn mecs(p: &Product, within: &FixedBitSet) -> Mecs {
    let n = p.num_states();
    let nodes: Vec<ProdState> = within.ones().map(ProdState::new).collect();
    let mut local = StateVec::filled(u32::MAX, n);
    for (i, &s) in nodes.iter().enumerate() {
        local[s] = i as u32;
    }
    let mut cand = within.clone();
    cand.grow(n);
    let mut allowed = ChoiceSet::with_capacity(p.num_choices());
    for &s in &nodes {
        for c in p.choices(s) {
            if p.succ_target[p.succs(c)]
                .iter()
                .all(|t| within.contains(t.index()))
            {
                allowed.insert(c);
            }
        }
    }
    let comp = loop {
        let mut g = Csr {
            start: Vec::with_capacity(nodes.len() + 1),
            adj: Vec::new(),
        };
        g.start.push(0);
        for &s in &nodes {
            if cand.contains(s.index()) {
                for c in p.choices(s) {
                    if allowed.contains(c) {
                        g.adj
                            .extend(p.succ_target[p.succs(c)].iter().map(|&t| local[t]));
                    }
                }
            }
            g.start.push(g.adj.len() as u32);
        }
        let (comp, _) = tarjan(&g);
        let mut changed = false;
        for &s in &nodes {
            if !cand.contains(s.index()) {
                continue;
            }
            let cs = comp[local[s] as usize];
            let mut any = false;
            for c in p.choices(s) {
                if !allowed.contains(c) {
                    continue;
                }
                let inside = p.succ_target[p.succs(c)]
                    .iter()
                    .all(|&t| cand.contains(t.index()) && comp[local[t] as usize] == cs);
                if inside {
                    any = true;
                } else {
                    allowed.set(c, false);
                    changed = true;
                }
            }
            if !any {
                cand.set(s.index(), false);
                changed = true;
            }
        }
        if !changed {
            break comp;
        }
    };
    let mut id = StateVec::filled(u32::MAX, n);
    let mut map = std::collections::HashMap::new();
    for &s in &nodes {
        if cand.contains(s.index()) {
            let c = comp[local[s] as usize];
            let next = map.len() as u32;
            id[s] = *map.entry(c).or_insert(next);
        }
    }
    let mut internal = ChoiceSet::with_capacity(p.num_choices());
    for &s in &nodes {
        if id[s] != u32::MAX {
            for c in p.choices(s) {
                if allowed.contains(c) {
                    internal.insert(c);
                }
            }
        }
    }
    Mecs {
        id,
        internal,
        count: map.len() as u32,
    }
}
