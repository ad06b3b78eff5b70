//! `crosscheck` against Spot: Spot's automata (through a `--tool` command
//! template running Spot's Python package) and kobuchi's translation agree on the dac
//! corpus; automata broken on purpose (one edge removed or added) whose language Spot
//! finds changed are caught, with a counterexample word that Spot confirms.

#[path = "common/oracle.rs"]
mod oracle;

use kobuchi::automata::Guard;
use kobuchi::automata::nba::Nba;
use kobuchi::automata::pipeline::nba_of_negation;
use kobuchi::crosscheck::{
    Failure, Options, SizeTable, Tool, compare_snapshots, crosscheck, crosscheck_with,
};
use kobuchi::export::hoa::nba_to_hoa;
use kobuchi::ltl::parse::parse;
use kobuchi::report::Render as _;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn corpus(file: &str) -> Vec<String> {
    std::fs::read_to_string(root().join(file))
        .unwrap()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(String::from)
        .collect()
}

/// A tool template translating `%f` with Spot's Python package into `%O`.
fn spot_tool(py: &Path, name: &str, options: &str) -> Tool {
    let script = format!(
        "import spot,sys; open(sys.argv[2],\"w\").write(spot.translate(sys.argv[1]{options}).to_str(\"hoa\"))"
    );
    Tool::command(
        &format!("{{{name}}}{} -c '{script}' %f %O", py.display()),
        Duration::from_secs(60),
    )
}

#[test]
fn crosscheck_against_spot_on_dac() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let formulas = corpus("formulas/literature/dac.ltl");
    assert_eq!(formulas.len(), 55);
    let tools = [spot_tool(&py, "spot", ", \"Buchi\", \"SBAcc\"")];
    let r = crosscheck_with(&formulas, &tools, &[2], 5);
    println!("{}", r.text());
    assert!(r.ok(), "{}", r.text());
    assert!(r.skipped.is_empty(), "{:?}", r.skipped);
    // 4 automata per formula: 4 intersections and 4 inclusions.
    assert_eq!(r.product_checks, 55 * 8);
    assert_eq!(r.sizes.rows.len(), 55 * 4);
    // The state sums of docs/translation.md: kobuchi 222, Spot 221 (B for ¬φ).
    let sum = |name: &str| -> usize {
        r.sizes
            .rows
            .iter()
            .filter(|x| x.automaton == name)
            .map(|x| x.states)
            .sum()
    };
    assert_eq!(sum("kobuchi(!φ)"), 222);
    assert_eq!(sum("spot(!φ)"), 221);
    // The JSON rendering parses back to the same table.
    let j: serde_json::Value = serde_json::from_str(&r.json()).unwrap();
    let table: SizeTable = serde_json::from_value(j["sizes"].clone()).unwrap();
    assert_eq!(table, r.sizes);
}

#[test]
fn crosscheck_against_spot_generalised_on_paper() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let formulas = corpus("formulas/paper.ltl");
    let tools = [spot_tool(&py, "spot-tgba", "")];
    let r = crosscheck(
        &formulas,
        &tools,
        &Options {
            ks: vec![1, 3],
            seed: 9,
            samples: 300,
            inclusion_k: 3,
        },
    );
    assert!(r.ok(), "{}", r.text());
    // φ_ex: Spot's B for ¬φ_ex is state-based already; det(B,K) agree on samples
    // with kobuchi's (same accepting structure).
    assert!(
        !r.det_differences.iter().any(|d| d.formula == 0),
        "{}",
        r.text()
    );
}

// ---------------------------------------------------------------- broken automata

const SPOT_EQUIVALENT_AND_WORDS: &str = r#"
import sys, json, spot
out = []
for job in json.load(sys.stdin):
    a = spot.automaton(job["hoa"])
    f = spot.formula(job["formula"])
    res = {"equivalent": bool(spot.are_equivalent(a, f))}
    if "word" in job:
        w = spot.parse_word(job["word"]).as_automaton()
        res["in_automaton"] = bool(a.intersects(w))
        res["in_formula"] = bool(spot.translate(f).intersects(w))
    out.append(res)
print(json.dumps(out))
"#;

fn spot_jobs(py: &Path, jobs: &[serde_json::Value]) -> Vec<serde_json::Value> {
    let mut child = Command::new(py)
        .args(["-c", SPOT_EQUIVALENT_AND_WORDS])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(&serde_json::to_vec(jobs).unwrap())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    serde_json::from_slice::<Vec<serde_json::Value>>(&out.stdout).unwrap()
}

/// Variants of `b`: each edge removed in turn (at most 6), and an edge `[t]` added
/// from the initial state to each accepting state.
fn broken_variants(b: &Nba) -> Vec<(String, Nba)> {
    let mut out = Vec::new();
    'remove: for q in 0..b.num_states() {
        for e in 0..b.edges[q].len() {
            let mut x = b.clone();
            x.edges[q].remove(e);
            out.push((format!("edge {e} of state {q} removed"), x));
            if out.len() >= 6 {
                break 'remove;
            }
        }
    }
    for q in 0..b.num_states() {
        if b.accepting[q] {
            let mut x = b.clone();
            x.edges[b.initial as usize].push((Guard::tt(), q as u32));
            out.push((format!("edge [t] {} -> {q} added", b.initial), x));
        }
    }
    out
}

#[test]
fn broken_automata_are_caught_with_a_counterexample() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let mut formulas = corpus("formulas/paper.ltl");
    formulas.extend(corpus("formulas/literature/dac.ltl").into_iter().take(30));
    let dir = tempfile::tempdir().unwrap();
    let mut cases = Vec::new();
    for text in &formulas {
        let phi = parse(text).unwrap();
        let b = nba_of_negation(&phi).unwrap();
        for (what, x) in broken_variants(&b) {
            cases.push((text.clone(), phi.negated().to_spot(), what, x));
        }
    }
    let jobs: Vec<serde_json::Value> = cases
        .iter()
        .map(|(_, neg, _, x)| serde_json::json!({"hoa": nba_to_hoa(x, "broken"), "formula": neg}))
        .collect();
    let eq = spot_jobs(&py, &jobs);
    let (mut changed, mut caught) = (0, 0);
    let mut words = Vec::new();
    for (i, ((text, neg, what, x), e)) in cases.iter().zip(&eq).enumerate() {
        let path = dir.path().join(format!("broken{i}.hoa"));
        std::fs::write(&path, nba_to_hoa(x, "broken")).unwrap();
        let tool = Tool::Hoa {
            name: "broken".into(),
            phi: None,
            neg: Some(path.display().to_string()),
        };
        let r = crosscheck_with(std::slice::from_ref(text), &[tool], &[2], 1);
        if e["equivalent"] == true {
            // Same language: no check may fail (det(B,K) may still differ).
            assert!(r.ok(), "{text}: {what}: {}", r.text());
            continue;
        }
        changed += 1;
        let f = r
            .failures
            .first()
            .unwrap_or_else(|| panic!("{text}: {what}: not caught\n{}", r.text()));
        caught += 1;
        let (word, wrong) = match f {
            Failure::Intersection { word, wrong, .. } | Failure::Inclusion { word, wrong, .. } => {
                (word, wrong.clone())
            }
            Failure::Membership {
                word, automaton, ..
            } => (word, vec![automaton.clone()]),
            Failure::Tool { message, .. } => panic!("{message}"),
        };
        assert_eq!(wrong, vec!["broken(!φ)".to_string()], "{text}: {what}");
        words.push(serde_json::json!({
            "hoa": nba_to_hoa(x, "broken"), "formula": neg, "word": word.text
        }));
    }
    println!(
        "{} variants, {changed} change the language, {caught} caught",
        cases.len()
    );
    assert!(
        changed >= 30,
        "only {changed} variants changed the language"
    );
    assert_eq!(caught, changed);
    // Spot confirms every counterexample: the broken automaton and ¬φ disagree on it.
    for (j, r) in words.iter().zip(spot_jobs(&py, &words)) {
        assert_ne!(r["in_automaton"], r["in_formula"], "{j}\n{r}");
    }
}

#[test]
fn snapshot_records_growth_and_breakage() {
    // A run pinned, then the same run with a bigger automaton for one formula.
    let formulas = vec!["G F a".to_string(), "a U b".to_string()];
    let before = crosscheck_with(&formulas, &[], &[2], 1);
    assert!(before.ok());
    let dir = tempfile::tempdir().unwrap();
    // G F a's B for ¬φ (F G !a) with an extra useless state: a larger, equivalent B.
    let phi = parse("G F a").unwrap();
    let mut b = nba_of_negation(&phi).unwrap();
    let n = b.num_states() as u32;
    b.edges.push(vec![(Guard::tt(), n)]);
    b.accepting.push(false);
    let path = dir.path().join("big.hoa");
    std::fs::write(&path, nba_to_hoa(&b, "big")).unwrap();
    let tool = Tool::Hoa {
        name: "kobuchi-next".into(),
        phi: None,
        neg: Some(path.display().to_string()),
    };
    let pinned = SizeTable {
        rows: before
            .sizes
            .rows
            .iter()
            .filter(|r| r.formula == "G F a" && r.automaton == "kobuchi(!φ)")
            .map(|r| {
                let mut r = r.clone();
                r.automaton = "kobuchi-next(!φ)".into();
                r
            })
            .collect(),
    };
    let after = crosscheck_with(&formulas[..1], &[tool], &[2], 1);
    assert!(after.ok(), "{}", after.text());
    let d = compare_snapshots(&pinned, &after.sizes);
    // One more state and its self-loop; det(B,K) is unchanged (the state is
    // unreachable).
    let grew: Vec<(&str, usize)> = d
        .grew
        .iter()
        .map(|c| (c.measure.as_str(), c.new - c.old))
        .collect();
    assert_eq!(grew, vec![("states", 1), ("edges", 1)], "{}", d.text());
    assert!(d.shrank.is_empty());
    assert!(d.broke.is_empty());
}
