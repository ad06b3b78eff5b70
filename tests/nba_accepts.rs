//! The translation against the semantics: for random formulas f and random lasso words
//! w, `ltl_to_nba(f).accepts(w) == (w ⊨ f)`, where `w ⊨ f` is computed by the evaluator
//! in `nba_support` (fixpoints over the lasso's positions), independent of the automata.

mod nba_support;

use kobuchi::automata::ltl2nba::{ltl_to_nba, translate_negation};
use kobuchi::ltl::Ltl;
use kobuchi::ltl::eval::Lasso;
use nba_support::{arb_lasso, arb_ltl, formula, holds};
use proptest::prelude::*;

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

/// The same property against the crate's own evaluator (`ltl::eval`, written by the
/// LTL front end) on `random_ltl` formulas with 4 propositions and depth 5.
#[test]
fn agrees_with_crate_evaluator() {
    use kobuchi::ltl::eval::eval;
    use kobuchi::ltl::random::{random_lasso, random_ltl};
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for _ in 0..1500 {
        let f = random_ltl(&mut rng, 4, 5);
        let b = translate_negation(&formula(f.clone(), 4));
        for _ in 0..8 {
            let w = random_lasso(&mut rng, 4, 4, 4);
            assert_eq!(b.accepts(&w), !eval(&f, &w), "{f:?} on {w:?}");
            assert_eq!(
                holds(&f, &w),
                eval(&f, &w),
                "evaluators disagree: {f:?} on {w:?}"
            );
        }
    }
}
