//! The report of a policy's exact evaluation (`kobuchi evaluate`, `validate --policy`):
//! the numbers of `exact::evaluate` against the optimum, rendered as text and JSON.

use super::round::{prob_text, round_sig, round2};
use crate::automata::dkcba::Dkcba;
use crate::exact::analysis::{Analysis, ProductKind};
use crate::exact::evaluate::{Evaluation, LOSS_TOLERANCE, evaluate_policy, witness};
use crate::policy::{Coverage, ProductPolicy, Rejecting, UndefinedPolicy};
use crate::product::{ProdChoice, ProdState, Product};
use crate::smdp::Smdp;
use fixedbitset::FixedBitSet;
use serde::Serialize;
use std::fmt::Write as _;

/// The evaluation report; field names are the stable JSON interface.
#[derive(Clone, Debug, Serialize)]
pub struct EvaluationReport {
    /// Model name.
    pub model: String,
    /// φ.
    pub formula: String,
    /// K.
    pub k: u32,
    /// `full` or `reachable`.
    pub product: &'static str,
    /// Product states.
    pub product_states: usize,
    /// How the policy file covered the product.
    pub coverage: Coverage,
    /// Product states reachable from the initial states under the policy.
    pub reachable_under_policy: usize,
    /// The first initial state's figures (that of the model's first initial state;
    /// kept for compatibility: `initial_states` lists every one).
    pub initial: InitialFigures,
    /// Every initial state's figures, in the model's order.
    pub initial_states: Vec<InitialFigures>,
    /// The least and largest figures over `initial_states`.
    pub initial_range: EvalInitialRange,
    /// Method and error bounds.
    pub precision: EvalPrecision,
    /// Reachable states where the policy takes an action outside W_p from a W state.
    pub states_leaving_w: usize,
    /// Reachable states where the policy loses probability against Pr_max.
    pub states_not_optimal: usize,
    /// The losing states, by expected visits × local loss (largest first; at most
    /// `top` of them).
    pub losing: Vec<LosingState>,
    /// The most probable path into the rejecting sink, if there is one.
    pub witness: Option<Witness>,
    /// Per reachable state (JSON only; empty unless asked for).
    pub states: Vec<StateFigures>,
}

/// The initial state under the policy and at the optimum.
#[derive(Clone, Debug, Serialize)]
pub struct InitialFigures {
    /// Model state.
    pub state: String,
    /// Automaton state.
    pub memory: String,
    /// Pr(G ¬Acc⊗) under the policy.
    pub sat_prob: f64,
    /// Pr_max.
    pub pr_max: f64,
    /// Pr_max − sat_prob.
    pub gap: f64,
    /// Whether the policy never leaves W from here.
    pub stays_in_winning: bool,
    /// The policy's discounted risk (when it stays in W).
    pub risk: Option<f64>,
    /// The minimal risk (when in W).
    pub min_risk: Option<f64>,
    /// risk − min_risk.
    pub risk_gap: Option<f64>,
}

/// The range of the initial states' figures under the policy and at the optimum.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct EvalInitialRange {
    /// Pr under the policy.
    pub sat_prob: super::MinMax,
    /// Pr_max.
    pub pr_max: super::MinMax,
}

impl EvalInitialRange {
    /// The range over `states` (not empty).
    fn of(states: &[InitialFigures]) -> EvalInitialRange {
        let range = |f: fn(&InitialFigures) -> f64| {
            super::MinMax::of(states.iter().map(f)).expect("a model has an initial state")
        };
        EvalInitialRange {
            sat_prob: range(|i| i.sat_prob),
            pr_max: range(|i| i.pr_max),
        }
    }
}

/// How the numbers were computed, and their bounds.
#[derive(Clone, Debug, Serialize)]
pub struct EvalPrecision {
    /// The method, in words.
    pub method: &'static str,
    /// Bound on |sat_prob − exact| over all states.
    pub sat_prob_error: f64,
    /// Sweeps.
    pub sat_prob_iterations: usize,
    /// Bound on |Pr_max − exact|.
    pub pr_max_error: f64,
    /// Bound on |risk − exact|.
    pub risk_error: f64,
    /// The induced chain's rule for states the policy leaves undefined
    /// (`policy::UndefinedPolicy`, e.g. `absorbing`).
    pub undefined_states: &'static str,
}

/// A state where the policy loses probability or leaves W.
#[derive(Clone, Debug, Serialize)]
pub struct LosingState {
    /// Model state.
    pub state: String,
    /// Automaton state.
    pub memory: String,
    /// The policy's action(s) with their probabilities (empty where undefined).
    pub action: Vec<ActionProb>,
    /// Expected visits from the initial state.
    pub visits: f64,
    /// Local loss v*(s) − Σ π T v*.
    pub loss: f64,
    /// visits × loss (these sum to the gap at the initial state).
    pub contribution: f64,
    /// In W but some chosen action is outside W_p.
    pub leaves_winning: bool,
    /// Pr under the policy from here.
    pub sat_prob: f64,
    /// Pr_max from here.
    pub pr_max: f64,
}

/// One action of a policy's distribution.
#[derive(Clone, Debug, Serialize)]
pub struct ActionProb {
    /// The action's name.
    pub action: String,
    /// Its probability.
    pub probability: f64,
}

/// A path into the rejecting sink.
#[derive(Clone, Debug, Serialize)]
pub struct Witness {
    /// Probability of the path under the policy.
    pub probability: f64,
    /// The steps, the last one in the sink.
    pub steps: Vec<WitnessStep>,
}

/// One state of a witness path.
#[derive(Clone, Debug, Serialize)]
pub struct WitnessStep {
    /// Model state.
    pub state: String,
    /// Automaton state.
    pub memory: String,
    /// Labels of the model state.
    pub labels: Vec<String>,
    /// The action taken next (none at the last step).
    pub action: Option<String>,
    /// Probability of the step to the next state.
    pub prob: Option<f64>,
}

/// Figures of one product state.
#[derive(Clone, Debug, Serialize)]
pub struct StateFigures {
    /// Model state.
    pub state: String,
    /// Automaton state.
    pub memory: String,
    /// Pr under the policy.
    pub sat_prob: f64,
    /// Pr_max.
    pub pr_max: f64,
    /// The policy's risk, where it stays in W.
    pub risk: Option<f64>,
}

/// What the report needs besides the analysis and the evaluation.
pub struct ReportInputs<'a> {
    /// The model.
    pub smdp: &'a Smdp,
    /// det(B,K).
    pub dkcba: &'a Dkcba,
    /// φ as written.
    pub formula: &'a str,
    /// γ_r.
    pub gamma_r: f64,
    /// Losing states to list.
    pub top: usize,
    /// Whether to list every reachable state's figures.
    pub all_states: bool,
}

/// The action(s) of `pol` at `s` with their probabilities.
pub(crate) fn action_probs(
    p: &Product,
    smdp: &Smdp,
    pol: &ProductPolicy,
    s: usize,
) -> Vec<ActionProb> {
    pol.entries(s)
        .iter()
        .map(|&(c, pr)| ActionProb {
            action: smdp.actions[p.choice_action[ProdChoice(c)].0 as usize].clone(),
            probability: pr,
        })
        .collect()
}

/// Actions as text: `-` (none), `UL` (one), `UL:0.5 DR:0.5` (probabilities to
/// [`super::round::DIGITS`] significant digits).
fn actions_text(acts: &[ActionProb]) -> String {
    match acts {
        [] => "-".into(),
        [one] => one.action.clone(),
        _ => acts
            .iter()
            .map(|a| format!("{}:{}", a.action, round_sig(a.probability)))
            .collect::<Vec<_>>()
            .join(" "),
    }
}

/// Evaluates `pol` against the analysis `a` and builds the report.
pub fn report(
    inp: &ReportInputs,
    a: &Analysis,
    pol: &ProductPolicy,
    coverage: Coverage,
) -> (EvaluationReport, Evaluation) {
    let ev = evaluate_policy(a, pol, UndefinedPolicy::Absorbing, Rejecting::Stop)
        .expect("the absorbing rule never fails");
    let r = build_report(inp, a, pol, coverage, &ev);
    (r, ev)
}

fn build_report(
    inp: &ReportInputs,
    a: &Analysis,
    pol: &ProductPolicy,
    coverage: Coverage,
    ev: &Evaluation,
) -> EvaluationReport {
    let cx = Ctx { inp, a, pol, ev };
    let order = reachable_order(&a.product, pol);
    let initial_states: Vec<InitialFigures> = a
        .product
        .initial_states
        .iter()
        .map(|&s| cx.initial_figures(s))
        .collect();
    let states_leaving_w = order.iter().filter(|&&s| cx.leaves(s)).count();
    let states_not_optimal = order
        .iter()
        .filter(|&&s| ev.loss[s] > LOSS_TOLERANCE)
        .count();
    let states = if inp.all_states {
        order.iter().map(|&s| cx.state_figures(s)).collect()
    } else {
        Vec::new()
    };
    EvaluationReport {
        model: inp.smdp.name.clone(),
        formula: inp.formula.to_string(),
        k: inp.dkcba.k,
        product: match a.kind {
            ProductKind::Full => "full",
            ProductKind::Reachable => "reachable",
        },
        product_states: a.product.num_states(),
        coverage,
        reachable_under_policy: order.len(),
        initial: initial_states[0].clone(),
        initial_range: EvalInitialRange::of(&initial_states),
        initial_states,
        precision: EvalPrecision {
            method: "induced chain; graph precomputation, then Gauss–Seidel interval iteration (sound bounds)",
            sat_prob_error: ev.sat_error(),
            sat_prob_iterations: ev.sat_iterations,
            pr_max_error: a.reach.error_bound(),
            risk_error: ev.risk_error,
            undefined_states: ev.undefined.name(),
        },
        states_leaving_w,
        states_not_optimal,
        losing: cx.losing(&order),
        witness: cx.witness(),
        states,
    }
}

/// The product states reachable from the initial ones under `pol`, in BFS order (a
/// rejecting state is not expanded).
fn reachable_order(p: &Product, pol: &ProductPolicy) -> Vec<usize> {
    let mut seen = FixedBitSet::with_capacity(p.num_states());
    let mut order = Vec::with_capacity(p.initial_states.len());
    for s in &p.initial_states {
        if !seen.put(s.index()) {
            order.push(s.index());
        }
    }
    let mut head = 0;
    while head < order.len() {
        let s = order[head];
        head += 1;
        if p.is_rejecting(ProdState::new(s)) {
            continue;
        }
        for &(c, _) in pol.entries(s) {
            for t in &p.succ_target[p.succs(ProdChoice(c))] {
                let t = t.index();
                if !seen.put(t) {
                    order.push(t);
                }
            }
        }
    }
    order
}

/// What the parts of an evaluation report are built from.
struct Ctx<'a> {
    inp: &'a ReportInputs<'a>,
    a: &'a Analysis,
    pol: &'a ProductPolicy,
    ev: &'a Evaluation,
}

impl Ctx<'_> {
    /// The (model state, automaton state) names of product state `s`.
    fn name(&self, s: usize) -> (String, String) {
        let (p, s) = (&self.a.product, ProdState::new(s));
        (
            self.inp.smdp.states[p.model_state[s] as usize].clone(),
            self.inp.dkcba.names[p.aut_state[s] as usize].clone(),
        )
    }

    /// Whether the policy leaves W at `s` (a state of W).
    fn leaves(&self, s: usize) -> bool {
        let w = &self.a.winning;
        w.states.contains(s)
            && self
                .pol
                .get(s)
                .is_some_and(|d| d.iter().any(|&(c, _)| !w.allows(ProdChoice(c))))
    }

    /// The `top` losing states of `order` (loss above tolerance, or leaving W), largest
    /// contribution (visits × loss) first, ties by BFS position.
    fn losing(&self, order: &[usize]) -> Vec<LosingState> {
        let ev = self.ev;
        let mut losing: Vec<usize> = order
            .iter()
            .copied()
            .filter(|&s| ev.loss[s] > LOSS_TOLERANCE || self.leaves(s))
            .collect();
        let contribution = |s: usize| ev.visits[s] * ev.loss[s];
        // Largest contribution first; ties by BFS position (stable sort).
        losing.sort_by(|&x, &y| contribution(y).total_cmp(&contribution(x)));
        losing
            .into_iter()
            .take(self.inp.top)
            .map(|s| {
                let (state, memory) = self.name(s);
                LosingState {
                    state,
                    memory,
                    action: action_probs(&self.a.product, self.inp.smdp, self.pol, s),
                    visits: ev.visits[s],
                    loss: ev.loss[s],
                    contribution: contribution(s),
                    leaves_winning: self.leaves(s),
                    sat_prob: ev.sat[s],
                    pr_max: self.a.reach.values[ProdState::new(s)],
                }
            })
            .collect()
    }

    /// The most probable path to a rejecting state under the policy, if any.
    fn witness(&self) -> Option<Witness> {
        let (p, m) = (&self.a.product, self.inp.smdp);
        witness(p, self.pol).map(|(states, choices, probs)| Witness {
            probability: probs.iter().product(),
            steps: states
                .iter()
                .enumerate()
                .map(|(i, &s)| {
                    let (state, memory) = self.name(s.index());
                    WitnessStep {
                        state,
                        memory,
                        labels: m.labels[p.model_state[s] as usize].clone(),
                        action: choices
                            .get(i)
                            .map(|&c| m.actions[p.choice_action[c].0 as usize].clone()),
                        prob: probs.get(i).copied(),
                    }
                })
                .collect(),
        })
    }

    /// The figures of the initial product state `pinit` against the optimum.
    fn initial_figures(&self, pinit: ProdState) -> InitialFigures {
        let (a, ev) = (self.a, self.ev);
        let init = pinit.index();
        let (state, memory) = self.name(init);
        let in_w = a.winning.states.contains(init);
        let stays = ev.stays_in_w.contains(init);
        InitialFigures {
            state,
            memory,
            sat_prob: ev.sat[init],
            pr_max: a.reach.values[pinit],
            gap: a.reach.values[pinit] - ev.sat[init],
            stays_in_winning: stays,
            risk: stays.then(|| ev.risk[init]),
            min_risk: in_w.then(|| a.risk.values[pinit]),
            risk_gap: match (stays, in_w) {
                (true, true) => Some(ev.risk[init] - a.risk.values[pinit]),
                _ => None,
            },
        }
    }

    /// The figures of product state `s` under the policy.
    fn state_figures(&self, s: usize) -> StateFigures {
        let (state, memory) = self.name(s);
        let ev = self.ev;
        StateFigures {
            state,
            memory,
            sat_prob: ev.sat[s],
            pr_max: self.a.reach.values[ProdState::new(s)],
            risk: ev.stays_in_w.contains(s).then(|| ev.risk[s]),
        }
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{}", round_sig(v)))
}

/// With several initial states: the others' figures (the first is on the `initial`
/// line) and the range over all.
fn other_initial_text(s: &mut String, r: &EvaluationReport) {
    if r.initial_states.len() <= 1 {
        return;
    }
    for i in &r.initial_states[1..] {
        let _ = writeln!(
            s,
            "also       {} [{}]: Pr = {} (Pr_max = {}, gap = {}), risk {} (min = {})",
            i.state,
            i.memory,
            prob_text(i.sat_prob),
            prob_text(i.pr_max),
            round_sig(i.gap),
            opt(i.risk),
            opt(i.min_risk)
        );
    }
    let g = &r.initial_range;
    let _ = writeln!(
        s,
        "range      over the {} initial states: Pr in [{}, {}], Pr_max in [{}, {}]",
        r.initial_states.len(),
        prob_text(g.sat_prob.min),
        prob_text(g.sat_prob.max),
        prob_text(g.pr_max.min),
        prob_text(g.pr_max.max)
    );
}

/// The report as text (numbers rounded to [`super::round::DIGITS`]
/// significant digits, error bounds to 2): summary, the top losing states, the witness.
pub fn to_text(r: &EvaluationReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "model      {}", r.model);
    let _ = writeln!(s, "formula    {}   K = {}", r.formula, r.k);
    let _ = writeln!(
        s,
        "policy     {} rules, {} of {} product states defined ({}), {} filled uniformly, {} reachable under the policy",
        r.coverage.rules,
        r.coverage.defined,
        r.product_states,
        r.product,
        r.coverage.filled_uniform,
        r.reachable_under_policy
    );
    let i = &r.initial;
    let _ = writeln!(
        s,
        "initial    {} [{}]: Pr = {} (Pr_max = {}, gap = {})",
        i.state,
        i.memory,
        prob_text(i.sat_prob),
        prob_text(i.pr_max),
        round_sig(i.gap)
    );
    let _ = writeln!(
        s,
        "risk       {} (min = {}, gap = {}){}",
        opt(i.risk),
        opt(i.min_risk),
        opt(i.risk_gap),
        if i.stays_in_winning {
            ""
        } else if i.min_risk.is_none() {
            "; the initial state is not in W: no risk value"
        } else {
            "; the policy can leave W: no risk value"
        }
    );
    other_initial_text(&mut s, r);
    let _ = writeln!(
        s,
        "precision  Pr ± {:e} ({} sweeps), Pr_max ± {:e}, risk ± {:e}; undefined states {}",
        round2(r.precision.sat_prob_error),
        r.precision.sat_prob_iterations,
        round2(r.precision.pr_max_error),
        round2(r.precision.risk_error),
        r.precision.undefined_states
    );
    let _ = writeln!(
        s,
        "losing     {} reachable states not optimal, {} leave W",
        r.states_not_optimal, r.states_leaving_w
    );
    if !r.losing.is_empty() {
        let _ = writeln!(s, "\ntop losing states (expected visits × local loss)");
        let w0 = r
            .losing
            .iter()
            .map(|e| e.state.chars().count())
            .max()
            .unwrap_or(0)
            .max(5);
        let w1 = r
            .losing
            .iter()
            .map(|e| e.memory.chars().count())
            .max()
            .unwrap_or(0)
            .max(6);
        let w2 = r
            .losing
            .iter()
            .map(|e| actions_text(&e.action).chars().count())
            .max()
            .unwrap_or(0)
            .max(6);
        let _ = writeln!(
            s,
            "  {:<w0$}  {:<w1$}  {:<w2$}  {:<12}  {:<12}  {:<12}  {:<12}  leaves W",
            "state", "memory", "action", "visits", "loss", "contribution", "Pr_max"
        );
        for e in &r.losing {
            let _ = writeln!(
                s,
                "  {:<w0$}  {:<w1$}  {:<w2$}  {:<12}  {:<12}  {:<12}  {:<12}  {}",
                e.state,
                e.memory,
                actions_text(&e.action),
                round_sig(e.visits),
                round_sig(e.loss),
                round_sig(e.contribution),
                prob_text(e.pr_max),
                if e.leaves_winning { "yes" } else { "no" }
            );
        }
    }
    match &r.witness {
        None => {
            let _ = writeln!(
                s,
                "\nwitness    none: the policy never reaches the rejecting sink"
            );
        }
        Some(w) => {
            let _ = writeln!(
                s,
                "\nwitness    most probable path into the rejecting sink ({} steps, probability {})",
                w.steps.len() - 1,
                round_sig(w.probability)
            );
            for st in &w.steps {
                let labels = if st.labels.is_empty() {
                    String::new()
                } else {
                    format!(" {{{}}}", st.labels.join(", "))
                };
                match (&st.action, st.prob) {
                    (Some(a), Some(pr)) => {
                        let pr = round_sig(pr);
                        let _ =
                            writeln!(s, "  {} [{}]{labels} --{a} ({pr})-->", st.state, st.memory);
                    }
                    _ => {
                        let _ = writeln!(s, "  {} [{}]{labels}", st.state, st.memory);
                    }
                }
            }
        }
    }
    s
}

/// π* of an analysis as kobuchi policy JSON (what `--save-policy` writes): the
/// reachable product states in BFS order from the initial state, rejecting states left
/// out (they need no action).
pub fn optimal_policy_json(
    a: &Analysis,
    smdp: &Smdp,
    d: &Dkcba,
    header: &crate::policy::write::Header,
) -> String {
    let states: Vec<ProdState> = a
        .bfs_order()
        .into_iter()
        .filter(|&s| !a.product.is_rejecting(s))
        .collect();
    crate::policy::write::kobuchi_json(&a.policy, &a.product, smdp, d, &states, header)
}
