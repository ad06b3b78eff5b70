//! The numeric settings of a problem, with the defaults defined once (in the manner of
//! Storm's solver environment): the risk measure and discount of the paper, and the
//! one set of tolerances every exact computation uses (docs/exact.md, "Precision").

use crate::smdp::RiskMeasure;

/// Default risk measure: f_λ = μ + λσ with λ = 1 (the paper's).
pub const DEFAULT_RISK: RiskMeasure = RiskMeasure::PAPER;
/// Default discount γ_r of the risk (the paper's).
pub const DEFAULT_GAMMA_R: f64 = crate::smdp::risk::PAPER_GAMMA_R;
/// Half-width of the max-probability intervals of interval iteration.
pub const EPS_PROB: f64 = 1e-12;
/// Bound on the error of the risk values.
pub const EPS_RISK: f64 = 1e-12;
/// Bound on the error of a given policy's risk values (`exact::evaluate`).
pub const EPS_EVAL_RISK: f64 = 1e-10;

/// Risk measure, discount and tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Risk measure f applied to every dwell distribution.
    pub risk: RiskMeasure,
    /// Discount γ_r of the risk value.
    pub gamma_r: f64,
    /// Precision of the max probabilities.
    pub eps_prob: f64,
    /// Precision of the risk values.
    pub eps_risk: f64,
    /// Precision of a given policy's risk values (its Pr(G ¬Acc⊗) uses `eps_prob`).
    pub eps_eval_risk: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            risk: DEFAULT_RISK,
            gamma_r: DEFAULT_GAMMA_R,
            eps_prob: EPS_PROB,
            eps_risk: EPS_RISK,
            eps_eval_risk: EPS_EVAL_RISK,
        }
    }
}
