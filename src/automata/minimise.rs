//! Exact minimisation of a deterministic safety automaton (one rejecting sink) by
//! partition refinement (Moore) over symbolic edges: the alphabet is split once into
//! the classes on which every guard is constant, and blocks are split by the block
//! their states reach on each class.

use super::alphabet::{Simplifier, partition};
use super::dkcba::Dkcba;
use super::{AutState, Cube, Guard};
use crate::ids::{IdVec, id_type};
use std::collections::{HashMap, HashSet};

/// The minimal automaton with the same language as `d`.
///
/// States whose language is empty (every word reaches the sink) are merged into the
/// sink; the rest are merged when no word separates them. States are renumbered
/// breadth-first from the initial state; the sink keeps the name `sink`, other blocks
/// the name of their first state. Sizes never grow.
pub fn minimise(d: &Dkcba) -> Dkcba {
    let n = d.num_states();
    let live = live_states(d);
    // 2. The alphabet classes of all guards, and the transition table on them.
    let mut seen: HashSet<&Guard> = HashSet::new();
    let mut distinct: Vec<&Guard> = d
        .edges
        .iter()
        .flatten()
        .map(|(g, _)| g)
        .filter(|g| seen.insert(g))
        .collect();
    distinct.sort();
    let mut atoms: Vec<Vec<Cube>> = partition(&distinct).into_iter().map(|c| c.cubes).collect();
    // Classes in the order of their smallest letter (a cube's smallest letter is its
    // positive part). The breadth-first numbering below then visits successors in the
    // order of the smallest letter leading to them, which depends only on the language,
    // not on how B or the guards were written.
    atoms.sort_by_key(|a| a.iter().map(|c| c.pos).min());
    let table: IdVec<AutState, Vec<AutState>> = d
        .edges
        .indices()
        .map(|q| atoms.iter().map(|a| d.step(q, a[0].pos)).collect())
        .collect();
    // 3. Moore refinement, starting from {dead states + sink} and {live states}.
    let mut block: IdVec<AutState, Block> = live.iter().map(|&l| Block(u32::from(l))).collect();
    let mut count = block.iter().map(|b| b.index() + 1).max().unwrap_or(0);
    loop {
        let mut ids: HashMap<(Block, Vec<Block>), Block> = HashMap::new();
        let next: IdVec<AutState, Block> = d
            .edges
            .indices()
            .map(|q| {
                let sig = if live[q] {
                    table[q].iter().map(|&t| block[t]).collect()
                } else {
                    Vec::new()
                };
                let len = Block::new(ids.len());
                *ids.entry((block[q], sig)).or_insert(len)
            })
            .collect();
        let new_count = ids.len();
        block = next;
        if new_count == count {
            break;
        }
        count = new_count;
    }
    debug_assert_eq!(block.len(), n);
    quotient(d, &atoms, &table, &block, count)
}

/// Step 1: the live states, those from which some infinite run avoids the sink.
fn live_states(d: &Dkcba) -> IdVec<AutState, bool> {
    let mut live = IdVec::filled(true, d.num_states());
    live[d.sink] = false;
    loop {
        let mut changed = false;
        for q in d.edges.indices() {
            if live[q] && !d.edges[q].iter().any(|&(_, t)| live[t]) {
                live[q] = false;
                changed = true;
            }
        }
        if !changed {
            return live;
        }
    }
}

/// Step 4, the quotient of `d` by `block` (`count` blocks), numbered breadth-first from the
/// initial block, its edges on the alphabet classes `atoms` (`table` per state).
fn quotient(
    d: &Dkcba,
    atoms: &[Vec<Cube>],
    table: &IdVec<AutState, Vec<AutState>>,
    block: &IdVec<AutState, Block>,
    count: usize,
) -> Dkcba {
    let sink_block = block[d.sink];
    let mut rep: IdVec<Block, Option<AutState>> = IdVec::filled(None, count);
    for q in d.edges.indices() {
        rep[block[q]].get_or_insert(q);
    }
    let mut order: IdVec<AutState, Block> = IdVec::default(); // new id -> old block
    let mut new_id: IdVec<Block, Option<AutState>> = IdVec::filled(None, count);
    let mut visit = |b: Block, order: &mut IdVec<AutState, Block>| -> AutState {
        *new_id[b].get_or_insert_with(|| order.push(b))
    };
    visit(block[d.initial], &mut order);
    let mut edges: IdVec<AutState, Vec<(Guard, AutState)>> = IdVec::default();
    let mut simplifier = Simplifier::default();
    let mut i = 0;
    while i < order.len() {
        let b = order[AutState::new(i)];
        i += 1;
        if b == sink_block {
            edges.push(vec![(Guard::tt(), AutState::new(i - 1))]);
            continue;
        }
        let r = rep[b].expect("every block has a state");
        let mut out: Vec<(AutState, Vec<Cube>)> = Vec::new();
        for (a, &t) in atoms.iter().zip(&table[r]) {
            let t = visit(block[t], &mut order);
            match out.iter_mut().find(|(u, _)| *u == t) {
                Some((_, cs)) => cs.extend_from_slice(a),
                None => out.push((t, a.clone())),
            }
        }
        edges.push(
            out.into_iter()
                .map(|(t, cs)| (simplifier.simplify(cs), t))
                .collect(),
        );
    }
    let sink = match new_id[sink_block] {
        Some(s) => s,
        None => {
            let s = order.push(sink_block);
            edges.push(vec![(Guard::tt(), s)]);
            s
        }
    };
    let names = order
        .iter()
        .map(|&b| {
            if b == sink_block {
                "sink".to_string()
            } else {
                d.names[rep[b].expect("nonempty block").index()].clone()
            }
        })
        .collect();
    Dkcba {
        aps: d.aps.clone(),
        k: d.k,
        initial: AutState(0),
        sink,
        edges,
        names,
    }
}

id_type!(
    /// A block of the partition refinement.
    Block
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::automata::counting::determinise;
    use crate::automata::counting::tests::{
        bounded_cobuchi_accepts, nba_not_phi_ex, random_lasso, random_nba,
    };
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn phi_ex_minimal_count_closed_form() {
        let nba = nba_not_phi_ex();
        for k in 1..=30u32 {
            let m = minimise(&determinise(&nba, k));
            assert_eq!(m.num_states(), ((k + 1) * (k + 1) + 1) as usize, "K = {k}");
            assert!(m.is_deterministic_and_complete());
        }
    }

    #[test]
    fn minimal_is_equivalent_idempotent_and_not_larger() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for case in 0..400 {
            let nba = random_nba(&mut rng, 3, 5);
            let k = rng.random_range(0..4);
            let d = determinise(&nba, k);
            let m = minimise(&d);
            let mm = minimise(&m);
            assert!(m.num_states() <= d.num_states());
            assert!(m.is_deterministic_and_complete(), "case {case}");
            assert_eq!(mm.num_states(), m.num_states(), "case {case}");
            assert_eq!(mm.num_edges(), m.num_edges(), "case {case}");
            assert_eq!(m.edges[m.sink].len(), 1);
            for _ in 0..20 {
                let w = random_lasso(&mut rng, 3, 5);
                let expect = bounded_cobuchi_accepts(&nba, &w, k);
                assert_eq!(d.accepts(&w), expect, "case {case}");
                assert_eq!(m.accepts(&w), expect, "case {case}");
                assert_eq!(mm.accepts(&w), expect, "case {case}");
            }
        }
    }

    /// Renumbering the states and rewriting the guards (each cube split in two on a
    /// free proposition, edges reversed) does not change the minimal automaton.
    #[test]
    fn numbering_is_canonical() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for case in 0..200 {
            let nba = random_nba(&mut rng, 3, 4);
            let d = determinise(&nba, rng.random_range(0..3));
            let n = d.num_states();
            // A random permutation of the states.
            let mut perm: IdVec<AutState, AutState> = d.edges.indices().collect();
            for i in (1..perm.len()).rev() {
                perm.swap(i, rng.random_range(0..=i));
            }
            let mut edges = IdVec::filled(Vec::new(), n);
            for (q, es) in d.edges.iter_enumerated() {
                let mut out: Vec<(Guard, AutState)> = es
                    .iter()
                    .map(|(g, t)| {
                        let mut cubes = Vec::new();
                        for &c in &g.cubes {
                            match (0..3).map(|i| 1u64 << i).find(|b| (c.pos | c.neg) & b == 0) {
                                Some(b) => {
                                    cubes.push(Cube {
                                        pos: c.pos | b,
                                        ..c
                                    });
                                    cubes.push(Cube {
                                        neg: c.neg | b,
                                        ..c
                                    });
                                }
                                None => cubes.push(c),
                            }
                        }
                        (Guard { cubes }, perm[*t])
                    })
                    .collect();
                out.reverse();
                edges[perm[q]] = out;
            }
            let e = Dkcba {
                initial: perm[d.initial],
                sink: perm[d.sink],
                edges,
                names: vec![String::new(); n],
                ..d.clone()
            };
            let (m1, m2) = (minimise(&d), minimise(&e));
            assert_eq!(m1.num_states(), m2.num_states(), "case {case}");
            assert_eq!((m1.initial, m1.sink), (m2.initial, m2.sink), "case {case}");
            for q in m1.edges.indices() {
                for l in 0..8u64 {
                    assert_eq!(m1.step(q, l), m2.step(q, l), "case {case}");
                }
            }
        }
    }

    /// Minimality checked by brute force: any two distinct states of the minimal
    /// automaton are told apart by some finite word that sends exactly one of them to
    /// the sink (search over pairs of states, breadth-first on letters).
    #[test]
    fn minimal_states_are_pairwise_distinguishable() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for _ in 0..150 {
            let nba = random_nba(&mut rng, 2, 4);
            let m = minimise(&determinise(&nba, rng.random_range(0..3)));
            let n = m.num_states();
            // States with an infinite sink-free run (nonempty language).
            let mut live: IdVec<AutState, bool> = IdVec::filled(true, n);
            live[m.sink] = false;
            for _ in 0..n {
                for q in m.edges.indices() {
                    if live[q] && (0..4u64).all(|l| !live[m.step(q, l)]) {
                        live[q] = false;
                    }
                }
            }
            assert_eq!(
                live.iter().filter(|&&l| !l).count(),
                1,
                "only the sink has an empty language"
            );
            // Pairs reachable backwards from a (live, dead) pair are distinguishable.
            let mut dist: IdVec<AutState, IdVec<AutState, bool>> = m
                .edges
                .indices()
                .map(|p| m.edges.indices().map(|q| live[p] != live[q]).collect())
                .collect();
            loop {
                let mut changed = false;
                for p in m.edges.indices() {
                    for q in m.edges.indices() {
                        if !dist[p][q] && (0..4u64).any(|l| dist[m.step(p, l)][m.step(q, l)]) {
                            dist[p][q] = true;
                            changed = true;
                        }
                    }
                }
                if !changed {
                    break;
                }
            }
            for (p, row) in dist.iter().enumerate() {
                for (q, &apart) in row.iter().enumerate() {
                    assert!(p == q || apart, "{p} and {q} are equivalent");
                }
            }
        }
    }
}
