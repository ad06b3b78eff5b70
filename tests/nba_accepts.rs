//! The translation against the semantics: for random formulas f and random lasso words
//! w, `ltl_to_nba(f).accepts(w) == (w ⊨ f)`, where `w ⊨ f` is computed by a small
//! evaluator written here from the definitions (fixpoints over the lasso's positions),
//! independent of the automata code.

use kobuchi::automata::ltl2nba::{ltl_to_nba, translate_negation};
use kobuchi::ltl::eval::Lasso;
use kobuchi::ltl::{Formula, Ltl};
use proptest::prelude::*;

/// `sat[i]`: the suffix from position i satisfies f (positions 0..|u|+|v|; after the
/// last one comes position |u|).
fn sat(f: &Ltl, w: &Lasso) -> Vec<bool> {
    let (u, n) = (w.prefix.len(), w.prefix.len() + w.cycle.len());
    let letter = |i: usize| if i < u { w.prefix[i] } else { w.cycle[i - u] };
    let nx = |i: usize| if i + 1 < n { i + 1 } else { u };
    // Least (until-like) or greatest (release-like) fixpoint of x = now | (keep & x')
    // resp. x = now & (stop | x').
    let lfp = |now: &[bool], keep: &[bool]| {
        let mut x = vec![false; n];
        for _ in 0..=n {
            x = (0..n).map(|i| now[i] || (keep[i] && x[nx(i)])).collect();
        }
        x
    };
    let gfp = |now: &[bool], stop: &[bool]| {
        let mut x = vec![true; n];
        for _ in 0..=n {
            x = (0..n).map(|i| now[i] && (stop[i] || x[nx(i)])).collect();
        }
        x
    };
    let all = vec![true; n];
    let none = vec![false; n];
    use Ltl::*;
    match f {
        True => all,
        False => none,
        Ap(p) => (0..n).map(|i| letter(i) >> p & 1 == 1).collect(),
        Not(a) => sat(a, w).iter().map(|b| !b).collect(),
        And(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x && y),
        Or(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x || y),
        Implies(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| !x || y),
        Equiv(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x == y),
        Xor(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x != y),
        Next(a) => {
            let s = sat(a, w);
            (0..n).map(|i| s[nx(i)]).collect()
        }
        Finally(a) => lfp(&sat(a, w), &all),
        Globally(a) => gfp(&sat(a, w), &none),
        Until(a, b) => lfp(&sat(b, w), &sat(a, w)),
        // a W b = (a U b) | G a
        WeakUntil(a, b) => {
            let (sa, sb) = (sat(a, w), sat(b, w));
            let b_or_a = zip(&sb, &sa, |x, y| x || y);
            gfp(&b_or_a, &sb)
        }
        // a R b: b holds up to and including the first a, or forever
        Release(a, b) => gfp(&sat(b, w), &sat(a, w)),
        // a M b = a R b with the a required
        StrongRelease(a, b) => {
            let (sa, sb) = (sat(a, w), sat(b, w));
            lfp(&zip(&sa, &sb, |x, y| x && y), &sb)
        }
    }
}

fn zip(a: &[bool], b: &[bool], f: impl Fn(bool, bool) -> bool) -> Vec<bool> {
    a.iter().zip(b).map(|(x, y)| f(*x, *y)).collect()
}

fn holds(f: &Ltl, w: &Lasso) -> bool {
    sat(f, w)[0]
}

fn formula(ltl: Ltl, naps: u32) -> Formula {
    Formula {
        aps: (0..naps).map(|i| format!("p{i}")).collect(),
        ltl,
    }
}

fn arb_ltl(naps: u32) -> impl Strategy<Value = Ltl> {
    let leaf = prop_oneof![
        1 => Just(Ltl::True),
        1 => Just(Ltl::False),
        8 => (0..naps).prop_map(Ltl::Ap),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            2 => inner.clone().prop_map(Ltl::lnot),
            2 => inner.clone().prop_map(Ltl::next),
            2 => inner.clone().prop_map(Ltl::finally),
            2 => inner.clone().prop_map(Ltl::globally),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::and(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::or(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::implies(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::equiv(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::xor(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::until(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::release(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::weak_until(a, b)),
            1 => (inner.clone(), inner).prop_map(|(a, b)| Ltl::strong_release(a, b)),
        ]
    })
}

fn arb_lasso(naps: u32) -> impl Strategy<Value = Lasso> {
    let letter = 0u64..(1u64 << naps);
    (
        proptest::collection::vec(letter.clone(), 0..4),
        proptest::collection::vec(letter, 1..4),
    )
        .prop_map(|(prefix, cycle)| Lasso { prefix, cycle })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// B accepts w ⇔ w ⊨ f, checked on eight words per formula.
    #[test]
    fn nba_accepts_iff_formula_holds(
        f in arb_ltl(3),
        words in proptest::collection::vec(arb_lasso(3), 8),
    ) {
        let nba = ltl_to_nba(&formula(f.clone(), 3));
        for w in &words {
            prop_assert_eq!(nba.accepts(w), holds(&f, w), "word {:?}, nba {:?}", w, nba);
        }
    }

    /// translate_negation accepts exactly the words violating φ.
    #[test]
    fn negation_accepts_iff_formula_fails(f in arb_ltl(3), w in arb_lasso(3)) {
        let nba = translate_negation(&formula(f.clone(), 3));
        prop_assert_eq!(nba.accepts(&w), !holds(&f, &w));
    }
}

/// Hand-derived cases, independent of the evaluator above.
#[test]
fn hand_picked() {
    let p = || Ltl::Ap(0);
    let q = || Ltl::Ap(1);
    let w = |prefix: &[u64], cycle: &[u64]| Lasso {
        prefix: prefix.to_vec(),
        cycle: cycle.to_vec(),
    };
    // G F p: accepted iff p occurs in the cycle.
    let gfp = ltl_to_nba(&formula(Ltl::globally(Ltl::finally(p())), 2));
    assert!(gfp.accepts(&w(&[0, 0], &[0, 1])));
    assert!(!gfp.accepts(&w(&[1, 1], &[0])));
    // p U q: q at position 2, p before.
    let puq = ltl_to_nba(&formula(Ltl::until(p(), q()), 2));
    assert!(puq.accepts(&w(&[1, 1, 2], &[0])));
    assert!(!puq.accepts(&w(&[1, 0, 2], &[0])));
    assert!(!puq.accepts(&w(&[], &[1])));
    // X !p
    let xnp = ltl_to_nba(&formula(Ltl::next(Ltl::lnot(p())), 2));
    assert!(xnp.accepts(&w(&[1], &[0])));
    assert!(!xnp.accepts(&w(&[0], &[1])));
    // false has no accepted word; true accepts all.
    let ff = ltl_to_nba(&formula(Ltl::False, 1));
    assert!(!ff.accepts(&w(&[], &[0])));
    let tt = ltl_to_nba(&formula(Ltl::True, 1));
    assert!(tt.accepts(&w(&[1], &[0])));
}
