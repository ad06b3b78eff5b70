//! `--phi-automaton`: deterministic automata for φ with any acceptance condition,
//! complemented in-crate, checked with Spot 2.13 as the language oracle.
//!
//! Spot writes, for every formula of the corpora, deterministic automata for φ in
//! several acceptance conditions (parity in its four variants, state- and
//! transition-based, generic Emerson–Lei, generalised Rabin and Streett, complete
//! and incomplete); kobuchi reads each with `parse_phi_hoa` and Spot checks that
//! kobuchi's B is equivalent to ¬φ and its automaton for L(D) to φ. Without the
//! venv the test prints "skipped: no oracle" (unless `KOBUCHI_REQUIRE_ORACLES=1`).

#[path = "common/corpus.rs"]
mod corpus;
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
    for file in corpus::FILES {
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

/// The hand-written automata for φ of formulas/hoa/ (Mungojerrie-style state-based
/// parity, transition-based incomplete Rabin, Emerson–Lei over a complemented set, and
/// one with `Inf(!0)` here): Spot confirms each is for φ, and kobuchi's complement for ¬φ.
#[test]
fn hand_written_automata_complement_to_not_phi() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let inf_not = "HOA: v1 States: 2 Start: 0 AP: 1 \"a\" Acceptance: 1 Inf(!0)
--BODY-- State: 0 [0] 1 State: 1 [0] 1 {0} [!0] 1 --END--";
    let mut cases: Vec<(String, String)> = [
        ("phi_ex_parity.hoa", "G F a & G F b & G !c"),
        ("phi_ex_rabin.hoa", "G F a & G F b & G !c"),
        ("fg_not_a_or_gf_b.hoa", "F G !a | G F b"),
    ]
    .iter()
    .map(|(f, phi)| {
        let text = std::fs::read_to_string(root().join("formulas/hoa").join(f)).unwrap();
        (text, phi.to_string())
    })
    .collect();
    // Incomplete (state 0 has no edge on !a) and Inf(!0): "a, then infinitely often !a".
    cases.push((inf_not.to_string(), "a & G F !a".to_string()));
    let mut items = Vec::new();
    for (text, phi) in &cases {
        let a = parse_phi_hoa("hand", text, None).unwrap_or_else(|d| panic!("{d}"));
        items.push((phi.clone(), false, text.clone()));
        items.push((phi.clone(), true, nba_to_hoa(&a.negation, "B")));
        items.push((phi.clone(), false, nba_to_hoa(&a.positive, "D")));
    }
    let bad = spot_equivalence(&py, &items);
    assert!(bad.is_empty(), "{bad:?}");
}

/// Refusals without an oracle: a nondeterministic automaton (two edges on one letter,
/// two initial states), and a condition whose normal form is too large.
#[test]
fn nondeterministic_automata_are_refused_with_the_reason() {
    let two_edges = "HOA: v1 States: 2 Start: 0 AP: 1 \"a\" Acceptance: 1 Inf(0)
--BODY-- State: 0 [t] 0 [0] 1 State: 1 [t] 1 {0} --END--";
    let d = parse_phi_hoa("two_edges", two_edges, None).unwrap_err();
    assert_eq!(
        d.message,
        "the automaton is not deterministic: state 0 has edges to 0 and to 1 on the letter `a`"
    );
    assert!(
        d.hint
            .as_deref()
            .unwrap()
            .contains("needs one run per word")
    );
    let two_starts = "HOA: v1 States: 2 Start: 0 Start: 0 Start: 1 AP: 0 Acceptance: 0 t
--BODY-- State: 0 [t] 0 State: 1 [t] 1 --END--";
    let d = parse_phi_hoa("two_starts", two_starts, None).unwrap_err();
    assert!(
        d.message.starts_with("a second initial state"),
        "{}",
        d.message
    );
    assert_eq!(d.line_col(), (1, 44), "at the `1` of `Start: 1`");
    // 13 Rabin pairs: the negation (a Streett condition) has 2^13 clauses.
    let pairs: Vec<String> = (0..13)
        .map(|i| format!("(Fin({}) & Inf({}))", 2 * i, 2 * i + 1))
        .collect();
    let rabin = format!(
        "HOA: v1 States: 1 Start: 0 AP: 0 Acceptance: 26 {} --BODY-- State: 0 [t] 0 --END--",
        pairs.join(" | ")
    );
    let d = parse_phi_hoa("rabin13", &rabin, None).unwrap_err();
    assert_eq!(d.message, "acceptance condition too large to complement");
}

/// End to end on robot5: `check --phi-automaton` with Spot's deterministic parity
/// automaton for φ gives the Pr_max, |W|, |W_p| and det(B,K) size of `check --spec φ`
/// (the reachable parts may differ: the initial memory state need not match), for
/// the formulas whose complement has the structure of kobuchi's own B (det(B,K)
/// depends on B, not only on L(B): for `F G a` and φ_ex the two differ, see
/// docs/translation.md).
#[test]
fn check_with_spots_parity_automata_matches_check_with_the_formula() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let formulas = [
        "G F a",
        "G !c",
        "F a",
        "a U b",
        "G F a & G !c",
        "F G !a | G F b",
        "G (a -> F b)",
        "F (a & F b)",
        "G F a | F G b",
    ];
    let script = r#"
import sys, json, spot
for line in sys.stdin:
    a = spot.translate(json.loads(line), 'deterministic', 'parity')
    print(json.dumps(a.to_str('hoa')))
"#;
    let input: Vec<String> = formulas
        .iter()
        .map(|f| serde_json::to_string(f).unwrap())
        .collect();
    let hoas = python_lines(&py, script, &input);
    let dir = tempfile::tempdir().unwrap();
    let kobuchi = |args: &[&str]| -> serde_json::Value {
        let out = Command::new(env!("CARGO_BIN_EXE_kobuchi"))
            .args(args)
            .current_dir(root())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let facts = |j: &serde_json::Value| {
        (
            j["initial"]["in_winning"].clone(),
            j["initial"]["sat_prob"].clone(),
            j["winning"]["states"].clone(),
            j["winning"]["pairs"].clone(),
            j["automaton_states"].clone(),
        )
    };
    for (f, hoa) in formulas.iter().zip(&hoas) {
        let path = dir.path().join("d.hoa");
        std::fs::write(&path, serde_json::from_str::<String>(hoa).unwrap()).unwrap();
        let path = path.to_str().unwrap();
        for k in ["3", "20"] {
            let base = [
                "check",
                "models/robot5.toml",
                "--spec",
                f,
                "-k",
                k,
                "--format",
                "json",
            ];
            let spec = kobuchi(&base);
            let phi = kobuchi(&[&base[..], &["--phi-automaton", path]].concat());
            assert_eq!(facts(&spec), facts(&phi), "{f}, K = {k}");
        }
    }
}
