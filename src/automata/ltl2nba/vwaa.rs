//! LTL (negation normal form) → very weak alternating automaton, after Gastin & Oddoux
//! (CAV 2001), Sect. 3. States are the temporal subformulas (and literals under `X`);
//! a transition is a cube and a conjunction of successor states; the co-Büchi
//! ("final") states are the eventualities `U`, `F`, `M`.

use std::collections::HashMap;

use crate::automata::Cube;
use crate::ltl::Ltl;

/// A set of VWAA states (a conjunction), sorted and without duplicates.
pub(crate) type Set = Vec<u32>;

/// A VWAA transition: on the letters of `cube`, go to all states of `to`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Trans {
    /// The letters.
    pub cube: Cube,
    /// The conjunction of successors.
    pub to: Set,
}

/// A very weak alternating automaton with one transition list per state.
#[derive(Clone, Debug, Default)]
pub struct Vwaa {
    /// The formula of each state.
    pub formulas: Vec<Ltl>,
    /// `delta[q]`: the transitions of q, simplified (no dominated transition).
    pub delta: Vec<Vec<Trans>>,
    /// Whether q is a co-Büchi state (an eventuality).
    pub is_final: Vec<bool>,
    /// δ of the whole formula: the transitions of the initial conjunctions.
    pub initial: Vec<Trans>,
    /// The initial conjunctions `φ̄`; when there is exactly one, it serves as the
    /// initial GBA state instead of a fresh one.
    pub initial_sets: Vec<Set>,
}

/// `a ⊆ b` on sorted sets.
pub fn subset(a: &[u32], b: &[u32]) -> bool {
    let mut j = 0;
    for &x in a {
        while j < b.len() && b[j] < x {
            j += 1;
        }
        if j == b.len() || b[j] != x {
            return false;
        }
        j += 1;
    }
    true
}

/// Sorted union.
pub(crate) fn union(a: &[u32], b: &[u32]) -> Set {
    let mut v: Set = a.iter().chain(b).copied().collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// `x ∧ X(me)`: every transition of `x` also keeps the state `me` pending.
fn and_stay(x: &[Trans], me: u32) -> Vec<Trans> {
    product(
        x,
        &[Trans {
            cube: Cube::TRUE,
            to: vec![me],
        }],
    )
}

/// The pairwise conjunction `a ⊗ b` (unsatisfiable cubes dropped), simplified.
pub fn product(a: &[Trans], b: &[Trans]) -> Vec<Trans> {
    simplify(product_raw(a, b))
}

/// The pairwise conjunction `a ⊗ b` without dominance pruning (needed where acceptance
/// still has to be read off the transitions, as in the GBA).
pub(crate) fn product_raw(a: &[Trans], b: &[Trans]) -> Vec<Trans> {
    let mut out = Vec::with_capacity(a.len() * b.len());
    for s in a {
        for t in b {
            if let Some(cube) = s.cube.and(t.cube) {
                out.push(Trans {
                    cube,
                    to: union(&s.to, &t.to),
                });
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

/// Removes duplicates and transitions dominated by another one (smaller cube, more
/// obligations): `(α1, e1)` goes when some `(α2, e2)` has `α1 ⇒ α2` and `e2 ⊆ e1`.
pub fn simplify(ts: Vec<Trans>) -> Vec<Trans> {
    undominated(ts, |t, u| t.cube.implies(u.cube) && subset(&u.to, &t.to))
}

/// Sorts and deduplicates `v`, then drops every element `x` for which another element
/// `y` has `dominated(x, y)`.
pub(crate) fn undominated<T: Ord>(mut v: Vec<T>, dominated: impl Fn(&T, &T) -> bool) -> Vec<T> {
    v.sort();
    v.dedup();
    let keep: Vec<bool> = (0..v.len())
        .map(|i| !(0..v.len()).any(|j| j != i && dominated(&v[i], &v[j])))
        .collect();
    v.into_iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(x, _)| x)
        .collect()
}

fn lit(i: u32, positive: bool) -> Cube {
    let bit = 1u64 << i;
    if positive {
        Cube { pos: bit, neg: 0 }
    } else {
        Cube { pos: 0, neg: bit }
    }
}

struct Builder {
    vwaa: Vwaa,
    ids: HashMap<Ltl, u32>,
    memo: HashMap<Ltl, Vec<Trans>>,
}

impl Builder {
    /// The state of a temporal formula or literal, created on first use.
    fn state(&mut self, f: &Ltl) -> u32 {
        if let Some(&q) = self.ids.get(f) {
            return q;
        }
        let q = self.vwaa.formulas.len() as u32;
        self.vwaa.formulas.push(f.clone());
        self.vwaa.delta.push(Vec::new());
        self.vwaa.is_final.push(matches!(
            f,
            Ltl::Until(..) | Ltl::Finally(..) | Ltl::StrongRelease(..)
        ));
        self.ids.insert(f.clone(), q);
        q
    }

    /// The conjunctions of states whose disjunction is `f` (`f̄` in Gastin & Oddoux).
    fn bar(&mut self, f: &Ltl) -> Vec<Set> {
        match f {
            Ltl::True => vec![vec![]],
            Ltl::False => vec![],
            Ltl::And(a, b) => {
                let (x, y) = (self.bar(a), self.bar(b));
                let mut out: Vec<Set> = Vec::new();
                for s in &x {
                    for t in &y {
                        out.push(union(s, t));
                    }
                }
                minimal_sets(out)
            }
            Ltl::Or(a, b) => {
                let mut out = self.bar(a);
                out.extend(self.bar(b));
                minimal_sets(out)
            }
            _ => vec![vec![self.state(f)]],
        }
    }

    /// δ(f) for an NNF formula.
    fn delta(&mut self, f: &Ltl) -> Vec<Trans> {
        if let Some(d) = self.memo.get(f) {
            return d.clone();
        }
        let tt = Cube::TRUE;
        let d = match f {
            Ltl::True => vec![Trans {
                cube: tt,
                to: vec![],
            }],
            Ltl::False => vec![],
            Ltl::Ap(i) => vec![Trans {
                cube: lit(*i, true),
                to: vec![],
            }],
            Ltl::Not(a) => match **a {
                Ltl::Ap(i) => vec![Trans {
                    cube: lit(i, false),
                    to: vec![],
                }],
                // Not reached on NNF input; negate through the NNF to stay total.
                _ => {
                    let g = crate::ltl::nnf::negate(a);
                    self.delta(&g)
                }
            },
            Ltl::And(a, b) => {
                let (x, y) = (self.delta(a), self.delta(b));
                product(&x, &y)
            }
            Ltl::Or(a, b) => {
                let mut x = self.delta(a);
                x.extend(self.delta(b));
                simplify(x)
            }
            Ltl::Next(a) => {
                let sets = self.bar(a);
                simplify(sets.into_iter().map(|to| Trans { cube: tt, to }).collect())
            }
            Ltl::Finally(b) => {
                let me = self.state(f);
                let mut x = self.delta(b);
                x.push(Trans {
                    cube: tt,
                    to: vec![me],
                });
                simplify(x)
            }
            Ltl::Globally(a) => {
                let me = self.state(f);
                let x = self.delta(a);
                and_stay(&x, me)
            }
            Ltl::Until(a, b) => {
                let me = self.state(f);
                let mut x = self.delta(b);
                let y = self.delta(a);
                x.extend(and_stay(&y, me));
                simplify(x)
            }
            Ltl::WeakUntil(a, b) => {
                // a W b = b ∨ (a ∧ X(a W b))
                let me = self.state(f);
                let mut x = self.delta(b);
                let y = self.delta(a);
                x.extend(and_stay(&y, me));
                simplify(x)
            }
            Ltl::Release(a, b) | Ltl::StrongRelease(a, b) => {
                // a R b = (a ∧ b) ∨ (b ∧ X(a R b)); a M b has the same δ and is an
                // eventuality (its acceptance differs, not its transitions)
                let me = self.state(f);
                let (x, y) = (self.delta(a), self.delta(b));
                let mut out = product(&x, &y);
                out.extend(and_stay(&y, me));
                simplify(out)
            }
            Ltl::Implies(..) | Ltl::Equiv(..) | Ltl::Xor(..) => {
                let g = crate::ltl::nnf::nnf(f);
                self.delta(&g)
            }
        };
        self.memo.insert(f.clone(), d.clone());
        d
    }
}

/// Keeps the ⊆-minimal sets (a disjunct implied by a smaller one is redundant).
fn minimal_sets(v: Vec<Set>) -> Vec<Set> {
    undominated(v, |x, y| subset(y, x))
}

/// The VWAA of an NNF formula: every reachable state with its simplified δ.
pub fn build(f: &Ltl) -> Vwaa {
    let mut b = Builder {
        vwaa: Vwaa::default(),
        ids: HashMap::new(),
        memo: HashMap::new(),
    };
    let init = b.delta(f);
    b.vwaa.initial = init;
    b.vwaa.initial_sets = b.bar(f);
    let mut done = 0;
    while done < b.vwaa.formulas.len() {
        let g = b.vwaa.formulas[done].clone();
        let d = b.delta(&g);
        b.vwaa.delta[done] = d;
        done += 1;
    }
    b.vwaa
}
