//! The reverse of a product's successor relation, for backward fixpoints: for each
//! state, the choices that have it as a successor (with multiplicity).

use super::Product;

/// Predecessor lists in CSR form: the choices with a successor entry into state `t`
/// are `choice[start[t]..start[t+1]]`, in increasing choice order.
#[derive(Clone, Debug)]
pub struct Predecessors {
    /// Per state, start of its predecessor choices (length = states + 1).
    pub start: Vec<u32>,
    /// Predecessor choices.
    pub choice: Vec<u32>,
    /// The state owning each choice ([`Product::choice_owner`]).
    pub owner: Vec<u32>,
}

impl Predecessors {
    /// Builds the reverse relation by counting sort (linear time).
    pub fn new(p: &Product) -> Self {
        let n = p.num_states();
        let mut start = vec![0u32; n + 1];
        for &t in &p.succ_target {
            start[t as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut choice = vec![0u32; p.succ_target.len()];
        for c in 0..p.num_choices() {
            for e in p.succs(c) {
                let t = p.succ_target[e] as usize;
                choice[fill[t] as usize] = c as u32;
                fill[t] += 1;
            }
        }
        Predecessors {
            start,
            choice,
            owner: p.choice_owner(),
        }
    }
    /// The choices leading into state `t`.
    #[inline]
    pub fn of(&self, t: u32) -> &[u32] {
        &self.choice[self.start[t as usize] as usize..self.start[t as usize + 1] as usize]
    }
}
