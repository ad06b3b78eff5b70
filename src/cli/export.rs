//! `kobuchi export`.

/// Options of `kobuchi export`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `kobuchi export`.
pub fn run(args: Args) -> crate::Result<()> {
    let _ = args;
    Err(crate::Error::Failed("`export` is not built yet".into()))
}
