//! `kobuchi export`: the time-abstract model, its product with det(B,K), or the Markov
//! chain the optimal policy π* induces, as PRISM language, PRISM explicit files, DOT,
//! Storm's DRN or UMB.

use super::{ModelArgs, ProductArg, write_out};
use crate::export::build::{compact_rewards, model, non_finite_reward, policy_chain, product};
use crate::export::exchange;
use crate::export::model_dot::to_dot;
use crate::export::prism::{product_compact, to_prism};
use crate::problem::load_model;
use std::path::{Path, PathBuf};

/// Output formats of `kobuchi export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    /// PRISM language (`mdp` / `dtmc`).
    Prism,
    /// PRISM explicit files: FILE.tra, FILE.lab, FILE.sta and reward files.
    Explicit,
    /// Graphviz DOT.
    Dot,
    /// Storm's explicit DRN.
    Drn,
    /// The unified Markov binary UMB (a tar archive).
    Umb,
}

/// Options of `kobuchi export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model, φ, K and the initial state.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output format (`--to` is an old spelling).
    #[arg(long, alias = "to", value_enum, default_value = "prism")]
    pub format: ExportFormat,
    /// Export the product with det(B,K) (labels "acc", "win"; rewards "risk", "dwell"):
    /// its reachable part, or with `--product=full` all of S × F.
    #[arg(
        long,
        value_enum,
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = "reachable"
    )]
    pub product: Option<ProductArg>,
    /// Export the Markov chain induced by the optimal policy π* on the reachable product,
    /// or with `--policy=FILE` by the policy in FILE (any format `evaluate` reads,
    /// detected by extension: `.csv`, else kobuchi JSON).
    #[arg(long, num_args = 0..=1, require_equals = true)]
    pub policy: Option<Option<PathBuf>>,
    /// Same as `--product full` (old spelling).
    #[arg(long, hide = true)]
    pub full: bool,
    /// With --product --format prism: one command per model choice, the automaton
    /// state updated by formulas, so that Storm/PRISM build the product themselves
    /// (much faster to build for large products; same states, labels and rewards).
    #[arg(long)]
    pub compact: bool,
    /// Mark every exported state initial (so a model checker reports all of them).
    #[arg(long)]
    pub all_initial: bool,
    /// Output file, or `-` for standard output (default). For `explicit`, the stem:
    /// FILE.tra, FILE.lab, FILE.sta, FILE.<reward>.trew|srew.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// Runs `kobuchi export`.
pub fn run(args: Args) -> crate::Result<()> {
    let kind = match (args.product, args.full) {
        (Some(ProductArg::Full), _) | (_, true) => Some(ProductArg::Full),
        (p, false) => p,
    };
    let chain = args.policy.is_some();
    let wants_product = kind.is_some() || chain;
    if args.compact && (kind.is_none() || chain || args.format != ExportFormat::Prism) {
        return Err(crate::Error::Input(
            "--compact needs --product and --format prism (and no --policy)".into(),
        ));
    }
    let (m, title) = if wants_product {
        let kind = kind.unwrap_or(ProductArg::Reachable).into();
        let problem = args.model.problem(kind)?;
        let (m, a) = match &args.policy {
            Some(Some(file)) => {
                let a = crate::exact::analysis::Analysis::of(&problem);
                let (pol, _) = crate::policy::load(
                    file,
                    None,
                    &problem,
                    &a.product,
                    crate::report::policy::UndefinedPolicy::Error,
                )?;
                (policy_chain(&problem, &a, &pol, args.all_initial), a)
            }
            _ => product(&problem, chain, args.all_initial),
        };
        if args.compact {
            let rewards = compact_rewards(&problem.smdp, &m, &a);
            let text = product_compact(&problem.smdp, problem.dkcba(), &m, &rewards);
            return write_out(args.output.as_deref(), &text);
        }
        (m, problem.smdp.name.clone())
    } else {
        let req = args.model.request(crate::product::ProductKind::Reachable)?;
        let smdp = load_model(&args.model.model, &req)?;
        // A formula given but not needed for the base model is still checked: a typo
        // must not pass silently.
        if let Some(f) = &args.model.spec {
            crate::ltl::parse::parse_named("--spec", f)?;
        }
        (model(&smdp, args.all_initial), smdp.name.clone())
    };
    if let Some((name, c, v)) = non_finite_reward(&m) {
        return Err(crate::Error::Failed(format!(
            "reward \"{name}\" of choice {c} is {v} (the risk measure is undefined for its dwell law)"
        )));
    }
    if args.format == ExportFormat::Prism
        && (m.num_states() as f64) * (m.num_choices() as f64) > 1e8
    {
        eprintln!(
            "note: {} states and {} commands: model checkers build a PRISM-language file in \
             time states × commands; --compact (with --product) or --format explicit is faster",
            m.num_states(),
            m.num_choices()
        );
    }
    match args.format {
        ExportFormat::Prism => write_out(args.output.as_deref(), &to_prism(&m)),
        ExportFormat::Dot => write_out(args.output.as_deref(), &to_dot(&m, &title)),
        ExportFormat::Drn => write_out(args.output.as_deref(), &exchange::to_drn(&m)?),
        ExportFormat::Umb => {
            let out = args.output.as_deref();
            crate::export::write::write_output_bytes(out, &exchange::to_umb(&m)?)
                .map_err(|e| crate::Error::io(out.unwrap_or(Path::new("-")), e))
        }
        ExportFormat::Explicit => {
            let files = exchange::to_explicit(&m)?;
            match args.output.as_deref() {
                Some(p) if p.as_os_str() != "-" => {
                    let stem = explicit_stem(p);
                    for (ext, text) in &files {
                        write_out(Some(&PathBuf::from(format!("{stem}.{ext}"))), text)?;
                    }
                    Ok(())
                }
                _ => {
                    let mut all = String::new();
                    for (ext, text) in &files {
                        all.push_str(&format!("==> {title}.{ext} <==\n{text}"));
                    }
                    write_out(None, &all)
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
