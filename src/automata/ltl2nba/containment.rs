//! Boolean simplification with language-containment checks, as in Spot's simplifier
//! (Babiak et al., TACAS 2012, "containment checks"): in a conjunction, a conjunct
//! implied by the others is dropped, and inside a disjunctive conjunct, sub-conjuncts
//! implied by the other conjuncts become `true`; in a disjunction, a disjunct implying
//! the others is dropped. `a ⇒ b` is decided exactly by checking that the TGBA of
//! `a ∧ ¬b` (built by the same VWAA route, without this pass) is empty.

use super::{gba, rewrite, tgba_reduce, vwaa};
use crate::ltl::Ltl;
use crate::ltl::nnf::{negate, nnf};

/// Formulas larger than this are left alone (each check is a translation).
const MAX_SIZE: usize = 80;
/// At most this many operands of one `&` / `|` are examined.
const MAX_PARTS: usize = 8;

/// Whether every word satisfying `a` satisfies `b`.
pub fn implies(a: &Ltl, b: &Ltl) -> bool {
    let f = rewrite::rewrite(&Ltl::and(nnf(a), negate(b)));
    match f {
        Ltl::False => true,
        Ltl::True => false,
        f => tgba_reduce::is_empty(&gba::build(&vwaa::build(&f))),
    }
}

fn flatten(f: &Ltl, and: bool, out: &mut Vec<Ltl>) {
    match f {
        Ltl::And(a, b) if and => {
            flatten(a, and, out);
            flatten(b, and, out);
        }
        Ltl::Or(a, b) if !and => {
            flatten(a, and, out);
            flatten(b, and, out);
        }
        g => out.push(g.clone()),
    }
}

/// The right-nested conjunction (`and`) or disjunction of `xs`; `true` or `false` when
/// there is none.
pub(super) fn join(xs: Vec<Ltl>, and: bool) -> Ltl {
    let mut it = xs.into_iter().rev();
    let Some(mut acc) = it.next() else {
        return if and { Ltl::True } else { Ltl::False };
    };
    for x in it {
        acc = if and {
            Ltl::and(x, acc)
        } else {
            Ltl::or(x, acc)
        };
    }
    acc
}

/// The conjunction of all parts but the i-th.
fn others(parts: &[Ltl], i: usize, and: bool) -> Ltl {
    join(
        parts
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, p)| p.clone())
            .collect(),
        and,
    )
}

fn simplify_node(f: &Ltl) -> Ltl {
    let and = matches!(f, Ltl::And(..));
    let mut parts = Vec::new();
    flatten(f, and, &mut parts);
    if parts.len() > MAX_PARTS {
        return f.clone();
    }
    // Drop redundant operands one at a time (each drop is checked against the rest).
    let mut i = 0;
    while i < parts.len() && parts.len() > 1 {
        let rest = others(&parts, i, and);
        let redundant = if and {
            implies(&rest, &parts[i])
        } else {
            implies(&parts[i], &rest)
        };
        if redundant {
            parts.remove(i);
        } else {
            i += 1;
        }
    }
    if and && parts.len() > 1 {
        // a ∧ ((b ∧ c) ∨ d) = a ∧ (b ∨ d) when a ⇒ c.
        for i in 0..parts.len() {
            if !matches!(parts[i], Ltl::Or(..)) {
                continue;
            }
            let context = others(&parts, i, true);
            let mut disjuncts = Vec::new();
            flatten(&parts[i], false, &mut disjuncts);
            let new: Vec<Ltl> = disjuncts
                .into_iter()
                .map(|d| {
                    let mut cs = Vec::new();
                    flatten(&d, true, &mut cs);
                    if cs.len() < 2 {
                        return d;
                    }
                    let kept: Vec<Ltl> = cs.into_iter().filter(|c| !implies(&context, c)).collect();
                    join(kept, true)
                })
                .collect();
            parts[i] = join(new, false);
        }
    }
    join(parts, and)
}

/// An equivalent formula, simplified bottom-up with containment checks and rewritten.
pub fn simplify(f: &Ltl) -> Ltl {
    if f.size() > MAX_SIZE {
        return f.clone();
    }
    rewrite::rewrite(&go(f))
}

fn go(f: &Ltl) -> Ltl {
    use Ltl::*;
    let g = match f {
        True | False | Ap(_) | Not(_) => return f.clone(),
        And(a, b) => Ltl::and(go(a), go(b)),
        Or(a, b) => Ltl::or(go(a), go(b)),
        Next(a) => Ltl::next(go(a)),
        Finally(a) => Ltl::finally(go(a)),
        Globally(a) => Ltl::globally(go(a)),
        Until(a, b) => Ltl::until(go(a), go(b)),
        Release(a, b) => Ltl::release(go(a), go(b)),
        WeakUntil(a, b) => Ltl::weak_until(go(a), go(b)),
        StrongRelease(a, b) => Ltl::strong_release(go(a), go(b)),
        Implies(..) | Equiv(..) | Xor(..) => return go(&nnf(f)),
    };
    match g {
        And(..) | Or(..) => simplify_node(&g),
        g => g,
    }
}
