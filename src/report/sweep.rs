//! The `sweep` report: Pr_max and |W| per K ([`crate::exact::sweep`]) rendered as text
//! (Pr_max rounded to 9 significant digits) and JSON (full precision).

use super::Render;
use crate::exact::analysis::Params;
use crate::problem::Problem;
use std::fmt::Write as _;

pub use crate::exact::sweep::{SweepPoint, SweepReport};

/// The sweep of `problem`'s model and B for ¬φ (kobuchi's translation, or the
/// `--automaton` file) over `ks` (its own K is ignored), on its product kind;
/// `tolerance` decides the convergence K.
pub fn sweep(problem: &Problem, ks: &[u32], tolerance: f64) -> crate::Result<SweepReport> {
    crate::exact::sweep::sweep_nba(
        &problem.smdp,
        &problem.translation.nba,
        &problem.spec_text(),
        ks,
        &Params::new(&problem.settings, problem.product),
        tolerance,
    )
}

impl Render for SweepReport {
    /// A summary line, then one row per K.
    fn text(&self) -> String {
        let r = self;
        let mut s = String::new();
        let _ = writeln!(s, "model      {}", r.model);
        let _ = writeln!(s, "formula    {}   ({} product)", r.formula, r.product);
        let opt = |k: Option<u32>| k.map_or_else(|| "none".into(), |k| k.to_string());
        let _ = writeln!(
            s,
            "least K    with W ≠ ∅: {}; with Pr_max within {:e} of its value at the largest K: {}",
            opt(r.k_nonempty_winning),
            r.epsilon,
            opt(r.k_converged)
        );
        let _ = writeln!(
            s,
            "\n  {:>4}  {:>10}  {:>10}  {:>8}  {:<14}  ±",
            "K", "|det(B,K)|", "product", "|W|", "Pr_max"
        );
        for p in &r.points {
            let _ = writeln!(
                s,
                "  {:>4}  {:>10}  {:>10}  {:>8}  {:<14}  {:.1e}",
                p.k,
                p.automaton_states,
                p.product_states,
                p.winning_states,
                super::round::prob_text(p.pr_max),
                p.error
            );
        }
        s
    }
    fn json(&self) -> String {
        super::json(self)
    }
}
