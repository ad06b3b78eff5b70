//! LTL parser (nom) for Spot's syntax. Owner: LTL front end.

use super::Formula;
use crate::diag::Diagnostic;

/// Parses one formula; errors name the source `<formula>`.
pub fn parse(text: &str) -> Result<Formula, Diagnostic> {
    parse_named("<formula>", text)
}

/// Parses one formula; `source_name` is used in diagnostics.
pub fn parse_named(source_name: &str, text: &str) -> Result<Formula, Diagnostic> {
    let _ = (source_name, text);
    todo!("LTL parser")
}
