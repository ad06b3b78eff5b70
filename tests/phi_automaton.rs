//! `--phi-automaton`: deterministic automata for φ with any acceptance condition,
//! complemented in-crate, checked with Spot 2.13 as the language oracle.
//!
//! Spot writes, for every formula of the corpora, deterministic automata for φ in
//! several acceptance conditions (parity in its four variants, state- and
//! transition-based, generic Emerson–Lei, generalised Rabin and Streett, complete
//! and incomplete); kobuchi reads each with `parse_phi_hoa` and Spot checks that
//! kobuchi's B is equivalent to ¬φ and its automaton for L(D) to φ. Without the
//! venv the test prints "skipped: no oracle" (unless `KOBUCHI_REQUIRE_ORACLES=1`).

#[path = "common/oracle.rs"]
mod oracle;

use kobuchi::automata::hoa::parse_phi_hoa;
use kobuchi::export::hoa::nba_to_hoa;
use kobuchi::ltl::parse::parse_lines;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every formula of the corpora, in Spot syntax.
fn corpus() -> Vec<String> {
    let mut out = Vec::new();
    for file in [
        "formulas/base.ltl",
        "formulas/paper.ltl",
        "formulas/regressions.ltl",
        "formulas/literature/dac.ltl",
        "formulas/literature/eh.ltl",
        "formulas/literature/sb.ltl",
    ] {
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        for (_, f) in parse_lines(file, &text) {
            out.push(f.unwrap_or_else(|d| panic!("{d}")).to_spot());
        }
    }
    out
}

/// Reads formulas (JSON strings, one a line) and prints `[i, variant, hoa]` for every
/// deterministic automaton Spot builds for each, in every variant; each is checked
/// equivalent to its formula here, so the inputs are right by Spot's own account.
const GENERATE: &str = r#"
import sys, json, spot
def det(f, *opts):
    return spot.translate(f, 'deterministic', *opts)
def par(kind, style, *opts):
    return lambda f: spot.change_parity(det(f, 'parity', *opts), kind, style)
variants = [
    ("parity min even", par(spot.parity_kind_min, spot.parity_style_even)),
    ("parity min odd", par(spot.parity_kind_min, spot.parity_style_odd)),
    ("parity max even", par(spot.parity_kind_max, spot.parity_style_even)),
    ("parity max odd", par(spot.parity_kind_max, spot.parity_style_odd, 'complete')),
    ("parity state-based", lambda f: det(f, 'parity', 'sbacc')),
    ("generic", lambda f: det(f, 'generic')),
    ("generic complete", lambda f: det(f, 'generic', 'complete')),
    ("generalised Rabin", lambda f: spot.to_generalized_rabin(det(f, 'generic'))),
    ("generalised Streett", lambda f: spot.to_generalized_streett(det(f, 'generic'))),
    ("Büchi", lambda f: det(f, 'generic', 'sbacc')),
]
n = 0
for i, line in enumerate(sys.stdin):
    f = spot.formula(json.loads(line))
    for name, make in variants:
        a = make(f)
        if not a.is_deterministic():
            continue
        assert spot.are_equivalent(a, f), (str(f), name)
        print(json.dumps([i, name, a.to_str('hoa')]))
        n += 1
print(json.dumps(["done", n]))
"#;

/// Reads `[formula, negated?, hoa]` lines and prints the indices of the automata that
/// are not equivalent to the formula (negated: to its negation).
const CHECK: &str = r#"
import sys, json, spot
bad = []
n = 0
for i, line in enumerate(sys.stdin):
    f, negated, hoa = json.loads(line)
    f = spot.formula(f)
    if negated:
        f = spot.formula.Not(f)
    a = spot.automaton(hoa)
    if not spot.are_equivalent(a, f):
        bad.append([i, str(f)])
    n += 1
print(json.dumps({"checked": n, "bad": bad}))
"#;

fn python_lines(py: &PathBuf, script: &str, input: &[String]) -> Vec<String> {
    let mut child = Command::new(py)
        .args(["-c", script])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("python starts");
    {
        let mut stdin = child.stdin.take().expect("stdin");
        for line in input {
            writeln!(stdin, "{line}").expect("write to python");
        }
    }
    let out = child.wait_with_output().expect("python runs");
    assert!(out.status.success(), "python failed");
    String::from_utf8(out.stdout)
        .expect("utf-8")
        .lines()
        .map(str::to_string)
        .collect()
}

/// Spot's verdicts on `(formula, negated, hoa)` triples: the failing ones.
fn spot_equivalence(py: &PathBuf, items: &[(String, bool, String)]) -> Vec<(usize, String)> {
    let input: Vec<String> = items
        .iter()
        .map(|t| serde_json::to_string(t).unwrap())
        .collect();
    let out = python_lines(py, CHECK, &input);
    let answer: serde_json::Value = serde_json::from_str(out.last().expect("answer")).unwrap();
    assert_eq!(answer["checked"].as_u64(), Some(items.len() as u64));
    serde_json::from_value(answer["bad"].clone()).unwrap()
}

#[test]
fn spot_automata_for_phi_complement_to_not_phi() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let formulas = corpus();
    let input: Vec<String> = formulas
        .iter()
        .map(|f| serde_json::to_string(f).unwrap())
        .collect();
    let lines = python_lines(&py, GENERATE, &input);
    let (last, automata) = lines.split_last().expect("output");
    let total: (String, usize) = serde_json::from_str(last).unwrap();
    assert_eq!(total.1, automata.len());
    let mut items = Vec::new();
    let mut variants = std::collections::BTreeMap::<String, usize>::new();
    let mut completed = 0;
    for line in automata {
        let (i, variant, hoa): (usize, String, String) = serde_json::from_str(line).unwrap();
        let name = format!("formula {} ({}), {variant}", i + 1, formulas[i]);
        let a = parse_phi_hoa(&name, &hoa, None).unwrap_or_else(|d| panic!("{d}"));
        *variants.entry(variant).or_default() += 1;
        completed += usize::from(a.info.completed);
        items.push((formulas[i].clone(), true, nba_to_hoa(&a.negation, &name)));
        items.push((formulas[i].clone(), false, nba_to_hoa(&a.positive, &name)));
    }
    // Every variant occurs on most of the corpus, and some automata are incomplete.
    assert!(variants.len() == 10, "{variants:?}");
    assert!(variants.values().all(|&n| n >= 40), "{variants:?}");
    assert!(completed >= 20, "only {completed} incomplete automata");
    let bad = spot_equivalence(&py, &items);
    let shown: Vec<String> = bad
        .iter()
        .take(10)
        .map(|(j, f)| format!("  {} not equivalent to {f}", items[*j].2))
        .collect();
    assert!(
        bad.is_empty(),
        "{} of {} automata wrong:\n{}",
        bad.len(),
        items.len(),
        shown.join("\n")
    );
    println!(
        "{} automata of {} formulas: {variants:?}",
        automata.len(),
        formulas.len()
    );
}
