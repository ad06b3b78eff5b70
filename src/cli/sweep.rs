//! `kobuchi sweep`: Pr_max and |W| over a range of counter bounds K, with a plot.

use super::{KSpec, ModelArgs, OutputArgs, ProductArg, ReportFormat};
use crate::report::sweep::sweep;
use std::path::PathBuf;

/// Options of `kobuchi sweep`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The model and φ; `-k` is a list or a range here (default `1..40`).
    #[command(flatten)]
    pub model: ModelArgs,
    /// Take every S-th K of a range (the last one always).
    #[arg(long, default_value_t = 1)]
    pub step: u32,
    /// Analyse the full product S × F or only its reachable part.
    #[arg(long, value_enum, default_value_t = ProductArg::Full)]
    pub product: ProductArg,
    /// The convergence tolerance: the report names the least K whose Pr_max is within
    /// this of its value at the largest K. (Not `--epsilon`, which is the PAC width of
    /// `learn` and `validate`.)
    #[arg(long, default_value_t = 1e-6, value_name = "TOL")]
    pub sweep_tolerance: f64,
    /// Folder for the SVG plot: DIR/sweep.svg, the curve Pr_max(K).
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Output format and file.
    #[command(flatten)]
    pub out: OutputArgs<ReportFormat>,
}

/// Runs `kobuchi sweep`.
pub fn run(args: Args) -> crate::Result<()> {
    let spec = args.model.k.clone().unwrap_or(KSpec::Range(1, 40));
    let ks = spec.values(args.step)?;
    let first = *ks
        .first()
        .ok_or_else(|| crate::Error::Input("-k: no K given".into()))?;
    let req = args
        .model
        .request_with_k(args.product.into(), Some(first))?;
    let problem = args.model.load(&req)?;
    let r = sweep(&problem, &ks, args.sweep_tolerance)?;
    if let Some(dir) = &args.plots {
        let svg = crate::compare::sweep_plot::sweep_svg(&r)?;
        super::validate::write_plot(dir, "sweep.svg", &svg)?;
    }
    args.out.write(&r)
}
