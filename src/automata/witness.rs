//! Lasso witnesses of non-emptiness of automaton products: L(A) ∩ L(B) for two Büchi
//! automata, L(A) ∩ L(D) for a Büchi automaton and a safety automaton det(B,K); and an
//! automaton moved onto a larger proposition list. The computations behind
//! `crosscheck`'s checks (the driver is the `crosscheck` stage).

use crate::graph::Node;
use crate::ids::IdVec;
use std::collections::HashMap;
use std::hash::Hash;

use super::dkcba::Dkcba;
use super::nba::Nba;
use super::{Cube, Guard, Letter};
use crate::ltl::eval::Lasso;

/// The most product states one emptiness check explores before giving up.
pub(crate) const MAX_PRODUCT_STATES: usize = 2_000_000;

/// A product exceeded [`MAX_PRODUCT_STATES`] states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TooLarge;

/// `nba` over the propositions `to` (every AP of `nba` must be in `to`).
pub(crate) fn align(nba: &Nba, to: &[String]) -> Nba {
    let map: Vec<usize> = nba
        .aps
        .iter()
        .map(|a| to.iter().position(|b| b == a).expect("AP in the union"))
        .collect();
    let bits = |m: u64| {
        let mut out = 0u64;
        for (i, &j) in map.iter().enumerate() {
            if m >> i & 1 == 1 {
                out |= 1 << j;
            }
        }
        out
    };
    Nba {
        aps: to.to_vec(),
        initial: nba.initial,
        accepting: nba.accepting.clone(),
        edges: nba
            .edges
            .iter()
            .map(|es| {
                es.iter()
                    .map(|(g, t)| {
                        let cubes = g
                            .cubes
                            .iter()
                            .map(|c| Cube {
                                pos: bits(c.pos),
                                neg: bits(c.neg),
                            })
                            .collect();
                        (Guard { cubes }, *t)
                    })
                    .collect()
            })
            .collect(),
    }
}

/// Some accepting lasso of the graph given by `init` and `succ`, or `None` when its
/// language is empty; `Err` when more than [`MAX_PRODUCT_STATES`] states are reached.
fn find_lasso<S: Clone + Eq + Hash>(
    init: S,
    succ: impl Fn(&S) -> Vec<(Letter, S)>,
    accepting: impl Fn(&S) -> bool,
) -> Result<Option<Lasso>, TooLarge> {
    let mut ids: HashMap<S, u32> = HashMap::new();
    let mut states: IdVec<Node, S> = vec![init.clone()].into();
    ids.insert(init, 0);
    // BFS tree for prefixes: parent and letter.
    let mut parent: IdVec<Node, Option<(u32, Letter)>> = vec![None].into();
    let mut out: IdVec<Node, Vec<(Letter, u32)>> = IdVec::default();
    let mut head = 0;
    while head < states.len() {
        if states.len() > MAX_PRODUCT_STATES {
            return Err(TooLarge);
        }
        let s = states[Node::new(head)].clone();
        let mut es = Vec::new();
        for (l, t) in succ(&s) {
            let id = match ids.get(&t) {
                Some(&id) => id,
                None => {
                    let id = states.len() as u32;
                    ids.insert(t.clone(), id);
                    states.push(t);
                    parent.push(Some((head as u32, l)));
                    id
                }
            };
            es.push((l, id));
        }
        out.push(es);
        head += 1;
    }
    // The one SCC routine of the project (iterative: products can be long chains).
    let g = crate::graph::Csr::from_fn(states.len(), |v| {
        out[Node::new(v)]
            .iter()
            .map(|&(_, t)| t)
            .collect::<Vec<u32>>()
    });
    let (_, sccs) = crate::graph::components(&g);
    for scc in sccs {
        if !crate::graph::is_cyclic(&g, &scc) {
            continue;
        }
        let Some(&s) = scc.iter().find(|&&x| accepting(&states[Node(x)])) else {
            continue;
        };
        // Prefix: the BFS tree path to s.
        let mut prefix = Vec::new();
        let mut x = s;
        while let Some((p, l)) = parent[Node(x)] {
            prefix.push(l);
            x = p;
        }
        prefix.reverse();
        // Cycle: BFS inside the SCC from s back to s.
        let inside: std::collections::HashSet<u32> = scc.iter().copied().collect();
        let mut back: HashMap<u32, (u32, Letter)> = HashMap::new();
        let mut queue = std::collections::VecDeque::from([s]);
        let mut found = None;
        'bfs: while let Some(a) = queue.pop_front() {
            for &(l, b) in &out[Node(a)] {
                if !inside.contains(&b) {
                    continue;
                }
                if b == s {
                    found = Some((a, l));
                    break 'bfs;
                }
                if let std::collections::hash_map::Entry::Vacant(e) = back.entry(b) {
                    e.insert((a, l));
                    queue.push_back(b);
                }
            }
        }
        let (mut a, l) = found.expect("s lies on a cycle of its SCC");
        let mut cycle = vec![l];
        while a != s {
            let (p, l) = back[&a];
            cycle.push(l);
            a = p;
        }
        cycle.reverse();
        return Ok(Some(Lasso { prefix, cycle }));
    }
    Ok(None)
}

/// A word in L(a) ∩ L(b): the product of the two Büchi automata with a flag that
/// waits for an accepting state of `a` (0) then of `b` (1).
pub(crate) fn intersection_witness(a: &Nba, b: &Nba) -> Result<Option<Lasso>, TooLarge> {
    find_lasso(
        (a.initial, b.initial, false),
        |&(p, q, f)| {
            let f2 = if !f {
                a.accepting[p as usize]
            } else {
                !b.accepting[q as usize]
            };
            let mut v = Vec::new();
            for (g, p2) in &a.edges[p as usize] {
                for (h, q2) in &b.edges[q as usize] {
                    for &c in &g.cubes {
                        for &d in &h.cubes {
                            if let Some(e) = c.and(d) {
                                v.push((e.pos, (*p2, *q2, f2)));
                            }
                        }
                    }
                }
            }
            v.sort_unstable();
            v.dedup();
            v
        },
        |&(p, _, f)| !f && a.accepting[p as usize],
    )
}

/// A word accepted by `a` and by the safety automaton `d` (a run never in its sink).
pub(crate) fn safety_witness(a: &Nba, d: &Dkcba) -> Result<Option<Lasso>, TooLarge> {
    if d.initial == d.sink {
        return Ok(None);
    }
    find_lasso(
        (a.initial, d.initial),
        |&(p, s)| {
            let mut v = Vec::new();
            for (g, p2) in &a.edges[p as usize] {
                for (h, s2) in &d.edges[s] {
                    if *s2 == d.sink {
                        continue;
                    }
                    for &c in &g.cubes {
                        for &e in &h.cubes {
                            if let Some(x) = c.and(e) {
                                v.push((x.pos, (*p2, *s2)));
                            }
                        }
                    }
                }
            }
            v.sort_unstable();
            v.dedup();
            v
        },
        |&(p, _)| a.accepting[p as usize],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gfa() -> Nba {
        Nba {
            aps: vec!["a".into()],
            initial: 0,
            accepting: vec![false, true],
            edges: vec![
                vec![
                    (Guard::cube(Cube { pos: 0, neg: 1 }), 0),
                    (Guard::cube(Cube { pos: 1, neg: 0 }), 1),
                ],
                vec![
                    (Guard::cube(Cube { pos: 0, neg: 1 }), 0),
                    (Guard::cube(Cube { pos: 1, neg: 0 }), 1),
                ],
            ],
        }
    }

    #[test]
    fn intersection_finds_a_common_word() {
        // G F a ∩ G F a is non-empty; the witness is accepted by both.
        let a = gfa();
        let w = intersection_witness(&a, &a).unwrap().expect("non-empty");
        assert!(a.accepts(&w));
        // G F a ∩ F G !a (one state looping on !a, accepting, after a guess) = ∅.
        let fgna = Nba {
            aps: vec!["a".into()],
            initial: 0,
            accepting: vec![false, true],
            edges: vec![
                vec![(Guard::tt(), 0), (Guard::cube(Cube { pos: 0, neg: 1 }), 1)],
                vec![(Guard::cube(Cube { pos: 0, neg: 1 }), 1)],
            ],
        };
        assert_eq!(intersection_witness(&a, &fgna).unwrap(), None);
    }
}
