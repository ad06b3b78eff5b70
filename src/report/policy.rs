//! Policy reports for the CLI: the exact evaluation of a policy against the optimum
//! (`kobuchi evaluate`), π* as a policy file (`--save-policy`), and K sweeps
//! (`kobuchi sweep`). Thin wrappers over `report::evaluate` and `exact::sweep` taking a
//! [`Problem`] (docs/policies.md).

use crate::exact::analysis::{Analysis, Params};
use crate::problem::Problem;

pub use super::evaluate::{EvaluationReport, to_json, to_text};
pub use crate::exact::sweep::{SweepReport, to_text as sweep_text};
pub use crate::policy::read::PolicyFormat;
pub use crate::policy::{Coverage, ProductPolicy, UndefinedPolicy};

/// `validate --policy FILE… --format json`: the validation report and the evaluation of
/// each external policy, in the order given.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ValidationWithPolicies<'a> {
    /// The learned runs against the truth.
    pub validation: &'a crate::compare::report::Report,
    /// The external policies' evaluations.
    pub policies: Vec<&'a EvaluationReport>,
}

impl ValidationWithPolicies<'_> {
    /// As pretty JSON (final newline).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("report serialises");
        s.push('\n');
        s
    }
}

/// Options of an evaluation report.
#[derive(Clone, Copy, Debug)]
pub struct EvaluateOptions {
    /// Losing states to list.
    pub top: usize,
    /// List the figures of every state reachable under the policy (JSON).
    pub all_states: bool,
}

/// Evaluates `pol` (resolved on `a.product`, e.g. by `export::scheduler::load`)
/// exactly and compares it with the optimum of `a`.
pub fn evaluate(
    problem: &Problem,
    a: &Analysis,
    pol: &ProductPolicy,
    coverage: Coverage,
    opts: EvaluateOptions,
) -> EvaluationReport {
    let inp = super::evaluate::ReportInputs {
        smdp: &problem.smdp,
        dkcba: problem.dkcba(),
        formula: &problem.formula_text,
        gamma_r: problem.settings.gamma_r,
        top: opts.top,
        all_states: opts.all_states,
    };
    super::evaluate::report(&inp, a, pol, coverage).0
}

/// π* of `a` as kobuchi policy JSON (reachable states in BFS order).
pub fn save_optimal(problem: &Problem, a: &Analysis) -> String {
    let header = crate::policy::write::Header {
        model: problem.smdp.name.clone(),
        formula: problem.formula_text.clone(),
        k: problem.k,
        comment: "π* of kobuchi check (memory = automaton state)".into(),
    };
    super::evaluate::optimal_policy_json(a, &problem.smdp, problem.dkcba(), &header)
}

/// The sweep of `problem`'s model and formula over `ks` (its own K is ignored), on
/// its product kind, with ε for the convergence K.
pub fn sweep(problem: &Problem, ks: &[u32], epsilon: f64) -> crate::Result<SweepReport> {
    let mut r = crate::exact::sweep::sweep(
        &problem.smdp,
        problem.formula(),
        ks,
        &Params::new(&problem.settings, problem.product),
        epsilon,
    )?;
    r.formula = problem.formula_text.clone();
    Ok(r)
}

/// The sweep as pretty JSON (final newline).
pub fn sweep_json(r: &SweepReport) -> String {
    let mut s = serde_json::to_string_pretty(r).expect("report serialises");
    s.push('\n');
    s
}

/// Parses `A..B` (inclusive), `A..=B`, a single `K` or a list `K1,K2,…`, taking every
/// `step`-th K of a range; an input error otherwise.
pub fn parse_ks(text: &str, step: u32) -> crate::Result<Vec<u32>> {
    let bad = || {
        crate::Error::Input(format!(
            "--k `{text}`: expected A..B, K or K1,K2,… (non-negative integers)"
        ))
    };
    let num = |s: &str| s.trim().parse::<u32>().map_err(|_| bad());
    if step == 0 {
        return Err(crate::Error::Input("--step must be at least 1".into()));
    }
    let ks: Vec<u32> = if let Some((a, b)) = text.split_once("..") {
        let (a, b) = (num(a)?, num(b.trim_start_matches('='))?);
        if a > b {
            return Err(bad());
        }
        let mut v: Vec<u32> = (a..=b).step_by(step as usize).collect();
        if v.last() != Some(&b) {
            v.push(b);
        }
        v
    } else {
        text.split(',').map(num).collect::<crate::Result<_>>()?
    };
    if let Some(&k) = ks.iter().find(|&&k| k > crate::automata::counting::MAX_K) {
        return Err(crate::Error::Input(format!(
            "--k: K = {k} is too large (at most {})",
            crate::automata::counting::MAX_K
        )));
    }
    Ok(ks)
}

/// The learned policy π̃* of `r` as kobuchi policy JSON: every (model state, automaton
/// state) outside the sink where the learner chose an action.
pub fn save_learned(problem: &Problem, r: &crate::learn::LearnResult) -> String {
    let (m, d) = (&problem.smdp, problem.dkcba());
    let mut rules = Vec::new();
    for s in 0..m.num_states() as u32 {
        for q in 0..d.num_states() as u32 {
            if q == d.sink {
                continue;
            }
            if let Some(a) = r.action(s, q) {
                rules.push((
                    m.states[s as usize].clone(),
                    d.names[q as usize].clone(),
                    vec![(m.actions[a.0 as usize].clone(), 1.0)],
                ));
            }
        }
    }
    let header = crate::policy::write::Header {
        model: m.name.clone(),
        formula: problem.formula_text.clone(),
        k: problem.k,
        comment: "π̃* of kobuchi learn (memory = automaton state)".into(),
    };
    crate::policy::write::rules_json(&rules, &header)
}
