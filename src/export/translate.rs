//! What `kobuchi translate` prints for a formula, or for every line of a formula file:
//! B for ¬φ, or with a K the minimal det(B,K), as HOA, DOT or a JSON size summary.

use crate::Error;
use crate::automata::counting::MAX_K;
use crate::automata::pipeline::{nba_of_negation, translate};
use crate::diag::{Diagnostic, Span};
use crate::export::automaton_dot::{dkcba_to_dot, nba_to_dot};
use crate::export::automaton_json::TranslateSummary;
use crate::export::hoa::{dkcba_to_hoa, nba_to_hoa};
use crate::ltl::Formula;
use crate::ltl::parse::parse_named;
use std::path::Path;

/// The renderings of an automaton.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AutomatonFormat {
    /// HOA v1.
    Hoa,
    /// Graphviz DOT.
    Dot,
    /// One JSON object of sizes per line.
    Json,
}

/// What to translate into: B for ¬φ (`k` = None) or the minimal det(B,K).
#[derive(Clone, Copy, Debug)]
pub struct Target {
    /// K of det(B,K), if any.
    pub k: Option<u32>,
    /// How to render it.
    pub format: AutomatonFormat,
}

impl Target {
    /// Checks K against [`MAX_K`].
    pub fn check(&self) -> crate::Result<()> {
        match self.k {
            Some(k) if k > MAX_K => Err(Error::Input(format!(
                "-k {k} is too large (at most {MAX_K})"
            ))),
            _ => Ok(()),
        }
    }
}

/// The output for a formula given on the command line (`text`); a translation limit
/// is a diagnostic over the whole formula.
pub fn formula(text: &str, target: &Target) -> crate::Result<String> {
    let phi = parse_named("<formula>", text)?;
    render(&phi, text.trim(), target).map_err(|e| match e {
        Error::Input(m) => Error::Diagnostic(Box::new(Diagnostic::new(
            "<formula>",
            text,
            Span::new(0, text.len()),
            m,
        ))),
        e => e,
    })
}

/// Hands `each` the output for every formula line of `text` (named `name`; blank and
/// `#` lines are skipped) as it is made, in order: the rendering, or the diagnostic
/// located at the line. Returns the number of formula lines.
pub fn lines(
    name: &str,
    text: &str,
    target: &Target,
    each: &mut dyn FnMut(Result<String, Diagnostic>) -> crate::Result<()>,
) -> crate::Result<usize> {
    let mut count = 0;
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let body = line.trim_end_matches(['\n', '\r']);
        let trimmed = body.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        count += 1;
        each(
            parse_named(name, body)
                .map_err(|d| d.relocate(name, text, start))
                .and_then(|phi| {
                    render(&phi, trimmed, target).map_err(|e| {
                        let span = Span::new(start, start + body.len());
                        Diagnostic::new(name, text, span, e.to_string())
                    })
                }),
        )?;
    }
    Ok(count)
}

/// [`lines`] of the formula file `path` (`-`: standard input, named `<stdin>`).
pub fn file(
    path: &Path,
    target: &Target,
    each: &mut dyn FnMut(Result<String, Diagnostic>) -> crate::Result<()>,
) -> crate::Result<usize> {
    let (name, bytes) = if path.as_os_str() == "-" {
        let mut b = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin(), &mut b)
            .map_err(|e| Error::read("<stdin>", e))?;
        ("<stdin>".to_string(), b)
    } else {
        let b = std::fs::read(path).map_err(|e| Error::read(path, e))?;
        (path.display().to_string(), b)
    };
    let text = utf8_source(&name, bytes)?;
    lines(&name, &text, target, each)
}

/// `bytes` of the source `name` as UTF-8 text, or a diagnostic at its first bad byte.
pub(crate) fn utf8_source(name: &str, bytes: Vec<u8>) -> crate::Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bad = e.as_bytes()[at];
        let lossy = String::from_utf8_lossy(e.as_bytes()).into_owned();
        Diagnostic::new(name, &lossy, Span::point(at), "the file is not UTF-8 text")
            .expected(["UTF-8 text"])
            .found(format!("byte 0x{bad:02x}"))
            .into()
    })
}

/// The requested output for one formula (`text` is how it was written); an input
/// error when the formula exceeds a translation limit.
fn render(phi: &Formula, text: &str, target: &Target) -> crate::Result<String> {
    let nba_name = format!("!({text})");
    Ok(match target.k {
        None => {
            let nba = nba_of_negation(phi)?;
            match target.format {
                AutomatonFormat::Hoa => nba_to_hoa(&nba, &nba_name),
                AutomatonFormat::Dot => nba_to_dot(&nba, &nba_name),
                AutomatonFormat::Json => TranslateSummary::new(text, &nba, None).to_json_line(),
            }
        }
        Some(k) => {
            let t = translate(phi, k)?;
            let name = format!("det(B,{k}) for {text}");
            match target.format {
                AutomatonFormat::Hoa => dkcba_to_hoa(&t.dkcba, &name),
                AutomatonFormat::Dot => dkcba_to_dot(&t.dkcba, &name),
                AutomatonFormat::Json => {
                    TranslateSummary::new(text, &t.nba, Some((&t.dkcba, t.unminimised_states)))
                        .to_json_line()
                }
            }
        }
    })
}
