//! LTL → state-based NBA translation. Owner: translator.

use super::nba::Nba;
use crate::ltl::Formula;

/// A state-based Büchi automaton accepting exactly the words satisfying `f`.
pub fn ltl_to_nba(f: &Formula) -> Nba {
    let _ = f;
    todo!("LTL to NBA")
}
