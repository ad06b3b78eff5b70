//! The exact ground truth a learner is compared with: the true product (full or
//! reachable), W and W_p, the maximal satisfaction probability and the minimal risk.

use crate::automata::dkcba::Dkcba;
use crate::exact::reach::{ReachResult, max_reach};
use crate::exact::risk::{RiskResult, min_risk, succ_risk};
use crate::exact::winning::{Winning, winning};
use crate::learn::ProductKind;
use crate::product::Product;
use crate::product::build;
use crate::smdp::{RiskMeasure, Smdp};
use fixedbitset::FixedBitSet;

/// Exact results on the true model.
pub struct Truth {
    /// Which product.
    pub kind: ProductKind,
    /// The true product.
    pub product: Product,
    /// W and W_p.
    pub win: Winning,
    /// Max probability of φ_B per product state.
    pub reach: ReachResult,
    /// Risk per successor entry.
    pub risk_of: Vec<f64>,
    /// Min risk V*, Q* on W.
    pub risk: RiskResult,
    /// Product states reachable from the initial one.
    pub reachable: FixedBitSet,
    /// Index of (s, q) in the product, per s·|F| + q (u32::MAX if absent).
    index: Vec<u32>,
    nq: u32,
    /// The risk measure and discount used.
    pub measure: RiskMeasure,
    /// γ_r.
    pub gamma_r: f64,
}

impl Truth {
    /// The exact analysis of `smdp` × `aut`.
    pub fn new(
        smdp: &Smdp,
        aut: &Dkcba,
        kind: ProductKind,
        measure: RiskMeasure,
        gamma_r: f64,
    ) -> Truth {
        let product = match kind {
            ProductKind::Full => build::full(smdp, aut),
            ProductKind::Reachable => build::reachable(smdp, aut),
        };
        let win = winning(&product);
        let reach = max_reach(&product, &win, 1e-12);
        let risk_of = succ_risk(&product, smdp, measure);
        let risk = min_risk(&product, &win, &risk_of, gamma_r, 1e-12);
        let nq = aut.num_states() as u32;
        let mut index = vec![u32::MAX; smdp.num_states() * nq as usize];
        for i in 0..product.num_states() {
            let k = product.model_state[i] * nq + product.aut_state[i];
            index[k as usize] = i as u32;
        }
        let mut reachable = FixedBitSet::with_capacity(product.num_states());
        let mut stack = vec![product.initial];
        reachable.insert(product.initial as usize);
        while let Some(s) = stack.pop() {
            for c in product.choices(s) {
                for e in product.succs(c) {
                    let t = product.succ_target[e];
                    if !reachable.put(t as usize) {
                        stack.push(t);
                    }
                }
            }
        }
        Truth {
            kind,
            product,
            win,
            reach,
            risk_of,
            risk,
            reachable,
            index,
            nq,
            measure,
            gamma_r,
        }
    }
    /// Whether (s, q) is a state of the product.
    pub fn contains(&self, s: u32, q: u32) -> bool {
        self.state_of(s, q).is_some()
    }
    /// The product index of (s, q).
    pub fn state_of(&self, s: u32, q: u32) -> Option<u32> {
        let i = self.index[(s * self.nq + q) as usize];
        (i != u32::MAX).then_some(i)
    }
    /// |W_p|.
    pub fn wp_size(&self) -> u32 {
        self.win.pairs.count_ones(..) as u32
    }
    /// |W|.
    pub fn w_size(&self) -> u32 {
        self.win.states.count_ones(..) as u32
    }
    /// Pr_max(φ_B) at the initial product state.
    pub fn sat_opt(&self) -> f64 {
        self.reach.values[self.product.initial as usize]
    }
}
