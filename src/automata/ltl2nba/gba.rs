//! VWAA → transition-based generalised Büchi automaton, after Gastin & Oddoux (CAV 2001),
//! Sect. 4: a state is a conjunction of VWAA states, δ'(e) = ⊗_{q∈e} δ(q), and there is
//! one acceptance set per final VWAA state f, holding the transitions that do not keep
//! f pending. Dominated transitions are dropped on the fly (their Sect. 4.2).

use std::collections::HashMap;

use crate::graph::{Csr, components};
use crate::ids::{IdVec, id_type};

use super::vwaa::{Set, Trans, Vwaa, subset};
use crate::automata::{Cube, Guard};

/// A TGBA edge: cube, target, and the acceptance sets it misses (sorted).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Edge {
    /// The letters.
    pub guard: Guard,
    /// Target state.
    pub to: TState,
    /// Acceptance sets this edge is *not* in.
    pub rej: Vec<u32>,
}

id_type!(
    /// A state of a [`Tgba`].
    TState
);

/// A TGBA; state 0 is initial.
#[derive(Clone, Debug, Default)]
pub struct Tgba {
    /// Number of acceptance sets.
    pub num_sets: u32,
    /// Outgoing edges per state.
    pub edges: IdVec<TState, Vec<Edge>>,
}

/// One strongly connected component of a TGBA and the edges that stay inside it.
pub(crate) struct Scc<'a> {
    /// Its states.
    pub states: Vec<TState>,
    /// Its internal edges (source and target in the component).
    pub internal: Vec<&'a Edge>,
}

impl Scc<'_> {
    /// Whether a run can stay here and be accepted: some internal edge, and every
    /// acceptance set hit by one of them.
    pub(crate) fn can_accept(&self, num_sets: u32) -> bool {
        !self.internal.is_empty()
            && (0..num_sets).all(|k| {
                self.internal
                    .iter()
                    .any(|e| e.rej.binary_search(&k).is_err())
            })
    }
}

impl Tgba {
    /// The SCC decomposition (the project's one Tarjan, [`crate::graph`]): the component
    /// of each state, and the components in reverse topological order.
    pub(crate) fn sccs(&self) -> (IdVec<TState, usize>, Vec<Scc<'_>>) {
        let n = self.edges.len();
        let g = Csr::from_fn(n, |s| self.edges[TState::new(s)].iter().map(|e| e.to.0));
        let (comp, comps) = components(&g);
        let comp_of: IdVec<TState, usize> = comp.iter().map(|&c| c as usize).collect();
        let sccs = comps
            .iter()
            .enumerate()
            .map(|(c, comp)| {
                let states: Vec<TState> = comp.iter().map(|&v| TState(v)).collect();
                let internal = states
                    .iter()
                    .flat_map(|&v| self.edges[v].iter())
                    .filter(|e| comp_of[e.to] == c)
                    .collect();
                Scc { states, internal }
            })
            .collect();
        (comp_of, sccs)
    }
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
fn simplify(ts: Vec<(Trans, Vec<u32>)>) -> Vec<(Trans, Vec<u32>)> {
    super::vwaa::undominated(ts, |(t1, r1), (t2, r2)| {
        t1.cube.implies(t2.cube) && subset(&t2.to, &t1.to) && subset(r2, r1)
    })
}

/// The reachable TGBA of `v`. State 0 is initial: the single initial conjunction, or a
/// fresh state with the transitions δ(φ).
pub fn build(v: &Vwaa) -> Tgba {
    let finals: Vec<u32> = (0..v.formulas.len() as u32)
        .filter(|&q| v.is_final[q as usize])
        .collect();
    let mut ids: HashMap<Set, TState> = HashMap::new();
    let mut sets: Vec<Option<Set>> = vec![None];
    if let [only] = v.initial_sets.as_slice() {
        sets[0] = Some(only.clone());
        ids.insert(only.clone(), TState(0));
    }
    let mut edges: IdVec<TState, Vec<Edge>> = vec![Vec::new()].into();
    let mut next = 0usize;
    while next < sets.len() {
        let with_rej: Vec<(Trans, Vec<u32>)> = match &sets[next] {
            // Taken once: its marks do not matter; use G&O's.
            None => v
                .initial
                .iter()
                .map(|t| (t.clone(), rejections(v, &finals, t)))
                .collect(),
            // For pruning, marks are tracked per component: f is missed when f's own
            // chosen transition keeps f pending. These only grow along the product, so
            // dominated partial products can be pruned at every step (no n^k blow-up of
            // the raw product).
            Some(e) => {
                let mut acc: Vec<(Trans, Vec<u32>)> = vec![(
                    Trans {
                        cube: Cube::TRUE,
                        to: vec![],
                    },
                    vec![],
                )];
                for &q in e {
                    let mark = finals.binary_search(&q).ok().map(|k| k as u32);
                    let mut out = Vec::with_capacity(acc.len() * 2);
                    for (t, r) in &acc {
                        for d in &v.delta[q as usize] {
                            let Some(cube) = t.cube.and(d.cube) else {
                                continue;
                            };
                            let mut r2 = r.clone();
                            if let Some(k) = mark
                                && d.to.binary_search(&q).is_ok()
                            {
                                r2.push(k);
                                r2.sort_unstable();
                                r2.dedup();
                            }
                            out.push((
                                Trans {
                                    cube,
                                    to: super::vwaa::union(&t.to, &d.to),
                                },
                                r2,
                            ));
                        }
                    }
                    acc = simplify(out);
                    if acc.is_empty() {
                        break;
                    }
                }
                // The final marks are G&O's (more generous, so smaller automata); a run
                // accepting under the per-component marks also accepts under these.
                acc.into_iter()
                    .map(|(t, _)| {
                        let r = rejections(v, &finals, &t);
                        (t, r)
                    })
                    .collect()
            }
        };
        let mut out = Vec::new();
        for (t, rej) in simplify(with_rej) {
            let to = match ids.get(&t.to) {
                Some(&id) => id,
                None => {
                    let id = edges.push(Vec::new());
                    ids.insert(t.to.clone(), id);
                    sets.push(Some(t.to.clone()));
                    id
                }
            };
            out.push(Edge {
                guard: Guard::cube(t.cube),
                to,
                rej,
            });
        }
        edges[TState::new(next)] = out;
        next += 1;
    }
    Tgba {
        num_sets: finals.len() as u32,
        edges,
    }
}
