//! HOA v1 input (<https://adl.github.io/hoaf/>): a hand-written lexer and
//! recursive-descent parser with byte spans, and the conversion of (generalised,
//! state- or transition-based) Büchi automata into a state-based [`Nba`].
//!
//! Every error is a [`Diagnostic`] pointing into the text; a feature outside the
//! supported subset (Fin, Rabin, parity, …, universal branching) is refused by name,
//! never read as a different automaton. docs/translation.md ("HOA in") says what is
//! accepted and how transition-based and generalised acceptance become state-based.

mod lexer;
mod semantics;
mod syntax;

use self::lexer::Tok;
use self::semantics::{Ctx, convert};
use self::syntax::Parser;
use super::nba::Nba;
use crate::diag::Diagnostic;

pub use self::semantics::LABEL_WORK;
pub use self::syntax::MAX_NESTING;

/// The most cubes a label may expand to in disjunctive normal form.
pub const MAX_LABEL_CUBES: usize = 4096;
/// The most states the state-based result may have.
pub const MAX_STATES: usize = 1_000_000;

/// One automaton of a HOA stream, converted to a state-based Büchi automaton.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HoaAutomaton {
    /// The `name:` header, if any.
    pub name: Option<String>,
    /// The `tool:` header's first string, if any.
    pub tool: Option<String>,
    /// The state-based Büchi automaton.
    pub nba: Nba,
    /// What the conversion did.
    pub info: Conversion,
}

/// What was read and what the conversion to a state-based [`Nba`] changed.
#[derive(Clone, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Conversion {
    /// Number of states of the HOA automaton.
    pub hoa_states: usize,
    /// Number of edges of the HOA automaton (edges with label `f` included).
    pub hoa_edges: usize,
    /// Number of acceptance sets the `Acceptance:` condition uses.
    pub acceptance_sets: usize,
    /// Whether some edge carried an acceptance mark (transition-based acceptance).
    pub transition_based: bool,
    /// Whether states were split by level and "entered through an accepting
    /// transition" (transition-based or generalised acceptance).
    pub split: bool,
    /// Whether a fresh initial state was added for several `Start:` states.
    pub fresh_initial: bool,
}
/// Every automaton of a HOA stream (automata ended by `--ABORT--` are skipped),
/// converted to state-based Büchi automata. With `model_aps`, every AP must be one of
/// these names (an AP the model lacks is an error at its name in `AP:`).
pub fn parse_hoa_stream(
    source_name: &str,
    text: &str,
    model_aps: Option<&[String]>,
) -> Result<Vec<HoaAutomaton>, Diagnostic> {
    let ctx = Ctx::new(source_name, text);
    let mut p = Parser::new(source_name, text)?;
    let mut out = Vec::new();
    loop {
        if p.tok == Tok::Eof {
            if out.is_empty() {
                return Err(no_automaton(&p));
            }
            return Ok(out);
        }
        if let Some(raw) = p.automaton()? {
            out.push(convert(&ctx, &raw, model_aps)?);
        }
    }
}

/// The error of a text that ends before its first automaton.
fn no_automaton(p: &Parser<'_>) -> Diagnostic {
    p.err(p.span, "no automaton in the file")
        .expected(["`HOA: v1`"])
        .found("end of file")
}

/// The one automaton of a HOA text; a second one is an error.
pub fn parse_hoa(
    source_name: &str,
    text: &str,
    model_aps: Option<&[String]>,
) -> Result<HoaAutomaton, Diagnostic> {
    let ctx = Ctx::new(source_name, text);
    let mut p = Parser::new(source_name, text)?;
    let mut first = None;
    loop {
        if p.tok == Tok::Eof {
            return first.ok_or_else(|| no_automaton(&p));
        }
        let start = p.span;
        if let Some(raw) = p.automaton()? {
            if first.is_some() {
                return Err(p
                    .err(start, "a second automaton in the file")
                    .expected(["one automaton (end of file after `--END--`)"]));
            }
            first = Some(convert(&ctx, &raw, model_aps)?);
        }
    }
}
