//! "ε-optimal with probability ≥ 1 − δ" (issue 21): what a certificate's two intervals
//! justify about the learned policy π̃. With probability ≥ 1 − δ both hold, Pr(φ) of π̃
//! ∈ [lo, hi] and Pr_max ∈ [lo′, hi′], so Pr_max − Pr(φ of π̃) ≤ hi′ − lo: π̃ is
//! (hi′ − lo)-optimal. The statement is made for the ε asked (`--epsilon`) when hi′ − lo
//! ≤ ε and W_p^k = W_p is certified (the value bounds take W^∞ = W); otherwise the
//! reason is given. See docs/learning.md, "Guarantees".

use crate::learn::pac::{Certificate, StopReason};
use serde::Serialize;

/// Why the ε-optimality statement is not made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NotStated {
    /// No ε was asked for (the certified gap is given all the same).
    NoEpsilon,
    /// W_p^k = W_p is not certified (too few samples or an unseen successor found):
    /// the value bounds' premise W^∞ = W may fail.
    Support,
    /// The sampling budget ran out before the bounds came within ε.
    Budget,
    /// The bounds came within ε, yet hi′ − lo > ε: the learned policy may be more than ε
    /// short of the optimum.
    Gap,
}

impl NotStated {
    /// The reason in words.
    pub fn describe(self) -> &'static str {
        match self {
            NotStated::NoEpsilon => "no epsilon was asked for",
            NotStated::Support => "W_p^k = W_p is not certified",
            NotStated::Budget => "the sampling budget ran out first",
            NotStated::Gap => {
                "the intervals came within epsilon but do not show the learned policy within epsilon of Pr_max"
            }
        }
    }
}

/// The optimality of the learned policy that a certificate justifies.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Optimality {
    /// 1 − δ.
    pub confidence: f64,
    /// The ε asked for (None: not given).
    pub epsilon: Option<f64>,
    /// hi(Pr_max) − lo(Pr(φ) of the learned policy), at least 0: with probability
    /// ≥ 1 − δ the learned policy is this close to the optimum (if W_p is certified).
    pub gap_bound: f64,
    /// Whether "ε-optimal with probability ≥ 1 − δ" is stated.
    pub epsilon_optimal: bool,
    /// Why it is not (absent when it is).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub not_stated: Option<NotStated>,
    /// The least transition probability the statement assumes (no p_min given: the one
    /// the samples certify; absent with a given p_min).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub assumes_pmin: Option<f64>,
}

impl Optimality {
    /// What `cert` justifies for the ε asked (`epsilon`).
    pub fn of(cert: &Certificate, epsilon: Option<f64>) -> Optimality {
        let gap_bound = (cert.pr_max.hi - cert.sat.lo).max(0.0);
        let not_stated = if !cert.support_ok {
            Some(NotStated::Support)
        } else {
            match epsilon {
                None => Some(NotStated::NoEpsilon),
                Some(e) if gap_bound <= e => None,
                Some(_) if cert.stop == StopReason::Budget => Some(NotStated::Budget),
                Some(_) => Some(NotStated::Gap),
            }
        };
        Optimality {
            confidence: cert.confidence,
            epsilon,
            gap_bound,
            epsilon_optimal: not_stated.is_none(),
            not_stated,
            assumes_pmin: cert.pmin.is_none().then_some(cert.pmin_used),
        }
    }

    /// The one-line statement, or why it is not made.
    pub fn statement(&self) -> String {
        let cond = self.assumes_pmin.map_or(String::new(), |p| {
            format!(" (assuming no transition probability below {p:.3e})")
        });
        let gap = format!("Pr_max - Pr(phi) <= {:.6}", self.gap_bound);
        match (self.not_stated, self.epsilon) {
            (None, Some(e)) => format!(
                "the learned policy is {e}-optimal with probability >= {} ({gap}){cond}",
                self.confidence
            ),
            (Some(NotStated::NoEpsilon), _) => format!(
                "with probability >= {}, {gap} for the learned policy{cond}; {}",
                self.confidence,
                NotStated::NoEpsilon.describe()
            ),
            (Some(r), e) => format!(
                "not stated epsilon-optimal (epsilon {}): {} ({gap})",
                e.map_or("none".to_string(), |e| e.to_string()),
                r.describe()
            ),
            (None, None) => unreachable!("a statement needs an epsilon"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::pac::Interval;

    fn cert(
        sat: (f64, f64),
        pr_max: (f64, f64),
        stop: StopReason,
        support_ok: bool,
    ) -> Certificate {
        let iv = |(lo, hi): (f64, f64)| Interval { lo, hi };
        Certificate {
            confidence: 0.99,
            pmin: Some(0.1),
            pmin_used: 0.1,
            support_samples: 10,
            relied_pairs: 1,
            support_delta_spent: 0.0,
            support_ok,
            missing_mass_max: 0.0,
            sat: iv(sat),
            pr_max: iv(pr_max),
            risk: None,
            stop,
            rounds: 1,
            steps: 0,
            episodes: 0,
            intervals: Vec::new(),
        }
    }

    #[test]
    fn stated_exactly_when_the_upper_optimum_minus_the_lower_value_is_within_epsilon() {
        // Widths 0.01 each, offset: hi′ − lo = 0.515 − 0.5 = 0.015.
        let c = cert((0.5, 0.51), (0.505, 0.515), StopReason::Epsilon, true);
        let o = Optimality::of(&c, Some(0.01));
        assert_eq!(o.gap_bound, 0.515 - 0.5);
        assert_eq!(o.not_stated, Some(NotStated::Gap));
        assert!(Optimality::of(&c, Some(0.02)).epsilon_optimal);
        // A budget stop with the gap above ε.
        let b = cert((0.4, 0.5), (0.45, 0.52), StopReason::Budget, true);
        assert_eq!(
            Optimality::of(&b, Some(0.01)).not_stated,
            Some(NotStated::Budget)
        );
        // Without certified support nothing is stated, however narrow.
        let s = cert((0.5, 0.5), (0.5, 0.5), StopReason::Epsilon, false);
        assert_eq!(
            Optimality::of(&s, Some(0.01)).not_stated,
            Some(NotStated::Support)
        );
        // No ε: the gap bound is still given.
        let n = Optimality::of(&c, None);
        assert_eq!(n.not_stated, Some(NotStated::NoEpsilon));
        assert!(!n.epsilon_optimal && n.gap_bound > 0.0);
        // The upper optimum below the lower value (the policy's bound is tighter): gap 0.
        let z = cert((0.6, 0.7), (0.55, 0.58), StopReason::Epsilon, true);
        assert_eq!(Optimality::of(&z, Some(1e-9)).gap_bound, 0.0);
    }
}
