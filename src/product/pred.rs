//! The reverse of a product's successor relation, for backward fixpoints: for each
//! state, the choices that have it as a successor (with multiplicity).

use super::{ChoiceVec, ProdChoice, ProdState, Product};

/// Predecessor lists in CSR form: the choices with a successor entry into state `t`
/// are `choice[start[t]..start[t+1]]`, in increasing choice order.
#[derive(Clone, Debug)]
pub struct Predecessors {
    /// Per state, start of its predecessor choices (length = states + 1).
    pub start: Vec<u32>,
    /// Predecessor choices.
    pub choice: Vec<ProdChoice>,
    /// The state owning each choice ([`Product::choice_owner`]).
    pub owner: ChoiceVec<ProdState>,
}

impl Predecessors {
    /// Builds the reverse relation by counting sort (linear time).
    pub(crate) fn new(p: &Product) -> Self {
        let (start, choice) = crate::graph::group_by_key(p.num_states(), || {
            (0..p.num_choices() as u32)
                .flat_map(move |c| p.succs(ProdChoice(c)).map(move |e| (p.succ_target[e].0, c)))
        });
        Predecessors {
            start,
            choice: choice.into_iter().map(ProdChoice).collect(),
            owner: p.choice_owner(),
        }
    }
    /// The choices leading into state `t`.
    #[inline]
    pub(crate) fn of(&self, t: ProdState) -> &[ProdChoice] {
        &self.choice[self.start[t.index()] as usize..self.start[t.index() + 1] as usize]
    }
}
