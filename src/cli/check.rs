//! `kobuchi check`: the exact analysis of a model, rendered as text or JSON.

use super::{ModelArgs, OutputArgs, ProductArg, ReportFormat, write_out};
use crate::report::check::check;
use std::path::PathBuf;

/// Options of `kobuchi check`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The model, φ, K and the initial state.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Analyse the full product S × F or only its reachable part.
    #[arg(long, value_enum, default_value_t = ProductArg::Full)]
    pub product: ProductArg,
    /// Output format and file.
    #[command(flatten)]
    pub out: OutputArgs<ReportFormat>,
    /// Also write π* as a kobuchi policy file (docs/policies.md).
    #[arg(long, value_name = "FILE")]
    pub save_policy: Option<PathBuf>,
    /// Rows of the π* table the text lists, in BFS order from the initial state (0: all).
    /// The default keeps the report readable (robot5 has 1 768 rows); JSON and
    /// --save-policy always hold every row.
    #[arg(long, value_name = "N", default_value_t = 20)]
    pub top: usize,
    /// When W is empty: the largest K searched for one with W ≠ ∅ (default 2K).
    #[arg(long, value_name = "K")]
    pub explain_bound: Option<u32>,
    /// Also write the shield as JSON: per (state, memory) the actions that keep the run
    /// in W (docs/python.md, "Shields").
    #[arg(long, value_name = "FILE")]
    pub save_shield: Option<PathBuf>,
    /// With --save-shield: allow the actions whose probability of φ_B is within λ of
    /// the best instead (λ in [0, 1]).
    #[arg(long, value_name = "LAMBDA", requires = "save_shield")]
    pub shield_threshold: Option<f64>,
}

/// Runs `kobuchi check`.
pub fn run(args: Args) -> crate::Result<()> {
    let problem = args.model.problem(args.product.into())?;
    let (mut r, a) = check(&problem, args.explain_bound);
    r.top = (args.top > 0).then_some(args.top);
    let shield = match &args.save_shield {
        Some(_) => Some(crate::report::shield::save_shield(
            &problem,
            &a,
            args.shield_threshold,
        )?),
        None => None,
    };
    if let Some(path) = args.save_policy.as_ref().filter(|_| r.policy.is_empty()) {
        eprintln!(
            "note: π* not written to {}: no reachable product state has Pr_max > 0, so every policy is optimal (and fails almost surely)",
            path.display()
        );
    } else if let Some(path) = &args.save_policy {
        write_out(
            Some(path),
            &crate::report::policy::save_optimal(&problem, &a),
        )?;
    }
    if let (Some(path), Some(json)) = (&args.save_shield, &shield) {
        write_out(Some(path), json)?;
    }
    args.out.write(&r)
}
