//! K sweeps: Pr_max(G ¬Acc⊗) at the initial state and |W| for a list of counter bounds
//! K, the least K with W ≠ ∅ and the least K whose Pr_max is within ε of the value at
//! the largest K. B for ¬φ is translated once; det(B,K), the product and the analysis
//! are rebuilt per K.

use super::analysis::{Params, ProductKind, analyse};
use crate::automata::counting::try_determinise;
use crate::automata::minimise::minimise;
use crate::automata::nba::Nba;
use crate::automata::pipeline::nba_of_negation;
use crate::ltl::Formula;
use crate::smdp::Smdp;
use serde::Serialize;

/// One K of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepPoint {
    /// The counter bound.
    pub k: u32,
    /// States of the minimal det(B,K), sink included.
    pub automaton_states: usize,
    /// States of the analysed product.
    pub product_states: usize,
    /// |W| on the analysed product.
    pub winning_states: usize,
    /// Pr_max from the initial product state.
    pub pr_max: f64,
    /// Bound on |pr_max − exact|.
    pub error: f64,
}

/// The result of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepReport {
    /// Model name.
    pub model: String,
    /// φ.
    pub formula: String,
    /// `full` or `reachable`.
    pub product: &'static str,
    /// ε of `k_converged`.
    pub epsilon: f64,
    /// One point per K, in the order given.
    pub points: Vec<SweepPoint>,
    /// The least K of the sweep with W ≠ ∅.
    pub k_nonempty_winning: Option<u32>,
    /// The least K of the sweep whose Pr_max is within ε of Pr_max at the largest K.
    pub k_converged: Option<u32>,
}

/// Runs the exact analysis of `smdp` with φ for every K in `ks` (sorted and
/// deduplicated first): B for ¬φ is built once, det(B,K) and the product per K.
/// `params.kind` chooses the full or the reachable product.
pub fn sweep(
    smdp: &Smdp,
    phi: &Formula,
    ks: &[u32],
    params: &Params,
    epsilon: f64,
) -> crate::Result<SweepReport> {
    let nba = nba_of_negation(phi)?;
    sweep_nba(smdp, &nba, &phi.to_string(), ks, params, epsilon)
}

/// [`sweep`] with the Büchi automaton B for ¬φ given (translated or read from a HOA
/// file), φ named `formula` in the report.
pub fn sweep_nba(
    smdp: &Smdp,
    nba: &Nba,
    formula: &str,
    ks: &[u32],
    params: &Params,
    epsilon: f64,
) -> crate::Result<SweepReport> {
    let mut ks = ks.to_vec();
    ks.sort_unstable();
    ks.dedup();
    let mut points = Vec::with_capacity(ks.len());
    for &k in &ks {
        let d = minimise(&try_determinise(nba, k)?);
        crate::product::build::check_size(smdp, &d)?;
        let a = analyse(smdp, &d, params);
        let init = a.product.initial;
        points.push(SweepPoint {
            k,
            automaton_states: d.num_states(),
            product_states: a.product.num_states(),
            winning_states: a.winning.states.count_ones(..),
            pr_max: a.reach.values[init],
            error: a.reach.error_bound(),
        });
    }
    let k_nonempty_winning = points.iter().find(|p| p.winning_states > 0).map(|p| p.k);
    let k_converged = points.last().and_then(|last| {
        points
            .iter()
            .find(|p| (p.pr_max - last.pr_max).abs() <= epsilon)
            .map(|p| p.k)
    });
    Ok(SweepReport {
        model: smdp.name.clone(),
        formula: formula.to_string(),
        product: match params.kind {
            ProductKind::Full => "full",
            ProductKind::Reachable => "reachable",
        },
        epsilon,
        points,
        k_nonempty_winning,
        k_converged,
    })
}
