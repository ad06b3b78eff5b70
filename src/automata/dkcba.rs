//! The deterministic K-co-Büchi automaton det(B,K) as a materialised, deterministic and
//! complete safety automaton with one rejecting sink `Acc_d`. A word is accepted iff
//! its run never enters the sink.

use super::{AutState, Guard, Letter};
use crate::ids::IdVec;

/// A materialised det(B,K) (possibly minimised).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dkcba {
    /// Proposition names; bit i of a letter is `aps[i]`.
    pub aps: Vec<String>,
    /// The counter bound K.
    pub k: u32,
    /// The initial state F_I.
    pub initial: AutState,
    /// The rejecting sink Acc_d (loops on every letter).
    pub sink: AutState,
    /// `edges[q]`: guards that partition 2^AP (deterministic and complete), with targets.
    pub edges: IdVec<AutState, Vec<(Guard, AutState)>>,
    /// A readable name per state (the counting function, or `sink`).
    pub names: Vec<String>,
}

impl Dkcba {
    /// Number of states, sink included.
    pub fn num_states(&self) -> usize {
        self.edges.len()
    }
    /// Number of (guard, target) edges.
    pub fn num_edges(&self) -> usize {
        self.edges.iter().map(Vec::len).sum()
    }
    /// Whether the guards out of every state partition 2^AP (checked on letter
    /// classes, not letter by letter).
    pub fn is_deterministic_and_complete(&self) -> bool {
        self.edges.iter().all(|es| {
            let guards: Vec<&Guard> = es.iter().map(|(g, _)| g).collect();
            super::alphabet::partition(&guards)
                .iter()
                .all(|c| c.guards.count_ones(..) == 1)
        })
    }
    /// The unique successor of `q` on `letter`.
    #[inline]
    pub fn step(&self, q: AutState, letter: Letter) -> AutState {
        self.edges[q]
            .iter()
            .find(|(g, _)| g.matches(letter))
            .map(|&(_, t)| t)
            .expect("det(B,K) is complete")
    }
    /// Whether the run on the lasso `prefix · cycle^ω` avoids the sink.
    pub fn accepts(&self, word: &crate::ltl::eval::Lasso) -> bool {
        let mut q = self.initial;
        for &l in &word.prefix {
            q = self.step(q, l);
        }
        // The run on cycle^ω is eventually periodic; |Q|+1 rounds reach the period.
        let mut seen: IdVec<AutState, bool> = IdVec::filled(false, self.num_states());
        loop {
            if q == self.sink {
                return false;
            }
            if seen[q] {
                return true;
            }
            seen[q] = true;
            for &l in &word.cycle {
                q = self.step(q, l);
                if q == self.sink {
                    return false;
                }
            }
        }
    }
}
