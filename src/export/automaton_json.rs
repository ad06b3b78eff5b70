//! The JSON summary `kobuchi translate --format json` prints, one object per formula
//! (field names and order are stable):
//! `{"formula": …, "aps": […], "nba": {"states": N, "transitions": M},
//!   "dkcba": {"k": K, "states": N, "transitions": M, "unminimised_states": N}}`.
//! `transitions` counts guarded edges (one per source, target pair after merging).

use crate::automata::dkcba::Dkcba;
use crate::automata::nba::Nba;
use serde::Serialize;

/// Size of an automaton.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub(crate) struct NbaSize {
    /// Number of states.
    pub states: usize,
    /// Number of guarded edges.
    pub transitions: usize,
}

/// Size of det(B,K), minimal and before minimisation.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub(crate) struct DkcbaSize {
    /// The bound K.
    pub k: u32,
    /// States of the minimal det(B,K), sink included.
    pub states: usize,
    /// Guarded edges of the minimal det(B,K).
    pub transitions: usize,
    /// States of det(B,K) before minimisation, sink included.
    pub unminimised_states: usize,
}

/// One line of `translate --format json`.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub(crate) struct TranslateSummary {
    /// The formula φ as given.
    pub formula: String,
    /// Its propositions in order of first appearance.
    pub aps: Vec<String>,
    /// B, the Büchi automaton for ¬φ.
    pub nba: NbaSize,
    /// det(B,K), only when K was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dkcba: Option<DkcbaSize>,
}

impl TranslateSummary {
    /// The summary of `nba` (for ¬`formula`) and, if given, of the minimal `dkcba` with
    /// its unminimised size.
    pub fn new(formula: &str, nba: &Nba, dkcba: Option<(&Dkcba, usize)>) -> Self {
        TranslateSummary {
            formula: formula.to_string(),
            aps: nba.aps.clone(),
            nba: NbaSize {
                states: nba.num_states(),
                transitions: nba.num_edges(),
            },
            dkcba: dkcba.map(|(d, unmin)| DkcbaSize {
                k: d.k,
                states: d.num_states(),
                transitions: d.num_edges(),
                unminimised_states: unmin,
            }),
        }
    }

    /// The summary as one line of JSON, newline-terminated.
    pub(crate) fn to_json_line(&self) -> String {
        let mut s = serde_json::to_string(self).expect("plain data serialises");
        s.push('\n');
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::automata::Guard;

    #[test]
    fn field_order_is_stable() {
        let nba = Nba {
            aps: vec!["a".into()],
            initial: 0,
            accepting: vec![true],
            edges: vec![vec![(Guard::tt(), 0)]],
        };
        let s = TranslateSummary::new("F a", &nba, None).to_json_line();
        assert_eq!(
            s,
            "{\"formula\":\"F a\",\"aps\":[\"a\"],\"nba\":{\"states\":1,\"transitions\":1}}\n"
        );
    }
}
