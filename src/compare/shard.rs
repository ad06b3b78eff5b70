//! Validation spread over processes or machines: `validate --shard I/N` runs its share
//! of the runs — run r when r mod N = I, each with the seeds derived from (seed, r) as
//! in the unsharded run — and writes a [`Part`]: the per-run metrics with the figures
//! of the exact analysis the report needs. [`merge`] checks that the parts belong to
//! one validation (same model, learner, seed, runs, configuration and truth; every
//! shard once) and aggregates all runs in run order with the one aggregation,
//! [`Report::aggregate`], so the merged report is byte-identical to the unsharded one.

use super::metrics::{self, RunMetrics};
use super::report::{Report, TruthFigures};
use super::{LearnConfig, learn_run};
use crate::diag::{Diagnostic, Span};
use crate::exact::analysis::Analysis;
use crate::learn::LearnerKind;
use crate::problem::Problem;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The format tag of a part file.
pub const PART_FORMAT: &str = "kobuchi-validate-part/2";

/// `I/N`: shard I of N (0 ≤ I < N).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShardSpec {
    /// I.
    pub index: u32,
    /// N.
    pub count: u32,
}

impl ShardSpec {
    /// Parses `I/N`.
    pub fn parse(s: &str) -> Result<ShardSpec, String> {
        let bad = || format!("`{s}`: expected I/N with 0 ≤ I < N, e.g. 0/5");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u32, u32) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index >= count {
            return Err(bad());
        }
        Ok(ShardSpec { index, count })
    }
    /// The runs of this shard among `runs`.
    pub fn runs(&self, runs: u32) -> Vec<u32> {
        (self.index..runs).step_by(self.count as usize).collect()
    }
}

/// One run of a part.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run's index r.
    pub run: u32,
    /// Its comparison with the truth.
    pub metrics: RunMetrics,
}

/// A part file: the runs of one shard.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// [`PART_FORMAT`].
    pub format: String,
    /// The model's name.
    pub model: String,
    /// The learner.
    pub learner: LearnerKind,
    /// The seed.
    pub seed: u64,
    /// Runs of the whole validation.
    pub runs: u32,
    /// I.
    pub shard: u32,
    /// N.
    pub shards: u32,
    /// The learner configuration, as text (parts of one validation have the same).
    pub config: String,
    /// The exact analysis' figures the report needs.
    pub truth: TruthFigures,
    /// The runs of this shard, in run order.
    pub results: Vec<RunRecord>,
}

/// Runs `which` (run indices) in parallel, each compared with `truth`, in the given order.
pub fn run_metrics(
    problem: &Problem,
    truth: &Analysis,
    cfg: &LearnConfig,
    seed: u64,
    which: &[u32],
) -> Vec<RunRecord> {
    let (smdp, aut) = (&problem.smdp, problem.dkcba());
    super::par_runs(which, |r| {
        let res = learn_run(smdp, aut, truth, cfg, seed, r as u64);
        RunRecord {
            run: r,
            metrics: metrics::compare(smdp, aut, truth, &res),
        }
    })
}

/// The part of shard `shard` of a validation of `runs` runs.
pub fn run_shard(
    problem: &Problem,
    truth: &Analysis,
    cfg: &LearnConfig,
    runs: u32,
    seed: u64,
    shard: ShardSpec,
) -> Part {
    Part {
        format: PART_FORMAT.to_string(),
        model: problem.smdp.name.clone(),
        learner: cfg.learner,
        seed,
        runs,
        shard: shard.index,
        shards: shard.count,
        config: format!("{cfg:?}"),
        truth: TruthFigures::of(truth),
        results: run_metrics(problem, truth, cfg, seed, &shard.runs(runs)),
    }
}

/// The part files at `paths` read back, each with its name (the path as given), with
/// located errors.
pub fn read_parts(paths: &[PathBuf]) -> crate::Result<Vec<(String, Part)>> {
    paths
        .iter()
        .map(|path| {
            let text = std::fs::read_to_string(path).map_err(|e| crate::Error::read(path, e))?;
            let name = path.display().to_string();
            let part = parse_part(&name, &text)?;
            Ok((name, part))
        })
        .collect()
}

/// A part file's text read back, with located errors.
pub fn parse_part(name: &str, text: &str) -> crate::Result<Part> {
    let part: Part = serde_json::from_str(text).map_err(|e| {
        let at = offset(text, e.line(), e.column());
        Diagnostic::new(name, text, Span::point(at), "not a validate part file")
            .expected([format!(
                "the JSON of `kobuchi validate --shard` ({PART_FORMAT})"
            )])
            .found(e.to_string())
    })?;
    if part.format != PART_FORMAT {
        let at = text.find(&part.format).unwrap_or(0);
        return Err(Diagnostic::new(
            name,
            text,
            Span::new(at, at + part.format.len()),
            "unknown part format",
        )
        .expected([PART_FORMAT.to_string()])
        .found(part.format.clone())
        .into());
    }
    Ok(part)
}

/// The byte offset of 1-based (`line`, `column`) in `text`.
fn offset(text: &str, line: usize, column: usize) -> usize {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    (start + column.saturating_sub(1)).min(text.len())
}

/// The report of the whole validation from its parts (`(file name, part)`).
pub fn merge(parts: &[(String, Part)]) -> crate::Result<Report> {
    let Some((_, first)) = parts.first() else {
        return Err(crate::Error::Input("merge: no part files given".into()));
    };
    let mut seen = vec![None::<&str>; first.shards as usize];
    for (name, p) in parts {
        let differs = |what: &str| {
            crate::Error::Input(format!(
                "{name}: its {what} differs from {}'s: the parts are not of one validation",
                parts[0].0
            ))
        };
        if p.model != first.model {
            return Err(differs("model"));
        }
        if p.learner != first.learner {
            return Err(differs("learner"));
        }
        if p.seed != first.seed {
            return Err(differs("seed"));
        }
        if p.runs != first.runs {
            return Err(differs("number of runs"));
        }
        if p.shards != first.shards {
            return Err(differs("number of shards"));
        }
        if p.config != first.config {
            return Err(differs("learner configuration"));
        }
        if p.truth != first.truth {
            return Err(differs("exact analysis"));
        }
        let want = ShardSpec {
            index: p.shard,
            count: p.shards,
        };
        let want = want.runs(p.runs);
        let got: Vec<u32> = p.results.iter().map(|r| r.run).collect();
        if p.shard >= p.shards || got != want {
            return Err(crate::Error::Input(format!(
                "{name}: shard {}/{} should hold runs {want:?}, it holds {got:?}",
                p.shard, p.shards
            )));
        }
        if let Some(other) = seen[p.shard as usize].replace(name) {
            return Err(crate::Error::Input(format!(
                "{name}: shard {}/{} is also {other}",
                p.shard, p.shards
            )));
        }
    }
    if let Some(i) = seen.iter().position(Option::is_none) {
        return Err(crate::Error::Input(format!(
            "merge: shard {i}/{} is missing",
            first.shards
        )));
    }
    let mut runs: Vec<&RunRecord> = parts.iter().flat_map(|(_, p)| &p.results).collect();
    runs.sort_by_key(|r| r.run);
    let metrics: Vec<RunMetrics> = runs.into_iter().map(|r| r.metrics.clone()).collect();
    Ok(Report::aggregate(
        &first.model,
        first.learner,
        &first.truth,
        &metrics,
        first.seed,
    ))
}

/// f64 fields that may be NaN or infinite: written as `null`, `"inf"`, `"-inf"` (JSON
/// has no such numbers), read back to the same value.
pub(crate) mod nonfinite {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_nan() {
            s.serialize_none()
        } else if v.is_infinite() {
            s.serialize_str(if *v > 0.0 { "inf" } else { "-inf" })
        } else {
            s.serialize_f64(*v)
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Num(f64),
        Text(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        match Option::<Repr>::deserialize(d)? {
            None => Ok(f64::NAN),
            Some(Repr::Num(x)) => Ok(x),
            Some(Repr::Text(t)) if t == "inf" => Ok(f64::INFINITY),
            Some(Repr::Text(t)) if t == "-inf" => Ok(f64::NEG_INFINITY),
            Some(Repr::Text(t)) => Err(serde::de::Error::custom(format!(
                "`{t}`: expected a number, null, \"inf\" or \"-inf\""
            ))),
        }
    }
}
