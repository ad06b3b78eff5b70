//! The `check` report: product sizes, W and W_p, the max satisfaction probability and
//! min risk of the initial state, and the optimal policy π* listed on (model state,
//! automaton state) with action names; as serde data with a text rendering.

use crate::exact::analysis::{Analysis, ProductKind};
use crate::problem::Problem;
use crate::product::values::Interned;
use crate::product::{ProdChoice, ProdState};
use crate::smdp::RiskMeasure;
use serde::Serialize;
use std::fmt::Write as _;

pub use super::round::{DIGITS, prob_text, round_sig, round2};

/// The `check` report; field names and order are the stable JSON interface.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Model name.
    pub model: String,
    /// φ as given; `null` when an automaton file alone is the specification.
    pub formula: Option<String>,
    /// K.
    pub k: u32,
    /// States of det(B,K), sink included.
    pub automaton_states: usize,
    /// The HOA file B was read from, with its hash (absent: kobuchi's translation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub automaton_source: Option<String>,
    /// The automaton file's HOA `name:`, else its path (absent: kobuchi's
    /// translation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub automaton_name: Option<String>,
    /// The risk measure, e.g. `{"kind": "mean+std", "lambda": 1.0}`.
    pub risk_measure: RiskMeasureView,
    /// γ_r.
    pub gamma_r: f64,
    /// Product sizes.
    pub product: ProductCounts,
    /// Winning region sizes.
    pub winning: WinningCounts,
    /// The first initial product state (that of the model's first initial state; kept
    /// for compatibility: `initial_states` lists every one).
    pub initial: Initial,
    /// Every initial product state, one per model initial state, in the model's order.
    pub initial_states: Vec<Initial>,
    /// The least and largest figures over `initial_states` (as Storm prints for a
    /// model with several initial states).
    pub initial_range: InitialRange,
    /// Error bounds of the numbers.
    pub precision: Precision,
    /// Automaton propositions missing from every label (false everywhere), etc.
    pub warnings: Vec<String>,
    /// Why W is empty or the initial state is outside W (null when neither holds;
    /// docs/exact.md, "Explanations").
    pub explanation: Option<super::explain::ExplanationView>,
    /// π* on the reachable product states with positive satisfaction probability,
    /// in BFS order from the initial state.
    pub policy: PolicyTable,
    /// Rows of `policy` the text lists (`None`: all); JSON always has every row.
    #[serde(skip)]
    pub top: Option<usize>,
}

/// Sizes of the product.
#[derive(Clone, Debug, Serialize)]
pub struct ProductCounts {
    /// `full` or `reachable`: which product was analysed.
    pub analysed: &'static str,
    /// |S × F|.
    pub states: usize,
    /// States reachable from the initial product state.
    pub reachable_states: usize,
    /// Transitions (successor entries) of S × F.
    pub transitions: usize,
    /// Transitions of the reachable part.
    pub reachable_transitions: usize,
}

/// Sizes of W and W_p.
#[derive(Clone, Debug, Serialize)]
pub struct WinningCounts {
    /// |W| on S × F (null when only the reachable part was analysed).
    pub states: Option<usize>,
    /// |W_p| on S × F (null when only the reachable part was analysed).
    pub pairs: Option<usize>,
    /// |W| restricted to reachable states.
    pub reachable_states: usize,
    /// |W_p| restricted to reachable states.
    pub reachable_pairs: usize,
}

/// The initial product state's figures.
#[derive(Clone, Debug, Serialize)]
pub struct Initial {
    /// Model state name.
    pub state: String,
    /// Automaton state (the policy's memory).
    pub memory: String,
    /// Whether it is in W.
    pub in_winning: bool,
    /// Pr_max(G ¬Acc⊗).
    pub sat_prob: f64,
    /// Min discounted risk when in W.
    pub risk: Option<f64>,
}

/// The range of the initial states' figures.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct InitialRange {
    /// Pr_max over every initial state.
    pub sat_prob: super::MinMax,
    /// The min risk over the initial states in W (null when none is).
    pub risk: Option<super::MinMax>,
}

impl InitialRange {
    /// The range over `states` (not empty).
    pub fn of(states: &[Initial]) -> InitialRange {
        InitialRange {
            sat_prob: super::MinMax::of(states.iter().map(|i| i.sat_prob))
                .expect("a model has an initial state"),
            risk: super::MinMax::of(states.iter().filter_map(|i| i.risk)),
        }
    }
}

/// Error bounds and iteration counts.
#[derive(Clone, Debug, Serialize)]
pub struct Precision {
    /// Bound on |sat_prob − exact| over all states.
    pub sat_prob_error: f64,
    /// Interval-iteration sweeps.
    pub sat_prob_iterations: usize,
    /// Bound on |risk − exact| over W.
    pub risk_error: f64,
    /// Value-iteration sweeps.
    pub risk_iterations: usize,
}

/// One line of the policy.
#[derive(Clone, Debug, Serialize)]
pub struct PolicyEntry<'a> {
    /// Model state name.
    pub state: &'a str,
    /// Automaton state name (memory).
    pub memory: &'a str,
    /// The action π* takes.
    pub action: &'a str,
    /// Whether the product state is in W.
    pub in_winning: bool,
    /// Pr_max from this state.
    pub sat_prob: f64,
    /// Min risk from this state (in W only).
    pub risk: Option<f64>,
}

/// The rows of π*, compact, by columns: names by number into the name tables, the
/// risk only for the rows in W (a row is 13 bytes and a bit on robot40, plus 8 in W,
/// where three owned names took about 150; robot40 K = 120 has 2 M rows). Serialised as the list
/// of [`PolicyEntry`] objects.
#[derive(Clone, Debug, Default)]
pub struct PolicyTable {
    states: Vec<String>,
    memories: Vec<String>,
    actions: Vec<String>,
    /// Per row: the model state, automaton state and action (`u32::MAX`: "-") numbers,
    /// interned (one or two bytes each).
    row_state: Interned<u32>,
    row_memory: Interned<u32>,
    row_action: Interned<u32>,
    /// Per row: Pr_max.
    sat_prob: Vec<f64>,
    /// Which rows are in W.
    in_winning: fixedbitset::FixedBitSet,
    /// The risk of each row in W, in row order.
    risks: Vec<f64>,
}

impl PolicyTable {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.sat_prob.len()
    }
    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.sat_prob.is_empty()
    }
    /// The rows in order.
    pub fn iter(&self) -> impl Iterator<Item = PolicyEntry<'_>> + '_ {
        let mut risks = self.risks.iter().copied();
        (0..self.len()).map(move |i| {
            let in_winning = self.in_winning.contains(i);
            PolicyEntry {
                state: &self.states[self.row_state.get(i) as usize],
                memory: &self.memories[self.row_memory.get(i) as usize],
                action: self
                    .actions
                    .get(self.row_action.get(i) as usize)
                    .map_or("-", |a| a.as_str()),
                in_winning,
                sat_prob: self.sat_prob[i],
                risk: if in_winning { risks.next() } else { None },
            }
        })
    }
}

impl Serialize for PolicyTable {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

/// A risk measure as a JSON object: its kind and its parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind")]
pub enum RiskMeasureView {
    /// μ + λσ.
    #[serde(rename = "mean+std")]
    MeanStd {
        /// λ.
        lambda: f64,
    },
    /// The α-quantile.
    #[serde(rename = "quantile")]
    Quantile {
        /// α.
        alpha: f64,
    },
    /// CVaR at α.
    #[serde(rename = "cvar")]
    Cvar {
        /// α.
        alpha: f64,
    },
}

impl From<RiskMeasure> for RiskMeasureView {
    fn from(m: RiskMeasure) -> Self {
        match m {
            RiskMeasure::MeanStd { lambda } => RiskMeasureView::MeanStd { lambda },
            RiskMeasure::Quantile { alpha } => RiskMeasureView::Quantile { alpha },
            RiskMeasure::Cvar { alpha } => RiskMeasureView::Cvar { alpha },
        }
    }
}

impl std::fmt::Display for RiskMeasureView {
    /// `mean+std(lambda=1)`, `quantile(alpha=0.1)`, `cvar(alpha=0.1)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            RiskMeasureView::MeanStd { lambda } => write!(f, "mean+std(lambda={lambda})"),
            RiskMeasureView::Quantile { alpha } => write!(f, "quantile(alpha={alpha})"),
            RiskMeasureView::Cvar { alpha } => write!(f, "cvar(alpha={alpha})"),
        }
    }
}

/// Runs the exact analysis of `problem` and builds its report; an empty W is explained
/// with a search for a larger K up to `explain_bound` (default
/// [`crate::exact::explain::default_bound`]).
pub fn check(problem: &Problem, explain_bound: Option<u32>) -> (Report, Analysis) {
    let a = Analysis::of(problem);
    let r = report_with(problem, &a, explain_bound);
    (r, a)
}

/// The report of an analysis of `problem` (explained with the default bound).
pub fn report(problem: &Problem, a: &Analysis) -> Report {
    report_with(problem, a, None)
}

/// The report of an analysis of `problem`, an empty W explained with a search up to
/// `explain_bound`.
pub fn report_with(problem: &Problem, a: &Analysis, explain_bound: Option<u32>) -> Report {
    let bound = explain_bound.unwrap_or_else(|| crate::exact::explain::default_bound(problem.k));
    let explanation = crate::exact::explain::explain(
        &problem.smdp,
        &problem.translation.nba,
        problem.k,
        a,
        bound,
    )
    .map(|e| super::explain::view(problem, &a.product, &e));
    let (m, d, p, w) = (&problem.smdp, problem.dkcba(), &a.product, &a.winning);
    let nf = d.num_states();
    let model_outcomes: usize = m
        .choices
        .iter()
        .flat_map(|cs| cs.iter().map(|c| c.outcomes.len()))
        .sum();
    let reach_choices = || {
        a.reachable
            .ones()
            .flat_map(|s| p.choices(ProdState::new(s)))
    };
    let reach_tr: usize = reach_choices().map(|c| p.succs(c).len()).sum();
    let reach_pairs = reach_choices().filter(|&c| w.allows(c)).count();
    let full = a.kind == ProductKind::Full;
    let name_of = |s: ProdState| {
        (
            m.states[p.model_state[s] as usize].clone(),
            d.names[p.aut_state[s] as usize].clone(),
        )
    };
    let risk_at = |s: ProdState| w.states.contains(s.index()).then(|| a.risk.values[s]);

    let initial_of = |init: ProdState| {
        let (state, memory) = name_of(init);
        Initial {
            state,
            memory,
            in_winning: w.states.contains(init.index()),
            sat_prob: a.reach.values[init],
            risk: risk_at(init),
        }
    };
    let initial_states: Vec<Initial> = p.initial_states.iter().map(|&s| initial_of(s)).collect();
    let mut warnings = Vec::new();
    for ap in crate::product::build::missing_aps(m, d) {
        warnings.push(format!(
            "proposition `{ap}` is a label of the model that holds in no state; it is false everywhere"
        ));
    }
    let mut policy = PolicyTable {
        states: m.states.clone(),
        memories: d.names.clone(),
        actions: m.actions.clone(),
        ..Default::default()
    };
    let listed = a
        .bfs_order()
        .into_iter()
        .filter(|&s| !p.is_rejecting(s) && a.reach.values[s] > 0.0);
    for s in listed {
        let row = policy.len();
        if w.states.contains(s.index()) {
            policy.in_winning.grow(row + 1);
            policy.in_winning.insert(row);
            policy.risks.push(a.risk.values[s]);
        }
        policy.row_state.push(p.model_state[s]);
        policy.row_memory.push(p.aut_state[s]);
        policy.row_action.push(
            a.policy
                .choice(s.index())
                .map_or(u32::MAX, |c| p.choice_action[ProdChoice(c)].0),
        );
        policy.sat_prob.push(a.reach.values[s]);
    }
    policy.in_winning.grow(policy.len());
    Report {
        model: m.name.clone(),
        formula: problem.formula_text.clone(),
        k: d.k,
        automaton_states: nf,
        automaton_source: match &problem.automaton {
            crate::automata::source::AutomatonSource::Translated => None,
            src => Some(src.display_name()),
        },
        automaton_name: problem.automaton_name.clone(),
        risk_measure: a.params.risk.into(),
        gamma_r: a.params.gamma_r,
        product: ProductCounts {
            analysed: a.kind.name(),
            states: m.num_states() * nf,
            reachable_states: a.reachable.count_ones(..),
            transitions: model_outcomes * nf,
            reachable_transitions: reach_tr,
        },
        winning: WinningCounts {
            states: full.then(|| w.states.count_ones(..)),
            pairs: full.then(|| w.pairs.count_ones(..)),
            reachable_states: w.states.intersection(&a.reachable).count(),
            reachable_pairs: reach_pairs,
        },
        initial: initial_states[0].clone(),
        initial_range: InitialRange::of(&initial_states),
        initial_states,
        precision: Precision {
            sat_prob_error: a.reach.error_bound(),
            sat_prob_iterations: a.reach.iterations,
            risk_error: a.risk.error_bound(a.params.gamma_r),
            risk_iterations: a.risk.iterations,
        },
        warnings,
        explanation,
        policy,
        top: None,
    }
}

/// The initial state's line; for several initial states one line each and the range.
fn initial_text(s: &mut String, r: &Report) {
    let line = |s: &mut String, head: &str, i: &Initial| {
        let _ = writeln!(
            s,
            "{head} {} [{}]: {} W, Pr_max = {}, risk = {}",
            i.state,
            i.memory,
            if i.in_winning { "in" } else { "not in" },
            prob_text(i.sat_prob),
            fmt_opt(i.risk)
        );
    };
    if r.initial_states.len() <= 1 {
        line(s, "initial   ", &r.initial);
        return;
    }
    let _ = writeln!(s, "initial    {} initial states:", r.initial_states.len());
    for i in &r.initial_states {
        line(s, "          ", i);
    }
    let range = &r.initial_range;
    let _ = writeln!(
        s,
        "           over the initial states: Pr_max in [{}, {}], risk {}",
        prob_text(range.sat_prob.min),
        prob_text(range.sat_prob.max),
        range.risk.map_or_else(
            || "- (none is in W)".to_string(),
            |m| format!("in [{}, {}]", round_sig(m.min), round_sig(m.max))
        )
    );
}

/// A figure as text: rounded to [`DIGITS`] significant digits, `-` when absent.
fn fmt_opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{}", round_sig(v)))
}

impl super::Render for Report {
    /// Pretty JSON, numbers at full precision.
    fn json(&self) -> String {
        super::json(self)
    }
    fn write_json(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        super::write_json(self, w)
    }
    /// A short summary, then the policy; figures rounded to [`DIGITS`] significant
    /// digits, error bounds to 2.
    fn text(&self) -> String {
        text(self)
    }
}

fn text(r: &Report) -> String {
    let mut s = String::new();
    for wmsg in &r.warnings {
        let _ = writeln!(s, "warning: {wmsg}");
    }
    let _ = writeln!(s, "model      {}", r.model);
    match (&r.formula, &r.automaton_name) {
        (Some(f), _) => {
            let _ = writeln!(s, "formula    {f}   K = {}", r.k);
        }
        (None, name) => {
            let name = name.as_deref().unwrap_or("-");
            let _ = writeln!(
                s,
                "spec       the automaton {name} (no formula)   K = {}",
                r.k
            );
        }
    }
    let _ = writeln!(s, "automaton  det(B,K): {} states", r.automaton_states);
    if let Some(src) = &r.automaton_source {
        let _ = writeln!(s, "           B from {src}");
    }
    let _ = writeln!(
        s,
        "product    {} states, {} transitions (S × F); reachable {} states, {} transitions; analysed: {}",
        r.product.states,
        r.product.transitions,
        r.product.reachable_states,
        r.product.reachable_transitions,
        r.product.analysed
    );
    let opt = |x: Option<usize>| x.map_or_else(|| "-".into(), |v| v.to_string());
    let _ = writeln!(
        s,
        "winning    |W| = {}, |W_p| = {}; reachable |W| = {}, |W_p| = {}",
        opt(r.winning.states),
        opt(r.winning.pairs),
        r.winning.reachable_states,
        r.winning.reachable_pairs
    );
    initial_text(&mut s, r);
    let _ = writeln!(
        s,
        "precision  Pr ± {:e} ({} sweeps), risk ± {:e} ({} sweeps; {}, γ_r = {})",
        round2(r.precision.sat_prob_error),
        r.precision.sat_prob_iterations,
        round2(r.precision.risk_error),
        r.precision.risk_iterations,
        r.risk_measure,
        r.gamma_r
    );
    if let Some(e) = &r.explanation {
        s.push_str(&super::explain::text(e, r.k));
    }
    if r.policy.is_empty() {
        let _ = writeln!(
            s,
            "\npolicy π*: none (no reachable product state has Pr_max > 0: every policy fails almost surely)"
        );
        return s;
    }
    let _ = writeln!(
        s,
        "\npolicy π* ({} reachable product states with Pr_max > 0; memory = automaton state)",
        r.policy.len()
    );
    let w0 = r
        .policy
        .iter()
        .map(|e| e.state.len())
        .max()
        .unwrap_or(0)
        .max(5);
    let w1 = r
        .policy
        .iter()
        .map(|e| e.memory.len())
        .max()
        .unwrap_or(0)
        .max(6);
    let w2 = r
        .policy
        .iter()
        .map(|e| e.action.len())
        .max()
        .unwrap_or(0)
        .max(6);
    let _ = writeln!(
        s,
        "  {:<w0$}  {:<w1$}  {:<w2$}  {:<3}  {:<12}  risk",
        "state", "memory", "action", "W", "Pr_max"
    );
    let shown = r.top.map_or(r.policy.len(), |n| n.min(r.policy.len()));
    for e in r.policy.iter().take(shown) {
        let _ = writeln!(
            s,
            "  {:<w0$}  {:<w1$}  {:<w2$}  {:<3}  {:<12}  {}",
            e.state,
            e.memory,
            e.action,
            if e.in_winning { "yes" } else { "no" },
            prob_text(e.sat_prob),
            fmt_opt(e.risk)
        );
    }
    if shown < r.policy.len() {
        let rest = r.policy.len() - shown;
        let _ = writeln!(
            s,
            "  … {rest} more row{} (--top 0 lists all; --format json and --save-policy have every row)",
            if rest == 1 { "" } else { "s" }
        );
    }
    s
}
