//! The names by which other tools' schedulers refer to product states and actions: a
//! product export's state valuations (model variables and `q`), its state names and its
//! PRISM-safe action names, as `kobuchi export --product` writes them (the naming of
//! `smdp::names`).

use super::{Coverage, ProductPolicy, UndefinedPolicy, complete};
use crate::diag::Diagnostic;
use crate::product::{ProdState, Product};
use crate::smdp::Smdp;
use std::collections::HashMap;

/// State and action names of a product export whose states are the product's states in
/// order.
#[derive(Clone, Debug, PartialEq)]
pub struct Naming {
    /// State names.
    pub names: Vec<String>,
    /// Variable names, in valuation order.
    pub variables: Vec<String>,
    /// Valuations, `variables.len()` values per state.
    pub values: Vec<i64>,
    /// Action names, index = `ActionId`.
    pub actions: Vec<String>,
}

impl Naming {
    /// The naming of the product `p` of `smdp`: its states in order, each valued by the
    /// model variables (`smdp::names::model_variables`) and `q` (the automaton state),
    /// named `STATE q=Q`; the PRISM-safe action names of `smdp`.
    pub fn of(smdp: &Smdp, p: &Product) -> Naming {
        let (vars, mvalues) = crate::smdp::names::model_variables(smdp);
        let nv = vars.len();
        let mut variables: Vec<String> = vars.into_iter().map(|v| v.name).collect();
        variables.push("q".into());
        let n = p.num_states();
        let mut values = Vec::with_capacity(n * (nv + 1));
        let mut names = Vec::with_capacity(n);
        for s in p.states() {
            let ms = p.model_state[s] as usize;
            let q = p.aut_state[s];
            values.extend_from_slice(&mvalues[ms * nv..(ms + 1) * nv]);
            values.push(q as i64);
            names.push(format!("{} q={}", smdp.states[ms], q));
        }
        Naming {
            names,
            variables,
            values,
            actions: crate::smdp::names::action_names(&smdp.actions),
        }
    }
    /// Number of states.
    pub(crate) fn num_states(&self) -> usize {
        self.names.len()
    }
    /// The valuation of state `s`.
    pub(crate) fn valuation(&self, s: usize) -> &[i64] {
        let n = self.variables.len();
        &self.values[s * n..(s + 1) * n]
    }
}

/// Product state of each valuation of a product export whose states are the product's
/// states in order (`from_product`).
pub(super) fn valuation_index(e: &Naming) -> HashMap<Vec<i64>, u32> {
    (0..e.num_states())
        .map(|s| (e.valuation(s).to_vec(), s as u32))
        .collect()
}

/// The product choice of `s` whose action has the export name `name`.
pub(super) fn choice_by_label(e: &Naming, p: &Product, s: u32, name: &str) -> Option<u32> {
    p.choices(ProdState(s))
        .find(|&c| e.actions[p.choice_action[c].0 as usize] == name)
        .map(|c| c.0)
}

pub(super) fn enabled(e: &Naming, p: &Product, s: u32) -> Vec<String> {
    p.choices(ProdState(s))
        .map(|c| format!("`{}`", e.actions[p.choice_action[c].0 as usize]))
        .collect()
}

pub(super) fn finish(
    mut pol: ProductPolicy,
    p: &Product,
    undefined: UndefinedPolicy,
    rules: usize,
    err: impl Fn(u32) -> Diagnostic,
) -> Result<(ProductPolicy, Coverage), Diagnostic> {
    let defined = pol.defined();
    let filled = complete(&mut pol, p, undefined).map_err(|s| err(s.0))?;
    let cov = Coverage {
        rules,
        defined,
        filled_uniform: filled,
        undefined: pol.num_states() - pol.defined(),
    };
    Ok((pol, cov))
}
