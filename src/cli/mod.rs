//! Command-line interface: one subcommand per pipeline stage, in data-flow order. The
//! CLI parses arguments, calls the library and renders (through
//! [`OutputArgs::write`], the one place a report is rendered); nothing else. One option
//! means one thing everywhere (Spot's rule): the model options ([`ModelArgs`]), `-k`
//! ([`KSpec`]), `-f/--formula`, `-F/--formula-file`, `--product`, `--format` and
//! `-o/--output` ([`OutputArgs`]), `--seed` ([`DEFAULT_SEED`]), `--policy FILE`,
//! `--plots DIR`. With no subcommand, `kobuchi` runs the built-in running example end
//! to end.

mod check;
mod crosscheck;
pub(crate) mod demo;
mod evaluate;
mod export;
mod learn;
mod merge;
mod progress;
mod sweep;
mod translate;
mod validate;

use crate::learn::LearnerKind;
pub(crate) use crate::problem::KSpec;
use crate::problem::{InputFormat, Problem, Request};
use crate::product::ProductKind;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

/// A clap value enum mirroring a library enum (the doc comments are the `--help` text),
/// with its conversion into the library's.
macro_rules! value_enum {
    ($(#[$m:meta])* $name:ident => $target:path {
        $($(#[$vm:meta])* $v:ident => $t:ident),+ $(,)?
    }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
        pub(crate) enum $name {
            $($(#[$vm])* $v),+
        }
        impl From<$name> for $target {
            fn from(x: $name) -> $target {
                match x {
                    $($name::$v => <$target>::$t),+
                }
            }
        }
    };
}
pub(crate) use value_enum;

/// Learning-based bounded synthesis for SMDPs with LTL specifications.
#[derive(Debug, Parser)]
#[command(
    name = "kobuchi",
    version,
    about,
    long_about = None,
    after_help = "Without a subcommand, `kobuchi` runs the running example (robot5) end to end: \
exact check, learning, validation, and writes its plots to out/ (README, \"What `cargo run \
--release` prints\")."
)]
pub(crate) struct Cli {
    /// The stage to run; without one, the running example runs end to end.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands, in data-flow order.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Translate ¬φ into a Büchi automaton, or with -k into det(B,K).
    Translate(translate::Args),
    /// Exact analysis of a model: winning region, max probability, min risk, policy.
    Check(check::Args),
    /// Learn W_p, T, D and the policy from simulation only.
    Learn(learn::Args),
    /// Run the learner R times and compare with the exact analysis.
    Validate(validate::Args),
    /// Merge the part files of `validate --shard` into the unsharded report.
    Merge(merge::Args),
    /// Evaluate a policy file exactly and compare it with the optimum.
    Evaluate(evaluate::Args),
    /// Pr_max and |W| over a range of K, with a plot.
    Sweep(sweep::Args),
    /// Export a model, its product or its induced chain (PRISM, explicit, DOT).
    Export(export::Args),
    /// Cross-check kobuchi's translation against other translators (ltlcross-style).
    Crosscheck(crosscheck::Args),
}

/// Parses the command line and runs the chosen stage.
/// On a terminal the stages draw their progress on standard error
/// ([`progress::terminal`]).
pub fn main() -> crate::Result<()> {
    let cli = Cli::parse();
    match progress::terminal() {
        Some(bars) => crate::progress::with_sink(bars, || run(cli.command)),
        None => run(cli.command),
    }
}

/// Runs the stage `command` names (the running example without one).
fn run(command: Option<Command>) -> crate::Result<()> {
    match command {
        None => demo::run(),
        Some(Command::Translate(a)) => translate::run(a),
        Some(Command::Check(a)) => check::run(a),
        Some(Command::Learn(a)) => learn::run(a),
        Some(Command::Validate(a)) => validate::run(a),
        Some(Command::Merge(a)) => merge::run(a),
        Some(Command::Evaluate(a)) => evaluate::run(a),
        Some(Command::Sweep(a)) => sweep::run(a),
        Some(Command::Export(a)) => export::run(a),
        Some(Command::Crosscheck(a)) => crosscheck::run_cli(a),
    }
}

/// How an error is shown: a located diagnostic renders itself (`file:line:col:
/// error: …` with the line and a caret); anything else gets the `error:` prefix.
pub fn render_error(e: &crate::Error) -> String {
    match e {
        crate::Error::Diagnostic(d) => d.to_string(),
        e => format!("error: {e}"),
    }
}

/// The PAC options of `learn` and `validate` (issue 12).
#[derive(Debug, Clone, Copy, clap::Args)]
pub(crate) struct PacArgs {
    /// Confidence 1 − δ of the guarantees (e.g. 0.99); learning then certifies itself.
    #[arg(long)]
    pub confidence: Option<f64>,
    /// A known lower bound on the non-zero transition probabilities.
    #[arg(long)]
    pub pmin: Option<f64>,
    /// Sample until the bounds are at most this wide (or the budget is spent).
    #[arg(long)]
    pub epsilon: Option<f64>,
    /// The confidence bounds on T: `union` (Clopper–Pearson with a union bound over the
    /// sample count) or `mixture` (an anytime-valid mixture confidence sequence).
    #[arg(long, value_enum, default_value_t = BoundArg::Union)]
    pub bound: BoundArg,
}

/// `--bound`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum BoundArg {
    /// Clopper–Pearson at level α/(n(n+1)).
    Union,
    /// Robbins' mixture confidence sequence, valid at every n at once.
    Mixture,
}

impl From<BoundArg> for crate::compare::BoundKind {
    fn from(b: BoundArg) -> Self {
        match b {
            BoundArg::Union => Self::Union,
            BoundArg::Mixture => Self::Mixture,
        }
    }
}

impl PacArgs {
    /// `cfg` with these options (checked).
    pub(crate) fn apply(
        self,
        cfg: crate::learn::LearnConfig,
    ) -> crate::Result<crate::learn::LearnConfig> {
        let mut cfg = crate::compare::with_pac(cfg, self.confidence, self.pmin, self.epsilon)?;
        cfg.bound = self.bound.into();
        Ok(cfg)
    }
}

/// The model and what to analyse in it: the same options in every subcommand.
#[derive(Debug, clap::Args)]
pub(crate) struct ModelArgs {
    /// The model file: TOML (explicit or grid), PRISM language (.prism .pm .nm .sm .ma),
    /// DRN, DRN.gz, UMB or a PRISM explicit .tra.
    pub model: PathBuf,
    /// The LTL formula φ in Spot syntax (overrides the model's [spec]).
    #[arg(long)]
    pub spec: Option<String>,
    /// Counter bound K of det(B,K) (overrides the model's [spec]); `sweep` also takes
    /// a list `1,5,9` or a range `1..30`.
    #[arg(short = 'k', long = "k", value_name = "K", value_parser = KSpec::parse)]
    pub k: Option<KSpec>,
    /// Initial state, by name (overrides the model's), e.g. `(3,3)` or `x=1,y=2`.
    #[arg(long)]
    pub initial: Option<String>,
    /// A HOA file with the Büchi automaton B for ¬φ to use instead of kobuchi's
    /// translation (its APs must be labels of the model); checked against φ when a
    /// formula is known, else it is the specification.
    #[arg(long, value_name = "FILE.hoa")]
    pub automaton: Option<PathBuf>,
    /// A HOA file with a deterministic automaton for φ, any acceptance condition
    /// (parity, Rabin, Streett, Emerson–Lei, …): B is its complement; checked against
    /// φ when a formula is known, else it is the specification.
    #[arg(long, value_name = "FILE.hoa", conflicts_with = "automaton")]
    pub phi_automaton: Option<PathBuf>,
    /// PRISM models: values of undefined constants, e.g. `N=2,K=4`.
    #[arg(long = "const", value_name = "NAME=VALUE,...")]
    pub consts: Option<String>,
    /// PRISM and explicit models: the reward structure read as the dwell time of each
    /// choice (default: 1 per step; rates give exponential dwells).
    #[arg(long)]
    pub dwell_reward: Option<String>,
    /// The dwell law of that reward (its value, or the mean of an exponential).
    #[arg(long, value_enum, default_value = "deterministic")]
    pub dwell_dist: DwellDistArg,
    /// The model file's format (default: detected from the extension and contents).
    #[arg(long, value_parser = parse_input_format)]
    pub input_format: Option<InputFormat>,
}

/// `--dwell-dist`: how `--dwell-reward` is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum DwellDistArg {
    /// The reward is the dwell time.
    Deterministic,
    /// The reward is the mean of an exponential dwell.
    Exponential,
}

fn parse_input_format(s: &str) -> Result<InputFormat, String> {
    InputFormat::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = InputFormat::ALL.iter().map(|(n, _)| *n).collect();
        format!("expected one of {}", names.join(", "))
    })
}

impl ModelArgs {
    /// The problem these options ask for, on the product of `product`.
    pub fn problem(&self, product: ProductKind) -> crate::Result<Problem> {
        self.load(&self.request(product)?)
    }
    /// The problem of `req` (these options, perhaps with another K), its warnings shown.
    pub fn load(&self, req: &Request) -> crate::Result<Problem> {
        let problem = Problem::load(&self.model, req)?;
        for w in &problem.warnings {
            eprintln!("warning: {}: {w}", self.model.display());
        }
        Ok(problem)
    }
    /// The request these options make (`-k` must be one K).
    pub(crate) fn request(&self, product: ProductKind) -> crate::Result<Request> {
        let k = self.k.as_ref().map(KSpec::one).transpose()?;
        self.request_with_k(product, k)
    }
    /// The request these options make with the counter bound `k` in place of `-k`.
    pub(crate) fn request_with_k(
        &self,
        product: ProductKind,
        k: Option<u32>,
    ) -> crate::Result<Request> {
        Ok(Request {
            spec: self.spec.clone(),
            k,
            initial: self.initial.clone(),
            product,
            automaton: self.automaton.clone(),
            phi_automaton: self.phi_automaton.clone(),
            consts: match &self.consts {
                Some(text) => crate::problem::parse_consts(text)?,
                None => Vec::new(),
            },
            dwell_reward: self.dwell_reward.clone(),
            dwell_exponential: self.dwell_dist == DwellDistArg::Exponential,
            input_format: self.input_format,
        })
    }
}

value_enum! {
    /// `--product`: which product to work on.
    ProductArg => ProductKind {
        /// S × F.
        Full => Full,
        /// The part reachable from the initial product state.
        Reachable => Reachable,
    }
}

value_enum! {
    /// `--learner`: which phase-1 learner runs.
    LearnerArg => LearnerKind {
        /// Per-(s,a) posterior shared by all automaton states, W_p^k as a safety fixpoint.
        Shared => Shared,
        /// The paper's Algorithm 1 (Q-learning of W_p on the product).
        Paper => Paper,
    }
}

value_enum! {
    /// `--format` of the reports.
    #[derive(Default)]
    ReportFormat => crate::report::Format {
        /// Readable text.
        #[default]
        Text => Text,
        /// JSON with stable field names, numbers at full precision.
        Json => Json,
    }
}

/// What a subcommand writes and where: the same two options in every subcommand, with
/// the formats `F` of that subcommand (the reports' `text|json`, `translate`'s
/// automaton formats, `export`'s model formats).
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct OutputArgs<F>
where
    F: clap::ValueEnum + Default + Clone + Send + Sync + 'static,
{
    // No `default_value_t` here: clap's derive caches the default in a static that
    // every `F` would share.
    /// Output format (default: the first one listed).
    #[arg(long, value_enum)]
    pub format: Option<F>,
    /// Output file, written atomically (`-` or absent: standard output).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
}

impl<F> OutputArgs<F>
where
    F: clap::ValueEnum + Default + Clone + Send + Sync + 'static,
{
    /// The chosen format, or the default.
    pub fn format(&self) -> F {
        self.format.clone().unwrap_or_default()
    }
}

impl OutputArgs<ReportFormat> {
    /// Renders `report` in the chosen format and writes it to the chosen output: the
    /// one place the CLI renders a report.
    pub fn write(&self, report: &dyn crate::report::Render) -> crate::Result<()> {
        match self.format().into() {
            crate::report::Format::Json => {
                let path = self.output.as_deref();
                crate::export::write::write_output_with(path, |w| report.write_json(w))
                    .map_err(|e| crate::Error::write(path.unwrap_or(Path::new("-")), e))
            }
            f => write_out(self.output.as_deref(), &crate::report::render(report, f)),
        }
    }
    /// Whether JSON was asked for.
    pub fn json(&self) -> bool {
        self.format() == ReportFormat::Json
    }
}

/// `--seed`: the one default of every subcommand that samples.
pub(crate) const DEFAULT_SEED: u64 = 0;

/// Writes `text` to `path` atomically (`-` or none: standard output).
pub(crate) fn write_out(path: Option<&Path>, text: &str) -> crate::Result<()> {
    crate::export::write::write_output(path, text)
        .map_err(|e| crate::Error::write(path.unwrap_or(Path::new("-")), e))
}
