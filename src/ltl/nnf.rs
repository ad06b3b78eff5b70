//! Negation normal form: negations only on propositions, no `->`, `<->`, `xor`.
//! The temporal operators X F G U R W M are all kept, using their duals
//! (¬X f = X ¬f, ¬(f U g) = ¬f R ¬g, ¬(f W g) = ¬f M ¬g, …).

use super::Ltl;

/// The negation normal form of `f`.
pub fn nnf(f: &Ltl) -> Ltl {
    to_nnf(f, false)
}

/// The negation normal form of `¬f`.
pub fn negate(f: &Ltl) -> Ltl {
    to_nnf(f, true)
}

/// True when `f` is in negation normal form.
pub fn is_nnf(f: &Ltl) -> bool {
    use Ltl::*;
    match f {
        True | False | Ap(_) => true,
        Not(a) => matches!(**a, Ap(_)),
        Implies(..) | Equiv(..) | Xor(..) => false,
        _ => f.children().iter().all(|c| is_nnf(c)),
    }
}

fn to_nnf(f: &Ltl, neg: bool) -> Ltl {
    use Ltl::*;
    let p = |g: &Ltl| to_nnf(g, false);
    let n = |g: &Ltl| to_nnf(g, true);
    match (f, neg) {
        (True, false) | (False, true) => True,
        (False, false) | (True, true) => False,
        (Ap(i), false) => Ap(*i),
        (Ap(i), true) => Ltl::lnot(Ap(*i)),
        (Not(a), _) => to_nnf(a, !neg),
        (And(a, b), false) => Ltl::and(p(a), p(b)),
        (And(a, b), true) => Ltl::or(n(a), n(b)),
        (Or(a, b), false) => Ltl::or(p(a), p(b)),
        (Or(a, b), true) => Ltl::and(n(a), n(b)),
        (Implies(a, b), false) => Ltl::or(n(a), p(b)),
        (Implies(a, b), true) => Ltl::and(p(a), n(b)),
        // a <-> b = (a & b) | (!a & !b);  !(a <-> b) = (a & !b) | (!a & b)
        (Equiv(a, b), false) | (Xor(a, b), true) => {
            Ltl::or(Ltl::and(p(a), p(b)), Ltl::and(n(a), n(b)))
        }
        (Equiv(a, b), true) | (Xor(a, b), false) => {
            Ltl::or(Ltl::and(p(a), n(b)), Ltl::and(n(a), p(b)))
        }
        (Next(a), _) => Ltl::next(to_nnf(a, neg)),
        (Finally(a), false) => Ltl::finally(p(a)),
        (Finally(a), true) => Ltl::globally(n(a)),
        (Globally(a), false) => Ltl::globally(p(a)),
        (Globally(a), true) => Ltl::finally(n(a)),
        (Until(a, b), false) => Ltl::until(p(a), p(b)),
        (Until(a, b), true) => Ltl::release(n(a), n(b)),
        (Release(a, b), false) => Ltl::release(p(a), p(b)),
        (Release(a, b), true) => Ltl::until(n(a), n(b)),
        (WeakUntil(a, b), false) => Ltl::weak_until(p(a), p(b)),
        (WeakUntil(a, b), true) => Ltl::strong_release(n(a), n(b)),
        (StrongRelease(a, b), false) => Ltl::strong_release(p(a), p(b)),
        (StrongRelease(a, b), true) => Ltl::weak_until(n(a), n(b)),
    }
}
