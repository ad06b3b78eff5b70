//! `kobuchi` with no subcommand: the running example end to end.

/// Runs `kobuchi` with no subcommand: the running example end to end.
pub fn run() -> crate::Result<()> {
    Err(crate::Error::Failed("`demo` is not built yet".into()))
}
