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
pub(crate) fn sweep_nba(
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
    let progress = crate::progress::start(crate::progress::Task::Sweep, Some(ks.len() as u64));
    for (i, &k) in ks.iter().enumerate() {
        progress.set(i as u64, Some(crate::progress::Detail::K(k)));
        let d = dkcba_at(smdp, nba, k)?;
        let a = analyse(smdp, &d, params);
        let init = a.product.initial();
        points.push(SweepPoint {
            k,
            automaton_states: d.num_states(),
            product_states: a.product.num_states(),
            winning_states: a.winning.states.count_ones(..),
            pr_max: a.reach.values[init],
            error: a.reach.error_bound(),
        });
    }
    progress.finish(ks.len() as u64, None);
    let k_nonempty_winning = first_nonempty(&points);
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

/// The least K of a sweep's points with W ≠ ∅.
fn first_nonempty(points: &[SweepPoint]) -> Option<u32> {
    points.iter().find(|p| p.winning_states > 0).map(|p| p.k)
}

/// The minimal det(`nba`, `k`), checked to make a product with `smdp` of a size the
/// analysis can hold.
fn dkcba_at(smdp: &Smdp, nba: &Nba, k: u32) -> crate::Result<crate::automata::dkcba::Dkcba> {
    let d = minimise(&try_determinise(nba, k)?);
    crate::product::build::check_size(smdp, &d)?;
    Ok(d)
}

/// Whether W ≠ ∅ on the product of `kind` of `smdp` and det(`nba`, `k`) (the winning
/// region alone, no values).
pub(crate) fn winning_nonempty(
    smdp: &Smdp,
    nba: &Nba,
    k: u32,
    kind: ProductKind,
) -> crate::Result<bool> {
    let d = dkcba_at(smdp, nba, k)?;
    let product = crate::product::build::build(smdp, &d, kind);
    Ok(!crate::exact::winning::winning(&product).states.is_clear())
}

/// The least K in `from..=to` with W ≠ ∅, by bisection: W ≠ ∅ is monotone in K (a
/// counting function of det(B,K) is one of det(B,K+1), whose language from it is
/// larger), so the search builds about log₂(to − from) products, the one at `to` first.
pub(crate) fn least_k_nonempty_winning(
    smdp: &Smdp,
    nba: &Nba,
    from: u32,
    to: u32,
    kind: ProductKind,
) -> crate::Result<Option<u32>> {
    let progress = crate::progress::start(crate::progress::Task::Sweep, None);
    let probes = std::cell::Cell::new(0u64);
    let nonempty = |k: u32| {
        progress.set(probes.get(), Some(crate::progress::Detail::K(k)));
        probes.set(probes.get() + 1);
        winning_nonempty(smdp, nba, k, kind)
    };
    let least = bisect(from, to, nonempty);
    progress.finish(probes.get(), None);
    least
}

/// The least `k` in `from..=to` with `holds(k)`, `holds` monotone, by bisection (`to`
/// first).
fn bisect(
    from: u32,
    to: u32,
    mut holds: impl FnMut(u32) -> crate::Result<bool>,
) -> crate::Result<Option<u32>> {
    if from > to || !holds(to)? {
        return Ok(None);
    }
    let (mut lo, mut hi) = (from, to);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if holds(mid)? {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    Ok(Some(hi))
}
