//! TGBA → state-based Büchi automaton by the counter ("level") construction of
//! Gastin & Oddoux (CAV 2001), Sect. 5, made SCC-aware as in Spot's degeneralisation
//! (Babiak et al., TACAS 2013): inside an SCC the counter runs only over the acceptance
//! sets that some edge of that SCC misses; an SCC that cannot be accepting gets one
//! non-accepting level; and on entering an SCC the level may be chosen freely (every
//! choice is sound, since a run crosses SCCs finitely often), here a fixed entry level
//! or the level at which the state was first reached (Spot's "level cache").

use std::collections::HashMap;

use super::gba::{TState, Tgba};
use crate::automata::nba::Nba;
use crate::automata::{Cube, Guard};
use crate::ids::IdVec;

/// Where the counter starts when a run enters an SCC.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entry {
    /// Level 0 (nothing seen yet).
    Bottom,
    /// The accepting level.
    Top,
}

/// Options of one degeneralisation run.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Entry level of an SCC when no level is cached for the state.
    pub entry: Entry,
    /// Count the acceptance sets in reverse order.
    pub reverse: bool,
}

struct SccInfo {
    /// SCC of each TGBA state.
    scc: IdVec<TState, usize>,
    /// Per SCC: the ordered sets the counter runs over, or `None` when the SCC cannot
    /// host an accepting run.
    sets: Vec<Option<Vec<u32>>>,
    /// Per SCC: it has no internal edge, so a run visits it at most once and the
    /// acceptance of its states does not matter.
    trivial: Vec<bool>,
}

fn scc_info(g: &Tgba, reverse: bool) -> SccInfo {
    let (scc, comps) = g.sccs();
    let mut sets = Vec::with_capacity(comps.len());
    let mut trivial = Vec::with_capacity(comps.len());
    for comp in &comps {
        trivial.push(comp.internal.is_empty());
        // Every set must be hit by some internal edge, else no accepting run stays here.
        if !comp.can_accept(g.num_sets) {
            sets.push(None);
            continue;
        }
        let mut rel: Vec<u32> = (0..g.num_sets)
            .filter(|&k| {
                comp.internal
                    .iter()
                    .any(|e| e.rej.binary_search(&k).is_ok())
            })
            .collect();
        if reverse {
            rel.reverse();
        }
        sets.push(Some(rel));
    }
    SccInfo { scc, sets, trivial }
}

/// The degeneralised automaton: reachable (state, level) pairs; edges with the same
/// target merged into one guard.
pub fn degeneralise(g: &Tgba, aps: &[String], opt: Options) -> Nba {
    let info = scc_info(g, opt.reverse);
    let top = |s: TState| -> u32 {
        match &info.sets[info.scc[s]] {
            Some(r) => r.len() as u32,
            None => 0,
        }
    };
    let entry = |s: TState| match opt.entry {
        Entry::Bottom => 0,
        Entry::Top => top(s),
    };
    let mut ids: HashMap<(TState, u32), u32> = HashMap::new();
    let mut cache: HashMap<TState, u32> = HashMap::new();
    let init = (TState(0), entry(TState(0)));
    let mut pairs: Vec<(TState, u32)> = vec![init];
    ids.insert(init, 0);
    cache.insert(TState(0), init.1);
    let mut edges: Vec<Vec<(Guard, u32)>> = Vec::new();
    let mut next = 0;
    while next < pairs.len() {
        let (s, i) = pairs[next];
        let c = info.scc[s];
        let mut out: Vec<(u32, Vec<Cube>)> = Vec::new();
        for e in &g.edges[s] {
            let j = if info.scc[e.to] == c {
                match &info.sets[c] {
                    None => 0,
                    Some(order) => {
                        let r = order.len() as u32;
                        let mut j = if i == r { 0 } else { i };
                        while j < r && e.rej.binary_search(&order[j as usize]).is_err() {
                            j += 1;
                        }
                        j
                    }
                }
            } else {
                *cache.entry(e.to).or_insert_with(|| entry(e.to))
            };
            let key = (e.to, j);
            cache.entry(e.to).or_insert(j);
            let id = match ids.get(&key) {
                Some(&id) => id,
                None => {
                    let id = pairs.len() as u32;
                    ids.insert(key, id);
                    pairs.push(key);
                    id
                }
            };
            match out.iter_mut().find(|(t, _)| *t == id) {
                Some((_, cs)) => cs.extend(e.guard.cubes.iter().copied()),
                None => out.push((id, e.guard.cubes.clone())),
            }
        }
        edges.push(
            out.into_iter()
                .map(|(t, cubes)| (super::guards::simplify(&Guard { cubes }), t))
                .collect(),
        );
        next += 1;
    }
    Nba {
        aps: aps.to_vec(),
        initial: 0,
        accepting: pairs
            .iter()
            .map(|&(s, i)| {
                let c = info.scc[s];
                if info.trivial[c] {
                    // Visited at most once: mark it so that simulation can merge it best.
                    opt.entry == Entry::Top
                } else {
                    info.sets[c].is_some() && i == top(s)
                }
            })
            .collect(),
        edges,
    }
}
