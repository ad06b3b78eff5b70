//! `kobuchi evaluate`: a policy file (kobuchi JSON, CSV, Storm scheduler, PRISM
//! strategy) evaluated exactly on the product and compared with the optimum.

use super::{ModelArgs, OutputArgs, ProductArg, ReportFormat, value_enum};
use crate::exact::analysis::Analysis;
use crate::report::policy::{EvaluateOptions, PolicyFormat, UndefinedPolicy, evaluate_file};
use std::path::PathBuf;

value_enum! {
    /// `--policy-format`.
    PolicyFormatArg => PolicyFormat {
        /// kobuchi policy JSON (what --save-policy writes; memoryless without "memory").
        Kobuchi => Kobuchi,
        /// Memoryless CSV `state,action[,probability]`.
        Csv => Csv,
        /// Storm's scheduler JSON, for the model `kobuchi export --product` wrote.
        Storm => Storm,
        /// PRISM's strategy export (`STATE=ACTION` lines), for the same export.
        Prism => Prism,
    }
}

value_enum! {
    /// `--undefined`.
    UndefinedArg => UndefinedPolicy {
        /// A reachable state the policy does not cover is an error.
        Error => Error,
        /// Take every enabled action with equal probability there.
        Uniform => Uniform,
    }
}

/// Options of `kobuchi evaluate`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The model, φ, K and the initial state.
    #[command(flatten)]
    pub model: ModelArgs,
    /// The policy file.
    #[arg(long, value_name = "FILE")]
    pub policy: PathBuf,
    /// Its format (default: by extension, `.csv` → csv; else a JSON array is Storm's
    /// scheduler, an object kobuchi's).
    #[arg(long, value_enum)]
    pub policy_format: Option<PolicyFormatArg>,
    /// What to do at reachable states the policy does not cover.
    #[arg(long, value_enum, default_value_t = UndefinedArg::Error)]
    pub undefined: UndefinedArg,
    /// Evaluate on the full product S × F or on its reachable part. The default is
    /// `reachable` here (`full` elsewhere): a policy file names the states it reaches,
    /// and on S × F every unreachable state would be counted as undefined.
    #[arg(long, value_enum, default_value_t = ProductArg::Reachable)]
    pub product: ProductArg,
    /// Losing states to list.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    /// Output format (JSON also lists every state reachable under the policy) and file.
    #[command(flatten)]
    pub out: OutputArgs<ReportFormat>,
}

/// Runs `kobuchi evaluate`.
pub fn run(args: Args) -> crate::Result<()> {
    let problem = args.model.problem(args.product.into())?;
    let opts = EvaluateOptions {
        top: args.top,
        all_states: args.out.json(),
    };
    let format = args.policy_format.map(PolicyFormat::from);
    let undefined = args.undefined.into();
    let r = evaluate_file(
        &problem,
        &Analysis::of(&problem),
        &args.policy,
        format,
        undefined,
        opts,
    )
    .map_err(|e| e.for_option("--policy"))?;
    args.out.write(&r)
}
