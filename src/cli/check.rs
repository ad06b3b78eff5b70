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
    let (r, a) = check(&problem);
    let shield = match &args.save_shield {
        Some(_) => Some(crate::report::shield::save_shield(
            &problem,
            &a,
            args.shield_threshold,
        )?),
        None => None,
    };
    if let Some(path) = &args.save_policy {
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
