//! The shield file of `kobuchi check --save-shield` and `problem.shield()`: per product
//! state outside Acc⊗ (model state, automaton memory) the allowed actions with their
//! values (`exact::shield`), as JSON; and a short text summary.

use super::Render;
use crate::exact::analysis::Analysis;
use crate::exact::shield::Shield;
use crate::problem::Problem;
use serde::Serialize;

/// One allowed action.
#[derive(Clone, Debug, Serialize)]
pub struct AllowedAction {
    /// The action's name.
    pub action: String,
    /// Q(s, a): the probability of φ_B after taking it (1 on W_p).
    pub value: f64,
}

/// The shield at one product state.
#[derive(Clone, Debug, Serialize)]
pub struct ShieldEntry {
    /// The product state's index.
    pub index: u32,
    /// The model state's name.
    pub state: String,
    /// The automaton memory's name.
    pub memory: String,
    /// Whether the state is in W.
    pub in_w: bool,
    /// The allowed actions, in the model's action order.
    pub actions: Vec<AllowedAction>,
}

/// The shield report; field names and order are the stable JSON interface.
#[derive(Clone, Debug, Serialize)]
pub struct ShieldReport {
    /// Model name.
    pub model: String,
    /// φ as given; `null` when an automaton file alone is the specification.
    pub formula: Option<String>,
    /// The automaton's name when it alone is the specification.
    pub automaton_name: Option<String>,
    /// K.
    pub k: u32,
    /// `full` or `reachable`.
    pub product: &'static str,
    /// `winning` (A_φ on W) or `threshold`.
    pub kind: &'static str,
    /// λ of a threshold shield.
    pub threshold: Option<f64>,
    /// Product states.
    pub product_states: usize,
    /// States with at least one allowed action.
    pub shielded_states: usize,
    /// Allowed (state, action) pairs.
    pub allowed_pairs: usize,
    /// Every product state outside Acc⊗, by index.
    pub states: Vec<ShieldEntry>,
}

/// The report of shield `sh` of `problem`'s analysis `a`.
pub fn report(problem: &Problem, a: &Analysis, sh: &Shield) -> ShieldReport {
    let (m, d, p) = (&problem.smdp, problem.dkcba(), &a.product);
    let mut states = Vec::new();
    for s in p.states().filter(|&s| !p.is_rejecting(s)) {
        let actions = sh
            .entries(s)
            .map(|e| AllowedAction {
                action: m.actions[sh.action[e].0 as usize].clone(),
                value: sh.value[e],
            })
            .collect();
        states.push(ShieldEntry {
            index: s.0,
            state: m.states[p.model_state[s] as usize].clone(),
            memory: d.names[p.aut_state[s] as usize].clone(),
            in_w: a.winning.states.contains(s.index()),
            actions,
        });
    }
    ShieldReport {
        model: m.name.clone(),
        formula: problem.formula_text.clone(),
        automaton_name: problem.automaton_name.clone(),
        k: problem.k,
        product: a.kind.name(),
        kind: if sh.threshold.is_some() {
            "threshold"
        } else {
            "winning"
        },
        threshold: sh.threshold,
        product_states: p.num_states(),
        shielded_states: (0..sh.num_states())
            .filter(|&i| sh.start[i + 1] > sh.start[i])
            .count(),
        allowed_pairs: sh.choice.len(),
        states,
    }
}

impl Render for ShieldReport {
    fn json(&self) -> String {
        super::json(self)
    }
    fn text(&self) -> String {
        let kind = match self.threshold {
            None => "winning shield (A_φ on W)".to_string(),
            Some(l) => format!("threshold shield (λ = {l})"),
        };
        format!(
            "{kind} of {} ({} product, {} states): {} states shielded, {} allowed pairs\n",
            self.model, self.product, self.product_states, self.shielded_states, self.allowed_pairs
        )
    }
}

/// The JSON file of `--save-shield`: the shield of `a` (threshold λ if given).
pub fn save_shield(
    problem: &Problem,
    a: &Analysis,
    threshold: Option<f64>,
) -> crate::Result<String> {
    let sh = crate::exact::shield::shield(a, threshold)?;
    Ok(report(problem, a, &sh).json())
}
