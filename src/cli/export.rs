//! `kobuchi export`: the time-abstract model, its product with det(B,K), or the Markov
//! chain the optimal policy π* induces, as PRISM language, PRISM explicit files or DOT.

use crate::exact::analysis::{Analysis, Params, ProductKind, analyse};
use crate::export::explicit::to_explicit;
use crate::export::mdp::{
    ChoiceRewards, ExportModel, Reward, Start, expected_choice_rewards, expected_product_rewards,
    lift_rewards, model_rewards, unlift_rewards,
};
use crate::export::model_dot::to_dot;
use crate::export::prism::to_prism;
use crate::export::write::write_output;
use crate::smdp::{RiskMeasure, Smdp};
use std::path::{Path, PathBuf};

/// Output formats of `kobuchi export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum To {
    /// PRISM language (`mdp` / `dtmc`).
    Prism,
    /// PRISM explicit files: FILE.tra, FILE.lab, FILE.sta and reward files.
    Explicit,
    /// Graphviz DOT.
    Dot,
}

/// Options of `kobuchi export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model file (TOML).
    pub model: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "prism")]
    pub to: To,
    /// Export the product with det(B,K) (labels "acc", "win"; reward "risk").
    #[arg(long)]
    pub product: bool,
    /// Export the Markov chain induced by the optimal policy π* on the product.
    #[arg(long)]
    pub policy: bool,
    /// With --product: the full product S × F instead of its reachable part.
    #[arg(long)]
    pub full: bool,
    /// With --product --to prism: one command per model choice, the automaton state
    /// updated by formulas, so that Storm/PRISM build the product themselves (much faster
    /// to build for large products; same states, labels and rewards).
    #[arg(long)]
    pub compact: bool,
    /// Mark every exported state initial (so a model checker reports all of them).
    #[arg(long)]
    pub all_initial: bool,
    /// The LTL formula φ (default: the model's spec).
    #[arg(long)]
    pub spec: Option<String>,
    /// Counter bound K of det(B,K) (default: the model's).
    #[arg(short = 'k')]
    pub k: Option<u32>,
    /// Override the model's initial state (by name, e.g. `(5,5)`).
    #[arg(long)]
    pub initial: Option<String>,
    /// Output file, or `-` for standard output (default). For `explicit`, the stem:
    /// FILE.tra, FILE.lab, FILE.sta, FILE.<reward>.trew|srew.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// The default risk measure and discount when neither the model nor the command
/// line gives one (the paper's: μ + σ, γ_r = 0.9).
const DEFAULT_RISK: RiskMeasure = RiskMeasure::MeanStd { lambda: 1.0 };
const DEFAULT_GAMMA_R: f64 = 0.9;

/// Runs `kobuchi export`.
pub fn run(args: Args) -> crate::Result<()> {
    let mut smdp = crate::smdp::parse::load(&args.model)?;
    if let Some(name) = &args.initial {
        smdp.initial = smdp
            .state_by_name(name)
            .ok_or_else(|| crate::Error::Input(format!("unknown state '{name}' (--initial)")))?;
    }
    if args.compact && (!args.product || args.policy || args.to != To::Prism) {
        return Err(crate::Error::Input(
            "--compact needs --product and --to prism (and no --policy)".into(),
        ));
    }
    if args.compact {
        let (model, smdp_d, rewards) = build_compact(&smdp, &args)?;
        let text = crate::export::prism::product_compact(&smdp, &smdp_d, &model, &rewards);
        return write(args.output.as_deref(), &text);
    }
    let model = build(&smdp, &args)?;
    for r in &model.rewards {
        if let Some(c) = r.per_choice.iter().position(|v| !v.is_finite()) {
            return Err(crate::Error::Failed(format!(
                "reward \"{}\" of choice {c} is {} (the risk measure is undefined for its dwell law)",
                r.name, r.per_choice[c]
            )));
        }
    }
    let title = smdp.name.clone();
    if args.to == To::Prism && (model.num_states() as f64) * (model.num_choices() as f64) > 1e8 {
        eprintln!(
            "note: {} states and {} commands: model checkers build a PRISM-language file in \
             time states × commands; --compact (with --product) or --to explicit is faster",
            model.num_states(),
            model.num_choices()
        );
    }
    match args.to {
        To::Prism => write(args.output.as_deref(), &to_prism(&model)),
        To::Dot => write(args.output.as_deref(), &to_dot(&model, &title)),
        To::Explicit => {
            let files = to_explicit(&model);
            match args.output.as_deref() {
                Some(p) if p.as_os_str() != "-" => {
                    let stem = explicit_stem(p);
                    for (ext, text) in files.files() {
                        let path = PathBuf::from(format!("{stem}.{ext}"));
                        write(Some(&path), text)?;
                    }
                    Ok(())
                }
                _ => {
                    let mut all = String::new();
                    for (ext, text) in files.files() {
                        all.push_str(&format!("==> {}.{ext} <==\n{text}", smdp.name));
                    }
                    write(None, &all)
                }
            }
        }
    }
}

/// FILE without a `.tra`/`.lab`/`.sta` extension, so `-o m.tra` and `-o m` agree.
fn explicit_stem(p: &Path) -> String {
    let s = p.display().to_string();
    for ext in [".tra", ".lab", ".sta"] {
        if let Some(stem) = s.strip_suffix(ext) {
            return stem.to_string();
        }
    }
    s
}

fn write(path: Option<&Path>, text: &str) -> crate::Result<()> {
    write_output(path, text).map_err(|e| crate::Error::io(path.unwrap_or(Path::new("-")), e))
}

/// The listed product, its automaton and its rewards per model choice, for `--compact`.
fn build_compact(
    smdp: &Smdp,
    args: &Args,
) -> crate::Result<(
    ExportModel,
    crate::automata::dkcba::Dkcba,
    Vec<ChoiceRewards>,
)> {
    let (m, d, a) = build_product(smdp, args)?;
    let rewards = m
        .rewards
        .iter()
        .map(|r| unlift_rewards(smdp, &a.product, r))
        .collect();
    Ok((m, d, rewards))
}

/// The export for the options: base model, product, or induced chain.
fn build(smdp: &Smdp, args: &Args) -> crate::Result<ExportModel> {
    if !args.product && !args.policy {
        // A formula given but not needed for the base model is still checked: a typo
        // must not pass silently.
        if let Some(f) = &args.spec {
            crate::ltl::parse::parse_named("--spec", f)?;
        }
        let rewards = model_rewards(smdp, smdp.spec.as_ref().map(|s| s.risk));
        let mut m = ExportModel::from_smdp(smdp, &rewards);
        if args.all_initial {
            m.initial = (0..smdp.num_states() as u32).collect();
        }
        return Ok(m);
    }
    Ok(build_product(smdp, args)?.0)
}

/// The product or induced-chain export, with the automaton and the analysis behind it.
fn build_product(
    smdp: &Smdp,
    args: &Args,
) -> crate::Result<(ExportModel, crate::automata::dkcba::Dkcba, Analysis)> {
    let (risk_measure, gamma_r) = smdp
        .spec
        .as_ref()
        .map(|s| (s.risk, s.gamma_r))
        .unwrap_or((DEFAULT_RISK, DEFAULT_GAMMA_R));
    let start = if args.all_initial {
        Start::All
    } else {
        Start::Initial
    };
    let formula_text = match (&args.spec, &smdp.spec) {
        (Some(f), _) => f.clone(),
        (None, Some(s)) => s.formula.clone(),
        (None, None) => {
            return Err(crate::Error::Input(format!(
                "{}: the model has no [spec]; give the formula with --spec",
                args.model.display()
            )));
        }
    };
    let k = match (args.k, &smdp.spec) {
        (Some(k), _) => k,
        (None, Some(s)) => s.k,
        (None, None) => {
            return Err(crate::Error::Input(format!(
                "{}: the model has no [spec] with a K; give the counter bound with -k",
                args.model.display()
            )));
        }
    };
    let phi = crate::ltl::parse::parse_named("--spec", &formula_text)?;
    let dkcba = crate::automata::pipeline::translate(&phi, k)?.dkcba;
    crate::product::build::check_size(smdp, &dkcba)?;
    let params = Params {
        risk: risk_measure,
        gamma_r,
        eps_prob: 1e-10,
        eps_risk: 1e-10,
        kind: if args.full && !args.policy {
            ProductKind::Full
        } else {
            ProductKind::Reachable
        },
    };
    let a = analyse(smdp, &dkcba, &params);
    let rewards = product_rewards(smdp, &a);
    let p = &a.product;
    let mut m = if args.policy {
        ExportModel::induced(
            smdp,
            p,
            &dkcba.names,
            Some(&a.winning.states),
            &a.policy,
            &rewards,
            start,
        )
    } else {
        ExportModel::from_product(
            smdp,
            p,
            &dkcba.names,
            Some(&a.winning.states),
            &rewards,
            start,
        )
    };
    m.ensure_props(&phi.aps);
    m.header.push(format!(
        "phi = {formula_text}, K = {k}, risk = {}, gamma_r = {gamma_r}",
        risk_measure.name()
    ));
    Ok((m, dkcba, a))
}

/// The product's reward structures: `risk` (Σ T·Risk per choice, from the exact
/// analysis' per-successor risk, so the export and `check` use the same numbers) and
/// `dwell` (the model choice's expected mean dwell time).
pub fn product_rewards(smdp: &Smdp, a: &Analysis) -> Vec<Reward> {
    let dwell = expected_choice_rewards(smdp, "dwell", |o| o.dwell.mean());
    vec![
        expected_product_rewards(&a.product, "risk", &a.succ_risk),
        lift_rewards(smdp, &a.product, &dwell),
    ]
}
