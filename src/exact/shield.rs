//! Shields: per product state (model state, automaton memory) the actions a safe agent
//! may take. The winning shield is A_φ(s) = {a | (s, a) ∈ W_p} on W (the actions that
//! keep the run in W forever; none outside W, where no action can). The threshold shield
//! with λ ∈ [0, 1] allows, at every state outside Acc⊗, the actions whose value
//! Q(s, a) = Σ_s' T(s'|s, a) Pr_max(s' ⊨ φ_B) is within λ of the best, max_a Q(s, a);
//! Q is exactly 1 on W_p (known without iteration). With λ = 0 it allows A_φ on W and
//! the max-probability actions elsewhere (TEMPEST's probabilistic shield, additive).

use super::analysis::Analysis;
use crate::product::{ProdChoice, ProdState, Product};
use crate::smdp::ActionId;

/// The allowed actions per product state, in CSR form.
#[derive(Clone, Debug, PartialEq)]
pub struct Shield {
    /// λ of the threshold shield; None for the winning shield.
    pub threshold: Option<f64>,
    /// Per product state, the start of its entries (length = states + 1).
    pub start: Vec<u32>,
    /// The product choice of each allowed action (in choice order).
    pub choice: Vec<ProdChoice>,
    /// Its action.
    pub action: Vec<ActionId>,
    /// Its value Q(s, a).
    pub value: Vec<f64>,
}

impl Shield {
    /// The allowed entries of state `s`.
    pub fn entries(&self, s: ProdState) -> std::ops::Range<usize> {
        self.start[s.index()] as usize..self.start[s.index() + 1] as usize
    }
    /// The allowed actions of state `s`.
    pub fn actions(&self, s: ProdState) -> &[ActionId] {
        &self.action[self.entries(s)]
    }
    /// Number of product states.
    pub fn num_states(&self) -> usize {
        self.start.len() - 1
    }
    /// The shield as an action mask, row-major (product states × `num_actions`, 1 =
    /// allowed). With `fallback`, a state without allowed actions gets its enabled
    /// actions (`Product::action_mask`), so that an agent always has a move.
    pub fn mask(&self, p: &Product, num_actions: usize, fallback: bool) -> Vec<i8> {
        let mut m = if fallback {
            p.action_mask(num_actions)
        } else {
            vec![0; p.num_states() * num_actions]
        };
        for s in p.states() {
            let row = &mut m[s.index() * num_actions..(s.index() + 1) * num_actions];
            if self.entries(s).is_empty() {
                continue;
            }
            row.fill(0);
            for a in self.actions(s) {
                row[a.0 as usize] = 1;
            }
        }
        m
    }
}

/// Q(s, a) of choice `c`: 1 on W_p, else the expected Pr_max of its successors.
pub(crate) fn choice_value(a: &Analysis, c: ProdChoice) -> f64 {
    if a.winning.allows(c) {
        return 1.0;
    }
    a.product
        .succ_pairs(c)
        .map(|(t, p)| p * a.reach.values[t])
        .sum()
}

/// The shield of `a`: the winning shield (`threshold` None) or the threshold shield
/// with λ = `threshold`, which must lie in [0, 1].
pub fn shield(a: &Analysis, threshold: Option<f64>) -> crate::Result<Shield> {
    if let Some(l) = threshold
        && !(0.0..=1.0).contains(&l)
    {
        return Err(crate::Error::Input(format!(
            "shield threshold {l}: expected a number in [0, 1]"
        )));
    }
    let p = &a.product;
    let mut sh = Shield {
        threshold,
        start: Vec::with_capacity(p.num_states() + 1),
        choice: Vec::new(),
        action: Vec::new(),
        value: Vec::new(),
    };
    sh.start.push(0);
    for s in p.states() {
        if !p.is_rejecting(s) {
            let q: Vec<(ProdChoice, f64)> = p.choices(s).map(|c| (c, choice_value(a, c))).collect();
            let best = q.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
            for (c, v) in q {
                let keep = match threshold {
                    None => a.winning.allows(c),
                    Some(l) => v >= best - l,
                };
                if keep {
                    sh.choice.push(c);
                    sh.action.push(p.choice_action[c]);
                    sh.value.push(v);
                }
            }
        }
        sh.start.push(sh.choice.len() as u32);
    }
    Ok(sh)
}
