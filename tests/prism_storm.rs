//! Storm is the referee of the PRISM-language reader: every model in stormpy's example
//! folders (`examples/files/{mdp,dtmc,ctmc,ma}/`) is built by kobuchi and by Storm's
//! sparse builder (`tests/oracle/prism_stats.py`, one Python process per test), and
//! the numbers of states, choices, transitions and initial states and every label's
//! state count must be equal; values of reachability and K-bounded properties must
//! agree to 1e-9. Skips without stormpy unless `KOBUCHI_REQUIRE_ORACLES=1`.

#![allow(clippy::result_large_err)]

#[path = "common/bin.rs"]
mod bin;
#[path = "common/oracle.rs"]
mod oracle;

use kobuchi::automata::pipeline::translate;
use kobuchi::exact::analysis::{Params, ProductKind, analyse};
use kobuchi::prism::{BuildOptions, build_str};
use kobuchi::smdp::RiskMeasure;
use kobuchi::smdp::explicit::{ExplicitModel, SmdpReading};
use serde_json::{Value, json};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Constants for the examples that leave some undefined (small instances).
fn consts_of(rel: &str) -> &'static str {
    match rel {
        "mdp/coin2.nm" => "K=2",
        "mdp/firewire.nm" => "delay=3,fast=0.5",
        "mdp/slipgrid_sketch.nm" => "V=2",
        "mdp/wlan0_collide.nm" => "COL=2,TRANS_TIME_MAX=10",
        "dtmc/brp.pm" => "N=16,MAX=2",
        _ => "",
    }
}

/// Files Storm's sparse builder refuses too, with the phrase our error must contain.
fn expected_error(rel: &str) -> Option<&'static str> {
    match rel {
        "mdp/system_composition.nm" | "mdp/system_composition2.nm" => Some("`system … endsystem`"),
        "mdp/coin2-2-illegalSynchronizingWrite.nm" => Some("assigns global variable `counter`"),
        _ => None,
    }
}

/// Runs the oracle on `jobs`; one result object per job, in order.
fn storm(py: &Path, jobs: &[Value]) -> Vec<Value> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/oracle/prism_stats.py");
    let mut child = Command::new(py)
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start prism_stats.py");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(Value::Array(jobs.to_vec()).to_string().as_bytes())
        .expect("write jobs");
    let out = child.wait_with_output().expect("prism_stats.py runs");
    assert!(
        out.status.success(),
        "prism_stats.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Storm logs to stdout too: keep the JSON lines.
    let res: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).expect("json line"))
        .collect();
    assert_eq!(res.len(), jobs.len(), "one result per job");
    res
}

fn consts(text: &str) -> Vec<(String, String)> {
    kobuchi::prism::parse_consts(text).expect("constants parse")
}

fn build(path: &Path, c: &str) -> Result<kobuchi::prism::Built, kobuchi::Diagnostic> {
    let text = std::fs::read_to_string(path).expect("read model");
    build_str(
        &path.display().to_string(),
        &text,
        &consts(c),
        &BuildOptions::default(),
    )
}

fn all_files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for sub in ["mdp", "dtmc", "ctmc", "ma"] {
        let mut fs: Vec<String> = std::fs::read_dir(dir.join(sub))
            .expect("example folder")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .filter(|f| {
                [".pm", ".nm", ".sm", ".ma", ".prism"]
                    .iter()
                    .any(|x| f.ends_with(x))
            })
            .map(|f| format!("{sub}/{f}"))
            .collect();
        fs.sort();
        out.extend(fs);
    }
    out
}

fn label_count(m: &ExplicitModel, name: &str) -> Option<usize> {
    m.labels
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, s)| s.len())
}

#[test]
fn every_stormpy_example_has_storms_sizes() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let dir = oracle::stormpy_examples(&py);
    let files = all_files(&dir);
    assert!(files.len() >= 40, "found {} example files", files.len());
    let jobs: Vec<Value> = files
        .iter()
        .map(|f| {
            json!({"path": dir.join(f).display().to_string(), "consts": consts_of(f),
                   "compat": f.starts_with("ctmc/"), "mp": true})
        })
        .collect();
    let res = storm(&py, &jobs);
    let mut compared = 0;
    for (f, r) in files.iter().zip(&res) {
        let ours = build(&dir.join(f), consts_of(f));
        if let Some(phrase) = expected_error(f) {
            assert!(r.get("error").is_some(), "{f}: Storm builds it");
            let e = ours
                .err()
                .unwrap_or_else(|| panic!("{f}: kobuchi builds it"));
            assert!(e.to_string().contains(phrase), "{f}: {e}");
            continue;
        }
        assert!(r.get("error").is_none(), "{f}: Storm: {}", r["error"]);
        let b = ours.unwrap_or_else(|e| panic!("{f}:\n{e}"));
        let m = &b.model;
        let got = json!({
            "type": m.model_type.storm_name(),
            "states": m.num_states, "choices": m.num_choices(),
            "transitions": m.num_transitions(), "initial": m.initial.len(),
        });
        let want = json!({
            "type": r["type"], "states": r["states"], "choices": r["choices"],
            "transitions": r["transitions"], "initial": r["initial"],
        });
        assert_eq!(got, want, "{f}");
        let labels = r["labels"].as_object().expect("labels");
        assert_eq!(labels.len(), m.labels.len(), "{f}: label sets {labels:?}");
        for (name, n) in labels {
            assert_eq!(
                label_count(m, name),
                n.as_u64().map(|x| x as usize),
                "{f}: label {name}"
            );
        }
        compared += 1;
    }
    assert!(compared >= 40, "{compared} models compared");
}

/// Models and labels for the value checks (non-trivial step-bounded values).
const VALUE_CASES: &[(&str, &str)] = &[
    ("dtmc/die.pm", "done"),
    ("dtmc/brp-16-2.pm", "target"),
    ("dtmc/leader-3-5.pm", "elected"),
    ("mdp/coin2-2.nm", "finished"),
    ("mdp/leader3.nm", "elected"),
    ("mdp/die_selection.nm", "done"),
    ("mdp/maze_2.nm", "goal"),
    ("mdp/slipgrid.nm", "goal"),
    ("mdp/firewire3-0.5.nm", "elected"),
    ("mdp/two_dice.nm", "seven"),
];

const KS: &[u32] = &[1, 2, 3, 5, 8, 13, 30];

/// Storm's LTL syntax for a formula over quoted labels (R, W, M and xor rewritten).
fn storm_ltl(f: &kobuchi::ltl::Formula) -> String {
    use kobuchi::ltl::Ltl;
    fn go(l: &Ltl, aps: &[String]) -> String {
        let b = |x: &Ltl| go(x, aps);
        match l {
            Ltl::True => "true".into(),
            Ltl::False => "false".into(),
            Ltl::Ap(i) => format!("\"{}\"", aps[*i as usize]),
            Ltl::Not(a) => format!("!({})", b(a)),
            Ltl::And(a, c) => format!("({}) & ({})", b(a), b(c)),
            Ltl::Or(a, c) => format!("({}) | ({})", b(a), b(c)),
            Ltl::Implies(a, c) => format!("!({}) | ({})", b(a), b(c)),
            Ltl::Equiv(a, c) => format!("(({0}) & ({1})) | (!({0}) & !({1}))", b(a), b(c)),
            Ltl::Xor(a, c) => format!("(({0}) & !({1})) | (!({0}) & ({1}))", b(a), b(c)),
            Ltl::Next(a) => format!("X ({})", b(a)),
            Ltl::Finally(a) => format!("F ({})", b(a)),
            Ltl::Globally(a) => format!("G ({})", b(a)),
            Ltl::Until(a, c) => format!("({}) U ({})", b(a), b(c)),
            Ltl::WeakUntil(a, c) => format!("(({0}) U ({1})) | G ({0})", b(a), b(c)),
            Ltl::Release(a, c) => format!("!((!({}) U !({})))", b(a), b(c)),
            Ltl::StrongRelease(a, c) => format!("({1}) U (({0}) & ({1}))", b(a), b(c)),
        }
    }
    go(&f.ltl, &f.aps)
}

/// Pr_max of φ under det(B,K) from the initial state: the number `kobuchi check` gives.
fn kobuchi_prob(m: &ExplicitModel, spec: &str, k: u32) -> f64 {
    let smdp = m.to_smdp(&SmdpReading::default()).expect("SMDP reading");
    let phi = kobuchi::ltl::parse::parse(spec).expect("spec parses");
    let d = translate(&phi, k).expect("translates").dkcba;
    let params = Params {
        risk: RiskMeasure::MeanStd { lambda: 0.0 },
        gamma_r: 0.9,
        eps_prob: 1e-11,
        eps_risk: 1e-6,
        eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
        kind: ProductKind::Reachable,
    };
    let a = analyse(&smdp, &d, &params);
    a.reach.values[kobuchi::product::ProdState::new(a.product.initial().index())]
}

/// Max probability of eventually reaching `label`, on the product with a trivial
/// automaton (which does not restrict the choices).
fn kobuchi_pmax_reach(m: &ExplicitModel, label: &str) -> f64 {
    let smdp = m.to_smdp(&SmdpReading::default()).expect("SMDP reading");
    let phi = kobuchi::ltl::parse::parse(&format!("G !\"{label}\"")).expect("parses");
    let d = translate(&phi, 1).expect("translates").dkcba;
    let p = kobuchi::product::build::full(&smdp, &d);
    let li = m.labels.iter().find(|(n, _)| n == label).expect("label");
    let mut in_label = fixedbitset::FixedBitSet::with_capacity(m.num_states as usize);
    li.1.iter().for_each(|&s| in_label.insert(s as usize));
    let mut target = fixedbitset::FixedBitSet::with_capacity(p.num_states());
    for s in 0..p.num_states() {
        if in_label.contains(p.model_state[kobuchi::product::ProdState::new(s)] as usize) {
            target.insert(s);
        }
    }
    let r = kobuchi::exact::reach::max_reach_target(&p, &target, 1e-11);
    r.values[kobuchi::product::ProdState::new(p.initial().index())]
}

/// K' of docs/models.md: det(B,K) for `F "L"` rejects once K letters without L have
/// been read, the first letter being the initial state's, so `F "L"` holds K-bounded
/// iff L holds within the first K states, i.e. within K−1 steps.
fn k_prime(k: u32) -> u32 {
    k - 1
}

#[test]
fn reachability_and_k_bounded_values_equal_storms() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let dir = oracle::stormpy_examples(&py);
    let mut jobs = Vec::new();
    for (f, l) in VALUE_CASES {
        let mut props = vec![
            format!("Pmax=? [F \"{l}\"]"),
            format!("Pmin=? [F \"{l}\"]"),
            format!("Pmax=? [G !\"{l}\"]"),
        ];
        props.extend(
            KS.iter()
                .map(|&k| format!("Pmax=? [F<={} \"{l}\"]", k_prime(k))),
        );
        jobs.push(json!({"path": dir.join(f).display().to_string(), "consts": consts_of(f), "props": props}));
    }
    let res = storm(&py, &jobs);
    for ((f, l), r) in VALUE_CASES.iter().zip(&res) {
        assert!(r.get("error").is_none(), "{f}: Storm: {}", r["error"]);
        let v: Vec<f64> = r["values"]
            .as_array()
            .expect("values")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect();
        let m = build(&dir.join(f), consts_of(f)).expect("builds").model;
        let close = |a: f64, b: f64, what: &str| {
            assert!((a - b).abs() <= 1e-9, "{f}: {what}: kobuchi {a}, Storm {b}")
        };
        close(kobuchi_pmax_reach(&m, l), v[0], &format!("Pmax F {l}"));
        let g = kobuchi_prob(&m, &format!("G !\"{l}\""), 3);
        close(g, v[2], &format!("Pmax G !{l}"));
        close(1.0 - g, v[1], &format!("Pmin F {l} = 1 - Pmax G !{l}"));
        for (i, &k) in KS.iter().enumerate() {
            close(
                kobuchi_prob(&m, &format!("F \"{l}\""), k),
                v[3 + i],
                &format!("F {l} with K={k} vs F<={}", k_prime(k)),
            );
        }
    }
}

#[test]
fn random_ltl_is_below_storms_ltl_value_and_grows_with_k() {
    use rand::SeedableRng;
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let dir = oracle::stormpy_examples(&py);
    let cases: &[(&str, &[&str])] = &[
        (
            "mdp/coin2-2.nm",
            &["finished", "agree", "all_coins_equal_1"],
        ),
        ("mdp/die_selection.nm", &["done", "six", "one"]),
        ("dtmc/leader-3-5.pm", &["elected"]),
        ("mdp/slipgrid.nm", &["goal", "pickup", "target"]),
    ];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    let mut jobs = Vec::new();
    let mut formulas = Vec::new();
    for (f, labels) in cases {
        let mut fs = Vec::new();
        while fs.len() < 6 {
            // Storm reads constants inside LTL as labels: simplify them away, skip the rest.
            let ltl = kobuchi::ltl::simplify::simplify(&kobuchi::ltl::random::random_ltl(
                &mut rng,
                labels.len() as u32,
                3,
            ));
            let phi = kobuchi::ltl::Formula {
                aps: labels.iter().map(|s| s.to_string()).collect(),
                ltl,
            };
            // Keep formulas that mention a proposition (constants only are trivial).
            let text = phi.to_spot();
            let constant = text.contains("true") || text.contains("false");
            if phi.ltl.size() > 2 && !constant && labels.iter().any(|l| text.contains(l)) {
                fs.push(phi);
            }
        }
        let props: Vec<String> = fs
            .iter()
            .map(|p| format!("Pmax=? [{}]", storm_ltl(p)))
            .collect();
        jobs.push(json!({"path": dir.join(f).display().to_string(), "consts": "", "props": props}));
        formulas.push(fs);
    }
    let res = storm(&py, &jobs);
    let mut nontrivial = 0;
    for (((f, _), fs), r) in cases.iter().zip(&formulas).zip(&res) {
        assert!(r.get("error").is_none(), "{f}: Storm: {}", r["error"]);
        let m = build(&dir.join(f), "").expect("builds").model;
        for (phi, sv) in fs.iter().zip(r["values"].as_array().expect("values")) {
            let storm_v = sv.as_f64().expect("number");
            let mut last = -1.0;
            for k in [0, 1, 2, 4, 8] {
                let ours = kobuchi_prob(&m, &phi.to_spot(), k);
                assert!(
                    ours <= storm_v + 1e-9,
                    "{f}: {phi} K={k}: kobuchi {ours} > Storm {storm_v}"
                );
                assert!(
                    ours >= last - 1e-9,
                    "{f}: {phi}: K={k} gives {ours} < {last}"
                );
                last = ours;
            }
            if last > 1e-9 {
                nontrivial += 1;
            }
        }
    }
    assert!(
        nontrivial >= 5,
        "only {nontrivial} formulas with a positive value"
    );
}

/// kobuchi's own PRISM models (models/prism/) and the language details the stormpy
/// examples do not use (`init … endinit`, pow, mod, ceil, log, =>, <=>, renaming of
/// actions and constants), against Storm's build.
#[test]
fn own_models_and_features_have_storms_sizes() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let features = r#"
mdp
const int N = 4;
const double p = 0.25;
formula near = (mod(x, 2) = 0) = (y > 0); // Storm reads no `<=>`
module a
  x : [0..N];
  y : [-2..2];
  [go]  x<N -> p : (x'=min(N, x + pow(2, y>0 ? 1 : 0))) + 1-p : (y'=max(-2, y-1));
  [sync] near => x>1 -> (y'=min(2, ceil(log(x+1, 2))));
  [] y<0 -> (y'=y+1);
endmodule
module b = a [x=u, y=v, go=come, N=M] endmodule
const int M = 3;
init x<=1 & u<=1 & y=0 & v!=2 endinit
label "near" = near;
label "both" = x=N & u=M;
"#;
    let dir = tempfile::tempdir().expect("temp dir");
    let fpath = dir.path().join("features.nm");
    std::fs::write(&fpath, features).expect("write");
    let mut cases: Vec<(PathBuf, &str)> = ["robot5.prism", "rover.nm", "queue.sm", "repair.ma"]
        .iter()
        .map(|f| (root.join("models/prism").join(f), ""))
        .collect();
    cases.push((fpath, ""));
    let jobs: Vec<Value> = cases
        .iter()
        .map(|(p, c)| {
            let label = if p.ends_with("robot5.prism") { "c" } else if p.ends_with("rover.nm") { "sample" } else if p.ends_with("repair.ma") { "spent" } else { "both" };
            let props: Vec<String> = if p.ends_with("queue.sm") { vec![] } else { vec![format!("Pmax=? [F \"{label}\"]")] };
            json!({"path": p.display().to_string(), "consts": c, "compat": true, "mp": true, "props": props, "label": label})
        })
        .collect();
    let res = storm(&py, &jobs);
    for (((p, c), r), job) in cases.iter().zip(&res).zip(&jobs) {
        assert!(
            r.get("error").is_none(),
            "{}: Storm: {}",
            p.display(),
            r["error"]
        );
        let b = build(p, c).unwrap_or_else(|e| panic!("{e}"));
        let m = &b.model;
        assert_eq!(
            json!([
                m.model_type.storm_name(),
                m.num_states,
                m.num_choices(),
                m.num_transitions(),
                m.initial.len()
            ]),
            json!([
                r["type"],
                r["states"],
                r["choices"],
                r["transitions"],
                r["initial"]
            ]),
            "{}",
            p.display()
        );
        for (name, n) in r["labels"].as_object().expect("labels") {
            assert_eq!(
                label_count(m, name),
                n.as_u64().map(|x| x as usize),
                "{}: label {name}",
                p.display()
            );
        }
        if let Some(v) = r["values"].as_array().and_then(|v| v.first()) {
            let label = job["label"].as_str().expect("label");
            if m.initial.len() == 1 {
                let ours = kobuchi_pmax_reach(m, label);
                let theirs = v.as_f64().expect("number");
                assert!(
                    (ours - theirs).abs() <= 1e-9,
                    "{}: Pmax F {label}: {ours} vs {theirs}",
                    p.display()
                );
            }
        }
    }
}

/// `kobuchi check FILE.nm --spec … -k K --format json` end to end, one PRISM file of
/// each type, against Storm: `F "L"` at K equals `Pmax=? [F<=K-1 "L"]`, `G !"L"` equals
/// `Pmax=? [G !"L"]`; a quoted expression that is not a label works like a label.
#[test]
fn check_on_prism_files_prints_storms_numbers() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let dir = oracle::stormpy_examples(&py);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // (file, constants, proposition as written in the spec, same for Storm, K)
    let cases: &[(PathBuf, &str, &str, &str, u32)] = &[
        (
            dir.join("mdp/coin2-2.nm"),
            "",
            "\"finished\"",
            "\"finished\"",
            12,
        ),
        (
            dir.join("mdp/leader3.nm"),
            "",
            "\"elected\"",
            "\"elected\"",
            6,
        ),
        (
            dir.join("dtmc/brp.pm"),
            "N=16,MAX=2",
            "\"target\"",
            "\"target\"",
            40,
        ),
        (
            dir.join("mdp/two_dice.nm"),
            "",
            "\"s1=7 & s2=7 & d1+d2=7\"",
            "s1=7 & s2=7 & d1+d2=7",
            4,
        ),
        (
            root.join("models/prism/rover.nm"),
            "",
            "\"x=4 & y=3\"",
            "x=4 & y=3",
            7,
        ),
        (
            root.join("models/prism/queue.sm"),
            "",
            "\"full\"",
            "\"full\"",
            9,
        ),
        (
            root.join("models/prism/repair.ma"),
            "",
            "\"spent\"",
            "\"spent\"",
            9,
        ),
    ];
    let jobs: Vec<Value> = cases
        .iter()
        .map(|(p, c, _, sp, k)| {
            let props = if p.extension().is_some_and(|e| e == "sm" || e == "ma") {
                // Step bounds are not Storm's semantics on continuous time: compare
                // the untimed value only (the jump chain keeps it).
                vec![format!("Pmax=? [G !{sp}]")]
            } else {
                vec![format!("Pmax=? [F<={} {sp}]", k_prime(*k)), format!("Pmax=? [G !{sp}]")]
            };
            json!({"path": p.display().to_string(), "consts": c, "compat": true, "mp": true, "props": props})
        })
        .collect();
    let res = storm(&py, &jobs);
    let run = bin::json_of;
    for ((p, c, prop, _, k), r) in cases.iter().zip(&res) {
        assert!(
            r.get("error").is_none(),
            "{}: Storm: {}",
            p.display(),
            r["error"]
        );
        let v: Vec<f64> = r["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let path = p.display().to_string();
        let ks = k.to_string();
        let mut base = vec![
            "check",
            path.as_str(),
            "-k",
            ks.as_str(),
            "--format",
            "json",
        ];
        if !c.is_empty() {
            base.extend(["--const", c]);
        }
        let g = format!("G !{prop}");
        let mut a = base.clone();
        a.extend(["--spec", g.as_str()]);
        let got = run(&a)["initial"]["sat_prob"].as_f64().expect("sat_prob");
        let want = *v.last().unwrap();
        assert!(
            (got - want).abs() <= 1e-9,
            "{path} G !{prop}: kobuchi {got}, Storm {want}"
        );
        if v.len() == 2 {
            let f = format!("F {prop}");
            let mut a = base.clone();
            a.extend(["--spec", f.as_str()]);
            let got = run(&a)["initial"]["sat_prob"].as_f64().expect("sat_prob");
            assert!(
                (got - v[0]).abs() <= 1e-9,
                "{path} F {prop} K={k}: kobuchi {got}, Storm {}",
                v[0]
            );
        }
    }
}

/// A state's valuation as the oracle writes it: `a=1,b=true`, variables sorted by name,
/// restricted to `vars` (Storm's simplifier drops variables that never change).
fn canonical_key(m: &ExplicitModel, s: u32, vars: &[String]) -> String {
    let v = m.valuations.as_ref().expect("valuations");
    let mut parts: Vec<(String, String)> = v
        .variables
        .iter()
        .zip(&v.values[s as usize])
        .filter(|(n, _)| vars.contains(n))
        .map(|(n, x)| (n.clone(), x.to_string()))
        .collect();
    parts.sort();
    parts
        .iter()
        .map(|(n, x)| format!("{n}={x}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// State by state (matched by valuation), the choices in Storm's order with their
/// labels and their distributions equal Storm's, for every example model with at most
/// 10 000 states.
#[test]
fn choices_come_in_storms_order_with_storms_distributions() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let dir = oracle::stormpy_examples(&py);
    let mut files = Vec::new();
    for f in all_files(&dir) {
        if expected_error(&f).is_some() {
            continue;
        }
        let b = build(&dir.join(&f), consts_of(&f)).expect("builds");
        if b.model.num_states <= 10_000 {
            files.push((f, b.model));
        }
    }
    let jobs: Vec<Value> = files
        .iter()
        .map(|(f, _)| {
            json!({"path": dir.join(f).display().to_string(), "consts": consts_of(f),
                   "compat": f.starts_with("ctmc/"), "mp": true, "detail": true})
        })
        .collect();
    let res = storm(&py, &jobs);
    let mut states = 0;
    for ((f, m), r) in files.iter().zip(&res) {
        let detail = r["detail"]
            .as_object()
            .unwrap_or_else(|| panic!("{f}: {}", r["error"]));
        assert_eq!(detail.len(), m.num_states as usize, "{f}");
        let vars: Vec<String> = detail
            .keys()
            .next()
            .map(|k| {
                k.split(',')
                    .filter_map(|p| p.split_once('='))
                    .map(|(n, _)| n.to_string())
                    .collect()
            })
            .unwrap_or_default();
        let keys: Vec<String> = (0..m.num_states)
            .map(|s| canonical_key(m, s, &vars))
            .collect();
        let deterministic = matches!(
            m.model_type,
            kobuchi::smdp::explicit::ModelType::Dtmc | kobuchi::smdp::explicit::ModelType::Ctmc
        );
        for s in 0..m.num_states {
            let theirs = detail
                .get(&keys[s as usize])
                .and_then(Value::as_array)
                .unwrap_or_else(|| {
                    panic!(
                        "{f}: Storm has no state {} (e.g. {:?})",
                        keys[s as usize],
                        detail.keys().next()
                    )
                });
            assert_eq!(
                theirs.len(),
                m.choices(s).len(),
                "{f}: choices of {}",
                keys[s as usize]
            );
            for (c, t) in m.choices(s).zip(theirs) {
                if !deterministic {
                    let labels: Vec<String> = m.choice_label[c].iter().cloned().collect();
                    let tl: Vec<String> = t[0]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_str().unwrap().to_string())
                        .collect();
                    assert_eq!(
                        labels, tl,
                        "{f}: labels of choice {c} in {}",
                        keys[s as usize]
                    );
                }
                // Storm keeps a Markovian state of an MA as probabilities (rates over
                // the exit rate); ExplicitModel keeps the rates.
                let scale = if m.model_type == kobuchi::smdp::explicit::ModelType::Ma
                    && m.is_markovian(s)
                {
                    m.entries(c).map(|e| m.entry_value[e]).sum::<f64>()
                } else {
                    1.0
                };
                let mut ours: Vec<(String, f64)> = m
                    .entries(c)
                    .map(|e| {
                        (
                            keys[m.entry_target[e] as usize].clone(),
                            m.entry_value[e] / scale,
                        )
                    })
                    .collect();
                ours.sort_by(|a, b| a.0.cmp(&b.0));
                let te = t[1].as_array().unwrap();
                assert_eq!(
                    ours.len(),
                    te.len(),
                    "{f}: entries of choice {c} in {}",
                    keys[s as usize]
                );
                for ((k, v), e) in ours.iter().zip(te) {
                    assert_eq!(
                        k,
                        e[0].as_str().unwrap(),
                        "{f}: targets in {}",
                        keys[s as usize]
                    );
                    let w = e[1].as_f64().unwrap();
                    assert!(
                        (v - w).abs() <= 1e-12 * w.abs().max(1.0),
                        "{f}: {} -> {k}: {v} vs {w}",
                        keys[s as usize]
                    );
                }
            }
            states += 1;
        }
    }
    assert!(states > 20_000, "{states} states compared");
}

/// `kobuchi check PATH --spec SPEC -k K --format json`: Pr_max at the initial state.
fn check_sat_prob(path: &str, spec: &str, k: &str) -> f64 {
    let o = Command::new(env!("CARGO_BIN_EXE_kobuchi"))
        .args(["check", path, "--spec", spec, "-k", k, "--format", "json"])
        .output()
        .expect("kobuchi runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: Value = serde_json::from_slice(&o.stdout).expect("json");
    j["initial"]["sat_prob"].as_f64().expect("number")
}

/// Outcomes of one command merging onto one target are summed (0.33 + 0.56 + 0.11 is
/// 1 + 2⁻⁵² in doubles, within the readers' tolerance, so it is 1), as Storm reads
/// them: `kobuchi check` agrees with Storm's `Pmax=? [F<=K-1 "a"]`.
#[test]
fn outcomes_merging_onto_one_target_are_summed_as_storm_does() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let f = dir.path().join("merge.nm");
    std::fs::write(
        &f,
        "mdp\nconst int N = 2;\nmodule m\n  x : [0..N] init 0;\n  \
         [go] x=0 -> 0.33:(x'=1) + 0.56:(x'=1) + 0.11:(x'=1);\n  \
         [try] x=0 -> 0.1:(x'=min(x+1,N)) + 0.2:(x'=min(x+2,N)) + 0.7:(x'=min(x+3,N));\n  \
         [] x>0 -> true;\nendmodule\nlabel \"a\" = x=1;\n",
    )
    .expect("write");
    let path = f.display().to_string();
    for (spec, prop) in [
        ("F \"a\"", "Pmax=? [F<=1 \"a\"]"),
        ("G !\"a\"", "Pmax=? [G !\"a\"]"),
    ] {
        let res = storm(
            &py,
            &[json!({"path": path, "consts": "", "compat": true, "mp": true, "props": [prop]})],
        );
        assert!(res[0].get("error").is_none(), "Storm: {}", res[0]["error"]);
        let theirs = res[0]["values"][0].as_f64().expect("a value");
        let ours = check_sat_prob(&path, spec, "2");
        assert!(
            (ours - theirs).abs() <= 1e-12,
            "{spec}: {ours} vs Storm {theirs}"
        );
    }
}

/// One tolerance on probability sums (`kobuchi::smdp::SUM_TOLERANCE`, Storm's default
/// precision 1e-6): a command summing to 1 − 5e-7 is read as written, outcomes merging
/// onto one target to 1 + 5e-7 are clamped to 1, with Storm's state, choice and
/// transition counts and its value of `Pmax=? [F<=1 "b"]`; a sum of 1 − 2e-6 is refused
/// at the command's file, line and column.
#[test]
fn probability_sums_have_one_tolerance_as_storm_reads_them() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let tol = kobuchi::smdp::SUM_TOLERANCE;
    assert_eq!(tol, 1e-6);
    let dir = tempfile::tempdir().expect("temp dir");
    let model = |d: &str| {
        format!(
            "mdp\nmodule m\n  x : [0..3] init 0;\n  \
             [go] x=0 -> 0.5:(x'=1) + (0.5-{d}):(x'=2);\n  \
             [up] x=0 -> 0.5:(x'=3) + (0.5+5e-7):(x'=3);\n  \
             [] x>0 -> true;\nendmodule\nlabel \"b\" = x=2;\nlabel \"c\" = x=3;\n"
        )
    };
    let within = dir.path().join("within.nm");
    std::fs::write(&within, model("5e-7")).expect("write");
    let path = within.display().to_string();
    let res = storm(
        &py,
        &[
            json!({"path": path, "consts": "", "compat": true, "mp": true,
                 "props": ["Pmax=? [F<=1 \"b\"]", "Pmax=? [F<=1 \"c\"]"]}),
        ],
    );
    assert!(res[0].get("error").is_none(), "Storm: {}", res[0]["error"]);
    let m = build(&within, "").unwrap_or_else(|e| panic!("{e}")).model;
    assert_eq!(
        json!([m.num_states, m.num_choices(), m.num_transitions()]),
        json!([res[0]["states"], res[0]["choices"], res[0]["transitions"]])
    );
    for (spec, want, exact) in [
        (
            "F \"b\"",
            res[0]["values"][0].as_f64().expect("a value"),
            false,
        ),
        ("F \"c\"", 1.0, true),
    ] {
        let ours = check_sat_prob(&path, spec, "2");
        if exact {
            // Storm keeps 1 + 5e-7 (it does not clamp); kobuchi's probability is 1.
            let theirs = res[0]["values"][1].as_f64().expect("a value");
            assert!((theirs - 1.0).abs() <= tol, "Storm {theirs}");
            assert_eq!(ours, want, "{spec}");
        } else {
            assert!((want - (0.5 - 5e-7)).abs() <= 1e-15, "Storm {want}");
            assert!(
                (ours - want).abs() <= 1e-15,
                "{spec}: {ours} vs Storm {want}"
            );
        }
    }
    let beyond = dir.path().join("beyond.nm");
    std::fs::write(&beyond, model("2e-6")).expect("write");
    let o = Command::new(env!("CARGO_BIN_EXE_kobuchi"))
        .args([
            "check",
            &beyond.display().to_string(),
            "--spec",
            "F \"b\"",
            "-k",
            "2",
        ])
        .output()
        .expect("kobuchi runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("{}:4:", beyond.display()))
            && err.contains("sum to 0.99999")
            && err.contains("tolerance 1e-6"),
        "{err}"
    );
}

/// `const int W = G/2;` is read when the value is whole, as Storm reads it (Storm's
/// state and transition counts); with an odd G it stays a type error located at the
/// expression (Storm truncates; docs/models.md says why kobuchi does not).
#[test]
fn int_constant_defined_by_a_whole_division_is_an_int() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = |g: u32| {
        format!(
            "mdp\nconst int G = {g};\nconst int W = G/2;\nmodule m\n  x : [0..W] init 0;\n  \
             [a] x<W -> 0.5:(x'=x+1) + 0.5:(x'=x);\n  [a] x=W -> true;\nendmodule\n"
        )
    };
    let even = dir.path().join("even.nm");
    std::fs::write(&even, model(10)).expect("write");
    let m = build(&even, "").unwrap_or_else(|e| panic!("{e}")).model;
    if let Some(py) = oracle::python("stormpy") {
        let res = storm(
            &py,
            &[
                json!({"path": even.display().to_string(), "consts": "", "compat": true, "mp": true, "props": []}),
            ],
        );
        assert_eq!(
            json!([m.num_states, m.num_transitions()]),
            json!([res[0]["states"], res[0]["transitions"]])
        );
    }
    assert_eq!(m.num_states, 6, "x in 0..=5");
    let odd = dir.path().join("odd.nm");
    std::fs::write(&odd, model(7)).expect("write");
    let Err(e) = build(&odd, "") else {
        panic!("3.5 is no int")
    };
    let e = e.to_string();
    assert!(
        e.contains("odd.nm:3:15")
            && e.contains("expected a value of type int")
            && e.contains("double (3.5, not a whole number)"),
        "{e}"
    );
}

/// A model with several initial states (`models/prism/walk.nm`, `init x>=1 & x<=3
/// endinit`): `check` lists every initial state with Storm's value at that state
/// (`Pmax=? [F<=K-1 "goal"]` for `F "goal"`, `Pmax=? [G !"trap"]`), the first of them
/// as `initial`, and the range over them; `evaluate` of the saved π* gives each the
/// same Pr and Pr_max.
#[test]
fn every_initial_state_has_storms_value() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("models/prism/walk.nm").display().to_string();
    let k = 4;
    let props = [
        format!("Pmax=? [F<={} \"goal\"]", k_prime(k)),
        "Pmax=? [G !\"trap\"]".to_string(),
    ];
    let job = json!({"path": path, "props": props, "per_initial": true});
    let res = storm(&py, &[job]);
    assert!(res[0].get("error").is_none(), "Storm: {}", res[0]["error"]);
    assert_eq!(res[0]["initial"], 3);
    let dir = tempfile::tempdir().expect("temp dir");
    let run = bin::json_of;
    let ks = k.to_string();
    for (i, spec) in ["F \"goal\"", "G !\"trap\""].iter().enumerate() {
        let storm_at = res[0]["per_initial"][i].as_object().expect("per initial");
        let policy = dir.path().join(format!("pi{i}.json"));
        let policy = policy.to_str().unwrap();
        let base = ["--spec", spec, "-k", &ks, "--format", "json"];
        let mut args = vec!["check", path.as_str(), "--save-policy", policy];
        args.extend(base);
        let j = run(&args);
        let listed = j["initial_states"].as_array().expect("initial_states");
        assert_eq!(listed.len(), storm_at.len(), "{spec}");
        assert_eq!(j["initial"], listed[0], "{spec}");
        let mut args = vec!["evaluate", path.as_str(), "--policy", policy];
        args.extend(base);
        let e = run(&args);
        let evaluated = e["initial_states"].as_array().expect("initial_states");
        assert_eq!(evaluated.len(), listed.len(), "{spec}");
        let mut values = Vec::new();
        for (c, ev) in listed.iter().zip(evaluated) {
            let state = c["state"].as_str().expect("state name");
            let want = storm_at[state]
                .as_f64()
                .unwrap_or_else(|| panic!("{state}"));
            for got in [&c["sat_prob"], &ev["sat_prob"], &ev["pr_max"]] {
                let got = got.as_f64().expect("number");
                assert!(
                    (got - want).abs() <= 1e-9,
                    "{spec} at {state}: {got} vs Storm {want}"
                );
            }
            assert_eq!(ev["state"], c["state"]);
            values.push(c["sat_prob"].as_f64().unwrap());
        }
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            j["initial_range"]["sat_prob"]["min"].as_f64(),
            Some(lo),
            "{spec}"
        );
        assert_eq!(
            j["initial_range"]["sat_prob"]["max"].as_f64(),
            Some(hi),
            "{spec}"
        );
    }
}
