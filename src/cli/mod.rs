//! Command-line interface: one subcommand per pipeline stage, in data-flow order.
//! The same option means the same everywhere: `--format`, `-o/--output`, `--seed`,
//! `-k`. With no subcommand, `kobuchi` runs the built-in running example end to end.

pub mod check;
pub mod demo;
pub mod export;
pub mod learn;
pub mod translate;
pub mod validate;

use clap::{Parser, Subcommand};

/// Learning-based bounded synthesis for SMDPs with LTL specifications.
#[derive(Debug, Parser)]
#[command(name = "kobuchi", version, about, long_about = None)]
pub struct Cli {
    /// The stage to run; without one, the running example runs end to end.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands, in data-flow order.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Translate ¬φ into a Büchi automaton, or with -k into det(B,K).
    Translate(translate::Args),
    /// Exact analysis of a model: winning region, max probability, min risk, policy.
    Check(check::Args),
    /// Learn W_p, T, D and the policy from simulation only.
    Learn(learn::Args),
    /// Run the learner R times and compare with the exact analysis.
    Validate(validate::Args),
    /// Export a model, its product or its induced chain (PRISM, explicit, DOT).
    Export(export::Args),
}

/// Parses the command line and runs the chosen stage.
pub fn main() -> crate::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        None => demo::run(),
        Some(Command::Translate(a)) => translate::run(a),
        Some(Command::Check(a)) => check::run(a),
        Some(Command::Learn(a)) => learn::run(a),
        Some(Command::Validate(a)) => validate::run(a),
        Some(Command::Export(a)) => export::run(a),
    }
}
