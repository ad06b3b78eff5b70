//! `kobuchi translate`.

/// Options of `kobuchi translate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `kobuchi translate`.
pub fn run(args: Args) -> crate::Result<()> {
    let _ = args;
    Err(crate::Error::Failed("`translate` is not built yet".into()))
}
