//! `kobuchi check`: the exact analysis of a model — product sizes, W and W_p, the max
//! satisfaction probability and min risk of the initial state, and the optimal policy
//! π* listed on (model state, automaton state) with action names.

use crate::automata::dkcba::Dkcba;
use crate::exact::analysis::{Analysis, Params, ProductKind, analyse};
use crate::smdp::{RiskMeasure, Smdp};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Significant digits of every probability and risk value in the output, so that
/// numeric noise below them does not churn snapshots.
pub const DIGITS: usize = 9;

/// Options of `kobuchi check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model file (TOML, explicit or grid).
    pub model: PathBuf,
    /// The LTL formula φ (overrides the model's [spec]).
    #[arg(long)]
    pub spec: Option<String>,
    /// Counter bound K of det(B,K) (overrides the model's).
    #[arg(short = 'k', long = "k")]
    pub k: Option<u32>,
    /// Initial state, by name (overrides the model's), e.g. `(3,3)`.
    #[arg(long)]
    pub initial: Option<String>,
    /// Analyse the full product S × F or only its reachable part.
    #[arg(long, value_enum, default_value_t = ProductArg::Full)]
    pub product: ProductArg,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Output file (`-` or absent: standard output).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// `--product`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProductArg {
    /// S × F.
    Full,
    /// The part reachable from the initial product state.
    Reachable,
}

/// `--format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A summary, then the policy, for people.
    Text,
    /// Machine-readable; the field names are stable.
    Json,
}

/// Default risk measure when the model has no [spec]: f_λ with λ = 1 (the paper's).
pub const DEFAULT_RISK: RiskMeasure = RiskMeasure::MeanStd { lambda: 1.0 };
/// Default γ_r when the model has no [spec] (the paper's).
pub const DEFAULT_GAMMA_R: f64 = 0.9;
/// Precision of the max probabilities.
pub const EPS_PROB: f64 = 1e-10;
/// Precision of the risk values.
pub const EPS_RISK: f64 = 1e-9;

/// The `check` report; field names and order are the stable JSON interface.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Model name.
    pub model: String,
    /// φ as given.
    pub formula: String,
    /// K.
    pub k: u32,
    /// States of det(B,K), sink included.
    pub automaton_states: usize,
    /// The risk measure, e.g. `mean+std(lambda=1)`.
    pub risk_measure: String,
    /// γ_r.
    pub gamma_r: f64,
    /// Product sizes.
    pub product: ProductCounts,
    /// Winning region sizes.
    pub winning: WinningCounts,
    /// The initial product state.
    pub initial: Initial,
    /// Error bounds of the numbers.
    pub precision: Precision,
    /// Automaton propositions missing from every label (false everywhere), etc.
    pub warnings: Vec<String>,
    /// π* on the reachable product states with positive satisfaction probability,
    /// in BFS order from the initial state.
    pub policy: Vec<PolicyEntry>,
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
pub struct PolicyEntry {
    /// Model state name.
    pub state: String,
    /// Automaton state name (memory).
    pub memory: String,
    /// The action π* takes.
    pub action: String,
    /// Whether the product state is in W.
    pub in_winning: bool,
    /// Pr_max from this state.
    pub sat_prob: f64,
    /// Min risk from this state (in W only).
    pub risk: Option<f64>,
}

/// `x` rounded to [`DIGITS`] significant digits.
pub fn round_sig(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{:.*e}", DIGITS - 1, x).parse().unwrap_or(x)
}

fn round2(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.1e}").parse().unwrap_or(x)
}

/// A readable name of a risk measure.
pub fn risk_name(m: RiskMeasure) -> String {
    match m {
        RiskMeasure::MeanStd { lambda } => format!("mean+std(lambda={lambda})"),
        RiskMeasure::Quantile { alpha } => format!("quantile(alpha={alpha})"),
        RiskMeasure::Cvar { alpha } => format!("cvar(alpha={alpha})"),
    }
}

/// What the report needs besides the analysis.
pub struct Inputs<'a> {
    /// The model (with the initial state already overridden).
    pub smdp: &'a Smdp,
    /// det(B,K).
    pub dkcba: &'a Dkcba,
    /// φ as written.
    pub formula: &'a str,
    /// Analysis parameters.
    pub params: Params,
}

/// Runs the analysis and builds the report.
pub fn report(inp: &Inputs) -> (Report, Analysis) {
    let a = analyse(inp.smdp, inp.dkcba, &inp.params);
    let r = build_report(inp, &a);
    (r, a)
}

fn build_report(inp: &Inputs, a: &Analysis) -> Report {
    let (m, d, p, w) = (inp.smdp, inp.dkcba, &a.product, &a.winning);
    let nf = d.num_states();
    let model_outcomes: usize = m
        .choices
        .iter()
        .flat_map(|cs| cs.iter().map(|c| c.outcomes.len()))
        .sum();
    let owner = p.choice_owner();
    let reach_tr: usize = a
        .reachable
        .ones()
        .flat_map(|s| p.choices(s as u32))
        .map(|c| p.succs(c).len())
        .sum();
    let reach_pairs = w
        .pairs
        .ones()
        .filter(|&c| a.reachable.contains(owner[c] as usize))
        .count();
    let full = a.kind == ProductKind::Full;
    let init = p.initial as usize;
    let name_of = |s: usize| {
        (
            m.states[p.model_state[s] as usize].clone(),
            d.names[p.aut_state[s] as usize].clone(),
        )
    };
    let risk_at = |s: usize| w.states.contains(s).then(|| round_sig(a.risk.values[s]));
    let (state, memory) = name_of(init);
    let mut warnings = Vec::new();
    for ap in crate::product::build::missing_aps(m, d) {
        warnings.push(format!(
            "proposition `{ap}` of the formula is in no label of the model; it is false everywhere"
        ));
    }
    let policy = a
        .bfs_order()
        .into_iter()
        .map(|s| s as usize)
        .filter(|&s| !p.is_rejecting(s as u32) && a.reach.values[s] > 0.0)
        .map(|s| {
            let (state, memory) = name_of(s);
            let action = a.policy[s]
                .map(|c| m.actions[p.choice_action[c as usize].0 as usize].clone())
                .unwrap_or_else(|| "-".into());
            PolicyEntry {
                state,
                memory,
                action,
                in_winning: w.states.contains(s),
                sat_prob: round_sig(a.reach.values[s]),
                risk: risk_at(s),
            }
        })
        .collect();
    Report {
        model: m.name.clone(),
        formula: inp.formula.to_string(),
        k: d.k,
        automaton_states: nf,
        risk_measure: risk_name(inp.params.risk),
        gamma_r: inp.params.gamma_r,
        product: ProductCounts {
            analysed: if full { "full" } else { "reachable" },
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
        initial: Initial {
            state,
            memory,
            in_winning: w.states.contains(init),
            sat_prob: round_sig(a.reach.values[init]),
            risk: risk_at(init),
        },
        precision: Precision {
            sat_prob_error: round2(a.reach.error_bound()),
            sat_prob_iterations: a.reach.iterations,
            risk_error: round2(a.risk.error_bound(inp.params.gamma_r)),
            risk_iterations: a.risk.iterations,
        },
        warnings,
        policy,
    }
}

/// The report as pretty JSON (with a final newline).
pub fn to_json(r: &Report) -> String {
    let mut s = serde_json::to_string_pretty(r).expect("report serialises");
    s.push('\n');
    s
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v}"))
}

/// The report as text: a short summary, then the policy.
pub fn to_text(r: &Report) -> String {
    let mut s = String::new();
    for wmsg in &r.warnings {
        let _ = writeln!(s, "warning: {wmsg}");
    }
    let _ = writeln!(s, "model      {}", r.model);
    let _ = writeln!(s, "formula    {}   K = {}", r.formula, r.k);
    let _ = writeln!(s, "automaton  det(B,K): {} states", r.automaton_states);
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
    let _ = writeln!(
        s,
        "initial    {} [{}]: {} W, Pr_max = {}, risk = {}",
        r.initial.state,
        r.initial.memory,
        if r.initial.in_winning { "in" } else { "not in" },
        r.initial.sat_prob,
        fmt_opt(r.initial.risk)
    );
    let _ = writeln!(
        s,
        "precision  Pr ± {:e} ({} sweeps), risk ± {:e} ({} sweeps; {}, γ_r = {})",
        r.precision.sat_prob_error,
        r.precision.sat_prob_iterations,
        r.precision.risk_error,
        r.precision.risk_iterations,
        r.risk_measure,
        r.gamma_r
    );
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
    for e in &r.policy {
        let _ = writeln!(
            s,
            "  {:<w0$}  {:<w1$}  {:<w2$}  {:<3}  {:<12}  {}",
            e.state,
            e.memory,
            e.action,
            if e.in_winning { "yes" } else { "no" },
            e.sat_prob,
            fmt_opt(e.risk)
        );
    }
    s
}

/// Loads the model, applies `--initial`, parses φ and translates it.
fn load_inputs(args: &Args) -> crate::Result<(Smdp, Dkcba, String, Params)> {
    let path = args.model.display().to_string();
    let mut smdp = crate::smdp::parse::load(&args.model)?;
    let spec = smdp.spec.clone();
    let (formula, phi) = match (&args.spec, &spec) {
        (Some(f), _) => (f.clone(), crate::ltl::parse::parse_named("--spec", f)?),
        (None, Some(s)) => (
            s.formula.clone(),
            crate::ltl::parse::parse_named(&format!("{path} [spec] formula"), &s.formula)?,
        ),
        (None, None) => {
            return Err(crate::Error::Input(format!(
                "{path}: the model has no [spec]; give the formula with --spec"
            )));
        }
    };
    let k = args.k.or(spec.as_ref().map(|s| s.k)).ok_or_else(|| {
        crate::Error::Input(format!(
            "{path}: the model has no [spec] with a K; give the counter bound with -k"
        ))
    })?;
    if let Some(name) = &args.initial {
        smdp.initial = smdp.state_by_name(name).ok_or_else(|| {
            let shown: Vec<&str> = smdp.states.iter().take(6).map(String::as_str).collect();
            crate::Error::Input(format!(
                "unknown state `{name}` given to --initial; {path} has {} states: {}{}",
                smdp.num_states(),
                shown.join(", "),
                if smdp.num_states() > shown.len() {
                    ", …"
                } else {
                    ""
                }
            ))
        })?;
    }
    if k > crate::automata::counting::MAX_K {
        let given = if args.k.is_some() {
            format!("-k {k}")
        } else {
            format!("{path}: [spec] k = {k}")
        };
        return Err(crate::Error::Input(format!(
            "{given} is too large (at most {})",
            crate::automata::counting::MAX_K
        )));
    }
    let dkcba = crate::automata::pipeline::translate(&phi, k)?.dkcba;
    crate::product::build::check_size(&smdp, &dkcba)?;
    let params = Params {
        risk: spec.as_ref().map_or(DEFAULT_RISK, |s| s.risk),
        gamma_r: spec.as_ref().map_or(DEFAULT_GAMMA_R, |s| s.gamma_r),
        eps_prob: EPS_PROB,
        eps_risk: EPS_RISK,
        kind: match args.product {
            ProductArg::Full => ProductKind::Full,
            ProductArg::Reachable => ProductKind::Reachable,
        },
    };
    Ok((smdp, dkcba, formula, params))
}

/// Runs `kobuchi check`.
pub fn run(args: Args) -> crate::Result<()> {
    let (smdp, dkcba, formula, params) = load_inputs(&args)?;
    let inp = Inputs {
        smdp: &smdp,
        dkcba: &dkcba,
        formula: &formula,
        params,
    };
    let (r, _) = report(&inp);
    let out = match args.format {
        Format::Json => to_json(&r),
        Format::Text => to_text(&r),
    };
    let path = args.output.as_deref();
    crate::export::write::write_output(path, &out)
        .map_err(|e| crate::Error::io(path.map_or("-".into(), |p| p.display().to_string()), e))
}
