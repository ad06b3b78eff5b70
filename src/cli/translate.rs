//! `kobuchi translate`: the Büchi automaton B for ¬φ, or with `-k` the minimal det(B,K),
//! as HOA, DOT or a JSON size summary; with `-f` one result per formula line.

use crate::Error;
use crate::automata::counting::MAX_K;
use crate::automata::pipeline::{nba_of_negation, translate};
use crate::diag::{Diagnostic, Span};
use crate::export::automaton_dot::{dkcba_to_dot, nba_to_dot};
use crate::export::automaton_json::TranslateSummary;
use crate::export::hoa::{dkcba_to_hoa, nba_to_hoa};
use crate::export::write::write_output;
use crate::ltl::Formula;
use crate::ltl::parse::parse_named;
use std::io::Write as _;
use std::path::PathBuf;

/// Output formats of `kobuchi translate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// HOA v1, one automaton after another.
    Hoa,
    /// Graphviz DOT, one digraph per formula.
    Dot,
    /// A JSON object of sizes per formula, one per line.
    Json,
}

/// Options of `kobuchi translate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The LTL formula φ in Spot syntax, e.g. 'G F a & G F b & G !c'.
    #[arg(
        required_unless_present = "formula_file",
        conflicts_with = "formula_file"
    )]
    pub formula: Option<String>,
    /// Read formulas from FILE, one a line (`-` for stdin; blank and `#` lines skipped).
    #[arg(short = 'f', long = "formula-file", value_name = "FILE")]
    pub formula_file: Option<PathBuf>,
    /// Output det(B,K) for this K (minimal) instead of the Büchi automaton B for ¬φ.
    #[arg(short = 'k', value_name = "K")]
    pub k: Option<u32>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Hoa)]
    pub format: Format,
    /// Write to FILE (atomically) instead of stdout; `-` is stdout. With -f, FILE is
    /// written only if every line succeeds (else it is left as it was, exit 2).
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Runs `kobuchi translate`.
///
/// With `-f`, every line is tried: to stdout, the results of the good lines are
/// printed and the diagnostics of the bad ones go to stderr (as Spot's tools do);
/// with `-o FILE`, nothing is written unless every line succeeded (the old file stays
/// as it was). Either way one bad line makes the exit code 2.
pub fn run(args: Args) -> crate::Result<()> {
    if let Some(k) = args.k
        && k > MAX_K
    {
        return Err(Error::Input(format!(
            "-k {k} is too large (at most {MAX_K})"
        )));
    }
    let to_file = args.output.as_deref().is_some_and(|p| p.as_os_str() != "-");
    let mut out = String::new();
    let mut failed = 0usize;
    let mut total = 0usize;
    match (&args.formula, &args.formula_file) {
        (Some(text), _) => {
            let phi = parse_named("<formula>", text)?;
            out.push_str(&render(&phi, text.trim(), &args).map_err(|e| match e {
                Error::Input(m) => Error::Diagnostic(Box::new(Diagnostic::new(
                    "<formula>",
                    text,
                    Span::new(0, text.len()),
                    m,
                ))),
                e => e,
            })?);
        }
        (None, Some(path)) => {
            let (name, text) = read_source(path)?;
            let mut offset = 0;
            for line in text.split_inclusive('\n') {
                let start = offset;
                offset += line.len();
                let body = line.trim_end_matches(['\n', '\r']);
                let trimmed = body.trim();
                if trimmed.is_empty() || trimmed.starts_with('#') {
                    continue;
                }
                total += 1;
                let result = parse_named(&name, body)
                    .map_err(|d| d.relocate(&name, &text, start))
                    .and_then(|phi| {
                        render(&phi, trimmed, &args).map_err(|e| {
                            let span = Span::new(start, start + body.len());
                            Diagnostic::new(&name, &text, span, e.to_string())
                        })
                    });
                match result {
                    Ok(r) if to_file => out.push_str(&r),
                    Ok(r) => {
                        let mut stdout = std::io::stdout().lock();
                        stdout
                            .write_all(r.as_bytes())
                            .and_then(|()| stdout.flush())
                            .map_err(|e| Error::io("<stdout>", e))?;
                    }
                    Err(d) => {
                        failed += 1;
                        eprintln!("{d}");
                    }
                }
            }
        }
        (None, None) => {
            return Err(Error::Input(
                "give a FORMULA or -f/--formula-file FILE".into(),
            ));
        }
    }
    if failed > 0 {
        let kept = if to_file { "; nothing was written" } else { "" };
        return Err(Error::Input(format!(
            "{failed} of {total} formulas failed{kept}"
        )));
    }
    write_output(args.output.as_deref(), &out)
        .map_err(|e| Error::io(args.output.as_deref().unwrap_or("<stdout>".as_ref()), e))?;
    Ok(())
}

/// The source name and text of `-f PATH` (`-` reads stdin); text that is not UTF-8
/// is a diagnostic at its first bad byte.
fn read_source(path: &std::path::Path) -> crate::Result<(String, String)> {
    let (name, bytes) = if path.as_os_str() == "-" {
        let mut b = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin(), &mut b)
            .map_err(|e| Error::io("<stdin>", e))?;
        ("<stdin>".to_string(), b)
    } else {
        let b = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        (path.display().to_string(), b)
    };
    match String::from_utf8(bytes) {
        Ok(s) => Ok((name, s)),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let bad = e.as_bytes()[at];
            let lossy = String::from_utf8_lossy(e.as_bytes()).into_owned();
            Err(
                Diagnostic::new(&name, &lossy, Span::point(at), "the file is not UTF-8 text")
                    .expected(["UTF-8 text"])
                    .found(format!("byte 0x{bad:02x}"))
                    .into(),
            )
        }
    }
}

/// The requested output for one formula (`text` is how it was written); an input
/// error when the formula exceeds a translation limit.
fn render(phi: &Formula, text: &str, args: &Args) -> crate::Result<String> {
    let nba_name = format!("!({text})");
    Ok(match args.k {
        None => {
            let nba = nba_of_negation(phi)?;
            match args.format {
                Format::Hoa => nba_to_hoa(&nba, &nba_name),
                Format::Dot => nba_to_dot(&nba, &nba_name),
                Format::Json => TranslateSummary::new(text, &nba, None).to_json_line(),
            }
        }
        Some(k) => {
            let t = translate(phi, k)?;
            let name = format!("det(B,{k}) for {text}");
            match args.format {
                Format::Hoa => dkcba_to_hoa(&t.dkcba, &name),
                Format::Dot => dkcba_to_dot(&t.dkcba, &name),
                Format::Json => {
                    TranslateSummary::new(text, &t.nba, Some((&t.dkcba, t.unminimised_states)))
                        .to_json_line()
                }
            }
        }
    })
}
