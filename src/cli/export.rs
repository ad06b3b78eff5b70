//! `kobuchi export`: the time-abstract model, its product with det(B,K), or the Markov
//! chain the optimal policy π* induces, as PRISM language, PRISM explicit files, DOT,
//! Storm's DRN or UMB (`--what model|product|chain`).

use super::{ModelArgs, OutputArgs, ProductArg, write_out};
use crate::export::build::{compact_rewards, model, non_finite_reward, policy_chain, product};
use crate::export::exchange;
use crate::export::model_dot::to_dot;
use crate::export::prism::{product_compact, to_prism};
use crate::problem::load_model;
use std::path::{Path, PathBuf};

/// Output formats of `kobuchi export`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ExportFormat {
    /// PRISM language (`mdp` / `dtmc`).
    #[default]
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

/// `--what`: what `export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum What {
    /// The time-abstract model.
    Model,
    /// The product with det(B,K) (labels "acc", "win"; rewards "risk", "dwell").
    Product,
    /// The Markov chain a policy induces on the product: π*, or the one of --policy.
    Chain,
}

/// Options of `kobuchi export`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The model, φ, K and the initial state.
    #[command(flatten)]
    pub model: ModelArgs,
    /// What to write (default: `chain` with --policy, `product` with --product, else
    /// `model`).
    #[arg(long, value_enum)]
    pub what: Option<What>,
    /// The product of `--what product|chain`: S × F (`full`, the default, as in every
    /// subcommand) or its part reachable from the initial state. A chain is induced
    /// from the initial state, so `--what chain` builds it on the reachable product
    /// unless `--product full` is given.
    #[arg(long, value_enum)]
    pub product: Option<ProductArg>,
    /// Write the chain induced by the policy in FILE (any format `evaluate` reads,
    /// detected by extension: `.csv`, else kobuchi JSON); implies `--what chain`.
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// Same as `--product full` (old spelling).
    #[arg(long, hide = true)]
    pub full: bool,
    /// With --what product --format prism: one command per model choice, the automaton
    /// state updated by formulas, so that Storm/PRISM build the product themselves
    /// (much faster to build for large products; same states, labels and rewards).
    #[arg(long)]
    pub compact: bool,
    /// Mark every exported state initial (so a model checker reports all of them).
    #[arg(long)]
    pub all_initial: bool,
    /// Output format and file; for `explicit`, FILE is the stem: FILE.tra, FILE.lab,
    /// FILE.sta, FILE.<reward>.trew|srew.
    #[command(flatten)]
    pub out: OutputArgs<ExportFormat>,
    /// Same as `--format` (old spelling).
    #[arg(long = "to", value_enum, hide = true)]
    pub to: Option<ExportFormat>,
}

/// Runs `kobuchi export`.
pub fn run(args: Args) -> crate::Result<()> {
    let format = args.to.unwrap_or(args.out.format());
    let kind = if args.full {
        Some(ProductArg::Full)
    } else {
        args.product
    };
    let what = args.what.unwrap_or(match (&args.policy, kind) {
        (Some(_), _) => What::Chain,
        (None, Some(_)) => What::Product,
        (None, None) => What::Model,
    });
    if args.policy.is_some() && what != What::Chain {
        return Err(crate::Error::Input(
            "--policy FILE exports the chain it induces: it needs --what chain".into(),
        ));
    }
    if args.compact && (what != What::Product || format != ExportFormat::Prism) {
        return Err(crate::Error::Input(
            "--compact needs --what product and --format prism".into(),
        ));
    }
    let output = args.out.output.as_deref();
    let (m, title) = if what != What::Model {
        let chain = what == What::Chain;
        let default = if chain {
            ProductArg::Reachable
        } else {
            ProductArg::Full
        };
        let problem = args.model.problem(kind.unwrap_or(default).into())?;
        let (m, a) = match &args.policy {
            Some(file) => {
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
            None => product(&problem, chain, args.all_initial),
        };
        if args.compact {
            let rewards = compact_rewards(&problem.smdp, &m, &a);
            let text = product_compact(&problem.smdp, problem.dkcba(), &m, &rewards);
            return write_out(output, &text);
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
    if format == ExportFormat::Prism && f64::from(m.num_states) * (m.num_choices() as f64) > 1e8 {
        eprintln!(
            "note: {} states and {} commands: model checkers build a PRISM-language file in \
             time states × commands; --compact (with --what product) or --format explicit is faster",
            m.num_states,
            m.num_choices()
        );
    }
    match format {
        ExportFormat::Prism => write_out(output, &to_prism(&m)),
        ExportFormat::Dot => write_out(output, &to_dot(&m, &title)),
        ExportFormat::Drn => write_out(output, &exchange::to_drn(&m)?),
        ExportFormat::Umb => {
            crate::export::write::write_output_bytes(output, &exchange::to_umb(&m)?)
                .map_err(|e| crate::Error::write(output.unwrap_or(Path::new("-")), e))
        }
        ExportFormat::Explicit => {
            let files = exchange::to_explicit(&m)?;
            match output {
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
