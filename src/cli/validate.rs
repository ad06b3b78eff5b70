//! `kobuchi validate`.

/// Options of `kobuchi validate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `kobuchi validate`.
pub fn run(args: Args) -> crate::Result<()> {
    let _ = args;
    Err(crate::Error::Failed("`validate` is not built yet".into()))
}
