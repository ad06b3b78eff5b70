//! `kobuchi learn`: learn W_p, T, D and the policy π̃* of a model from simulation only.

use super::{
    DEFAULT_SEED, LearnerArg, ModelArgs, OutputArgs, PacArgs, ProductArg, ReportFormat,
    progress_bar, write_out,
};
use crate::compare;
use crate::report::learn::report;
use std::path::PathBuf;

/// Options of `kobuchi learn`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The model, φ, K and the initial state.
    #[command(flatten)]
    pub model: ModelArgs,
    /// The phase-1 learner.
    #[arg(long, value_enum, default_value = "shared")]
    pub learner: LearnerArg,
    /// The product state space: S × F, or its part reachable from the initial state.
    #[arg(long, value_enum, default_value_t = ProductArg::Full)]
    pub product: ProductArg,
    /// Seed of the simulator and the learner.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Phase-1 episode budget (default: 2000 shared, 20000 paper).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub episodes: Option<u32>,
    /// PAC guarantees.
    #[command(flatten)]
    pub pac: PacArgs,
    /// Output format and file.
    #[command(flatten)]
    pub out: OutputArgs<ReportFormat>,
    /// Also write the learned policy π̃* as a kobuchi policy file (docs/policies.md).
    #[arg(long, value_name = "FILE")]
    pub save_policy: Option<PathBuf>,
}

/// Runs `kobuchi learn`.
pub fn run(args: Args) -> crate::Result<()> {
    let problem = args.model.problem(args.product.into())?;
    let learner = args.learner.into();
    let pac = args.pac;
    let cfg = compare::config(&problem, learner, args.episodes);
    let cfg = pac.apply(cfg)?;
    let pb = progress_bar(cfg.episodes as u64, "learn");
    let (r, guarantee) = compare::learn_problem_certified(&problem, &cfg, args.seed, &mut |pr| {
        if let Some(pb) = &pb {
            pb.set_position(pr.episode as u64);
            pb.set_message(format!("|W_p^k| {}", pr.wp_size));
        }
    });
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    if let Some(path) = &args.save_policy {
        write_out(
            Some(path),
            &crate::report::policy::save_learned(&problem, &r),
        )?;
    }
    let mut rep = report(&problem, learner, args.seed, &r);
    rep.guarantee = guarantee;
    args.out.write(&rep)
}
