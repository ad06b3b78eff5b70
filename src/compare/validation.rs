//! The one validation entry point of `kobuchi validate`, `Problem.validate` and
//! `kobuchi.run`: a [`ValidateConfig`] in, a [`Validated`] out. It chooses what the
//! options ask for — one shard's part file, one run's record, the coverage of the PAC
//! guarantees, or R runs with the external policies read on the same product — and
//! checks the combinations a part file cannot hold. Rendering (reports, plots, the
//! bench line) is `report::validate`'s.

use super::coverage::{self, CoverageReport};
use super::shard::{self, Part, RunRecord, ShardSpec};
use super::{LearnConfig, LearnResult, Report, RunMetrics};
use crate::exact::analysis::Analysis;
use crate::learn::LearnerKind;
use crate::policy::{Coverage, ProductPolicy, UndefinedPolicy};
use crate::problem::Problem;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Which runs of the validation to make.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// All runs, aggregated into a report (or a coverage measurement with a confidence).
    All,
    /// The runs of one shard, as a part file (`validate --shard I/N`).
    Shard(ShardSpec),
    /// One run's record (`kobuchi.run`).
    Run(u32),
}

/// What a validation does.
#[derive(Clone, Debug)]
pub struct ValidateConfig {
    /// The phase-1 learner.
    pub learner: LearnerKind,
    /// Number of runs R of the whole validation (at least 1).
    pub runs: u32,
    /// Run r uses seeds derived from (seed, r).
    pub seed: u64,
    /// Phase-1 episode budget per run (the learner's default without).
    pub episodes: Option<u32>,
    /// `--confidence`: measure the coverage of the PAC guarantees instead.
    pub confidence: Option<f64>,
    /// `--pmin` (needs a confidence).
    pub pmin: Option<f64>,
    /// `--epsilon` (needs a confidence).
    pub epsilon: Option<f64>,
    /// `--bound`: the confidence-bound construction on T.
    pub bound: super::BoundKind,
    /// Which runs.
    pub select: Selection,
    /// Policy files learned elsewhere, read on the truth's product (`--policy`).
    pub policies: Vec<PathBuf>,
    /// The caller draws the plots of run 0 (refused with a shard).
    pub plots: bool,
}

/// An external policy read on the truth's product.
#[derive(Clone, Debug)]
pub struct LoadedPolicy {
    /// The file it was read from.
    pub file: PathBuf,
    /// The policy.
    pub policy: ProductPolicy,
    /// How its rules covered the product.
    pub coverage: Coverage,
}

/// R runs compared with the truth.
pub struct Runs {
    /// Their aggregate.
    pub report: Report,
    /// Per-run comparison, in run order.
    pub runs: Vec<RunMetrics>,
    /// The learned result of run 0 (for pictures).
    pub first: Option<LearnResult>,
    /// The external policies, in the order given.
    pub policies: Vec<LoadedPolicy>,
    /// Wall time of the runs.
    pub elapsed: Duration,
}

impl Runs {
    /// Simulated steps of all runs (phase 1 and π_tr).
    pub fn simulated_steps(&self) -> u64 {
        self.runs
            .iter()
            .map(|r| r.transitions + r.tr_transitions)
            .sum()
    }
}

/// What a validation found, by [`Selection`] and confidence.
pub enum Outcome {
    /// One shard's part file.
    Part(Part),
    /// One run's record.
    Record(RunRecord),
    /// The coverage of the PAC guarantees.
    Coverage(CoverageReport),
    /// R runs.
    Runs(Box<Runs>),
}

/// A validation with the exact analysis it compared with.
pub struct Validated {
    /// The configuration it ran.
    pub config: ValidateConfig,
    /// The exact ground truth.
    pub truth: Analysis,
    /// Wall time of the exact analysis.
    pub exact_time: Duration,
    /// What it found.
    pub outcome: Outcome,
}

/// Runs the validation `config` asks for on `problem`, computing the exact analysis
/// first; the finished runs are reported as [`crate::progress::Task::Validate`].
pub fn run(problem: &Problem, config: ValidateConfig) -> crate::Result<Validated> {
    let cfg = prepare(problem, &config)?;
    let t0 = Instant::now();
    let truth = Analysis::of(problem);
    let exact_time = t0.elapsed();
    let outcome = outcome(problem, &truth, &config, &cfg)?;
    Ok(Validated {
        config,
        truth,
        exact_time,
        outcome,
    })
}

/// [`run`] against an exact analysis of `problem` the caller already holds.
pub fn run_with(
    problem: &Problem,
    truth: &Analysis,
    config: &ValidateConfig,
) -> crate::Result<Outcome> {
    let cfg = prepare(problem, config)?;
    outcome(problem, truth, config, &cfg)
}

fn outcome(
    problem: &Problem,
    truth: &Analysis,
    config: &ValidateConfig,
    cfg: &LearnConfig,
) -> crate::Result<Outcome> {
    let (runs, seed) = (config.runs, config.seed);
    match config.select {
        Selection::Shard(s) => Ok(Outcome::Part(shard::run_shard(
            problem, truth, cfg, runs, seed, s,
        ))),
        Selection::Run(r) => {
            let mut recs = shard::run_metrics(problem, truth, cfg, seed, &[r]);
            Ok(Outcome::Record(recs.remove(0)))
        }
        Selection::All => {
            let (smdp, aut) = (&problem.smdp, problem.dkcba());
            if let Some(rs) = coverage::coverage_runs(smdp, aut, truth, cfg, runs, seed, 1.0) {
                let rep = CoverageReport::new(&smdp.name, cfg, truth, &rs, 1.0);
                return Ok(Outcome::Coverage(rep));
            }
            let policies = load_policies(problem, truth, &config.policies)?;
            let t1 = Instant::now();
            let (metrics, first) = super::validate_runs(smdp, aut, truth, cfg, runs, seed);
            let elapsed = t1.elapsed();
            Ok(Outcome::Runs(Box::new(Runs {
                report: Report::new(&smdp.name, config.learner, truth, &metrics, seed),
                runs: metrics,
                first,
                policies,
                elapsed,
            })))
        }
    }
}

/// The external policies, each read on `truth`'s product (undefined states an error).
fn load_policies(
    problem: &Problem,
    truth: &Analysis,
    files: &[PathBuf],
) -> crate::Result<Vec<LoadedPolicy>> {
    files
        .iter()
        .map(|file| {
            let (policy, coverage) =
                crate::policy::load(file, None, problem, &truth.product, UndefinedPolicy::Error)
                    .map_err(|e| e.for_option("--policy"))?;
            Ok(LoadedPolicy {
                file: file.clone(),
                policy,
                coverage,
            })
        })
        .collect()
}

/// The learner configuration of `config`, checked: the run count, the PAC options, and
/// the options a part file or a single record cannot hold (they carry per-run figures
/// only).
fn prepare(problem: &Problem, config: &ValidateConfig) -> crate::Result<LearnConfig> {
    if config.runs == 0 {
        return Err(crate::Error::Input("--runs must be at least 1".into()));
    }
    let cfg = super::config(problem, config.learner, config.episodes);
    let mut cfg = super::with_pac(cfg, config.confidence, config.pmin, config.epsilon)?;
    cfg.bound = config.bound;
    if config.select == Selection::All {
        return Ok(cfg);
    }
    let unsupported = |what: &str| {
        Err(crate::Error::Input(format!(
            "--shard does not support {what} (a part file holds the runs' figures only; run it unsharded)"
        )))
    };
    if config.confidence.is_some() {
        return unsupported("--confidence (the coverage of the PAC guarantees)");
    }
    if !config.policies.is_empty() {
        return unsupported("--policy");
    }
    if config.plots {
        return unsupported("--plots");
    }
    Ok(cfg)
}
