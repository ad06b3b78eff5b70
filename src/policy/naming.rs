//! The names by which other tools' schedulers refer to product states and actions: a
//! product export's state valuations (model variables and `q`), its state names and its
//! PRISM-safe action names (built by `export::scheduler::naming` from the product's
//! export, as `kobuchi export --product` writes it).

use super::{Coverage, ProductPolicy, UndefinedPolicy, complete};
use crate::diag::Diagnostic;
use crate::product::Product;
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
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.names.len()
    }
    /// The valuation of state `s`.
    pub fn valuation(&self, s: usize) -> &[i64] {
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
    p.choices(s)
        .find(|&c| e.actions[p.choice_action[c].0 as usize] == name)
        .map(|c| c as u32)
}

pub(super) fn enabled(e: &Naming, p: &Product, s: u32) -> Vec<String> {
    p.choices(s)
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
    let filled = complete(&mut pol, p, undefined).map_err(err)?;
    let cov = Coverage {
        rules,
        defined,
        filled_uniform: filled,
        undefined: pol.num_states() - pol.defined(),
    };
    Ok((pol, cov))
}
