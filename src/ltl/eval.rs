//! Direct evaluation of LTL on ultimately periodic words u·v^ω, written from the
//! semantics (not via automata), as the independent oracle for translation tests.
//! Owner: LTL front end.

use super::Ltl;

/// A letter: bit `i` set iff proposition `i` holds.
pub type Letter = u64;

/// The ultimately periodic word `prefix · cycle^ω`; `cycle` is never empty.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lasso {
    /// The finite prefix u.
    pub prefix: Vec<Letter>,
    /// The repeated part v (non-empty).
    pub cycle: Vec<Letter>,
}

/// Whether `prefix · cycle^ω` satisfies `f`.
pub fn eval(f: &Ltl, word: &Lasso) -> bool {
    let _ = (f, word);
    todo!("lasso evaluator")
}
