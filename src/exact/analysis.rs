//! The exact facade: the whole ground truth of one model and automaton in one call —
//! product, W and W_p, max probability with π_tr, min risk with π_win, and the combined
//! policy π* — as `check`, `export`, `learn`, `validate` and `evaluate` all use it,
//! with the one set of tolerances of [`Settings`].

use super::reach::{ReachResult, max_reach_with};
use super::risk::{RiskResult, combined, min_risk_scc, succ_risk};
use super::winning::{Winning, winning_with};
use crate::automata::AutState;
use crate::automata::dkcba::Dkcba;
use crate::policy::ProductPolicy;
use crate::problem::{Problem, Settings};
use crate::product::build::build;
use crate::product::{PairIndex, Predecessors, ProdState, Product};
use crate::smdp::{RiskMeasure, Smdp, StateId};
use fixedbitset::FixedBitSet;

pub use crate::product::ProductKind;

/// Parameters of the analysis.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    /// Risk measure f applied to every dwell distribution.
    pub risk: RiskMeasure,
    /// Discount γ_r of the risk.
    pub gamma_r: f64,
    /// Precision of the max-probability values (half-width of the intervals).
    pub eps_prob: f64,
    /// Precision of the risk values (γ_r/(1−γ_r)·residual).
    pub eps_risk: f64,
    /// Precision of a given policy's risk values (`exact::evaluate`).
    pub eps_eval_risk: f64,
    /// Full or reachable product.
    pub kind: ProductKind,
}

impl Params {
    /// The parameters of `settings` on the product of `kind`.
    pub fn new(settings: &Settings, kind: ProductKind) -> Params {
        Params {
            risk: settings.risk,
            gamma_r: settings.gamma_r,
            eps_prob: settings.eps_prob,
            eps_risk: settings.eps_risk,
            eps_eval_risk: settings.eps_eval_risk,
            kind,
        }
    }
}

/// Everything the exact analysis computes.
pub struct Analysis {
    /// The parameters it ran with.
    pub params: Params,
    /// Which product was built.
    pub kind: ProductKind,
    /// The product analysed.
    pub product: Product,
    /// Product states reachable from the initial one.
    pub reachable: FixedBitSet,
    /// W and W_p.
    pub winning: Winning,
    /// Max probabilities and π_tr.
    pub reach: ReachResult,
    /// Risk per successor entry (interned).
    pub succ_risk: crate::product::EntryValues,
    /// Min risk on W and π_win.
    pub risk: RiskResult,
    /// π* = π_win on W, π_tr outside (deterministic).
    pub policy: ProductPolicy,
    /// The product state of each pair (s, q).
    index: PairIndex,
}

/// Runs the exact analysis.
pub fn analyse(smdp: &Smdp, d: &Dkcba, params: &Params) -> Analysis {
    analyse_product(smdp, params, build(smdp, d, params.kind))
}

/// The exact analysis on `product`, a product of `smdp` (with any automaton) of kind
/// `params.kind`.
fn analyse_product(smdp: &Smdp, params: &Params, product: Product) -> Analysis {
    let reachable = product.reachable().into_bits();
    let pred = Predecessors::new(&product);
    let winning = winning_with(&product, &pred);
    let reach = max_reach_with(&product, &pred, &winning, params.eps_prob);
    drop(pred);
    let succ_risk = succ_risk(&product, smdp, params.risk);
    let risk = min_risk_scc(
        &product,
        &winning,
        &succ_risk,
        params.gamma_r,
        params.eps_risk,
    );
    let policy =
        ProductPolicy::from_deterministic(&combined(&winning, &reach.policy, &risk.policy));
    let index = PairIndex::new(&product, smdp.num_states());
    Analysis {
        params: *params,
        kind: params.kind,
        product,
        reachable,
        winning,
        reach,
        succ_risk,
        risk,
        policy,
        index,
    }
}

impl Analysis {
    /// The exact analysis of `problem` (its product kind and settings).
    pub fn of(problem: &Problem) -> Analysis {
        Analysis::of_kind(problem, problem.product)
    }
    /// The same problem on the product of `kind`.
    /// The product the problem's size check built is used when it is of `kind`.
    pub fn of_kind(problem: &Problem, kind: ProductKind) -> Analysis {
        let params = Params::new(&problem.settings, kind);
        match problem.prebuilt.take(kind) {
            Some(p) => analyse_product(&problem.smdp, &params, p),
            None => analyse(&problem.smdp, problem.dkcba(), &params),
        }
    }
    /// Product states reachable from the initial state in BFS order.
    pub fn bfs_order(&self) -> Vec<ProdState> {
        self.product.bfs_order()
    }
    /// Whether (s, q) is a state of the product.
    pub(crate) fn contains(&self, s: StateId, q: AutState) -> bool {
        self.state_of(s, q).is_some()
    }
    /// The product index of (s, q).
    pub fn state_of(&self, s: StateId, q: AutState) -> Option<ProdState> {
        self.index.get(&self.product, s.0, q.0)
    }
    /// |W_p|.
    pub fn wp_size(&self) -> u32 {
        self.winning.pairs.count_ones(..) as u32
    }
    /// |W|.
    pub fn w_size(&self) -> u32 {
        self.winning.states.count_ones(..) as u32
    }
    /// Q(s, c) of the min risk for a W_p choice `c` (NaN outside W_p), from the final
    /// values: the number π_win was chosen by.
    pub fn risk_q(&self, c: crate::product::ProdChoice) -> f64 {
        if !self.winning.allows(c) {
            return f64::NAN;
        }
        super::risk::q_value(
            &self.product,
            c,
            &self.succ_risk,
            self.params.gamma_r,
            &self.risk.values,
        )
    }
    /// Pr_max(φ_B) at the initial product state.
    pub fn sat_opt(&self) -> f64 {
        self.reach.values[self.product.initial()]
    }
}
