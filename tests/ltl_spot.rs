//! Differential tests against Spot 2.13 (the reference parser and an independent
//! equivalence checker):
//! - every corpus line, and random formulas written with as few parentheses as the
//!   precedence allows, in every spelling and Spot's glued form (`GFp0`), are read by
//!   Spot as the same formula as our parse (printed fully parenthesised);
//! - our lasso evaluator agrees with Spot's word acceptance (`aut.intersects(word)`)
//!   on random formulas and words;
//! - `simplify` and `nnf` results are language-equivalent to their input according to
//!   Spot (`spot.are_equivalent`, via automata).
//!
//! Python is found by `common/oracle.rs` (`KOBUCHI_PYTHON` or `.venv`).

#[path = "common/oracle.rs"]
mod oracle;

use kobuchi::ltl::eval::{Lasso, eval};
use kobuchi::ltl::nnf::nnf;
use kobuchi::ltl::parse::{parse, parse_lines};
use kobuchi::ltl::random::{random_lasso, random_ltl};
use kobuchi::ltl::simplify::simplify;
use kobuchi::ltl::{Formula, Ltl};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

/// Spot reads each `(left, right)` pair; `mode` is `same` (identical formulas after
/// Spot's parse) or `equiv` (same language). Returns the indices that fail.
const SCRIPT: &str = r#"
import sys, json, spot
mode = sys.argv[1]
bad = []
i = -1
for i, line in enumerate(sys.stdin):
    a, b = json.loads(line)
    try:
        fa, fb = spot.formula(a), spot.formula(b)
    except Exception as e:
        bad.append([i, str(e)])
        continue
    ok = (fa == fb) if mode == "same" else spot.are_equivalent(fa, fb)
    if not ok:
        bad.append([i, str(fa) + "  vs  " + str(fb)])
print(json.dumps({"checked": i + 1, "bad": bad}))
"#;

fn spot_check(py: &Path, mode: &str, pairs: &[(String, String)]) -> Vec<(usize, String)> {
    let mut child = Command::new(py)
        .args(["-c", SCRIPT, mode])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("python starts");
    {
        let mut stdin = child.stdin.take().expect("stdin");
        for pair in pairs {
            let line = serde_json::to_string(&[&pair.0, &pair.1]).expect("json");
            writeln!(stdin, "{line}").expect("write to python");
        }
    }
    let out = child.wait_with_output().expect("python runs");
    assert!(out.status.success(), "python failed");
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let answer: serde_json::Value = serde_json::from_str(text.trim()).expect("json answer");
    assert_eq!(
        answer["checked"].as_u64(),
        Some(pairs.len() as u64),
        "Spot saw every pair"
    );
    serde_json::from_value(answer["bad"].clone()).expect("list of mismatches")
}

fn report(what: &str, pairs: &[(String, String)], bad: &[(usize, String)]) {
    let lines: Vec<String> = bad
        .iter()
        .take(10)
        .map(|(i, why)| format!("  {:?} / {:?}: {why}", pairs[*i].0, pairs[*i].1))
        .collect();
    assert!(
        bad.is_empty(),
        "{what}: {} mismatches\n{}",
        bad.len(),
        lines.join("\n")
    );
}

/// Loosest (1) to tightest (6) binding, as in docs/ltl.md.
fn level(f: &Ltl) -> u8 {
    use Ltl::*;
    match f {
        Implies(..) | Equiv(..) => 1,
        Or(..) => 2,
        Xor(..) => 3,
        And(..) => 4,
        Until(..) | Release(..) | WeakUntil(..) | StrongRelease(..) => 5,
        Not(_) | Next(_) | Finally(_) | Globally(_) => 6,
        True | False | Ap(_) => 7,
    }
}

fn right_assoc(l: u8) -> bool {
    l == 1 || l == 5
}

/// Writes `f` with only the parentheses precedence needs, in random spellings, with
/// random glueing of prefix operators (`GFp0`) as Spot allows.
fn write_min(f: &Ltl, aps: &[String], rng: &mut ChaCha8Rng, out: &mut String) {
    use Ltl::*;
    let pick = |rng: &mut ChaCha8Rng, xs: &[&'static str]| xs[rng.random_range(0..xs.len())];
    match f {
        True => out.push_str(pick(rng, &["true", "1"])),
        False => out.push_str(pick(rng, &["false", "0"])),
        Ap(i) => kobuchi::ltl::print::write_ap(out, &aps[*i as usize]),
        Not(a) | Next(a) | Finally(a) | Globally(a) => {
            let op = match f {
                Not(_) => pick(rng, &["!", "~"]),
                Next(_) => "X",
                Finally(_) => pick(rng, &["F", "F", "<>"]),
                _ => pick(rng, &["G", "G", "[]"]),
            };
            let mut inner = String::new();
            wrap(a, level(a) < 6, aps, rng, &mut inner);
            out.push_str(op);
            let c = inner.chars().next().unwrap_or(' ');
            let glue = c.is_ascii_alphabetic() || c == '_' || c == '(' || c == '!';
            if !(glue && rng.random_bool(0.5)) {
                out.push(' ');
            }
            out.push_str(&inner);
        }
        And(a, b)
        | Or(a, b)
        | Xor(a, b)
        | Implies(a, b)
        | Equiv(a, b)
        | Until(a, b)
        | Release(a, b)
        | WeakUntil(a, b)
        | StrongRelease(a, b) => {
            let op = match f {
                And(..) => pick(rng, &["&", "&&", "/\\"]),
                Or(..) => pick(rng, &["|", "||", "\\/"]),
                Xor(..) => pick(rng, &["xor", "^"]),
                Implies(..) => pick(rng, &["->", "=>"]),
                Equiv(..) => pick(rng, &["<->", "<=>"]),
                Until(..) => "U",
                Release(..) => "R",
                WeakUntil(..) => "W",
                _ => "M",
            };
            let l = level(f);
            let (la, lb) = (level(a), level(b));
            let paren_a = la < l || (la == l && right_assoc(l));
            let paren_b = lb < l || (lb == l && !right_assoc(l));
            wrap(a, paren_a, aps, rng, out);
            out.push(' ');
            out.push_str(op);
            out.push(' ');
            wrap(b, paren_b, aps, rng, out);
        }
    }
}

fn wrap(f: &Ltl, paren: bool, aps: &[String], rng: &mut ChaCha8Rng, out: &mut String) {
    if paren {
        out.push('(');
    }
    write_min(f, aps, rng, out);
    if paren {
        out.push(')');
    }
}

fn corpus_formulas() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("formulas");
    let mut out = Vec::new();
    for file in [
        "base.ltl",
        "paper.ltl",
        "literature/dac.ltl",
        "literature/eh.ltl",
        "literature/sb.ltl",
    ] {
        let text = std::fs::read_to_string(root.join(file)).expect("corpus file");
        for (line, res) in parse_lines(file, &text) {
            assert!(res.is_ok(), "{file}:{line}");
            out.push(text.lines().nth(line - 1).unwrap_or("").to_string());
        }
    }
    out
}

#[test]
fn spot_reads_our_inputs_as_we_do() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let names: Vec<String> = ["p0", "p1", "b_c", "U"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut texts = corpus_formulas();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..400 {
        let f = random_ltl(&mut rng, 4, 5);
        let mut s = String::new();
        write_min(&f, &names, &mut rng, &mut s);
        texts.push(s);
    }
    let pairs: Vec<(String, String)> = texts
        .iter()
        .map(|t| match parse(t) {
            Ok(f) => (t.clone(), f.to_spot()),
            Err(d) => panic!("{t:?} does not parse:\n{d}"),
        })
        .collect();
    let bad = spot_check(&py, "same", &pairs);
    report("Spot reads these differently", &pairs, &bad);
    // The oracle is not vacuous: a wrong associativity is caught.
    let control = [("a U b U c".to_string(), "(a U b) U c".to_string())];
    assert_eq!(spot_check(&py, "same", &control).len(), 1);
}

#[test]
fn spot_confirms_simplify_and_nnf_preserve_the_language() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let names: Vec<String> = (0..4).map(|i| format!("p{i}")).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut pairs = Vec::new();
    for _ in 0..300 {
        let ltl = random_ltl(&mut rng, 4, 5);
        let f = Formula {
            aps: names.clone(),
            ltl,
        };
        let s = f.with_ltl(simplify(&nnf(&f.ltl)));
        pairs.push((f.to_spot(), s.to_spot()));
    }
    for text in corpus_formulas() {
        let f = parse(&text).expect("corpus parses");
        let s = f.with_ltl(simplify(&f.ltl));
        pairs.push((f.to_spot(), s.to_spot()));
    }
    let bad = spot_check(&py, "equiv", &pairs);
    report("Spot finds these inequivalent", &pairs, &bad);
    let control = [("a W b".to_string(), "a U b".to_string())];
    assert_eq!(spot_check(&py, "equiv", &control).len(), 1);
}

/// Spot's syntax for a lasso word over `p0..p{n-1}`: `l; l; cycle{l; l}`.
fn spot_word(w: &Lasso, n: u32) -> String {
    let letter = |l: u64| {
        if n == 0 {
            return "1".to_string();
        }
        (0..n)
            .map(|i| format!("{}p{i}", if l >> i & 1 == 1 { "" } else { "!" }))
            .collect::<Vec<_>>()
            .join("&")
    };
    let mut parts: Vec<String> = w.prefix.iter().map(|&l| letter(l)).collect();
    let cycle: Vec<String> = w.cycle.iter().map(|&l| letter(l)).collect();
    parts.push(format!("cycle{{{}}}", cycle.join("; ")));
    parts.join("; ")
}

const WORD_SCRIPT: &str = r#"
import sys, json, spot
out = []
for line in sys.stdin:
    f, words = json.loads(line)
    aut = spot.formula(f).translate()
    out.append([aut.intersects(spot.parse_word(w).as_automaton()) for w in words])
print(json.dumps(out))
"#;

#[test]
fn evaluator_agrees_with_spot_on_random_words() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let n = 3;
    let names: Vec<String> = (0..n).map(|i| format!("p{i}")).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let mut cases = Vec::new();
    for _ in 0..300 {
        let f = Formula {
            aps: names.clone(),
            ltl: random_ltl(&mut rng, n, 4),
        };
        let words: Vec<Lasso> = (0..4).map(|_| random_lasso(&mut rng, n, 3, 4)).collect();
        cases.push((f, words));
    }
    let mut child = Command::new(&py)
        .args(["-c", WORD_SCRIPT])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("python starts");
    {
        let mut stdin = child.stdin.take().expect("stdin");
        for (f, words) in &cases {
            let ws: Vec<String> = words.iter().map(|w| spot_word(w, n)).collect();
            let line = serde_json::to_string(&(f.to_spot(), ws)).expect("json");
            writeln!(stdin, "{line}").expect("write to python");
        }
    }
    let out = child.wait_with_output().expect("python runs");
    assert!(out.status.success(), "python failed");
    let answers: Vec<Vec<bool>> =
        serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).expect("json answer");
    assert_eq!(answers.len(), cases.len());
    let (mut checked, mut accepted) = (0, 0);
    for ((f, words), spot_says) in cases.iter().zip(&answers) {
        for (w, &expected) in words.iter().zip(spot_says) {
            assert_eq!(
                eval(&f.ltl, w),
                expected,
                "{} on {}",
                f.to_spot(),
                spot_word(w, n)
            );
            checked += 1;
            accepted += usize::from(expected);
        }
    }
    // Both answers occur, so the comparison is not vacuous.
    assert!(
        accepted > checked / 10 && accepted < checked * 9 / 10,
        "{accepted}/{checked}"
    );
}
