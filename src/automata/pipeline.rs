//! The whole automaton stage for one specification: ¬φ → NNF → simplified → NBA B →
//! det(B,K) → minimal det(B,K). This is what the product is built from.

use super::counting::try_determinise;
use super::dkcba::Dkcba;
use super::ltl2nba::try_ltl_to_nba;
use super::minimise::minimise;
use super::nba::Nba;
use crate::ltl::Formula;
use crate::ltl::nnf::{negate, nnf_size};
use crate::ltl::simplify::simplify;

/// The automata of one specification φ.
#[derive(Clone, Debug)]
pub struct Translation {
    /// φ as given.
    pub formula: Formula,
    /// The state-based Büchi automaton B for ¬φ.
    pub nba: Nba,
    /// Number of states of det(B,K) before minimisation (sink included).
    pub unminimised_states: usize,
    /// The minimal det(B,K).
    pub dkcba: Dkcba,
}

/// The most nodes the negation normal form of ¬φ may have beyond 4 × |φ|: `<->` and
/// `xor` are expanded by copying both operands, so a chain of n of them grows as 2ⁿ.
pub const MAX_NNF_NODES: u64 = 10_000;

/// The Büchi automaton for ¬`phi` (negation, NNF, simplification, translation); an
/// input error when `phi` has more than 64 propositions or its NNF would exceed
/// max([`MAX_NNF_NODES`], 4·|φ|) nodes.
pub fn nba_of_negation(phi: &Formula) -> crate::Result<Nba> {
    let nodes = nnf_size(&phi.ltl, true);
    let limit = MAX_NNF_NODES.max(4 * phi.ltl.size() as u64);
    if nodes > limit {
        return Err(crate::Error::Input(format!(
            "the negation normal form of ¬φ would have {} nodes (limit {limit}): `<->` and `xor` copy both operands; rewrite the chain",
            if nodes == u64::MAX {
                "more than 1.8e19".to_string()
            } else {
                nodes.to_string()
            }
        )));
    }
    let neg = phi.with_ltl(simplify(&negate(&phi.ltl)));
    try_ltl_to_nba(&neg)
}

/// Translates `phi` into B for ¬φ and the minimal det(B,`k`); an input error (exit 2)
/// when `k` exceeds [`MAX_K`](super::counting::MAX_K), `phi` has too many propositions
/// or det(B,K) exceeds [`MAX_DKCBA_STATES`](super::counting::MAX_DKCBA_STATES).
pub fn translate(phi: &Formula, k: u32) -> crate::Result<Translation> {
    translate_with_nba(phi, nba_of_negation(phi)?, k)
}

/// φ with a given B for ¬φ (e.g. read from a HOA file) and the minimal det(B,`k`); the
/// same limits as [`translate`]. B is used as given: nothing checks that L(B) = L(¬φ)
/// (`crosscheck` does that).
pub(crate) fn translate_with_nba(phi: &Formula, nba: Nba, k: u32) -> crate::Result<Translation> {
    let full = try_determinise(&nba, k)?;
    Ok(Translation {
        formula: phi.clone(),
        unminimised_states: full.num_states(),
        dkcba: minimise(&full),
        nba,
    })
}
