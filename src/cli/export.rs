//! `kobuchi export`: the time-abstract model, its product with det(B,K), or the Markov
//! chain the optimal policy π* induces, as PRISM language, PRISM explicit files, DOT,
//! Storm's DRN or UMB (`--what model|product|chain`).

use super::{ModelArgs, OutputArgs, ProductArg, value_enum};
use crate::export::file::{self, Format, Options, Source, What};
use crate::problem::load_model_warned;
use std::path::PathBuf;

value_enum! {
    /// Output formats of `kobuchi export`.
    #[derive(Default)]
    ExportFormat => Format {
        /// PRISM language (`mdp` / `dtmc`).
        #[default]
        Prism => Prism,
        /// PRISM explicit files: FILE.tra, FILE.lab, FILE.sta and reward files.
        Explicit => Explicit,
        /// Graphviz DOT.
        Dot => Dot,
        /// Storm's explicit DRN.
        Drn => Drn,
        /// The unified Markov binary UMB (a tar archive).
        Umb => Umb,
    }
}

value_enum! {
    /// `--what`: what `export` writes.
    WhatArg => What {
        /// The time-abstract model.
        Model => Model,
        /// The product with det(B,K) (labels "acc", "win"; rewards "risk", "dwell").
        Product => Product,
        /// The Markov chain a policy induces on the product: π*, or the one of --policy.
        Chain => Chain,
    }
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
    pub what: Option<WhatArg>,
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
    let kind = if args.full {
        Some(ProductArg::Full)
    } else {
        args.product
    };
    let what = args.what.map_or(
        match (&args.policy, kind) {
            (Some(_), _) => What::Chain,
            (None, Some(_)) => What::Product,
            (None, None) => What::Model,
        },
        What::from,
    );
    let opts = Options {
        what,
        format: args.to.unwrap_or(args.out.format()).into(),
        policy: args.policy.as_deref(),
        compact: args.compact,
        all_initial: args.all_initial,
    };
    opts.check()?;
    let prepared = if what == What::Model {
        let req = args.model.request(crate::product::ProductKind::Reachable)?;
        let (smdp, warnings) = load_model_warned(&args.model.model, &req)?;
        for w in &warnings {
            eprintln!("warning: {}: {w}", args.model.model.display());
        }
        // A formula given but not needed for the base model is still checked (syntax
        // and propositions): a typo must not pass silently.
        if let Some(f) = &args.model.spec {
            crate::problem::formula_over(&smdp, "--spec", f)?;
        }
        file::prepare(Source::Model(&smdp), &opts)?
    } else {
        // A chain is induced from the initial state: on the reachable product by default.
        let default = match what {
            What::Chain => ProductArg::Reachable,
            _ => ProductArg::Full,
        };
        let problem = args.model.problem(kind.unwrap_or(default).into())?;
        file::prepare(Source::Problem(&problem), &opts)?
    };
    if let Some(note) = prepared.note() {
        eprintln!("{note}");
    }
    prepared.write(args.out.output.as_deref())
}
