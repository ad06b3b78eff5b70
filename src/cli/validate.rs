//! `kobuchi validate`: R learning runs in parallel, each compared with the exact analysis.

use super::{
    DEFAULT_SEED, LearnerArg, ModelArgs, OutputArgs, PacArgs, ProductArg, ReportFormat, write_out,
};
use crate::compare::{
    self,
    validation::{Selection, ValidateConfig},
};
use crate::report::validate;
use std::path::{Path, PathBuf};

/// Options of `kobuchi validate`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The model, φ, K and the initial state.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Number of independent runs.
    #[arg(long, default_value_t = 10)]
    pub runs: u32,
    /// Seed; run r uses seeds derived from (seed, r).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// The phase-1 learner.
    #[arg(long, value_enum, default_value = "shared")]
    pub learner: LearnerArg,
    /// The product state space.
    #[arg(long, value_enum, default_value_t = ProductArg::Full)]
    pub product: ProductArg,
    /// Phase-1 episode budget per run.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub episodes: Option<u32>,
    /// PAC guarantees: with --confidence, measure their coverage instead.
    #[command(flatten)]
    pub pac: PacArgs,
    /// Folder for the SVG plots: DIR/ind.svg (Ind^k curve) and, for grid models,
    /// DIR/grid.svg.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Print wall time and simulated steps per second to stderr.
    #[arg(long)]
    pub bench: bool,
    /// Output format and file.
    #[command(flatten)]
    pub out: OutputArgs<ReportFormat>,
    /// Policy files learned elsewhere (any format `evaluate` reads), evaluated exactly
    /// on the same product and reported beside the learned runs.
    #[arg(long, num_args = 1.., value_name = "FILE")]
    pub policy: Vec<PathBuf>,
    /// Run only shard I of N (runs r with r mod N = I) and write its part file (JSON),
    /// for `kobuchi merge` (docs/python.md, "Many runs").
    #[arg(long, value_name = "I/N", value_parser = compare::shard::ShardSpec::parse)]
    pub shard: Option<compare::shard::ShardSpec>,
}

/// Writes `contents` to `dir/name` atomically, creating `dir`.
pub(crate) fn write_plot(dir: &Path, name: &str, contents: &str) -> crate::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::write(dir, e))?;
    write_out(Some(&dir.join(name)), contents)
}

/// Runs `kobuchi validate`.
pub fn run(args: Args) -> crate::Result<()> {
    let problem = args.model.problem(args.product.into())?;
    let config = ValidateConfig {
        learner: args.learner.into(),
        runs: args.runs,
        seed: args.seed,
        episodes: args.episodes,
        confidence: args.pac.confidence,
        pmin: args.pac.pmin,
        epsilon: args.pac.epsilon,
        bound: args.pac.bound.into(),
        select: args.shard.map_or(Selection::All, Selection::Shard),
        policies: args.policy,
        plots: args.plots.is_some(),
    };
    let v = compare::validation::run(&problem, config);
    let v = v?;
    if let Some(line) = validate::bench(&v).filter(|_| args.bench) {
        eprintln!("{line}");
    }
    if let Some(dir) = &args.plots {
        for (name, svg) in validate::plots(&problem, &v)? {
            write_plot(dir, name, &svg)?;
        }
    }
    args.out.write(&validate::report(&problem, v))
}
