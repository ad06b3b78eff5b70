//! `kobuchi crosscheck`: ltlcross-style checks of kobuchi's translation against other
//! translators (command templates) or HOA files, with a size table and snapshots.

use super::{DEFAULT_SEED, KSpec, OutputArgs, ReportFormat};
use crate::report::crosscheck::{Options, Request, Tool, formulas_of_file, negation_files, run};
use std::path::PathBuf;
use std::time::Duration;

/// Options of `kobuchi crosscheck`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// A file of formulas, one a line (`#` comments; `--file` is an old spelling).
    #[arg(
        short = 'F',
        long = "formula-file",
        alias = "file",
        value_name = "FILE",
        required_unless_present = "formula"
    )]
    pub file: Option<PathBuf>,
    /// A formula (may be repeated).
    #[arg(short = 'f', long = "formula", value_name = "TEXT")]
    pub formula: Vec<String>,
    /// A translator: `{name}CMD %f > %O` (%f: the formula, quoted; %O: output file).
    /// Run for φ and for ¬φ. May be repeated.
    #[arg(long = "tool")]
    pub tool: Vec<String>,
    /// A HOA file (or pattern with %i = formula number) with an automaton for ¬φ.
    #[arg(long = "neg-automaton", value_name = "FILE.hoa")]
    pub neg_automaton: Vec<String>,
    /// K values for det(B,K) (sizes and comparison): a K, a list `2,5` or a range
    /// `1..4`.
    #[arg(short = 'k', long = "k", value_name = "K", value_parser = KSpec::parse, default_value = "2")]
    pub k: KSpec,
    /// Seed of the sampled lassos.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Seconds allowed per tool run.
    #[arg(long, default_value_t = 60)]
    pub timeout: u64,
    /// Write the size table (JSON) to this file.
    #[arg(long)]
    pub snapshot: Option<PathBuf>,
    /// Compare the size table with this snapshot: what grew, shrank, broke.
    #[arg(long = "compare-snapshot")]
    pub compare_snapshot: Option<PathBuf>,
    /// Output format and file.
    #[command(flatten)]
    pub out: OutputArgs<ReportFormat>,
}

/// Runs `kobuchi crosscheck`; exit code 1 when a check failed or a pinned row broke.
pub(crate) fn run_cli(args: Args) -> crate::Result<()> {
    let mut formulas = match &args.file {
        Some(p) => formulas_of_file(p).map_err(|e| e.for_option("-F"))?,
        None => Vec::new(),
    };
    formulas.extend(args.formula.iter().cloned());
    let timeout = Duration::from_secs(args.timeout);
    let commands = args.tool.iter().map(|t| Tool::command(t, timeout));
    let req = Request {
        formulas,
        tools: commands
            .chain(negation_files(&args.neg_automaton))
            .collect(),
        options: Options {
            ks: args.k.values(1)?,
            seed: args.seed,
            ..Options::default()
        },
        snapshot: args.snapshot.clone(),
        compare: args.compare_snapshot.clone(),
    };
    let outcome = run(&req)?;
    args.out.write(&outcome)?;
    outcome.verdict()
}
