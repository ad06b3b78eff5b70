//! An automaton checked against φ: a word in L(A) ∩ L(φ) (or L(A) ∩ L(¬φ)) found by
//! the emptiness check of `crosscheck` ([`intersection_witness`]) on the product of
//! A with kobuchi's own Büchi automaton for φ (or ¬φ), and confirmed on φ by the
//! direct LTL evaluator. `--automaton` and `--phi-automaton` refuse automata whose
//! language meets the wrong side.

use super::nba::Nba;
use super::pipeline::nba_of_negation;
use super::witness::{TooLarge, align, intersection_witness};
use crate::ltl::Formula;
use crate::ltl::eval::{Lasso, eval};

/// The outcome of one check.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// No word of the automaton lies on the side checked.
    Disjoint,
    /// `lasso` (letters over `aps`) is accepted by the automaton and lies on the side
    /// checked, as the direct evaluation of φ confirms.
    Word {
        /// The word.
        lasso: Lasso,
        /// The propositions of its letters (bit i = `aps[i]`).
        aps: Vec<String>,
    },
    /// The product exceeded [`MAX_PRODUCT_STATES`] states: not decided.
    TooLarge,
}

/// Whether `a` accepts a word that satisfies φ (`satisfying`) or one that violates
/// it: the emptiness of L(a) ∩ L(φ) (resp. L(¬φ)). An input error when φ is too large
/// to translate.
pub fn meets(phi: &Formula, a: &Nba, satisfying: bool) -> crate::Result<Verdict> {
    // kobuchi translates the negation of its argument.
    let side = if satisfying {
        nba_of_negation(&phi.negated())?
    } else {
        nba_of_negation(phi)?
    };
    let mut aps = phi.aps.clone();
    for x in side.aps.iter().chain(&a.aps) {
        if !aps.contains(x) {
            aps.push(x.clone());
        }
    }
    let (side, a) = (align(&side, &aps), align(a, &aps));
    let lasso = match intersection_witness(&a, &side) {
        Ok(None) => return Ok(Verdict::Disjoint),
        Ok(Some(w)) => w.shortened(),
        Err(TooLarge) => return Ok(Verdict::TooLarge),
    };
    // φ's propositions come first in `aps`, so the letters read the same for φ.
    if eval(&phi.ltl, &lasso) != satisfying || !a.accepts(&lasso) {
        return Err(crate::Error::Failed(format!(
            "internal error: the emptiness check gave the word {} that the automaton or φ does not confirm",
            crate::ltl::print::lasso_text(&lasso, &aps)
        )));
    }
    Ok(Verdict::Word { lasso, aps })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse::parse;

    #[test]
    fn an_automaton_for_phi_meets_phi() {
        let phi = parse("F a").unwrap();
        let for_neg = nba_of_negation(&phi).unwrap();
        assert_eq!(meets(&phi, &for_neg, true).unwrap(), Verdict::Disjoint);
        assert!(meets(&phi, &for_neg, false).unwrap().is_word());
        let for_phi = nba_of_negation(&phi.negated()).unwrap();
        let Verdict::Word { lasso, .. } = meets(&phi, &for_phi, true).unwrap() else {
            panic!("F a meets F a");
        };
        assert!(eval(&phi.ltl, &lasso) && for_phi.accepts(&lasso));
        // A formula over more propositions than the automaton: aligned.
        let wider = parse("F a & G F b").unwrap();
        assert!(meets(&wider, &for_phi, true).unwrap().is_word());
        assert_eq!(
            meets(&wider, &for_neg, true).unwrap(),
            Verdict::Disjoint,
            "G !a excludes F a & G F b"
        );
    }

    impl Verdict {
        fn is_word(&self) -> bool {
            matches!(self, Verdict::Word { .. })
        }
    }
}
