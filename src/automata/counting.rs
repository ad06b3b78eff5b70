//! det(B,K): the K-bounded counting determinisation of the NBA B for ¬φ read as a
//! universal co-Büchi automaton (SEMANTICS.md), lazily and materialised.
//! Owner: automata back end.

use super::dkcba::Dkcba;
use super::nba::Nba;

/// The reachable part of det(`nba`, `k`), unminimised.
pub fn determinise(nba: &Nba, k: u32) -> Dkcba {
    let _ = (nba, k);
    todo!("counting construction")
}
