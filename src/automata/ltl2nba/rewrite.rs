//! Language-preserving rewriting of NNF formulas before the VWAA is built, so that it
//! has fewer states: constant folding, merging of `F`s in disjunctions and `G`s in
//! conjunctions (`F a | F b = F(a | b)`), and the rules of Etessami & Holzmann
//! (CONCUR 2000) / Spot for eventual and universal subformulas (`F e = e`, `G u = u`,
//! `F(a & q) = F a & q`, `G(a | q) = G a | q` for q both eventual and universal).

use crate::ltl::Ltl;

/// `f ≡ F f`, decided syntactically.
fn eventual(f: &Ltl) -> bool {
    use Ltl::*;
    match f {
        True | False | Finally(_) => true,
        And(a, b) | Or(a, b) | Release(a, b) => eventual(a) && eventual(b),
        Next(a) | Globally(a) => eventual(a),
        Until(_, b) => eventual(b),
        StrongRelease(a, b) => eventual(a) && eventual(b),
        _ => false,
    }
}

/// `f ≡ G f`, decided syntactically.
fn universal(f: &Ltl) -> bool {
    use Ltl::*;
    match f {
        True | False | Globally(_) => true,
        And(a, b) | Or(a, b) | Until(a, b) => universal(a) && universal(b),
        Next(a) | Finally(a) => universal(a),
        Release(_, b) => universal(b),
        WeakUntil(a, b) => universal(a) && universal(b),
        _ => false,
    }
}

/// Invariant under taking or adding prefixes: `X q = F q = G q = q`.
fn suffix_invariant(f: &Ltl) -> bool {
    eventual(f) && universal(f)
}

fn flatten(f: Ltl, and: bool, out: &mut Vec<Ltl>) {
    match f {
        Ltl::And(a, b) if and => {
            flatten(*a, and, out);
            flatten(*b, and, out);
        }
        Ltl::Or(a, b) if !and => {
            flatten(*a, and, out);
            flatten(*b, and, out);
        }
        g => out.push(g),
    }
}

fn complement_literals(xs: &[Ltl]) -> bool {
    xs.iter().any(|x| match x {
        Ltl::Not(a) => xs.contains(a),
        _ => false,
    })
}

/// Rebuilds a conjunction (`and`) or disjunction of already rewritten operands.
fn junction(xs: Vec<Ltl>, and: bool) -> Ltl {
    let (unit, zero) = if and {
        (Ltl::True, Ltl::False)
    } else {
        (Ltl::False, Ltl::True)
    };
    let mut flat = Vec::new();
    for x in xs {
        flatten(x, and, &mut flat);
    }
    flat.retain(|x| *x != unit);
    if flat.contains(&zero) || complement_literals(&flat) {
        return zero;
    }
    // Merge G's (conjunction) or F's (disjunction), X's, and FG's / GF's.
    let mut rest = Vec::new();
    let mut nexts = Vec::new();
    let mut mono = Vec::new(); // G under &, F under |
    let mut nested = Vec::new(); // F G under &, G F under |
    for x in flat {
        match x {
            Ltl::Next(a) => nexts.push(*a),
            Ltl::Globally(a) if and => mono.push(*a),
            Ltl::Finally(a) if !and => mono.push(*a),
            Ltl::Finally(a) if and && matches!(*a, Ltl::Globally(_)) => match *a {
                Ltl::Globally(b) => nested.push(*b),
                _ => unreachable!(),
            },
            Ltl::Globally(a) if !and && matches!(*a, Ltl::Finally(_)) => match *a {
                Ltl::Finally(b) => nested.push(*b),
                _ => unreachable!(),
            },
            g => rest.push(g),
        }
    }
    let mut parts = rest;
    let single = |xs: Vec<Ltl>, k: &dyn Fn(Ltl) -> Ltl| -> Option<Ltl> {
        if xs.is_empty() {
            return None;
        }
        let inner = if xs.len() == 1 {
            xs.into_iter().next().expect("one")
        } else {
            junction(xs, and)
        };
        Some(rewrite(&k(inner)))
    };
    parts.extend(single(nexts, &Ltl::next));
    // F x | q = F(x | q) and G x & q = G(x & q) for suffix-invariant q: one state less.
    if !mono.is_empty() {
        let (qs, others): (Vec<Ltl>, Vec<Ltl>) = parts.into_iter().partition(suffix_invariant);
        parts = others;
        mono.extend(qs);
        for x in nested.drain(..) {
            mono.push(if and {
                Ltl::finally(Ltl::globally(x))
            } else {
                Ltl::globally(Ltl::finally(x))
            });
        }
    }
    if and {
        parts.extend(single(mono, &Ltl::globally));
        parts.extend(single(nested, &|x| Ltl::finally(Ltl::globally(x))));
    } else {
        parts.extend(single(mono, &Ltl::finally));
        parts.extend(single(nested, &|x| Ltl::globally(Ltl::finally(x))));
    }
    // The merged parts may have become constants.
    parts.retain(|x| *x != unit);
    if parts.contains(&zero) {
        return zero;
    }
    parts.sort();
    parts.dedup();
    super::containment::join(parts, and)
}

/// The operands of `f` as an `&` (`and`) or `|` (otherwise) when there are several and
/// one of them is a junction of the dual kind with a suffix-invariant operand mixed
/// with others.
fn splittable(f: &Ltl, and: bool) -> Option<Vec<Ltl>> {
    let mut parts = Vec::new();
    flatten(f.clone(), and, &mut parts);
    if parts.len() < 2 {
        return None;
    }
    let mixed = parts.iter().any(|p| {
        let mut inner = Vec::new();
        flatten(p.clone(), !and, &mut inner);
        inner.len() > 1 && inner.iter().any(suffix_invariant) && !inner.iter().all(suffix_invariant)
    });
    mixed.then_some(parts)
}

/// An equivalent NNF formula, usually with fewer temporal subformulas.
pub(crate) fn rewrite(f: &Ltl) -> Ltl {
    use Ltl::*;
    match f {
        True | False | Ap(_) | Not(_) => f.clone(),
        Implies(..) | Equiv(..) | Xor(..) => rewrite(&crate::ltl::nnf::nnf(f)),
        And(a, b) => junction(vec![rewrite(a), rewrite(b)], true),
        Or(a, b) => junction(vec![rewrite(a), rewrite(b)], false),
        Next(a) => {
            let a = rewrite(a);
            if matches!(a, True | False) || suffix_invariant(&a) {
                a
            } else {
                Ltl::next(a)
            }
        }
        Finally(a) => {
            let a = rewrite(a);
            if eventual(&a) {
                return a;
            }
            // F(d1 | d2) = F d1 | F d2, when some d_i has a suffix-invariant conjunct
            // that the next rule can pull out (the pure F's merge again).
            if let Some(ds) = splittable(&a, false) {
                return junction(
                    ds.into_iter().map(|d| rewrite(&Ltl::finally(d))).collect(),
                    false,
                );
            }
            // F(x & q) = F x & q for suffix-invariant q.
            let mut xs = Vec::new();
            flatten(a.clone(), true, &mut xs);
            let (qs, others): (Vec<Ltl>, Vec<Ltl>) = xs.into_iter().partition(suffix_invariant);
            if !qs.is_empty() && !others.is_empty() {
                let inner = rewrite(&Ltl::finally(junction(others, true)));
                return junction(vec![inner, junction(qs, true)], true);
            }
            Ltl::finally(a)
        }
        Globally(a) => {
            let a = rewrite(a);
            if universal(&a) {
                return a;
            }
            // G(c1 & c2) = G c1 & G c2, when some c_i has a suffix-invariant disjunct.
            if let Some(cs) = splittable(&a, true) {
                return junction(
                    cs.into_iter().map(|c| rewrite(&Ltl::globally(c))).collect(),
                    true,
                );
            }
            // G(x | q) = G x | q for suffix-invariant q.
            let mut xs = Vec::new();
            flatten(a.clone(), false, &mut xs);
            let (qs, others): (Vec<Ltl>, Vec<Ltl>) = xs.into_iter().partition(suffix_invariant);
            if !qs.is_empty() && !others.is_empty() {
                let inner = rewrite(&Ltl::globally(junction(others, false)));
                return junction(vec![inner, junction(qs, false)], false);
            }
            Ltl::globally(a)
        }
        Until(a, b) => {
            let (a, b) = (rewrite(a), rewrite(b));
            match (&a, &b) {
                (_, True | False) => b,
                (False, _) => b,
                (True, _) => rewrite(&Ltl::finally(b)),
                _ if a == b || eventual(&b) => b,
                _ => Ltl::until(a, b),
            }
        }
        Release(a, b) => {
            let (a, b) = (rewrite(a), rewrite(b));
            match (&a, &b) {
                (_, True | False) => b,
                (True, _) => b,
                (False, _) => rewrite(&Ltl::globally(b)),
                _ if a == b || universal(&b) => b,
                _ => Ltl::release(a, b),
            }
        }
        WeakUntil(a, b) => {
            let (a, b) = (rewrite(a), rewrite(b));
            match (&a, &b) {
                (True, _) | (_, True) => True,
                (False, _) => b,
                (_, False) => rewrite(&Ltl::globally(a)),
                _ if a == b => a,
                _ => Ltl::weak_until(a, b),
            }
        }
        StrongRelease(a, b) => {
            let (a, b) = (rewrite(a), rewrite(b));
            match (&a, &b) {
                (_, False) | (False, _) => False,
                (True, _) => b,
                (_, True) => rewrite(&Ltl::finally(a)),
                _ if a == b => a,
                _ => Ltl::strong_release(a, b),
            }
        }
    }
}
