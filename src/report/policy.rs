//! Policy reports for the CLI: the exact evaluation of a policy against the optimum
//! (`kobuchi evaluate`) and π* as a policy file (`--save-policy`). Thin wrappers over
//! `exact::evaluate` and `report::evaluate` taking a
//! [`Problem`] (docs/policies.md).

use crate::exact::analysis::Analysis;
use crate::problem::Problem;

pub use super::evaluate::{EvaluationReport, to_text};
pub use crate::policy::read::PolicyFormat;
pub use crate::policy::{Coverage, ProductPolicy, UndefinedPolicy};

impl super::Render for EvaluationReport {
    fn json(&self) -> String {
        super::json(self)
    }
    fn text(&self) -> String {
        to_text(self)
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

/// Evaluates `pol` (resolved on `a.product`, e.g. by `policy::load`)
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
        formula: &problem.spec_text(),
        gamma_r: problem.settings.gamma_r,
        top: opts.top,
        all_states: opts.all_states,
    };
    super::evaluate::report(&inp, a, pol, coverage).0
}

/// `kobuchi evaluate`: the policy file at `path` (in `format`, or the one its name and
/// content say) resolved on `a.product` with the `undefined` rule by [`crate::policy::load`],
/// then evaluated exactly and compared with the optimum of `a`.
pub fn evaluate_file(
    problem: &Problem,
    a: &Analysis,
    path: &std::path::Path,
    format: Option<PolicyFormat>,
    undefined: UndefinedPolicy,
    opts: EvaluateOptions,
) -> crate::Result<EvaluationReport> {
    let (pol, cov) = crate::policy::load(path, format, problem, &a.product, undefined)?;
    Ok(evaluate(problem, a, &pol, cov, opts))
}

/// π* of `a` as kobuchi policy JSON (reachable states in BFS order).
pub fn save_optimal(problem: &Problem, a: &Analysis) -> String {
    let header = crate::policy::write::Header {
        model: problem.smdp.name.clone(),
        formula: problem.spec_text(),
        k: problem.k,
        comment: "π* of kobuchi check (memory = automaton state)".into(),
    };
    super::evaluate::optimal_policy_json(a, &problem.smdp, problem.dkcba(), &header)
}

/// The learned policy π̃* of `r` as kobuchi policy JSON: every (model state, automaton
/// state) outside the sink where the learner chose an action.
pub(crate) fn save_learned(problem: &Problem, r: &crate::learn::LearnResult) -> String {
    let (m, d) = (&problem.smdp, problem.dkcba());
    let mut rules = Vec::new();
    for s in 0..m.num_states() as u32 {
        for q in d.edges.indices().filter(|&q| q != d.sink) {
            if let Some(a) = r.action(s, q.0) {
                rules.push((
                    m.states[s as usize].clone(),
                    d.names[q.index()].clone(),
                    vec![(m.actions[a.0 as usize].clone(), 1.0)],
                ));
            }
        }
    }
    let header = crate::policy::write::Header {
        model: m.name.clone(),
        formula: problem.spec_text(),
        k: problem.k,
        comment: "π̃* of kobuchi learn (memory = automaton state)".into(),
    };
    crate::policy::write::rules_json(&rules, &header)
}
