//! `kobuchi translate`: the Büchi automaton B for ¬φ, or with `-k` the minimal det(B,K),
//! as HOA, DOT or a JSON size summary; with `-F` one result per formula line.

use super::{KSpec, OutputArgs, value_enum, write_out};
use crate::Error;
use crate::export::translate::{self, AutomatonFormat, Target, formula};
use std::path::PathBuf;

value_enum! {
    /// Output formats of `kobuchi translate`.
    #[derive(Default)]
    Format => AutomatonFormat {
        /// HOA v1, one automaton after another.
        #[default]
        Hoa => Hoa,
        /// Graphviz DOT, one digraph per formula.
        Dot => Dot,
        /// A JSON object of sizes per formula, one per line.
        Json => Json,
    }
}

/// Options of `kobuchi translate`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The LTL formula φ in Spot syntax, e.g. 'G F a & G F b & G !c' (same as -f).
    #[arg(
        required_unless_present_any = ["formula_file", "formulas"],
        conflicts_with = "formula_file"
    )]
    pub formula: Option<String>,
    /// An LTL formula φ (may be repeated; one result each, in order).
    #[arg(
        short = 'f',
        long = "formula",
        value_name = "TEXT",
        conflicts_with = "formula_file"
    )]
    pub formulas: Vec<String>,
    /// Read formulas from FILE, one a line (`-` for stdin; blank and `#` lines skipped).
    #[arg(short = 'F', long = "formula-file", value_name = "FILE")]
    pub formula_file: Option<PathBuf>,
    /// Output det(B,K) for this K (minimal) instead of the Büchi automaton B for ¬φ.
    #[arg(short = 'k', long = "k", value_name = "K", value_parser = KSpec::parse)]
    pub k: Option<KSpec>,
    /// Output format and file (with -F, FILE is written only if every line succeeds;
    /// else it is left as it was, exit 2).
    #[command(flatten)]
    pub out: OutputArgs<Format>,
}

/// Runs `kobuchi translate`.
///
/// With `-F`, every line is tried: to stdout, the results of the good lines are
/// printed and the diagnostics of the bad ones go to stderr (as Spot's tools do);
/// with `-o FILE`, nothing is written unless every line succeeded (the old file stays
/// as it was). Either way one bad line makes the exit code 2.
pub fn run(args: Args) -> crate::Result<()> {
    let target = Target {
        k: args.k.as_ref().map(KSpec::one).transpose()?,
        format: args.out.format().into(),
    };
    target.check()?;
    let to_file = args
        .out
        .output
        .as_deref()
        .is_some_and(|p| p.as_os_str() != "-");
    let mut out = String::new();
    let mut failed = 0usize;
    let texts: Vec<&String> = args.formula.iter().chain(&args.formulas).collect();
    let total = match (texts.is_empty(), &args.formula_file) {
        (false, _) => {
            for text in &texts {
                out.push_str(&formula(text, &target)?);
            }
            texts.len()
        }
        (true, Some(path)) => translate::file(path, &target, &mut |result| {
            match result {
                Ok(r) if to_file => out.push_str(&r),
                // A closed pipe (`| head`) ends the output quietly, as elsewhere.
                Ok(r) => crate::export::write::write_output(None, &r)
                    .map_err(|e| Error::write("<stdout>", e))?,
                Err(d) => {
                    failed += 1;
                    eprintln!("{d}");
                }
            }
            Ok(())
        })
        .map_err(|e| match e {
            // The file itself could not be read (not a write of the results).
            Error::Io {
                op: crate::IoOp::Read,
                ..
            } => e.for_option("-F"),
            e => e,
        })?,
        (true, None) => {
            return Err(Error::Input(
                "give a FORMULA, -f/--formula TEXT or -F/--formula-file FILE".into(),
            ));
        }
    };
    if failed > 0 {
        let kept = if to_file { "; nothing was written" } else { "" };
        return Err(Error::Input(format!(
            "{failed} of {total} formulas failed{kept}"
        )));
    }
    write_out(args.out.output.as_deref(), &out)
}
