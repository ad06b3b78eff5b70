//! TGBA → state-based Büchi automaton by the counter ("level") construction of
//! Gastin & Oddoux (CAV 2001), Sect. 5: a state (s, i) has seen acceptance sets
//! 0..i in order since the last accepting visit; level `r` (all seen) is accepting.

use std::collections::HashMap;

use super::gba::Tgba;
use crate::automata::nba::Nba;
use crate::automata::{Cube, Guard};

/// The next level after taking an edge that misses the sets `rej` (sorted), from level `i`.
fn next_level(i: u32, r: u32, rej: &[u32]) -> u32 {
    let mut j = if i == r { 0 } else { i };
    while j < r && rej.binary_search(&j).is_err() {
        j += 1;
    }
    j
}

/// The degeneralised automaton: reachable (state, level) pairs from (0, 0); edges with
/// the same target merged into one guard.
pub fn degeneralise(g: &Tgba, aps: &[String]) -> Nba {
    let r = g.num_sets;
    let mut ids: HashMap<(u32, u32), u32> = HashMap::new();
    let mut pairs: Vec<(u32, u32)> = vec![(0, 0)];
    ids.insert((0, 0), 0);
    let mut edges: Vec<Vec<(Guard, u32)>> = Vec::new();
    let mut next = 0;
    while next < pairs.len() {
        let (s, i) = pairs[next];
        let mut out: Vec<(u32, Vec<Cube>)> = Vec::new();
        for e in &g.edges[s as usize] {
            let j = next_level(i, r, &e.rej);
            let key = (e.to, j);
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
                Some((_, cs)) => cs.push(e.cube),
                None => out.push((id, vec![e.cube])),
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
        accepting: pairs.iter().map(|&(_, i)| i == r).collect(),
        edges,
    }
}
