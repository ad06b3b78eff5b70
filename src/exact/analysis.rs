//! The whole exact analysis of one model and automaton in one call, as `kobuchi check`
//! (and anyone wanting the ground truth) runs it: product, W and W_p, max probability
//! with π_tr, min risk with π_win, and the combined policy π*.

use super::reach::{ReachResult, max_reach_with};
use super::risk::{RiskResult, combined, min_risk, succ_risk};
use super::winning::{Winning, winning_with};
use crate::automata::dkcba::Dkcba;
use crate::product::Predecessors;
use crate::product::Product;
use crate::product::build::{full, reachable, reachable_set};
use crate::smdp::{RiskMeasure, Smdp};
use fixedbitset::FixedBitSet;

/// Which product to analyse.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProductKind {
    /// S × F, state `s·|F| + q` (what SEMANTICS.md calls S⊗).
    Full,
    /// Only the part reachable from the initial product state (same values there).
    Reachable,
}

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
    /// Full or reachable product.
    pub kind: ProductKind,
}

/// Everything the exact analysis computes.
pub struct Analysis {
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
    /// Risk per successor entry.
    pub succ_risk: Vec<f64>,
    /// Min risk on W and π_win.
    pub risk: RiskResult,
    /// π* = π_win on W, π_tr outside.
    pub policy: Vec<Option<u32>>,
}

/// Runs the exact analysis.
pub fn analyse(smdp: &Smdp, d: &Dkcba, params: &Params) -> Analysis {
    let product = match params.kind {
        ProductKind::Full => full(smdp, d),
        ProductKind::Reachable => reachable(smdp, d),
    };
    let reachable = reachable_set(&product);
    let pred = Predecessors::new(&product);
    let winning = winning_with(&product, &pred);
    let reach = max_reach_with(&product, &pred, &winning, params.eps_prob);
    drop(pred);
    let succ_risk = succ_risk(&product, smdp, params.risk);
    let risk = min_risk(
        &product,
        &winning,
        &succ_risk,
        params.gamma_r,
        params.eps_risk,
    );
    let policy = combined(&winning, &reach.policy, &risk.policy);
    Analysis {
        kind: params.kind,
        product,
        reachable,
        winning,
        reach,
        succ_risk,
        risk,
        policy,
    }
}

impl Analysis {
    /// Product states reachable from the initial state in BFS order (successors in
    /// choice order): a stable order for listings.
    pub fn bfs_order(&self) -> Vec<u32> {
        let p = &self.product;
        let mut seen = FixedBitSet::with_capacity(p.num_states());
        let mut order = vec![p.initial];
        seen.insert(p.initial as usize);
        let mut head = 0;
        while head < order.len() {
            let s = order[head];
            head += 1;
            for c in p.choices(s) {
                for e in p.succs(c) {
                    let t = p.succ_target[e];
                    if !seen.put(t as usize) {
                        order.push(t);
                    }
                }
            }
        }
        order
    }
}
