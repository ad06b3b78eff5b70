//! `kobuchi check`.

/// Options of `kobuchi check`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `kobuchi check`.
pub fn run(args: Args) -> crate::Result<()> {
    let _ = args;
    Err(crate::Error::Failed("`check` is not built yet".into()))
}
