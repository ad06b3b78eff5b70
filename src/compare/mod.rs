//! COMPARISON stage: learned versus exact (coincidence ratio, satisfaction probability
//! and risk of the learned policy evaluated exactly). Owner: learning.
//!
//! [`validate`] runs R independent learners in parallel (rayon; run r draws from seeds
//! derived from (seed, r) only, so the result is the same for any thread count) and
//! compares each with the exact analysis of the true model ([`truth`]).

pub mod coverage;
pub mod metrics;
pub mod plot;
pub mod report;
pub mod shard;
pub mod sweep_plot;
pub mod validation;

pub use metrics::RunMetrics;
pub use report::Report;

use crate::automata::dkcba::Dkcba;
use crate::exact::analysis::Analysis;
/// The confidence-bound construction a [`crate::learn::LearnConfig`] selects (`--bound`).
pub use crate::learn::interval::BoundKind;
use crate::learn::{self, LearnConfig, LearnResult, LearnerKind, ProductKind};
use crate::problem::Problem;
use crate::smdp::Smdp;
use crate::smdp::sim::ModelSimulator;
use fixedbitset::FixedBitSet;
use rayon::prelude::*;

/// splitmix64: a seed per (seed, run, stream), independent of scheduling.
pub(crate) fn derive_seed(seed: u64, run: u64, stream: u64) -> u64 {
    let mut z =
        seed ^ run.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One learning run with seeds derived from (`seed`, `run`), on the states `truth` uses.
pub fn learn_run(
    smdp: &Smdp,
    aut: &Dkcba,
    truth: &Analysis,
    cfg: &LearnConfig,
    seed: u64,
    run: u64,
    progress: &mut dyn FnMut(learn::Progress),
) -> LearnResult {
    truth_run(smdp, aut, truth, cfg, (seed, run), progress).0
}

/// [`learn_run`], handing back the run's simulator too (for certification).
pub(crate) fn truth_run(
    smdp: &Smdp,
    aut: &Dkcba,
    truth: &Analysis,
    cfg: &LearnConfig,
    (seed, run): (u64, u64),
    progress: &mut dyn FnMut(learn::Progress),
) -> (LearnResult, ModelSimulator) {
    let usable =
        |s: u32, q: u32| truth.contains(crate::smdp::StateId(s), crate::automata::AutState(q));
    let usable: Option<&dyn Fn(u32, u32) -> bool> = match truth.kind {
        ProductKind::Full => None,
        ProductKind::Reachable => Some(&usable),
    };
    seeded_sim_run(smdp, aut, usable, cfg, seed, run, progress)
}

/// The learning run `kobuchi learn` makes — run 0 of `seed` on `problem`'s product kind
/// (the reachable product is built only to hand the learner its state set) — followed by
/// `learn::pac::certify` on the same simulator: the figures of `kobuchi learn
/// --confidence` (no certificate without `cfg.confidence`).
pub fn learn_problem_certified(
    problem: &Problem,
    cfg: &LearnConfig,
    seed: u64,
    progress: &mut dyn FnMut(learn::Progress),
) -> (LearnResult, Option<learn::pac::Certificate>) {
    let (res, mut sim) = problem_run(problem, cfg, seed, progress);
    let cert = learn::pac::certify(&mut sim, &res, cfg, 1.0);
    (res, cert)
}

/// `cfg` with the PAC options of `--confidence`, `--pmin`, `--epsilon`, checked:
/// confidence in (0, 1), p_min in (0, 1], ε > 0; p_min and ε need a confidence.
pub fn with_pac(
    mut cfg: LearnConfig,
    confidence: Option<f64>,
    pmin: Option<f64>,
    epsilon: Option<f64>,
) -> crate::Result<LearnConfig> {
    let bad = |m: &str| Err(crate::Error::Input(m.to_string()));
    if confidence.is_some_and(|c| !(c > 0.0 && c < 1.0)) {
        return bad("--confidence must lie strictly between 0 and 1 (e.g. 0.99)");
    }
    if pmin.is_some_and(|p| !(p > 0.0 && p <= 1.0)) {
        return bad("--pmin must lie in (0, 1]");
    }
    if epsilon.is_some_and(|e| !(e > 0.0 && e.is_finite())) {
        return bad("--epsilon must be positive");
    }
    if confidence.is_none() && (pmin.is_some() || epsilon.is_some()) {
        return bad("--pmin and --epsilon need --confidence");
    }
    cfg.confidence = confidence;
    cfg.pmin = pmin;
    cfg.epsilon = epsilon;
    Ok(cfg)
}

fn problem_run(
    problem: &Problem,
    cfg: &LearnConfig,
    seed: u64,
    progress: &mut dyn FnMut(learn::Progress),
) -> (LearnResult, ModelSimulator) {
    let (smdp, aut) = (&problem.smdp, problem.dkcba());
    match problem.product {
        ProductKind::Full => seeded_sim_run(smdp, aut, None, cfg, seed, 0, progress),
        ProductKind::Reachable => {
            let p = crate::product::build::reachable(smdp, aut);
            let nq = aut.num_states() as u32;
            let mut allowed = FixedBitSet::with_capacity(smdp.num_states() * nq as usize);
            for i in p.states() {
                allowed.insert((p.model_state[i] * nq + p.aut_state[i]) as usize);
            }
            let keep = |s: u32, q: u32| allowed.contains((s * nq + q) as usize);
            seeded_sim_run(smdp, aut, Some(&keep), cfg, seed, 0, progress)
        }
    }
}

/// A seeded run that hands back its simulator (for certification).
fn seeded_sim_run(
    smdp: &Smdp,
    aut: &Dkcba,
    usable: Option<&dyn Fn(u32, u32) -> bool>,
    cfg: &LearnConfig,
    seed: u64,
    run: u64,
    progress: &mut dyn FnMut(learn::Progress),
) -> (LearnResult, ModelSimulator) {
    let mut sim = ModelSimulator::new(smdp.clone(), derive_seed(seed, run, 0));
    let mut cfg = cfg.clone();
    cfg.seed = derive_seed(seed, run, 1);
    let res = learn::learn(&mut sim, aut, usable, &cfg, progress);
    (res, sim)
}

/// The learner configuration of `problem` (its risk measure and discount), with the
/// episode budget when given.
pub fn config(problem: &Problem, learner: LearnerKind, episodes: Option<u32>) -> LearnConfig {
    let mut cfg = LearnConfig::for_settings(learner, &problem.settings);
    if let Some(n) = episodes {
        cfg.episodes = n;
    }
    cfg
}

/// All runs of a validation, in run order.
pub struct Validation {
    /// The exact ground truth.
    pub truth: Analysis,
    /// Per-run comparison.
    pub runs: Vec<RunMetrics>,
    /// The learned result of run 0 (for pictures).
    pub first: Option<LearnResult>,
}

/// Runs `runs` learners in parallel and compares each with `truth`. `tick` is called
/// once per finished run (from any thread).
pub fn validate(
    smdp: &Smdp,
    aut: &Dkcba,
    truth: Analysis,
    cfg: &LearnConfig,
    runs: u32,
    seed: u64,
    tick: &(dyn Fn() + Sync),
) -> Validation {
    let (runs, first) = validate_runs(smdp, aut, &truth, cfg, runs, seed, tick);
    Validation { truth, runs, first }
}

/// [`validate`] on a borrowed truth: the per-run comparisons in run order and the
/// learned result of run 0.
pub(crate) fn validate_runs(
    smdp: &Smdp,
    aut: &Dkcba,
    truth: &Analysis,
    cfg: &LearnConfig,
    runs: u32,
    seed: u64,
    tick: &(dyn Fn() + Sync),
) -> (Vec<RunMetrics>, Option<LearnResult>) {
    let results: Vec<(RunMetrics, Option<LearnResult>)> = (0..runs)
        .into_par_iter()
        .map(|r| {
            let res = learn_run(smdp, aut, truth, cfg, seed, r as u64, &mut |_| {});
            let m = metrics::compare(smdp, truth, &res, cfg);
            tick();
            (m, (r == 0).then_some(res))
        })
        .collect();
    let mut first = None;
    let mut out = Vec::with_capacity(results.len());
    for (m, r) in results {
        if r.is_some() {
            first = r;
        }
        out.push(m);
    }
    (out, first)
}
