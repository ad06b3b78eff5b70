//! Reductions of the TGBA before degeneralisation, all language-preserving: removal of
//! states that cannot reach an accepting SCC, quotient by mutual direct simulation with
//! transition marks (an edge is matched by edges in at least the same acceptance sets),
//! and removal of letters from edges dominated by an edge to a simulating state with at
//! least its marks. Spot does the same on its TGBA (Babiak et al., TACAS 2013).

use fixedbitset::FixedBitSet;

use super::gba::{Edge, TState, Tgba};
use super::guards::{cube_implies_cubes, guard_implies, guard_minus, simplify};
use super::vwaa::subset;
use crate::automata::{Cube, Guard};
use crate::ids::{IdSet, IdVec};

/// Merges edges with the same target and marks; drops false guards.
fn merge(es: Vec<Edge>) -> Vec<Edge> {
    let mut out: Vec<Edge> = Vec::new();
    for e in es {
        match out.iter_mut().find(|o| o.to == e.to && o.rej == e.rej) {
            Some(o) => o.guard.cubes.extend(e.guard.cubes),
            None => out.push(e),
        }
    }
    for o in &mut out {
        o.guard = simplify(&o.guard);
    }
    out.retain(|o| !o.guard.is_false());
    out
}

/// Keeps the states reachable from 0 that can reach an SCC where every acceptance set
/// is hit by an internal edge; renumbers breadth-first from 0.
fn remove_useless(g: &Tgba) -> Tgba {
    let n = g.edges.len();
    let (_, comps) = g.sccs();
    let mut useful: IdSet<TState> = IdSet::with_capacity(n);
    for comp in comps.iter().filter(|c| c.can_accept(g.num_sets)) {
        for &v in &comp.states {
            useful.insert(v);
        }
    }
    let mut preds: IdVec<TState, Vec<TState>> = IdVec::filled(Vec::new(), n);
    for (s, es) in g.edges.iter_enumerated() {
        for e in es {
            preds[e.to].push(s);
        }
    }
    let mut stack: Vec<TState> = useful.iter().collect();
    while let Some(q) = stack.pop() {
        for &p in &preds[q] {
            if !useful.put(p) {
                stack.push(p);
            }
        }
    }
    if n == 0 || !useful.contains(TState(0)) {
        return Tgba {
            num_sets: g.num_sets,
            edges: vec![Vec::new()].into(),
        };
    }
    let mut id: IdVec<TState, Option<TState>> = IdVec::filled(None, n);
    let mut order = vec![TState(0)];
    id[TState(0)] = Some(TState(0));
    let mut i = 0;
    while i < order.len() {
        for e in &g.edges[order[i]] {
            let t = e.to;
            if useful.contains(t) && id[t].is_none() {
                id[t] = Some(TState::new(order.len()));
                order.push(t);
            }
        }
        i += 1;
    }
    Tgba {
        num_sets: g.num_sets,
        edges: order
            .iter()
            .map(|&q| {
                merge(
                    g.edges[q]
                        .iter()
                        .filter_map(|e| {
                            id[e.to].map(|to| Edge {
                                guard: e.guard.clone(),
                                to,
                                rej: e.rej.clone(),
                            })
                        })
                        .collect(),
                )
            })
            .collect(),
    }
}

/// `sim[q]` holds r when r simulates q: every q-edge `(α, q', M)` is covered, letter by
/// letter, by r-edges `(β, r', R)` with `R ⊆ M` (at least the same sets) and q' ≤ r'.
fn simulation(g: &Tgba) -> Vec<FixedBitSet> {
    let n = g.edges.len();
    let sim: Vec<FixedBitSet> = (0..n)
        .map(|_| {
            let mut s = FixedBitSet::with_capacity(n);
            s.insert_range(..);
            s
        })
        .collect();
    let preds = super::reduce::predecessors(
        n,
        g.edges
            .iter_enumerated()
            .flat_map(|(q, es)| es.iter().map(move |e| (q.index(), e.to.index()))),
    );
    let mut cover: Vec<Cube> = Vec::new();
    super::reduce::refine(sim, &preds, |sim, q, r| {
        g.edges[TState::new(q)].iter().all(|e| {
            cover.clear();
            cover.extend(
                g.edges[TState::new(r)]
                    .iter()
                    .filter(|f| subset(&f.rej, &e.rej) && sim[e.to.index()].contains(f.to.index()))
                    .flat_map(|f| f.guard.cubes.iter().copied()),
            );
            e.guard.cubes.iter().all(|&c| cube_implies_cubes(c, &cover))
        })
    })
}

fn quotient(g: &Tgba, sim: &[FixedBitSet]) -> Option<Tgba> {
    let n = g.edges.len();
    let mut class: IdVec<TState, Option<TState>> = IdVec::filled(None, n);
    let mut count = 0usize;
    for q in 0..n {
        if class[TState::new(q)].is_some() {
            continue;
        }
        for r in q..n {
            let rs = TState::new(r);
            if class[rs].is_none() && sim[q].contains(r) && sim[r].contains(q) {
                class[rs] = Some(TState::new(count));
            }
        }
        count += 1;
    }
    if count == n {
        return None;
    }
    let class: IdVec<TState, TState> = class
        .into_iter()
        .map(|c| c.expect("every state has a class"))
        .collect();
    let mut edges: IdVec<TState, Vec<Edge>> = IdVec::filled(Vec::new(), count);
    for (q, es) in g.edges.iter_enumerated() {
        for e in es {
            edges[class[q]].push(Edge {
                guard: e.guard.clone(),
                to: class[e.to],
                rej: e.rej.clone(),
            });
        }
    }
    // Keep the initial state at 0.
    let c0 = class[TState(0)];
    edges.swap(0, c0.index());
    let swap = |t: TState| {
        if t == TState(0) {
            c0
        } else if t == c0 {
            TState(0)
        } else {
            t
        }
    };
    for es in edges.iter_mut() {
        for e in es.iter_mut() {
            e.to = swap(e.to);
        }
    }
    Some(Tgba {
        num_sets: g.num_sets,
        edges: edges.into_iter().map(merge).collect(),
    })
}

/// Drops the letters of each edge `(α, t, M)` covered by sibling edges `(β, u, R)` that
/// dominate it strictly: t ≤ u and `R ⊆ M`, not both ways.
fn prune(g: &mut Tgba, sim: &[FixedBitSet]) -> bool {
    let mut changed = false;
    for q in 0..g.edges.len() {
        let es = &g.edges[TState::new(q)];
        let geq = |a: &Edge, b: &Edge| {
            // b dominates a
            sim[a.to.index()].contains(b.to.index()) && subset(&b.rej, &a.rej)
        };
        let mut new = Vec::with_capacity(es.len());
        let mut touched = false;
        for (i, e) in es.iter().enumerate() {
            let cover: Vec<Cube> = es
                .iter()
                .enumerate()
                .filter(|(j, f)| *j != i && geq(e, f) && !geq(f, e))
                .flat_map(|(_, f)| f.guard.cubes.iter().copied())
                .collect();
            if cover.is_empty() {
                new.push(e.clone());
                continue;
            }
            let rest = guard_minus(&e.guard, &Guard { cubes: cover });
            if !guard_implies(&e.guard, &rest) {
                touched = true;
            }
            if !rest.is_false() {
                new.push(Edge {
                    guard: rest,
                    to: e.to,
                    rej: e.rej.clone(),
                });
            }
        }
        if touched {
            changed = true;
            g.edges[TState::new(q)] = merge(new);
        }
    }
    changed
}

/// Whether the TGBA accepts no word (no accepting SCC reachable from state 0).
pub fn is_empty(g: &Tgba) -> bool {
    let r = remove_useless(g);
    r.edges.len() == 1 && r.edges[TState(0)].is_empty()
}

/// A state's outgoing edges as (target class, missed sets, guard), sorted.
type Signature = Vec<(TState, Vec<u32>, Guard)>;

/// Quotient by a bisimulation found by signature refinement: states whose edges reach
/// the same classes with the same marks and (syntactically) the same guards are merged.
/// Cheap (no implication checks), it shrinks the TGBA before the quadratic simulation.
fn bisimulation_quotient(g: &Tgba) -> Tgba {
    use std::collections::HashMap;
    let n = g.edges.len();
    let mut class: IdVec<TState, TState> = IdVec::filled(TState(0), n);
    let mut count = 1usize;
    loop {
        // Keyed by the old class too, so each round refines the last one and an
        // unchanged count means a stable partition.
        let mut ids: HashMap<(TState, Signature), TState> = HashMap::new();
        let mut next: IdVec<TState, TState> = IdVec::filled(TState(0), n);
        for (q, es) in g.edges.iter_enumerated() {
            let mapped: Vec<Edge> = es
                .iter()
                .map(|e| Edge {
                    guard: e.guard.clone(),
                    to: class[e.to],
                    rej: e.rej.clone(),
                })
                .collect();
            let mut sig: Signature = merge(mapped)
                .into_iter()
                .map(|e| (e.to, e.rej, e.guard))
                .collect();
            sig.sort();
            let len = TState::new(ids.len());
            next[q] = *ids.entry((class[q], sig)).or_insert(len);
        }
        let new_count = ids.len();
        class = next;
        if new_count == count {
            break;
        }
        count = new_count;
    }
    if count == n {
        return g.clone();
    }
    // Classes are numbered by first member, so the initial state's class is 0 only if
    // renumbered: map class ids in order of first appearance starting from state 0.
    let mut renum: IdVec<TState, Option<TState>> = IdVec::filled(None, count);
    let mut k = 0u32;
    for &c in &class {
        if renum[c].is_none() {
            renum[c] = Some(TState(k));
            k += 1;
        }
    }
    let renum: IdVec<TState, TState> = renum
        .into_iter()
        .map(|c| c.expect("every class has a member"))
        .collect();
    let mut edges: IdVec<TState, Vec<Edge>> = IdVec::filled(Vec::new(), count);
    let mut done: IdSet<TState> = IdSet::with_capacity(count);
    for (q, es) in g.edges.iter_enumerated() {
        let c = renum[class[q]];
        if done.put(c) {
            continue;
        }
        edges[c] = merge(
            es.iter()
                .map(|e| Edge {
                    guard: e.guard.clone(),
                    to: renum[class[e.to]],
                    rej: e.rej.clone(),
                })
                .collect(),
        );
    }
    Tgba {
        num_sets: g.num_sets,
        edges,
    }
}

/// All TGBA reductions to a fixpoint.
pub fn reduce(g: &Tgba) -> Tgba {
    let start = remove_useless(&bisimulation_quotient(&remove_useless(g)));
    super::reduce::to_fixpoint(start, simulation, quotient, prune, remove_useless)
}
