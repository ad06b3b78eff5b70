//! VWAA → transition-based generalised Büchi automaton, after Gastin & Oddoux (CAV 2001),
//! Sect. 4: a state is a conjunction of VWAA states, δ'(e) = ⊗_{q∈e} δ(q), and there is
//! one acceptance set per final VWAA state f, holding the transitions that do not keep
//! f pending. Dominated transitions are dropped on the fly (their Sect. 4.2).

use std::collections::HashMap;

use super::vwaa::{Set, Trans, Vwaa, product_raw, subset};
use crate::automata::{Cube, Guard};

/// A TGBA edge: cube, target, and the acceptance sets it misses (sorted).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Edge {
    /// The letters.
    pub guard: Guard,
    /// Target state.
    pub to: u32,
    /// Acceptance sets this edge is *not* in.
    pub rej: Vec<u32>,
}

/// A TGBA; state 0 is initial.
#[derive(Clone, Debug, Default)]
pub struct Tgba {
    /// Number of acceptance sets.
    pub num_sets: u32,
    /// Outgoing edges per state.
    pub edges: Vec<Vec<Edge>>,
}

/// The acceptance sets (indices into `finals`) that the transition `(cube, to)` misses.
fn rejections(v: &Vwaa, finals: &[u32], t: &Trans) -> Vec<u32> {
    let mut rej = Vec::new();
    for (k, &f) in finals.iter().enumerate() {
        if t.to.binary_search(&f).is_err() {
            continue;
        }
        let discharged = v.delta[f as usize].iter().any(|d| {
            t.cube.implies(d.cube) && d.to.binary_search(&f).is_err() && subset(&d.to, &t.to)
        });
        if !discharged {
            rej.push(k as u32);
        }
    }
    rej
}

/// `(α1, e1, r1)` is dominated by `(α2, e2, r2)` when `α1 ⇒ α2`, `e2 ⊆ e1`, `r2 ⊆ r1`.
fn simplify(mut ts: Vec<(Trans, Vec<u32>)>) -> Vec<(Trans, Vec<u32>)> {
    ts.sort();
    ts.dedup();
    let keep: Vec<bool> = (0..ts.len())
        .map(|i| {
            !(0..ts.len()).any(|j| {
                j != i
                    && ts[i].0.cube.implies(ts[j].0.cube)
                    && subset(&ts[j].0.to, &ts[i].0.to)
                    && subset(&ts[j].1, &ts[i].1)
            })
        })
        .collect();
    ts.into_iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(t, _)| t)
        .collect()
}

/// The reachable TGBA of `v`. State 0 is initial: the single initial conjunction, or a
/// fresh state with the transitions δ(φ).
pub fn build(v: &Vwaa) -> Tgba {
    let finals: Vec<u32> = (0..v.formulas.len() as u32)
        .filter(|&q| v.is_final[q as usize])
        .collect();
    let mut ids: HashMap<Set, u32> = HashMap::new();
    let mut sets: Vec<Option<Set>> = vec![None];
    if let [only] = v.initial_sets.as_slice() {
        sets[0] = Some(only.clone());
        ids.insert(only.clone(), 0);
    }
    let mut edges: Vec<Vec<Edge>> = vec![Vec::new()];
    let mut next = 0usize;
    while next < sets.len() {
        let trans: Vec<Trans> = match &sets[next] {
            None => v.initial.clone(),
            Some(e) => {
                let mut acc = vec![Trans {
                    cube: Cube::TRUE,
                    to: vec![],
                }];
                for &q in e {
                    acc = product_raw(&acc, &v.delta[q as usize]);
                    if acc.is_empty() {
                        break;
                    }
                }
                acc
            }
        };
        let with_rej: Vec<(Trans, Vec<u32>)> = trans
            .into_iter()
            .map(|t| {
                let r = rejections(v, &finals, &t);
                (t, r)
            })
            .collect();
        let mut out = Vec::new();
        for (t, rej) in simplify(with_rej) {
            let to = match ids.get(&t.to) {
                Some(&id) => id,
                None => {
                    let id = sets.len() as u32;
                    ids.insert(t.to.clone(), id);
                    sets.push(Some(t.to.clone()));
                    edges.push(Vec::new());
                    id
                }
            };
            out.push(Edge {
                guard: Guard::cube(t.cube),
                to,
                rej,
            });
        }
        edges[next] = out;
        next += 1;
    }
    Tgba {
        num_sets: finals.len() as u32,
        edges,
    }
}
