//! Boolean reasoning on guards in DNF: implication checks by Shannon splitting (so no
//! letter is ever enumerated) and a cheap cube-merging simplifier.

use crate::automata::alphabet::{CubeSplit, split_cube};
use crate::automata::{Cube, Guard};

/// Whether every letter satisfying `c` satisfies some cube of `cubes`.
///
/// Whether every letter of `c` satisfies some cube of `cubes` (the one implementation
/// lives with the alphabet classes).
pub use crate::automata::alphabet::cube_covered as cube_implies_cubes;

/// Whether `a` implies `b` (every letter of `a` is a letter of `b`).
pub(crate) fn guard_implies(a: &Guard, b: &Guard) -> bool {
    a.cubes.iter().all(|&c| cube_implies_cubes(c, &b.cubes))
}

/// An equivalent guard with no cube implied by another and with pairs of cubes that
/// differ in one literal's polarity merged (`a&b | a&!b` = `a`); cubes sorted.
pub fn simplify(g: &Guard) -> Guard {
    let mut cubes: Vec<Cube> = g
        .cubes
        .iter()
        .copied()
        .filter(|c| c.pos & c.neg == 0)
        .collect();
    loop {
        cubes.sort();
        cubes.dedup();
        let mut changed = false;
        // Absorption: drop cubes implied by another one.
        let mut keep = vec![true; cubes.len()];
        for i in 0..cubes.len() {
            for j in 0..cubes.len() {
                if i != j && keep[j] && cubes[i].implies(cubes[j]) && cubes[i] != cubes[j] {
                    keep[i] = false;
                    changed = true;
                    break;
                }
            }
        }
        let mut next: Vec<Cube> = cubes
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(c, _)| *c)
            .collect();
        // Resolution on one variable: c&x | c&!x = c; also c&x | c'&!x with c' ⊆ c
        // lets the first lose x (c | c'&!x).
        'outer: for i in 0..next.len() {
            for j in 0..next.len() {
                if i == j {
                    continue;
                }
                let (a, b) = (next[i], next[j]);
                let clash = (a.pos & b.neg) | (a.neg & b.pos);
                if clash.count_ones() != 1 {
                    continue;
                }
                let a_rest = Cube {
                    pos: a.pos & !clash,
                    neg: a.neg & !clash,
                };
                let b_rest = Cube {
                    pos: b.pos & !clash,
                    neg: b.neg & !clash,
                };
                if a_rest.implies(b_rest) {
                    // a = a_rest & l, b = b_rest & !l with a_rest ⊆ b_rest:
                    // a | b = a_rest | b (for letters of a_rest, either l or !l; !l ones are in b).
                    next[i] = a_rest;
                    changed = true;
                    break 'outer;
                }
            }
        }
        cubes = next;
        if !changed {
            break;
        }
    }
    if cubes.contains(&Cube::TRUE) {
        return Guard::tt();
    }
    cubes.sort();
    Guard { cubes }
}

/// The letters of `c` that satisfy no cube of `cubes`, as disjoint cubes (Shannon
/// splitting on the variables of compatible cubes).
pub(crate) fn cube_minus(c: Cube, cubes: &[Cube]) -> Vec<Cube> {
    match split_cube(c, cubes) {
        CubeSplit::Implied => Vec::new(),
        CubeSplit::Disjoint => vec![c],
        CubeSplit::Halves(compat, hi, lo) => {
            let mut out = cube_minus(hi, &compat);
            out.extend(cube_minus(lo, &compat));
            out
        }
    }
}

/// `a ∧ ¬b`, simplified.
pub(crate) fn guard_minus(a: &Guard, b: &Guard) -> Guard {
    let cubes = a
        .cubes
        .iter()
        .flat_map(|&c| cube_minus(c, &b.cubes))
        .collect();
    simplify(&Guard { cubes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn arb_cube() -> impl Strategy<Value = Cube> {
        (0u64..16, 0u64..16).prop_map(|(p, n)| Cube {
            pos: p & !n,
            neg: n & !p,
        })
    }

    fn arb_guard() -> impl Strategy<Value = Guard> {
        proptest::collection::vec(arb_cube(), 0..4).prop_map(|cubes| Guard { cubes })
    }

    proptest! {
        /// Each operation against the truth table over the 16 letters of 4 propositions.
        #[test]
        fn guard_operations_match_truth_tables(a in arb_guard(), b in arb_guard()) {
            let letters = 0u64..16;
            let imp = letters.clone().all(|l| !a.matches(l) || b.matches(l));
            prop_assert_eq!(guard_implies(&a, &b), imp);
            let s = simplify(&a);
            let m = guard_minus(&a, &b);
            for l in letters {
                prop_assert_eq!(s.matches(l), a.matches(l));
                prop_assert_eq!(m.matches(l), a.matches(l) && !b.matches(l));
            }
        }
    }
}
