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

/// The number of nodes of `nnf(f)` (with `negated`, of `negate(f)`), computed in
/// linear time without building it, saturating at `u64::MAX`. `<->` and `xor` copy both
/// operands in both polarities, so a chain of n of them has about 2ⁿ nodes.
pub(crate) fn nnf_size(f: &Ltl, negated: bool) -> u64 {
    let (pos, neg) = sizes(f);
    if negated { neg } else { pos }
}

/// (size of nnf(f), size of nnf(¬f)).
fn sizes(f: &Ltl) -> (u64, u64) {
    use Ltl::*;
    let add = |xs: &[u64]| xs.iter().fold(1u64, |acc, &x| acc.saturating_add(x));
    match f {
        True | False => (1, 1),
        Ap(_) => (1, 2),
        Not(a) => {
            let (p, n) = sizes(a);
            (n, p)
        }
        Next(a) | Finally(a) | Globally(a) => {
            let (p, n) = sizes(a);
            (add(&[p]), add(&[n]))
        }
        And(a, b)
        | Or(a, b)
        | Until(a, b)
        | Release(a, b)
        | WeakUntil(a, b)
        | StrongRelease(a, b) => {
            let ((pa, na), (pb, nb)) = (sizes(a), sizes(b));
            (add(&[pa, pb]), add(&[na, nb]))
        }
        Implies(a, b) => {
            let ((pa, na), (pb, nb)) = (sizes(a), sizes(b));
            (add(&[na, pb]), add(&[pa, nb]))
        }
        // (a & b) | (!a & !b), and its negation (a & !b) | (!a & b): 3 junctions.
        Equiv(a, b) | Xor(a, b) => {
            let ((pa, na), (pb, nb)) = (sizes(a), sizes(b));
            let both = add(&[2, pa, pb, na, nb]);
            (both, both)
        }
    }
}

/// True when `f` is in negation normal form (the tests' check).
#[cfg(test)]
pub(crate) fn is_nnf(f: &Ltl) -> bool {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::random::random_ltl;
    use rand::SeedableRng;

    #[test]
    fn nnf_size_is_the_size_of_the_nnf() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..2000 {
            let f = random_ltl(&mut rng, 3, 5);
            assert_eq!(nnf_size(&f, false), nnf(&f).size() as u64, "{f:?}");
            assert_eq!(nnf_size(&f, true), negate(&f).size() as u64, "{f:?}");
        }
    }

    #[test]
    fn an_iff_chain_doubles_without_being_built() {
        let mut f = Ltl::Ap(0);
        for i in 1..200 {
            f = Ltl::equiv(f, Ltl::Ap(i % 2));
        }
        assert_eq!(nnf_size(&f, false), u64::MAX);
    }
}
