//! Language-preserving simplifications (F F p = F p, X true = true, …). Owner: LTL
//! front end.
//!
//! Every rule rewrites the root of a subformula into an equivalent, strictly smaller
//! one, so [`simplify`] (rules bottom-up, repeated to a fixpoint) terminates, never
//! grows a formula, and is idempotent. Each rule is property-tested against the lasso
//! evaluator.

use super::Ltl;

/// A formula equivalent to `f`, never larger, with `simplify(simplify(f)) == simplify(f)`.
pub fn simplify(f: &Ltl) -> Ltl {
    let mut cur = pass(f);
    loop {
        let next = pass(&cur);
        if next == cur {
            return cur;
        }
        cur = next;
    }
}

/// One bottom-up pass: simplify the children, then rewrite the root until no rule
/// applies.
fn pass(f: &Ltl) -> Ltl {
    use Ltl::*;
    let s = |g: &Ltl| Box::new(pass(g));
    let mut node = match f {
        True | False | Ap(_) => f.clone(),
        Not(a) => Not(s(a)),
        Next(a) => Next(s(a)),
        Finally(a) => Finally(s(a)),
        Globally(a) => Globally(s(a)),
        And(a, b) => And(s(a), s(b)),
        Or(a, b) => Or(s(a), s(b)),
        Implies(a, b) => Implies(s(a), s(b)),
        Equiv(a, b) => Equiv(s(a), s(b)),
        Xor(a, b) => Xor(s(a), s(b)),
        Until(a, b) => Until(s(a), s(b)),
        Release(a, b) => Release(s(a), s(b)),
        WeakUntil(a, b) => WeakUntil(s(a), s(b)),
        StrongRelease(a, b) => StrongRelease(s(a), s(b)),
    };
    while let Some(g) = rewrite_root(&node) {
        node = g;
    }
    node
}

/// The first rule of [`RULES`] that applies at the root of `f`, applied.
fn rewrite_root(f: &Ltl) -> Option<Ltl> {
    RULES.iter().find_map(|(_, rule)| rule(f))
}

/// A rewrite at the root: `Some(g)` with `g ≡ f` and `size(g) < size(f)`.
type Rule = fn(&Ltl) -> Option<Ltl>;

/// True when `a` is `¬b` or `b` is `¬a`.
fn complementary(a: &Ltl, b: &Ltl) -> bool {
    matches!(a, Ltl::Not(x) if **x == *b) || matches!(b, Ltl::Not(y) if **y == *a)
}

/// `¬a`, folding a double negation (never larger than `Not(a)`).
fn not(a: &Ltl) -> Ltl {
    match a {
        Ltl::Not(x) => (**x).clone(),
        _ => Ltl::lnot(a.clone()),
    }
}

/// Backward-closed formulas ("eventualities"): if one holds at position k it holds at
/// every j ≤ k. `F x` is one, and so is every suffix-invariant formula; `&` and `|`
/// preserve the property. For them `F φ ≡ φ`, `a U φ ≡ φ` and `G φ` is suffix invariant.
fn eventual(f: &Ltl) -> bool {
    match f {
        Ltl::Finally(_) => true,
        Ltl::And(a, b) | Ltl::Or(a, b) => eventual(a) && eventual(b),
        _ => suffix_invariant(f),
    }
}

/// Forward-closed formulas: if one holds at position k it holds at every j ≥ k. `G x`
/// is one, and so is every suffix-invariant formula; `&` and `|` preserve it. For them
/// `G φ ≡ φ`, `a R φ ≡ φ` and `F φ` is suffix invariant.
fn universal(f: &Ltl) -> bool {
    match f {
        Ltl::Globally(_) => true,
        Ltl::And(a, b) | Ltl::Or(a, b) => universal(a) && universal(b),
        _ => suffix_invariant(f),
    }
}

/// Formulas whose truth is the same at every position (no finite prefix matters), such
/// as `G F x` and `F G x`: `G φ` for an eventuality φ (it says φ holds infinitely
/// often), `F φ` for a forward-closed φ, constants, and `&`, `|`, `X` of such. For them
/// `X φ ≡ F φ ≡ G φ ≡ φ`.
fn suffix_invariant(f: &Ltl) -> bool {
    match f {
        Ltl::True | Ltl::False => true,
        Ltl::Globally(a) => eventual(a),
        Ltl::Finally(a) => universal(a),
        Ltl::Next(a) => suffix_invariant(a),
        Ltl::And(a, b) | Ltl::Or(a, b) => suffix_invariant(a) && suffix_invariant(b),
        _ => false,
    }
}

/// The rules, by name, tried in order at each node.
pub(crate) const RULES: &[(&str, Rule)] = &[
    // --- negation
    ("not-const", |f| match f {
        Ltl::Not(a) => match **a {
            Ltl::True => Some(Ltl::False),
            Ltl::False => Some(Ltl::True),
            _ => None,
        },
        _ => None,
    }),
    ("not-not", |f| match f {
        Ltl::Not(a) => match &**a {
            Ltl::Not(b) => Some((**b).clone()),
            _ => None,
        },
        _ => None,
    }),
    // --- and
    ("and-const", |f| match f {
        Ltl::And(a, b) => match (&**a, &**b) {
            (Ltl::False, _) | (_, Ltl::False) => Some(Ltl::False),
            (Ltl::True, x) | (x, Ltl::True) => Some(x.clone()),
            _ => None,
        },
        _ => None,
    }),
    ("and-idem", |f| match f {
        Ltl::And(a, b) if a == b => Some((**a).clone()),
        _ => None,
    }),
    ("and-contra", |f| match f {
        Ltl::And(a, b) if complementary(a, b) => Some(Ltl::False),
        _ => None,
    }),
    // a & (a | b) = a, and its mirror images
    ("and-absorb", |f| match f {
        Ltl::And(a, b) => match (&**a, &**b) {
            (x, Ltl::Or(p, q)) | (Ltl::Or(p, q), x) if **p == *x || **q == *x => Some(x.clone()),
            _ => None,
        },
        _ => None,
    }),
    // X a & X b = X (a & b)
    ("and-next", |f| match f {
        Ltl::And(a, b) => match (&**a, &**b) {
            (Ltl::Next(x), Ltl::Next(y)) => Some(Ltl::next(Ltl::and((**x).clone(), (**y).clone()))),
            _ => None,
        },
        _ => None,
    }),
    // G a & G b = G (a & b)
    ("and-globally", |f| match f {
        Ltl::And(a, b) => match (&**a, &**b) {
            (Ltl::Globally(x), Ltl::Globally(y)) => {
                Some(Ltl::globally(Ltl::and((**x).clone(), (**y).clone())))
            }
            _ => None,
        },
        _ => None,
    }),
    // --- or
    ("or-const", |f| match f {
        Ltl::Or(a, b) => match (&**a, &**b) {
            (Ltl::True, _) | (_, Ltl::True) => Some(Ltl::True),
            (Ltl::False, x) | (x, Ltl::False) => Some(x.clone()),
            _ => None,
        },
        _ => None,
    }),
    ("or-idem", |f| match f {
        Ltl::Or(a, b) if a == b => Some((**a).clone()),
        _ => None,
    }),
    ("or-excluded-middle", |f| match f {
        Ltl::Or(a, b) if complementary(a, b) => Some(Ltl::True),
        _ => None,
    }),
    // a | (a & b) = a, and its mirror images
    ("or-absorb", |f| match f {
        Ltl::Or(a, b) => match (&**a, &**b) {
            (x, Ltl::And(p, q)) | (Ltl::And(p, q), x) if **p == *x || **q == *x => Some(x.clone()),
            _ => None,
        },
        _ => None,
    }),
    // X a | X b = X (a | b)
    ("or-next", |f| match f {
        Ltl::Or(a, b) => match (&**a, &**b) {
            (Ltl::Next(x), Ltl::Next(y)) => Some(Ltl::next(Ltl::or((**x).clone(), (**y).clone()))),
            _ => None,
        },
        _ => None,
    }),
    // F a | F b = F (a | b)
    ("or-finally", |f| match f {
        Ltl::Or(a, b) => match (&**a, &**b) {
            (Ltl::Finally(x), Ltl::Finally(y)) => {
                Some(Ltl::finally(Ltl::or((**x).clone(), (**y).clone())))
            }
            _ => None,
        },
        _ => None,
    }),
    // --- implies, equiv, xor
    ("implies-const", |f| match f {
        Ltl::Implies(a, b) => match (&**a, &**b) {
            (Ltl::False, _) | (_, Ltl::True) => Some(Ltl::True),
            (Ltl::True, x) => Some(x.clone()),
            (x, Ltl::False) => Some(not(x)),
            _ => None,
        },
        _ => None,
    }),
    ("implies-self", |f| match f {
        Ltl::Implies(a, b) if a == b => Some(Ltl::True),
        _ => None,
    }),
    ("equiv-const", |f| match f {
        Ltl::Equiv(a, b) => match (&**a, &**b) {
            (Ltl::True, x) | (x, Ltl::True) => Some(x.clone()),
            (Ltl::False, x) | (x, Ltl::False) => Some(not(x)),
            _ => None,
        },
        _ => None,
    }),
    ("equiv-self", |f| match f {
        Ltl::Equiv(a, b) if a == b => Some(Ltl::True),
        Ltl::Equiv(a, b) if complementary(a, b) => Some(Ltl::False),
        _ => None,
    }),
    ("xor-const", |f| match f {
        Ltl::Xor(a, b) => match (&**a, &**b) {
            (Ltl::False, x) | (x, Ltl::False) => Some(x.clone()),
            (Ltl::True, x) | (x, Ltl::True) => Some(not(x)),
            _ => None,
        },
        _ => None,
    }),
    ("xor-self", |f| match f {
        Ltl::Xor(a, b) if a == b => Some(Ltl::False),
        Ltl::Xor(a, b) if complementary(a, b) => Some(Ltl::True),
        _ => None,
    }),
    // --- unary temporal
    ("next-const", |f| match f {
        Ltl::Next(a) if matches!(**a, Ltl::True | Ltl::False) => Some((**a).clone()),
        _ => None,
    }),
    ("finally-const", |f| match f {
        Ltl::Finally(a) if matches!(**a, Ltl::True | Ltl::False) => Some((**a).clone()),
        _ => None,
    }),
    ("globally-const", |f| match f {
        Ltl::Globally(a) if matches!(**a, Ltl::True | Ltl::False) => Some((**a).clone()),
        _ => None,
    }),
    // F φ = φ for an eventuality φ: F F p = F p, F (F a & F b) = F a & F b,
    // F G F p = G F p
    ("finally-eventual", |f| match f {
        Ltl::Finally(a) if eventual(a) => Some((**a).clone()),
        _ => None,
    }),
    // G φ = φ for a forward-closed φ: G G p = G p, G F G p = F G p
    ("globally-universal", |f| match f {
        Ltl::Globally(a) if universal(a) => Some((**a).clone()),
        _ => None,
    }),
    // X under G F or F G, or under G of an eventuality (F of a forward-closed φ),
    // goes: G F X a = G F a, F G X a = F G a, G X φ = G φ for φ ≡ F φ, F X φ = F φ
    // for φ ≡ G φ (each is X G F a = G F a once X is pulled out: G X φ = X G φ).
    // Without them G F X¹³ a makes a tableau track 2¹³ pending X obligations.
    ("gf-next", |f| match f {
        Ltl::Globally(a) => match &**a {
            Ltl::Finally(b) => match &**b {
                Ltl::Next(c) => Some(Ltl::globally(Ltl::finally((**c).clone()))),
                _ => None,
            },
            _ => None,
        },
        _ => None,
    }),
    ("fg-next", |f| match f {
        Ltl::Finally(a) => match &**a {
            Ltl::Globally(b) => match &**b {
                Ltl::Next(c) => Some(Ltl::finally(Ltl::globally((**c).clone()))),
                _ => None,
            },
            _ => None,
        },
        _ => None,
    }),
    ("globally-next-eventual", |f| match f {
        Ltl::Globally(a) => match &**a {
            Ltl::Next(b) if eventual(b) => Some(Ltl::globally((**b).clone())),
            _ => None,
        },
        _ => None,
    }),
    ("finally-next-universal", |f| match f {
        Ltl::Finally(a) => match &**a {
            Ltl::Next(b) if universal(b) => Some(Ltl::finally((**b).clone())),
            _ => None,
        },
        _ => None,
    }),
    // X φ = φ for a suffix-invariant φ: X F G p = F G p, X G F p = G F p
    ("next-suffix-invariant", |f| match f {
        Ltl::Next(a) if suffix_invariant(a) => Some((**a).clone()),
        _ => None,
    }),
    // G F a | G F b = G F (a | b)
    ("or-gf", |f| match f {
        Ltl::Or(a, b) => match (&**a, &**b) {
            (Ltl::Globally(x), Ltl::Globally(y)) => match (&**x, &**y) {
                (Ltl::Finally(p), Ltl::Finally(q)) => Some(Ltl::globally(Ltl::finally(Ltl::or(
                    (**p).clone(),
                    (**q).clone(),
                )))),
                _ => None,
            },
            _ => None,
        },
        _ => None,
    }),
    // F G a & F G b = F G (a & b)
    ("and-fg", |f| match f {
        Ltl::And(a, b) => match (&**a, &**b) {
            (Ltl::Finally(x), Ltl::Finally(y)) => match (&**x, &**y) {
                (Ltl::Globally(p), Ltl::Globally(q)) => Some(Ltl::finally(Ltl::globally(
                    Ltl::and((**p).clone(), (**q).clone()),
                ))),
                _ => None,
            },
            _ => None,
        },
        _ => None,
    }),
    // a & G a = G a
    ("and-globally-absorb", |f| match f {
        Ltl::And(a, b) => match (&**a, &**b) {
            (x, g @ Ltl::Globally(y)) | (g @ Ltl::Globally(y), x) if **y == *x => Some(g.clone()),
            _ => None,
        },
        _ => None,
    }),
    // a | F a = F a
    ("or-finally-absorb", |f| match f {
        Ltl::Or(a, b) => match (&**a, &**b) {
            (x, g @ Ltl::Finally(y)) | (g @ Ltl::Finally(y), x) if **y == *x => Some(g.clone()),
            _ => None,
        },
        _ => None,
    }),
    // a U φ = φ for an eventuality φ (a U F b = F b)
    ("until-eventual", |f| match f {
        Ltl::Until(_, b) if eventual(b) => Some((**b).clone()),
        _ => None,
    }),
    // a R φ = φ for a forward-closed φ (a R G b = G b)
    ("release-universal", |f| match f {
        Ltl::Release(_, b) if universal(b) => Some((**b).clone()),
        _ => None,
    }),
    // F (a U b) = F b
    ("finally-until", |f| match f {
        Ltl::Finally(a) => match &**a {
            Ltl::Until(_, b) => Some(Ltl::finally((**b).clone())),
            _ => None,
        },
        _ => None,
    }),
    // G (a R b) = G b
    ("globally-release", |f| match f {
        Ltl::Globally(a) => match &**a {
            Ltl::Release(_, b) => Some(Ltl::globally((**b).clone())),
            _ => None,
        },
        _ => None,
    }),
    // X a U X b = X (a U b), and the same for R, W, M
    ("next-distributes", |f| {
        let (a, b) = match f {
            Ltl::Until(a, b)
            | Ltl::Release(a, b)
            | Ltl::WeakUntil(a, b)
            | Ltl::StrongRelease(a, b) => (a, b),
            _ => return None,
        };
        let (Ltl::Next(x), Ltl::Next(y)) = (&**a, &**b) else {
            return None;
        };
        let (x, y) = ((**x).clone(), (**y).clone());
        Some(Ltl::next(match f {
            Ltl::Until(..) => Ltl::until(x, y),
            Ltl::Release(..) => Ltl::release(x, y),
            Ltl::WeakUntil(..) => Ltl::weak_until(x, y),
            _ => Ltl::strong_release(x, y),
        }))
    }),
    // --- until: a U b = b | (a & X (a U b))
    ("until-const", |f| match f {
        Ltl::Until(a, b) => match (&**a, &**b) {
            (_, Ltl::True) => Some(Ltl::True),
            (_, Ltl::False) => Some(Ltl::False),
            (Ltl::False, x) => Some(x.clone()),
            (Ltl::True, x) => Some(Ltl::finally(x.clone())),
            _ => None,
        },
        _ => None,
    }),
    ("until-self", |f| match f {
        Ltl::Until(a, b) if a == b => Some((**a).clone()),
        _ => None,
    }),
    // a U (a U b) = a U b ; (a U b) U b = a U b
    ("until-nested", |f| match f {
        Ltl::Until(a, b) => match (&**a, &**b) {
            (x, Ltl::Until(p, _)) if **p == *x => Some((**b).clone()),
            (Ltl::Until(_, q), y) if **q == *y => Some((**a).clone()),
            _ => None,
        },
        _ => None,
    }),
    // --- weak until: a W b = (a U b) | G a
    ("weak-until-const", |f| match f {
        Ltl::WeakUntil(a, b) => match (&**a, &**b) {
            (_, Ltl::True) | (Ltl::True, _) => Some(Ltl::True),
            (Ltl::False, x) => Some(x.clone()),
            (x, Ltl::False) => Some(Ltl::globally(x.clone())),
            _ => None,
        },
        _ => None,
    }),
    ("weak-until-self", |f| match f {
        Ltl::WeakUntil(a, b) if a == b => Some((**a).clone()),
        _ => None,
    }),
    // --- release: a R b = ¬(¬a U ¬b)
    ("release-const", |f| match f {
        Ltl::Release(a, b) => match (&**a, &**b) {
            (_, Ltl::True) => Some(Ltl::True),
            (_, Ltl::False) => Some(Ltl::False),
            (Ltl::True, x) => Some(x.clone()),
            (Ltl::False, x) => Some(Ltl::globally(x.clone())),
            _ => None,
        },
        _ => None,
    }),
    ("release-self", |f| match f {
        Ltl::Release(a, b) if a == b => Some((**a).clone()),
        _ => None,
    }),
    // --- strong release: a M b = b U (a & b)
    ("strong-release-const", |f| match f {
        Ltl::StrongRelease(a, b) => match (&**a, &**b) {
            (_, Ltl::False) | (Ltl::False, _) => Some(Ltl::False),
            (Ltl::True, x) => Some(x.clone()),
            (x, Ltl::True) => Some(Ltl::finally(x.clone())),
            _ => None,
        },
        _ => None,
    }),
    ("strong-release-self", |f| match f {
        Ltl::StrongRelease(a, b) if a == b => Some((**a).clone()),
        _ => None,
    }),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::Ltl::*;
    use crate::ltl::eval::eval;
    use crate::ltl::nnf::nnf;
    use crate::ltl::random::strategies::{arb_lasso, arb_ltl};
    use proptest::prelude::*;

    fn p(i: u32) -> Ltl {
        Ap(i)
    }

    #[test]
    fn named_examples() {
        let a = p(0);
        let b = p(1);
        let cases = [
            (
                Ltl::finally(Ltl::finally(a.clone())),
                Ltl::finally(a.clone()),
            ),
            (
                Ltl::globally(Ltl::globally(a.clone())),
                Ltl::globally(a.clone()),
            ),
            (Ltl::next(True), True),
            (Ltl::next(False), False),
            (Ltl::until(a.clone(), True), True),
            (Ltl::until(False, a.clone()), a.clone()),
            (Ltl::until(a.clone(), False), False),
            (
                Ltl::globally(Ltl::finally(Ltl::globally(a.clone()))),
                Ltl::finally(Ltl::globally(a.clone())),
            ),
            (
                Ltl::finally(Ltl::globally(Ltl::finally(a.clone()))),
                Ltl::globally(Ltl::finally(a.clone())),
            ),
            (
                Ltl::next(Ltl::finally(Ltl::globally(a.clone()))),
                Ltl::finally(Ltl::globally(a.clone())),
            ),
            (
                Ltl::or(Ltl::finally(a.clone()), Ltl::finally(b.clone())),
                Ltl::finally(Ltl::or(a.clone(), b.clone())),
            ),
            (Ltl::and(a.clone(), a.clone()), a.clone()),
            (Ltl::or(a.clone(), Ltl::lnot(a.clone())), True),
            (Ltl::and(Ltl::lnot(a.clone()), a.clone()), False),
            // nested: X X true → true; (a & true) U (b | false) → a U b
            (Ltl::next(Ltl::next(True)), True),
            (
                Ltl::until(Ltl::and(a.clone(), True), Ltl::or(b.clone(), False)),
                Ltl::until(a.clone(), b.clone()),
            ),
            // a rule enabled only after the children are simplified:
            // F (F a & true) → F F a → F a
            (
                Ltl::finally(Ltl::and(Ltl::finally(a.clone()), True)),
                Ltl::finally(a.clone()),
            ),
        ];
        for (f, want) in cases {
            assert_eq!(simplify(&f), want, "{f:?}");
        }
        // φ_ex is already simple
        let phi = Ltl::and(
            Ltl::and(
                Ltl::globally(Ltl::finally(a.clone())),
                Ltl::globally(Ltl::finally(b)),
            ),
            Ltl::globally(Ltl::lnot(p(2))),
        );
        // G F a & G F b merges into G (F a & F b): equivalent and smaller
        let s = simplify(&phi);
        assert!(s.size() <= phi.size());
    }

    /// One instance of each rule's pattern, built from arbitrary subformulas `x`, `y`,
    /// so that the rule's side condition holds by construction.
    fn instances(x: &Ltl, y: &Ltl) -> Vec<(&'static str, Ltl)> {
        let mut out = boolean_instances(x, y);
        out.extend(unary_temporal_instances(x, y));
        out.extend(binary_temporal_instances(x, y));
        out
    }

    /// The instances of the rules of the Boolean connectives.
    fn boolean_instances(x: &Ltl, y: &Ltl) -> Vec<(&'static str, Ltl)> {
        let (x, y) = (x.clone(), y.clone());
        let nx = || Ltl::lnot(x.clone());
        vec![
            ("not-const", Ltl::lnot(True)),
            ("not-const", Ltl::lnot(False)),
            ("not-not", Ltl::lnot(nx())),
            ("and-const", Ltl::and(x.clone(), True)),
            ("and-const", Ltl::and(False, x.clone())),
            ("and-idem", Ltl::and(x.clone(), x.clone())),
            ("and-contra", Ltl::and(x.clone(), nx())),
            ("and-contra", Ltl::and(nx(), x.clone())),
            (
                "and-absorb",
                Ltl::and(x.clone(), Ltl::or(y.clone(), x.clone())),
            ),
            (
                "and-absorb",
                Ltl::and(Ltl::or(x.clone(), y.clone()), x.clone()),
            ),
            (
                "and-next",
                Ltl::and(Ltl::next(x.clone()), Ltl::next(y.clone())),
            ),
            (
                "and-globally",
                Ltl::and(Ltl::globally(x.clone()), Ltl::globally(y.clone())),
            ),
            ("or-const", Ltl::or(x.clone(), False)),
            ("or-const", Ltl::or(True, x.clone())),
            ("or-idem", Ltl::or(x.clone(), x.clone())),
            ("or-excluded-middle", Ltl::or(x.clone(), nx())),
            ("or-excluded-middle", Ltl::or(nx(), x.clone())),
            (
                "or-absorb",
                Ltl::or(x.clone(), Ltl::and(x.clone(), y.clone())),
            ),
            (
                "or-absorb",
                Ltl::or(Ltl::and(y.clone(), x.clone()), x.clone()),
            ),
            (
                "or-next",
                Ltl::or(Ltl::next(x.clone()), Ltl::next(y.clone())),
            ),
            (
                "or-finally",
                Ltl::or(Ltl::finally(x.clone()), Ltl::finally(y.clone())),
            ),
            ("implies-const", Ltl::implies(False, x.clone())),
            ("implies-const", Ltl::implies(x.clone(), True)),
            ("implies-const", Ltl::implies(True, x.clone())),
            ("implies-const", Ltl::implies(x.clone(), False)),
            ("implies-self", Ltl::implies(x.clone(), x.clone())),
            ("equiv-const", Ltl::equiv(x.clone(), True)),
            ("equiv-const", Ltl::equiv(False, x.clone())),
            ("equiv-self", Ltl::equiv(x.clone(), x.clone())),
            ("equiv-self", Ltl::equiv(x.clone(), nx())),
            ("xor-const", Ltl::xor(x.clone(), False)),
            ("xor-const", Ltl::xor(True, x.clone())),
            ("xor-self", Ltl::xor(x.clone(), x.clone())),
            ("xor-self", Ltl::xor(nx(), x.clone())),
        ]
    }

    /// The instances of the rules of X, F and G (and their mixtures).
    fn unary_temporal_instances(x: &Ltl, y: &Ltl) -> Vec<(&'static str, Ltl)> {
        let (x, y) = (x.clone(), y.clone());
        vec![
            ("next-const", Ltl::next(True)),
            ("next-const", Ltl::next(False)),
            ("finally-const", Ltl::finally(True)),
            ("finally-const", Ltl::finally(False)),
            ("globally-const", Ltl::globally(True)),
            ("globally-const", Ltl::globally(False)),
            ("finally-eventual", Ltl::finally(Ltl::finally(x.clone()))),
            (
                "finally-eventual",
                Ltl::finally(Ltl::and(Ltl::finally(x.clone()), Ltl::finally(y.clone()))),
            ),
            (
                "finally-eventual",
                Ltl::finally(Ltl::globally(Ltl::finally(x.clone()))),
            ),
            (
                "finally-eventual",
                Ltl::finally(Ltl::or(
                    Ltl::finally(x.clone()),
                    Ltl::finally(Ltl::globally(y.clone())),
                )),
            ),
            (
                "globally-universal",
                Ltl::globally(Ltl::globally(x.clone())),
            ),
            (
                "globally-universal",
                Ltl::globally(Ltl::or(Ltl::globally(x.clone()), Ltl::globally(y.clone()))),
            ),
            (
                "globally-universal",
                Ltl::globally(Ltl::finally(Ltl::globally(x.clone()))),
            ),
            (
                "globally-universal",
                Ltl::globally(Ltl::and(
                    Ltl::globally(x.clone()),
                    Ltl::globally(Ltl::finally(y.clone())),
                )),
            ),
            (
                "next-suffix-invariant",
                Ltl::next(Ltl::finally(Ltl::globally(x.clone()))),
            ),
            (
                "next-suffix-invariant",
                Ltl::next(Ltl::globally(Ltl::finally(x.clone()))),
            ),
            (
                "next-suffix-invariant",
                Ltl::next(Ltl::globally(Ltl::and(
                    Ltl::finally(x.clone()),
                    Ltl::finally(y.clone()),
                ))),
            ),
            (
                "next-suffix-invariant",
                Ltl::next(Ltl::finally(Ltl::or(
                    Ltl::globally(x.clone()),
                    Ltl::globally(y.clone()),
                ))),
            ),
            (
                "next-suffix-invariant",
                Ltl::next(Ltl::next(Ltl::or(
                    Ltl::globally(Ltl::finally(x.clone())),
                    True,
                ))),
            ),
            (
                "or-gf",
                Ltl::or(
                    Ltl::globally(Ltl::finally(x.clone())),
                    Ltl::globally(Ltl::finally(y.clone())),
                ),
            ),
            (
                "and-fg",
                Ltl::and(
                    Ltl::finally(Ltl::globally(x.clone())),
                    Ltl::finally(Ltl::globally(y.clone())),
                ),
            ),
            (
                "and-globally-absorb",
                Ltl::and(x.clone(), Ltl::globally(x.clone())),
            ),
            (
                "and-globally-absorb",
                Ltl::and(Ltl::globally(x.clone()), x.clone()),
            ),
            (
                "or-finally-absorb",
                Ltl::or(x.clone(), Ltl::finally(x.clone())),
            ),
            (
                "or-finally-absorb",
                Ltl::or(Ltl::finally(x.clone()), x.clone()),
            ),
        ]
    }

    /// The instances of the rules of U, R, W and M.
    fn binary_temporal_instances(x: &Ltl, y: &Ltl) -> Vec<(&'static str, Ltl)> {
        let (x, y) = (x.clone(), y.clone());
        vec![
            (
                "until-eventual",
                Ltl::until(x.clone(), Ltl::finally(y.clone())),
            ),
            (
                "until-eventual",
                Ltl::until(
                    x.clone(),
                    Ltl::or(
                        Ltl::finally(y.clone()),
                        Ltl::globally(Ltl::finally(x.clone())),
                    ),
                ),
            ),
            (
                "release-universal",
                Ltl::release(x.clone(), Ltl::globally(y.clone())),
            ),
            (
                "release-universal",
                Ltl::release(
                    x.clone(),
                    Ltl::and(
                        Ltl::globally(y.clone()),
                        Ltl::finally(Ltl::globally(x.clone())),
                    ),
                ),
            ),
            (
                "finally-until",
                Ltl::finally(Ltl::until(x.clone(), y.clone())),
            ),
            (
                "globally-release",
                Ltl::globally(Ltl::release(x.clone(), y.clone())),
            ),
            (
                "next-distributes",
                Ltl::until(Ltl::next(x.clone()), Ltl::next(y.clone())),
            ),
            (
                "next-distributes",
                Ltl::release(Ltl::next(x.clone()), Ltl::next(y.clone())),
            ),
            (
                "next-distributes",
                Ltl::weak_until(Ltl::next(x.clone()), Ltl::next(y.clone())),
            ),
            (
                "next-distributes",
                Ltl::strong_release(Ltl::next(x.clone()), Ltl::next(y.clone())),
            ),
            ("until-const", Ltl::until(x.clone(), True)),
            ("until-const", Ltl::until(x.clone(), False)),
            ("until-const", Ltl::until(False, x.clone())),
            ("until-const", Ltl::until(True, x.clone())),
            ("until-self", Ltl::until(x.clone(), x.clone())),
            (
                "until-nested",
                Ltl::until(x.clone(), Ltl::until(x.clone(), y.clone())),
            ),
            (
                "until-nested",
                Ltl::until(Ltl::until(y.clone(), x.clone()), x.clone()),
            ),
            ("weak-until-const", Ltl::weak_until(x.clone(), True)),
            ("weak-until-const", Ltl::weak_until(True, x.clone())),
            ("weak-until-const", Ltl::weak_until(False, x.clone())),
            ("weak-until-const", Ltl::weak_until(x.clone(), False)),
            ("weak-until-self", Ltl::weak_until(x.clone(), x.clone())),
            ("gf-next", Ltl::globally(Ltl::finally(Ltl::next(x.clone())))),
            ("fg-next", Ltl::finally(Ltl::globally(Ltl::next(x.clone())))),
            (
                "globally-next-eventual",
                Ltl::globally(Ltl::next(Ltl::finally(x.clone()))),
            ),
            (
                "finally-next-universal",
                Ltl::finally(Ltl::next(Ltl::globally(x.clone()))),
            ),
            ("release-const", Ltl::release(x.clone(), True)),
            ("release-const", Ltl::release(x.clone(), False)),
            ("release-const", Ltl::release(True, x.clone())),
            ("release-const", Ltl::release(False, x.clone())),
            ("release-self", Ltl::release(x.clone(), x.clone())),
            (
                "strong-release-const",
                Ltl::strong_release(x.clone(), False),
            ),
            (
                "strong-release-const",
                Ltl::strong_release(False, x.clone()),
            ),
            ("strong-release-const", Ltl::strong_release(True, x.clone())),
            ("strong-release-const", Ltl::strong_release(x.clone(), True)),
            ("strong-release-self", Ltl::strong_release(x.clone(), x)),
        ]
    }

    #[test]
    fn every_rule_has_instances() {
        let names: std::collections::BTreeSet<_> = instances(&p(0), &p(1))
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        for (name, _) in RULES {
            assert!(names.contains(name), "rule {name} has no test instance");
        }
        assert_eq!(names.len(), RULES.len());
    }

    fn rule(name: &str) -> Rule {
        match RULES.iter().find(|(n, _)| *n == name) {
            Some((_, r)) => *r,
            None => panic!("no rule {name}"),
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1500))]

        /// Each rule, on its own, fires on its pattern, shrinks it and keeps the
        /// language (checked on random lassos with the evaluator).
        #[test]
        fn each_rule_is_sound_and_shrinks(
            x in arb_ltl(3, 3),
            y in arb_ltl(3, 3),
            words in proptest::collection::vec(arb_lasso(3), 8),
        ) {
            for (name, f) in instances(&x, &y) {
                let g = rule(name)(&f);
                prop_assert!(g.is_some(), "{} did not fire on {:?}", name, f);
                let g = g.unwrap_or(True);
                prop_assert!(g.size() < f.size(), "{} grew {:?} into {:?}", name, f, g);
                for w in &words {
                    prop_assert_eq!(eval(&g, w), eval(&f, w), "{}: {:?} vs {:?} on {:?}", name, f, g, w);
                }
            }
        }

        #[test]
        fn simplify_preserves_language_never_grows_idempotent(
            f in arb_ltl(3, 5),
            words in proptest::collection::vec(arb_lasso(3), 8),
        ) {
            let s = simplify(&f);
            prop_assert!(s.size() <= f.size());
            prop_assert_eq!(&simplify(&s), &s);
            for w in &words {
                prop_assert_eq!(eval(&s, w), eval(&f, w), "{:?} vs {:?} on {:?}", f, s, w);
            }
        }

        /// The translator runs `simplify(nnf(f))`: check that combination too.
        #[test]
        fn simplify_after_nnf(
            f in arb_ltl(3, 5),
            words in proptest::collection::vec(arb_lasso(3), 8),
        ) {
            let n = nnf(&f);
            let s = simplify(&n);
            prop_assert!(s.size() <= n.size());
            prop_assert!(crate::ltl::nnf::is_nnf(&s), "{:?}", s);
            for w in &words {
                prop_assert_eq!(eval(&s, w), eval(&f, w));
            }
        }
    }
}
