//! Nondeterministic Büchi automata with **state-based** acceptance, one initial state,
//! and guarded edges. Read as a universal co-Büchi automaton, the NBA for ¬φ accepts
//! exactly the words satisfying φ (SEMANTICS.md).

use super::{Guard, Letter};

/// A state-based Büchi automaton over 2^`aps`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Nba {
    /// Proposition names; bit i of a letter is `aps[i]`.
    pub aps: Vec<String>,
    /// The single initial state.
    pub initial: u32,
    /// `accepting[q]`: q is a Büchi state.
    pub accepting: Vec<bool>,
    /// `edges[q]`: the outgoing edges of q as (guard, target); guards never false.
    pub edges: Vec<Vec<(Guard, u32)>>,
}

impl Nba {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.edges.len()
    }
    /// Number of edges (guard, target) pairs.
    pub fn num_edges(&self) -> usize {
        self.edges.iter().map(Vec::len).sum()
    }
    /// The successors of `q` on `letter`, in edge order, possibly repeated.
    pub fn successors(&self, q: u32, letter: Letter) -> impl Iterator<Item = u32> + '_ {
        self.edges[q as usize]
            .iter()
            .filter(move |(g, _)| g.matches(letter))
            .map(|&(_, t)| t)
    }
}
