//! The learning corpus (benches/corpus/corpus.toml, issue 21), its fast part in CI: every
//! small entry is a non-trivial bounded problem as its manifest says, and on the
//! held-out half the default learner finds W_p exactly and never reports a learned
//! policy better than the optimum. Seeds 101.. here; benches/corpus/run.py reports the
//! full table (seeds 1.. by default). Entries from stormpy's example files need the
//! oracle venv (tests/common/oracle.rs) and are skipped without it.

#[path = "common/bin.rs"]
mod bin;
#[path = "common/oracle.rs"]
mod oracle;

use bin::{crate_dir, json_of as json};
use std::path::PathBuf;

#[derive(serde::Deserialize)]
struct Manifest {
    model: Vec<Entry>,
}

#[derive(serde::Deserialize)]
struct Entry {
    name: String,
    path: String,
    spec: String,
    k: u32,
    split: String,
    #[serde(default)]
    size: Option<String>,
}

fn manifest() -> Vec<Entry> {
    let text = std::fs::read_to_string(crate_dir().join("benches/corpus/corpus.toml")).unwrap();
    toml::from_str::<Manifest>(&text).unwrap().model
}

/// stormpy's example files, from the oracle venv's interpreter.
fn stormpy_files() -> Option<PathBuf> {
    let py = oracle::python("stormpy")?;
    Some(oracle::stormpy_examples(&py))
}

/// The model file of `e`, or None when it lives in stormpy's examples and there is no venv.
fn resolve(e: &Entry, stormpy: &Option<PathBuf>) -> Option<String> {
    let p = if let Some(rest) = e.path.strip_prefix("repo:") {
        crate_dir().join(rest)
    } else if let Some(rest) = e.path.strip_prefix("stormpy:") {
        stormpy.as_ref()?.join(rest)
    } else {
        crate_dir().join("benches/corpus").join(&e.path)
    };
    Some(p.display().to_string())
}

fn small(e: &Entry) -> bool {
    e.size.as_deref().unwrap_or("small") == "small"
}

#[test]
fn the_manifest_is_split_in_halves_of_distinct_models() {
    let m = manifest();
    let mut names: Vec<&str> = m.iter().map(|e| e.name.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), m.len(), "model names are unique");
    assert!(m.len() >= 30, "at least 30 models (issue 21), {}", m.len());
    let held = m.iter().filter(|e| e.split == "held-out").count();
    let tune = m.iter().filter(|e| e.split == "tune").count();
    assert_eq!(held + tune, m.len(), "split is tune or held-out");
    assert!(
        held.abs_diff(tune) <= 1,
        "halves: {held} held out, {tune} tune"
    );
}

/// Each small entry loads, and its exact Pr_max at the initial state is in (0, 1] — with
/// an empty winning region the learner would have nothing to find.
#[test]
fn every_small_entry_is_a_nontrivial_bounded_problem() {
    let stormpy = stormpy_files();
    for e in manifest().iter().filter(|e| small(e)) {
        let Some(path) = resolve(e, &stormpy) else {
            continue;
        };
        let k = e.k.to_string();
        let v = json(&[
            "check", &path, "--spec", &e.spec, "-k", &k, "--format", "json",
        ]);
        let p = v["initial"]["sat_prob"].as_f64().unwrap();
        assert!(p > 0.0 && p <= 1.0, "{}: Pr_max = {p}", e.name);
    }
}

/// The held-out half, 4 runs each at seeds 101..104: W_p^k = W_p in at least 99 % of the
/// runs (issue 21's target; the learner was never tuned on these models), and a learned
/// policy's exact value never exceeds the optimum.
#[test]
fn the_shared_learner_finds_wp_on_the_held_out_half() {
    let stormpy = stormpy_files();
    let (mut runs, mut exact, mut optimal) = (0u64, 0u64, 0u64);
    for e in manifest()
        .iter()
        .filter(|e| small(e) && e.split == "held-out")
    {
        let Some(path) = resolve(e, &stormpy) else {
            continue;
        };
        let k = e.k.to_string();
        let v = json(&[
            "validate", &path, "--spec", &e.spec, "-k", &k, "--runs", "4", "--seed", "101",
            "--format", "json",
        ]);
        runs += v["runs"].as_u64().unwrap();
        exact += v["converged_runs"].as_u64().unwrap();
        let within = &v["sat_prob"]["optimal_within"][0];
        assert_eq!(within["epsilon"].as_f64(), Some(1e-6), "{}", e.name);
        optimal += within["runs"].as_u64().unwrap();
        let opt = v["sat_prob"]["optimal"].as_f64().unwrap();
        let best = v["sat_prob"]["learned_median"].as_f64().unwrap();
        assert!(
            best <= opt + 1e-9,
            "{}: learned {best} > optimal {opt}",
            e.name
        );
    }
    println!("held-out: W_p exact in {exact}/{runs} runs, optimal within 1e-6 in {optimal}/{runs}");
    assert!(runs > 0);
    assert!(100 * exact >= 99 * runs, "W_p exact in {exact}/{runs} runs");
}
