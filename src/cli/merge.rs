//! `kobuchi merge`: the part files of `validate --shard I/N` merged into the report of
//! the unsharded run.

use super::{OutputArgs, ReportFormat};
use std::path::PathBuf;

/// Options of `kobuchi merge`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The part files, one per shard, in any order.
    #[arg(required = true, num_args = 1.., value_name = "PART.json")]
    pub parts: Vec<PathBuf>,
    /// Output format and file.
    #[command(flatten)]
    pub out: OutputArgs<ReportFormat>,
}

/// Runs `kobuchi merge`.
pub fn run(args: Args) -> crate::Result<()> {
    let parts = crate::compare::shard::read_parts(&args.parts)?;
    args.out.write(&crate::report::validate::merged(&parts)?)
}
