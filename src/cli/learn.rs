//! `kobuchi learn`.

/// Options of `kobuchi learn`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `kobuchi learn`.
pub fn run(args: Args) -> crate::Result<()> {
    let _ = args;
    Err(crate::Error::Failed("`learn` is not built yet".into()))
}
