//! Language-preserving reductions of state-based Büchi automata: removal of useless
//! states, quotient by mutual direct simulation, and removal of edges to "little
//! brothers" (Somenzi & Bloem, CAV 2000; Bustan & Grumberg 2003), with edges to the same
//! target merged into one simplified guard.

use crate::graph::{Csr, components, is_cyclic};
use fixedbitset::FixedBitSet;

use super::guards::{cube_implies_cubes, guard_implies, guard_minus, simplify};
use crate::automata::nba::Nba;
use crate::automata::{Cube, Guard};

/// The automaton with no run: one non-accepting initial state and no edge.
pub fn empty(aps: &[String]) -> Nba {
    Nba {
        aps: aps.to_vec(),
        initial: 0,
        accepting: vec![false],
        edges: vec![vec![]],
    }
}

/// Keeps only states reachable from the initial state that can reach an accepting
/// cycle; renumbers them in breadth-first order from the initial state.
pub(crate) fn remove_useless(a: &Nba) -> Nba {
    let n = a.num_states();
    let g = Csr::from_fn(n, |q| a.edges[q].iter().map(|&(_, t)| t));
    // Good: in a non-trivial SCC that holds an accepting state.
    let mut good = FixedBitSet::with_capacity(n);
    for scc in components(&g).1 {
        if is_cyclic(&g, &scc) && scc.iter().any(|&v| a.accepting[v as usize]) {
            for v in scc {
                good.insert(v as usize);
            }
        }
    }
    // Useful: can reach a good state (backward search).
    let mut preds: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (q, es) in a.edges.iter().enumerate() {
        for (_, t) in es {
            preds[*t as usize].push(q as u32);
        }
    }
    let mut useful = good.clone();
    let mut stack: Vec<usize> = good.ones().collect();
    while let Some(q) = stack.pop() {
        for &p in &preds[q] {
            if !useful.contains(p as usize) {
                useful.insert(p as usize);
                stack.push(p as usize);
            }
        }
    }
    if !useful.contains(a.initial as usize) {
        return empty(&a.aps);
    }
    // Renumber reachable useful states in BFS order.
    let mut id = vec![u32::MAX; n];
    let mut order = vec![a.initial as usize];
    id[a.initial as usize] = 0;
    let mut i = 0;
    while i < order.len() {
        let q = order[i];
        for (_, t) in &a.edges[q] {
            let t = *t as usize;
            if useful.contains(t) && id[t] == u32::MAX {
                id[t] = order.len() as u32;
                order.push(t);
            }
        }
        i += 1;
    }
    Nba {
        aps: a.aps.clone(),
        initial: 0,
        accepting: order.iter().map(|&q| a.accepting[q]).collect(),
        edges: order
            .iter()
            .map(|&q| {
                a.edges[q]
                    .iter()
                    .filter(|(_, t)| id[*t as usize] != u32::MAX)
                    .map(|(g, t)| (g.clone(), id[*t as usize]))
                    .collect()
            })
            .collect(),
    }
}

/// The direct simulation preorder: `sim[q]` holds r when r simulates q (r accepting
/// whenever q is, and every q-edge is matched letter by letter by r-edges into states
/// simulating the q-successor). Greatest fixpoint by refinement.
pub(crate) fn direct_simulation(a: &Nba) -> Vec<FixedBitSet> {
    let n = a.num_states();
    let sim: Vec<FixedBitSet> = (0..n)
        .map(|q| {
            let mut s = FixedBitSet::with_capacity(n);
            for r in 0..n {
                if !a.accepting[q] || a.accepting[r] {
                    s.insert(r);
                }
            }
            s
        })
        .collect();
    let preds = predecessors(
        n,
        (0..n).flat_map(|q| a.edges[q].iter().map(move |(_, t)| (q, *t as usize))),
    );
    let mut cover: Vec<Cube> = Vec::new();
    refine(sim, &preds, |sim, q, r| {
        a.edges[q].iter().all(|(alpha, q2)| {
            cover.clear();
            cover.extend(
                a.edges[r]
                    .iter()
                    .filter(|(_, r2)| sim[*q2 as usize].contains(*r2 as usize))
                    .flat_map(|(b, _)| b.cubes.iter().copied()),
            );
            alpha.cubes.iter().all(|&c| cube_implies_cubes(c, &cover))
        })
    })
}

/// The greatest simulation below `sim`: removes r from `sim[q]` while `simulates(sim,
/// q, r)` fails, until nothing changes (q ≠ r). `preds[q]` lists the states with an
/// edge to q: when r leaves `sim[q]`, only the pairs (p, s) with p → q and s → r can
/// stop holding, so only those are checked again (a worklist, not rounds over all n²
/// pairs; the fixpoint is the same).
pub(super) fn refine(
    mut sim: Vec<FixedBitSet>,
    preds: &[Vec<u32>],
    mut simulates: impl FnMut(&[FixedBitSet], usize, usize) -> bool,
) -> Vec<FixedBitSet> {
    let n = sim.len();
    let mut queued = FixedBitSet::with_capacity(n * n);
    let mut work: Vec<(u32, u32)> = Vec::new();
    for (q, row) in sim.iter().enumerate() {
        for r in row.ones() {
            if q != r {
                queued.insert(q * n + r);
                work.push((q as u32, r as u32));
            }
        }
    }
    while let Some((q, r)) = work.pop() {
        let (q, r) = (q as usize, r as usize);
        queued.set(q * n + r, false);
        if !sim[q].contains(r) || simulates(&sim, q, r) {
            continue;
        }
        sim[q].set(r, false);
        for &p in &preds[q] {
            for &s in &preds[r] {
                let (p, s) = (p as usize, s as usize);
                if p != s && sim[p].contains(s) && !queued.put(p * n + s) {
                    work.push((p as u32, s as u32));
                }
            }
        }
    }
    sim
}

/// Per state, the states with an edge to it (each once).
pub(super) fn predecessors(n: usize, edges: impl Iterator<Item = (usize, usize)>) -> Vec<Vec<u32>> {
    let mut preds: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (from, to) in edges {
        preds[to].push(from as u32);
    }
    for p in &mut preds {
        p.sort_unstable();
        p.dedup();
    }
    preds
}

/// Groups edges by target (OR of guards), simplifies guards, drops false ones.
pub(crate) fn merge_edges(es: Vec<(Guard, u32)>) -> Vec<(Guard, u32)> {
    let mut by: Vec<(u32, Vec<Cube>)> = Vec::new();
    for (g, t) in es {
        match by.iter_mut().find(|(u, _)| *u == t) {
            Some((_, cs)) => cs.extend(g.cubes),
            None => by.push((t, g.cubes)),
        }
    }
    by.into_iter()
        .map(|(t, cubes)| (simplify(&Guard { cubes }), t))
        .filter(|(g, _)| !g.is_false())
        .collect()
}

/// Quotient by mutual simulation; `None` when every class is a singleton.
fn quotient(a: &Nba, sim: &[FixedBitSet]) -> Option<Nba> {
    let n = a.num_states();
    let mut class = vec![u32::MAX; n];
    let mut reps: Vec<usize> = Vec::new();
    for q in 0..n {
        if class[q] != u32::MAX {
            continue;
        }
        let c = reps.len() as u32;
        reps.push(q);
        for r in q..n {
            if class[r] == u32::MAX && sim[q].contains(r) && sim[r].contains(q) {
                class[r] = c;
            }
        }
    }
    if reps.len() == n {
        return None;
    }
    let mut edges: Vec<Vec<(Guard, u32)>> = vec![Vec::new(); reps.len()];
    for q in 0..n {
        for (g, t) in &a.edges[q] {
            edges[class[q] as usize].push((g.clone(), class[*t as usize]));
        }
    }
    Some(Nba {
        aps: a.aps.clone(),
        initial: class[a.initial as usize],
        accepting: reps.iter().map(|&q| a.accepting[q]).collect(),
        edges: edges.into_iter().map(merge_edges).collect(),
    })
}

/// Removes from every edge `q -α-> t` the letters on which q has an edge into a state
/// that strictly simulates t (the edge goes when no letter is left). Sound letter by
/// letter: on each letter the edges to simulation-maximal targets stay. Returns whether
/// something changed.
fn prune_little_brothers(a: &mut Nba, sim: &[FixedBitSet]) -> bool {
    let mut changed = false;
    for q in 0..a.num_states() {
        let es = &a.edges[q];
        let mut new = Vec::with_capacity(es.len());
        let mut touched = false;
        for (alpha, t) in es {
            let t = *t as usize;
            let cover: Vec<Cube> = es
                .iter()
                .filter(|(_, u)| {
                    let u = *u as usize;
                    u != t && sim[t].contains(u) && !sim[u].contains(t)
                })
                .flat_map(|(b, _)| b.cubes.iter().copied())
                .collect();
            if cover.is_empty() {
                new.push((alpha.clone(), t as u32));
                continue;
            }
            let rest = guard_minus(alpha, &Guard { cubes: cover });
            if !guard_implies(alpha, &rest) {
                touched = true;
            }
            if !rest.is_false() {
                new.push((rest, t as u32));
            }
        }
        if touched {
            changed = true;
            a.edges[q] = new;
        }
    }
    changed
}

/// All reductions to a fixpoint: useless states, simulation quotient, little brothers.
pub fn reduce(a: &Nba) -> Nba {
    let start = remove_useless(&Nba {
        edges: a.edges.iter().cloned().map(merge_edges).collect(),
        ..a.clone()
    });
    to_fixpoint(
        start,
        direct_simulation,
        quotient,
        prune_little_brothers,
        remove_useless,
    )
}

/// The reduction loop the NBA and the TGBA share: quotient by the simulation while that
/// merges states, else prune little brothers, removing useless states after each step,
/// until neither changes anything.
pub(super) fn to_fixpoint<A>(
    mut cur: A,
    simulation: impl Fn(&A) -> Vec<FixedBitSet>,
    quotient: impl Fn(&A, &[FixedBitSet]) -> Option<A>,
    prune: impl Fn(&mut A, &[FixedBitSet]) -> bool,
    remove_useless: impl Fn(&A) -> A,
) -> A {
    loop {
        let sim = simulation(&cur);
        if let Some(q) = quotient(&cur, &sim) {
            cur = remove_useless(&q);
            continue;
        }
        if prune(&mut cur, &sim) {
            cur = remove_useless(&cur);
            continue;
        }
        return cur;
    }
}
