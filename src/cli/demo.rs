//! `kobuchi` with no subcommand: the running example end to end
//! ([`crate::report::demo`]), its report on standard output and its plots in `out/`.

use super::validate::write_plot;
use std::path::Path;

/// Runs `kobuchi` with no subcommand.
pub fn run() -> crate::Result<()> {
    // Written through the one stdout writer: a closed pipe (`| head`) is quiet.
    let plots = crate::report::demo::running_example(&mut |line| {
        let _ = crate::export::write::write_output(None, &format!("{line}\n"));
    })?;
    for (name, svg) in plots {
        write_plot(Path::new("out"), &name, &svg)?;
    }
    Ok(())
}
