//! `kobuchi translate`: the Büchi automaton B for ¬φ, or with `-k` the minimal det(B,K),
//! as HOA, DOT or a JSON size summary; with `-f` one result per formula line.

use crate::Error;
use crate::automata::counting::MAX_K;
use crate::automata::pipeline::{nba_of_negation, translate};
use crate::export::automaton_dot::{dkcba_to_dot, nba_to_dot};
use crate::export::automaton_json::TranslateSummary;
use crate::export::hoa::{dkcba_to_hoa, nba_to_hoa};
use crate::export::write::write_output;
use crate::ltl::Formula;
use crate::ltl::parse::parse_named;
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
    /// Write to FILE (atomically) instead of stdout; `-` is stdout.
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Runs `kobuchi translate`.
pub fn run(args: Args) -> crate::Result<()> {
    if let Some(k) = args.k
        && k > MAX_K
    {
        return Err(Error::Input(format!(
            "-k {k} is too large (at most {MAX_K})"
        )));
    }
    let mut out = String::new();
    let mut failed = 0usize;
    let mut total = 0usize;
    match (&args.formula, &args.formula_file) {
        (Some(text), _) => {
            let phi = parse_named("<formula>", text)?;
            out.push_str(&render(&phi, text.trim(), &args));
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
                match parse_named(&name, body) {
                    Ok(phi) => out.push_str(&render(&phi, trimmed, &args)),
                    Err(d) => {
                        failed += 1;
                        eprintln!("{}", d.relocate(&name, &text, start));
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
    write_output(args.output.as_deref(), &out)
        .map_err(|e| Error::io(args.output.as_deref().unwrap_or("<stdout>".as_ref()), e))?;
    if failed > 0 {
        return Err(Error::Input(format!(
            "{failed} of {total} formulas could not be parsed"
        )));
    }
    Ok(())
}

/// The source name and text of `-f PATH` (`-` reads stdin).
fn read_source(path: &std::path::Path) -> crate::Result<(String, String)> {
    if path.as_os_str() == "-" {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
            .map_err(|e| Error::io("<stdin>", e))?;
        Ok(("<stdin>".into(), s))
    } else {
        let s = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Ok((path.display().to_string(), s))
    }
}

/// The requested output for one formula (`text` is how it was written).
fn render(phi: &Formula, text: &str, args: &Args) -> String {
    let nba_name = format!("!({text})");
    match args.k {
        None => {
            let nba = nba_of_negation(phi);
            match args.format {
                Format::Hoa => nba_to_hoa(&nba, &nba_name),
                Format::Dot => nba_to_dot(&nba, &nba_name),
                Format::Json => TranslateSummary::new(text, &nba, None).to_json_line(),
            }
        }
        Some(k) => {
            let t = translate(phi, k);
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
    }
}
