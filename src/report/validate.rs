//! The `validate` reports: the learned runs against the exact analysis
//! ([`crate::compare::Report`]), the coverage of the PAC guarantees
//! ([`crate::compare::coverage::CoverageReport`]), and external policies evaluated
//! beside the learned runs ([`Validation`]).

use super::Render;
use super::evaluate::EvaluationReport;
use crate::compare::Report;
use crate::compare::coverage::CoverageReport;
use crate::compare::plot;
use crate::compare::validation::{Outcome, Validated};
use crate::exact::analysis::Analysis;
use crate::problem::Problem;
use serde::Serialize;

impl Render for Report {
    fn json(&self) -> String {
        super::json(self)
    }
    /// A readable summary.
    fn text(&self) -> String {
        let o = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v}"));
        let mut s = String::new();
        s += &format!(
            "validate {} (learner {}, product {}, {} run{}, seed {})\n",
            self.model,
            self.learner.name(),
            self.product.name(),
            self.runs,
            if self.runs == 1 { "" } else { "s" },
            self.seed
        );
        s += &format!(
            "  product: {} states, |W| = {}, |W_p| = {}\n",
            self.product_states, self.w_size, self.wp_size
        );
        if self.initial_states > 1 {
            s += &format!(
                "  the model has {} initial states: the runs learn from the first, and the figures below are taken there\n",
                self.initial_states
            );
        }
        if self.wp_size == 0 {
            s += "  W_p^k = W_p, episodes to converge, Ind^k: n/a (W_p is empty)\n";
        } else {
            s += &self.convergence_text();
        }
        s += &self.sat_text();
        if self.wp_size == 0 {
            s += "  risk gap, optimal actions, posterior on W_p: n/a (W_p is empty)\n";
        } else {
            s += &self.gap_text();
        }
        s += &format!(
            "  per run: episodes median {}, max {}; simulated steps median {}, max {}\n",
            o(self.episodes.median),
            o(self.episodes.max),
            o(self.transitions.median),
            o(self.transitions.max)
        );
        s += &format!(
            "  induced chain of the learned policies: undefined states {}, rejecting states {}\n",
            self.undefined_states, self.rejecting_states
        );
        s
    }
}

impl Report {
    /// The convergence lines of the text (W_p^k = W_p, Ind^k).
    fn convergence_text(&self) -> String {
        let o = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v}"));
        format!(
            "  W_p^k = W_p in {}/{} runs; episodes to converge: median {}, max {}; transitions: median {}, max {}\n  mean Ind^k reaches 0.99 at episode {}; final mean Ind^k {:.4}\n",
            self.converged_runs,
            self.runs,
            o(self.episodes_to_converge.median),
            o(self.episodes_to_converge.max),
            o(self.transitions_to_converge.median),
            o(self.transitions_to_converge.max),
            self.ind_099_episode
                .map_or("-".to_string(), |k| k.to_string()),
            self.ind_final_mean
        )
    }

    /// The lines on the satisfaction probability: the learned values, the runs optimal
    /// within each ε, the value gap's quartiles, the decision states never sampled.
    fn sat_text(&self) -> String {
        let sp = &self.sat_prob;
        let within: Vec<String> = sp
            .optimal_within
            .iter()
            .map(|w| format!("{:e} in {}/{}", w.epsilon, w.runs, self.runs))
            .collect();
        let g = &sp.gap;
        let mut s = format!(
            "  sat prob at the initial state: optimal {:.6}, learned min {:.6}, median {:.6}; optimal within {}\n  value gap (optimal - learned) over runs: min {:.3e}, q1 {:.3e}, median {:.3e}, q3 {:.3e}, max {:.3e}\n",
            sp.optimal,
            sp.learned_min,
            sp.learned_median,
            within.join(", "),
            g.min,
            g.q1,
            g.median,
            g.q3,
            g.max
        );
        let u = &self.unsampled_decisions;
        s += "  decision states reached under the learned policy, never sampled by the learner: ";
        if u.runs == 0 {
            s += "none\n";
        } else {
            let names: Vec<String> = u.examples.iter().map(ToString::to_string).collect();
            s += &format!(
                "in {}/{} runs (per run median {}, max {}), e.g. {}\n",
                u.runs,
                self.runs,
                u.per_run.median.unwrap_or(0.0),
                u.per_run.max.unwrap_or(0.0),
                names.join(", ")
            );
        }
        s
    }

    /// The risk-gap and posterior lines of the text (figures over W_p).
    fn gap_text(&self) -> String {
        format!(
            "  risk gap (V^pi - V*)/V*: median {:.4}%, max {:.4}%; optimal actions: median {:.1}%, min {:.1}%\n  posterior on W_p: |T~ - T| median {:.4}, max {:.4}; dwell mean rel. error median {:.4}, max {:.4}\n",
            100.0 * self.risk.gap_median,
            100.0 * self.risk.gap_max,
            100.0 * self.risk.optimal_action_share_median,
            100.0 * self.risk.optimal_action_share_min,
            self.posterior.t_error_median,
            self.posterior.t_error_max,
            self.posterior.dwell_mean_error_median,
            self.posterior.dwell_mean_error_max
        )
    }
}

impl Render for CoverageReport {
    fn json(&self) -> String {
        super::json(self)
    }
    /// Readable text.
    fn text(&self) -> String {
        let r = |n: u32| format!("{n}/{}", self.runs);
        let mut s = format!(
            "coverage of the guarantees on {} ({} run{}, confidence {}, pmin {}, epsilon {})\n",
            self.model,
            self.runs,
            if self.runs == 1 { "" } else { "s" },
            self.confidence,
            self.pmin.map_or("none".to_string(), |v| v.to_string()),
            self.epsilon.map_or("none".to_string(), |v| v.to_string())
        );
        s += &format!(
            "  all statements true in {} (coverage {:.4}): W_p^k = W_p {}, T in its intervals {}, Pr(phi) {}, Pr_max {}\n",
            r(self.covered_runs),
            self.coverage,
            r(self.wp_equal_runs),
            r(self.t_covered_runs),
            r(self.sat_covered_runs),
            r(self.pr_max_covered_runs)
        );
        if let Some(k) = self.risk_covered_runs {
            s += &format!("  risk on W in its intervals {}\n", r(k));
        }
        s += &format!(
            "  mean width: Pr(phi) {:.6}, Pr_max {:.6} (exact Pr_max {:.6}); stopped on epsilon {}, on the budget {}\n",
            self.sat_width_mean,
            self.pr_max_width_mean,
            self.pr_max_exact,
            self.stopped_by_epsilon,
            self.stopped_by_budget
        );
        let g = &self.gap_bound;
        s += &format!(
            "  certified gap hi(Pr_max) - lo(Pr(phi)) over runs: min {:.6}, median {:.6}, max {:.6}\n",
            g.min, g.median, g.max
        );
        if let Some(e) = &self.epsilon_statements {
            s += &format!(
                "  epsilon {}: Pr(phi) interval within it in {} (both intervals {}); stated epsilon-optimal with probability >= {} in {}, true in {} of them (truly epsilon-optimal {}); not stated: support {}, budget {}, gap {}\n",
                e.epsilon,
                r(e.sat_width_within_runs),
                r(e.widths_within_runs),
                self.confidence,
                r(e.stated_runs),
                e.stated_true_runs,
                r(e.true_runs),
                e.not_stated_support,
                e.not_stated_budget,
                e.not_stated_gap
            );
        }
        s += &format!(
            "  per run (mean): {:.1} episodes, {:.0} simulated steps learning, {:.0} certifying\n",
            self.episodes_mean, self.learn_steps_mean, self.certify_steps_mean
        );
        s
    }
}

/// `validate --policy`: the validation and the external policies, evaluated exactly.
#[derive(Clone, Debug, Serialize)]
pub struct Validation {
    /// The learned runs against the exact analysis.
    pub validation: Report,
    /// Each external policy's evaluation, in the order given.
    pub policies: Vec<ExternalPolicy>,
}

/// One external policy of `validate --policy`.
#[derive(Clone, Debug, Serialize)]
#[serde(transparent)]
pub struct ExternalPolicy {
    /// The file it was read from (text only).
    #[serde(skip)]
    pub file: String,
    /// Its exact evaluation.
    pub report: EvaluationReport,
}

impl Render for Validation {
    /// Without external policies, just the validation report.
    fn json(&self) -> String {
        if self.policies.is_empty() {
            self.validation.json()
        } else {
            super::json(self)
        }
    }
    fn text(&self) -> String {
        let mut t = self.validation.text();
        for p in &self.policies {
            t += &format!("\npolicy {}, evaluated exactly\n", p.file);
            t += &p.report.text();
        }
        t
    }
}

impl Render for crate::compare::shard::Part {
    /// A part file is JSON only: its text rendering is the JSON too.
    fn text(&self) -> String {
        self.json()
    }
    fn json(&self) -> String {
        super::json(self)
    }
}

/// The merged report of part files: the report the unsharded `validate` writes.
pub fn merged(parts: &[(String, crate::compare::shard::Part)]) -> crate::Result<Validation> {
    Ok(Validation {
        validation: crate::compare::shard::merge(parts)?,
        policies: Vec::new(),
    })
}

/// What `validate` prints for a [`Validated`]: a part file, a run's record, a coverage
/// report, or the validation with its external policies evaluated exactly.
pub enum ValidateReport {
    /// `--shard`.
    Part(crate::compare::shard::Part),
    /// `kobuchi.run`.
    Record(crate::compare::shard::RunRecord),
    /// `--confidence`.
    Coverage(CoverageReport),
    /// The runs (boxed: the largest variant by far).
    Validation(Box<Validation>),
}

impl Render for ValidateReport {
    fn text(&self) -> String {
        match self {
            ValidateReport::Part(p) => p.text(),
            ValidateReport::Record(r) => super::json(r),
            ValidateReport::Coverage(c) => c.text(),
            ValidateReport::Validation(v) => v.text(),
        }
    }
    fn json(&self) -> String {
        match self {
            ValidateReport::Part(p) => p.json(),
            ValidateReport::Record(r) => super::json(r),
            ValidateReport::Coverage(c) => c.json(),
            ValidateReport::Validation(v) => v.json(),
        }
    }
}

/// The report of `v`, the external policies evaluated exactly on its truth (the three
/// losing states `evaluate` lists by default).
pub fn report(problem: &Problem, v: Validated) -> ValidateReport {
    outcome_report(problem, &v.truth, v.outcome)
}

/// [`report`] of an outcome of `compare::validation::run_with` against `truth`.
pub fn outcome_report(problem: &Problem, truth: &Analysis, outcome: Outcome) -> ValidateReport {
    match outcome {
        Outcome::Part(p) => ValidateReport::Part(p),
        Outcome::Record(r) => ValidateReport::Record(r),
        Outcome::Coverage(c) => ValidateReport::Coverage(c),
        Outcome::Runs(runs) => {
            let opts = super::policy::EvaluateOptions {
                top: 3,
                all_states: false,
            };
            let policies = runs
                .policies
                .into_iter()
                .map(|p| ExternalPolicy {
                    file: p.file.display().to_string(),
                    report: super::policy::evaluate(problem, truth, &p.policy, p.coverage, opts),
                })
                .collect();
            ValidateReport::Validation(Box::new(Validation {
                validation: runs.report,
                policies,
            }))
        }
    }
}

/// The SVG plots of `v`'s runs as (file name, contents): `ind.svg` (the Ind^k curve
/// over all runs) and, for grid models, `grid.svg` (run 0's policy). None for a part,
/// a record or a coverage measurement.
pub fn plots(problem: &Problem, v: &Validated) -> crate::Result<Vec<(&'static str, String)>> {
    let Outcome::Runs(runs) = &v.outcome else {
        return Ok(Vec::new());
    };
    let (smdp, n) = (&problem.smdp, v.config.runs);
    let title = format!(
        "{}: Ind^k over {n} run{} ({} learner, {} product)",
        smdp.name,
        if n == 1 { "" } else { "s" },
        v.config.learner.name(),
        problem.product.name()
    );
    let curve = crate::compare::report::ind_curve(&runs.runs);
    let mut out = vec![("ind.svg", plot::ind_svg(&curve, &title)?)];
    if let Some(first) = &runs.first
        && let Some(svg) = plot::grid_svg(
            smdp,
            first,
            crate::compare::derive_seed(v.config.seed, 0, 2),
        )?
    {
        out.push(("grid.svg", svg));
    }
    Ok(out)
}

/// `validate --bench`'s line: the wall times and the simulation rate (None for a part,
/// a record or a coverage measurement).
pub fn bench(v: &Validated) -> Option<String> {
    let Outcome::Runs(runs) = &v.outcome else {
        return None;
    };
    let steps = runs.simulated_steps();
    Some(format!(
        "bench: exact analysis {:.3} s; {} run{} in {:.3} s wall ({} threads); {} simulated steps, {:.3e} steps/s",
        v.exact_time.as_secs_f64(),
        v.config.runs,
        if v.config.runs == 1 { "" } else { "s" },
        runs.elapsed.as_secs_f64(),
        rayon::current_num_threads(),
        steps,
        steps as f64 / runs.elapsed.as_secs_f64()
    ))
}
