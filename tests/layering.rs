//! Sanity check of the one-way data flow (formula → automaton → product → problem →
//! exact | learn → compare → crosscheck → report → export, with the graph routines and
//! the progress events below all): a stage's source may refer only to stages before it. `cli`
//! drives everything; `exact` and `learn` are siblings and must not see each other —
//! the learner never gets the exact answer.

use std::fs;
use std::path::Path;

/// Stages in data-flow order: each may use the stages before it, except that `exact`
/// and `learn` are siblings that never see each other (the learner never gets the
/// exact answer). Model readers (`prism`, `formats`) feed the model stage's exchange
/// type; `problem` bundles what a subcommand loads; `policy` reads policies against a
/// problem's product and builds the chains they induce.
const ORDER: &[&str] = &[
    "ids",
    "graph",
    "diag",
    "progress",
    "ltl",
    "automata",
    "smdp",
    "prism",
    "formats",
    "product",
    "problem",
    "policy",
    "exact",
    "learn",
    "compare",
    "crosscheck",
    "report",
    "export",
];

/// Pairs (stage, stage it must not use) beyond the order.
const SIBLINGS: &[(&str, &str)] = &[("exact", "learn"), ("learn", "exact")];

/// The stages `stage` may use.
fn allowed(stage: &str) -> Vec<&'static str> {
    let at = ORDER.iter().position(|s| *s == stage).expect("a stage");
    ORDER[..at]
        .iter()
        .copied()
        .filter(|u| !SIBLINGS.contains(&(stage, u)))
        .collect()
}

/// What the CLI may call: the loader, the facades, the reports, the renderers. It
/// never reaches into an analysis or a learner (Storm's storm-cli rule: parse, call,
/// render).
const CLI_MAY_USE: &[&str] = &[
    "Error",
    "IoOp",
    "Result",
    "diag",
    "ltl::parse",
    "ltl::Formula",
    "automata::pipeline",
    "automata::counting::MAX_K",
    "problem",
    // The one policy reader (every format, located errors).
    "policy::load",
    "product::ProductKind",
    "exact::analysis",
    "learn::LearnerKind",
    // The learner's configuration value (Storm's Environment): the CLI fills it in.
    "learn::LearnConfig",
    // The stages' progress events, drawn only on a terminal (cli::progress).
    "progress",
    "learn::ProductKind",
    "compare",
    "report",
    "export",
];

/// The stages and the CLI: every top-level module of the crate.
fn stages() -> impl Iterator<Item = &'static str> {
    ORDER.iter().copied().chain(["cli"])
}

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Stages named as `crate::<stage>` in `text`, also inside `use crate::{a, b::c}` groups
/// (comments included: a doc link to a downstream stage is a dependency too).
fn referenced(text: &str) -> Vec<&'static str> {
    let mut heads: Vec<String> = Vec::new();
    for (i, _) in text.match_indices("crate::") {
        let rest = &text[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let body = &group[..group.find('}').unwrap_or(group.len())];
            heads.extend(body.split(',').map(|p| head(p.trim())));
        } else {
            heads.push(head(rest));
        }
    }
    stages().filter(|s| heads.iter().any(|h| h == s)).collect()
}

fn head(path: &str) -> String {
    path.chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

#[test]
fn stages_only_use_upstream_stages() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut violations = Vec::new();
    for &stage in ORDER {
        let allowed = allowed(stage);
        let mut files = Vec::new();
        let dir = src.join(stage);
        if dir.is_dir() {
            sources(&dir, &mut files);
        }
        let single = src.join(format!("{stage}.rs"));
        if single.is_file() {
            files.push(single);
        }
        assert!(!files.is_empty(), "stage {stage} has no source under src/");
        for file in files {
            let text = fs::read_to_string(&file).unwrap();
            for used in referenced(&text) {
                if used != stage && !allowed.contains(&used) {
                    violations.push(format!("{} uses crate::{used}", file.display()));
                }
            }
        }
    }
    assert!(
        violations.is_empty(),
        "layering violations:\n{}",
        violations.join("\n")
    );
}

/// Every `crate::…` path in `text`, groups expanded (`crate::{a::b, c::{d, e}}` gives
/// `a::b`, `c::d`, `c::e`).
fn crate_paths(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices("crate::") {
        expand("", &text[i + "crate::".len()..], &mut out);
    }
    out
}

/// The paths of one use tree starting at `rest`, each prefixed with `prefix`.
fn expand(prefix: &str, rest: &str, out: &mut Vec<String>) {
    let path: String = rest
        .chars()
        .take_while(|&c| c.is_alphanumeric() || c == '_' || c == ':')
        .collect();
    let after = &rest[path.len()..];
    let full = format!("{prefix}{path}");
    if let Some(group) = after.strip_prefix('{') {
        let mut depth = 0;
        let mut start = 0;
        let mut end = group.len();
        let mut members = Vec::new();
        for (k, c) in group.char_indices() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => {
                    end = k;
                    break;
                }
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    members.push(&group[start..k]);
                    start = k + 1;
                }
                _ => {}
            }
        }
        members.push(&group[start..end]);
        for m in members {
            let m = m.trim();
            if !m.is_empty() {
                expand(&full, m, out);
            }
        }
    } else {
        out.push(full.trim_end_matches(':').to_string());
    }
}

#[test]
fn the_cli_only_parses_calls_and_renders() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cli");
    let mut files = Vec::new();
    sources(&dir, &mut files);
    let mut violations = Vec::new();
    for file in files {
        let text = fs::read_to_string(&file).unwrap();
        for path in crate_paths(&text) {
            let allowed = CLI_MAY_USE
                .iter()
                .any(|a| path == *a || path.starts_with(&format!("{a}::")));
            if !allowed && !path.starts_with("cli") {
                violations.push(format!("{} uses crate::{path}", file.display()));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "the CLI reaches into the library's internals:\n{}",
        violations.join("\n")
    );
}

/// The library reports progress as events; only the CLI draws them (indicatif).
#[test]
fn only_the_cli_draws_progress() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let cli = src.join("cli");
    let bad: Vec<String> = files
        .iter()
        .filter(|f| !f.starts_with(&cli))
        .filter(|f| fs::read_to_string(f).unwrap().contains("indicatif"))
        .map(|f| f.display().to_string())
        .collect();
    assert!(bad.is_empty(), "indicatif outside src/cli: {bad:?}");
}

#[test]
fn tests_and_benches_use_the_library_not_the_cli() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for d in ["tests", "benches"] {
        sources(&root.join(d), &mut files);
    }
    let bad: Vec<String> = files
        .iter()
        .filter(|f| {
            let t = fs::read_to_string(f).unwrap();
            t.contains(&["kobuchi", "::cli::"].concat())
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(bad.is_empty(), "import the CLI: {bad:?}");
}

#[test]
fn the_rule_catches_a_downstream_use() {
    // The checker itself must see a downstream reference in both spellings.
    assert_eq!(referenced("use crate::exact::winning;"), vec!["exact"]);
    assert_eq!(
        referenced("use crate::{ltl::Formula, automata}; x"),
        vec!["ltl", "automata"]
    );
    assert_eq!(referenced("crate::learn::bayes::Dirichlet"), vec!["learn"]);
    assert_eq!(
        crate_paths("use crate::{exact::reach, problem::{Problem, Request}}; crate::learn::x"),
        vec![
            "exact::reach",
            "problem::Problem",
            "problem::Request",
            "learn::x"
        ]
    );
}
