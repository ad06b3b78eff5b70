//! Exact minimisation of a deterministic safety automaton (one rejecting sink) by
//! partition refinement (Moore) over symbolic edges: the alphabet is split once into
//! the classes on which every guard is constant, and blocks are split by the block
//! their states reach on each class.

use super::alphabet::{Simplifier, partition};
use super::dkcba::Dkcba;
use super::{Cube, Guard};
use std::collections::{HashMap, HashSet};

/// The minimal automaton with the same language as `d`.
///
/// States whose language is empty (every word reaches the sink) are merged into the
/// sink; the rest are merged when no word separates them. States are renumbered
/// breadth-first from the initial state; the sink keeps the name `sink`, other blocks
/// the name of their first state. Sizes never grow.
pub fn minimise(d: &Dkcba) -> Dkcba {
    let n = d.num_states();
    // 1. Live states: those from which some infinite run avoids the sink.
    let mut live = vec![true; n];
    live[d.sink as usize] = false;
    loop {
        let mut changed = false;
        for q in 0..n {
            if live[q] && !d.edges[q].iter().any(|&(_, t)| live[t as usize]) {
                live[q] = false;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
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
    let table: Vec<Vec<u32>> = (0..n as u32)
        .map(|q| atoms.iter().map(|a| d.step(q, a[0].pos)).collect())
        .collect();
    // 3. Moore refinement, starting from {dead states + sink} and {live states}.
    let mut block: Vec<u32> = live.iter().map(|&l| u32::from(l)).collect();
    let mut count = block.iter().copied().max().map_or(0, |m| m as usize + 1);
    loop {
        let mut ids: HashMap<(u32, Vec<u32>), u32> = HashMap::new();
        let next: Vec<u32> = (0..n)
            .map(|q| {
                let sig = if live[q] {
                    table[q].iter().map(|&t| block[t as usize]).collect()
                } else {
                    Vec::new()
                };
                let len = ids.len() as u32;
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
    // 4. The quotient, numbered breadth-first from the initial block.
    let sink_block = block[d.sink as usize];
    let mut rep: Vec<Option<u32>> = vec![None; count];
    for q in 0..n as u32 {
        rep[block[q as usize] as usize].get_or_insert(q);
    }
    let mut order: Vec<u32> = Vec::new(); // new id -> old block
    let mut new_id: Vec<Option<u32>> = vec![None; count];
    let mut visit = |b: u32, order: &mut Vec<u32>| -> u32 {
        *new_id[b as usize].get_or_insert_with(|| {
            order.push(b);
            order.len() as u32 - 1
        })
    };
    visit(block[d.initial as usize], &mut order);
    let mut edges: Vec<Vec<(Guard, u32)>> = Vec::new();
    let mut simplifier = Simplifier::default();
    let mut i = 0;
    while i < order.len() {
        let b = order[i];
        i += 1;
        if b == sink_block {
            edges.push(vec![(Guard::tt(), i as u32 - 1)]);
            continue;
        }
        let r = rep[b as usize].expect("every block has a state") as usize;
        let mut out: Vec<(u32, Vec<Cube>)> = Vec::new();
        for (a, &t) in atoms.iter().zip(&table[r]) {
            let t = visit(block[t as usize], &mut order);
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
    let sink = match new_id[sink_block as usize] {
        Some(s) => s,
        None => {
            order.push(sink_block);
            let s = order.len() as u32 - 1;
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
                d.names[rep[b as usize].expect("nonempty block") as usize].clone()
            }
        })
        .collect();
    Dkcba {
        aps: d.aps.clone(),
        k: d.k,
        initial: 0,
        sink,
        edges,
        names,
    }
}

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
            assert_eq!(m.edges[m.sink as usize].len(), 1);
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
            let n = d.num_states() as u32;
            // A random permutation of the states.
            let mut perm: Vec<u32> = (0..n).collect();
            for i in (1..perm.len()).rev() {
                perm.swap(i, rng.random_range(0..=i));
            }
            let mut edges = vec![Vec::new(); n as usize];
            for (q, es) in d.edges.iter().enumerate() {
                let mut out: Vec<(Guard, u32)> = es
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
                        (Guard { cubes }, perm[*t as usize])
                    })
                    .collect();
                out.reverse();
                edges[perm[q] as usize] = out;
            }
            let e = Dkcba {
                initial: perm[d.initial as usize],
                sink: perm[d.sink as usize],
                edges,
                names: vec![String::new(); n as usize],
                ..d.clone()
            };
            let (m1, m2) = (minimise(&d), minimise(&e));
            assert_eq!(m1.num_states(), m2.num_states(), "case {case}");
            assert_eq!((m1.initial, m1.sink), (m2.initial, m2.sink), "case {case}");
            for q in 0..m1.num_states() as u32 {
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
            let mut live = vec![true; n];
            live[m.sink as usize] = false;
            for _ in 0..n {
                for q in 0..n {
                    if live[q] && (0..4u64).all(|l| !live[m.step(q as u32, l) as usize]) {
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
            let mut dist: Vec<Vec<bool>> = (0..n)
                .map(|p| (0..n).map(|q| live[p] != live[q]).collect())
                .collect();
            loop {
                let mut changed = false;
                for p in 0..n {
                    for q in 0..n {
                        if !dist[p][q]
                            && (0..4u64).any(|l| {
                                dist[m.step(p as u32, l) as usize][m.step(q as u32, l) as usize]
                            })
                        {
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
