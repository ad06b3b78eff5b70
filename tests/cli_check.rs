//! `kobuchi check` end to end through the binary: JSON figures against an independent
//! computation (a robot world and φ_ex's det(B,K) built here from docs/semantics.md and run
//! through the library), overrides, bad input (exit 2 with a located diagnostic), and
//! golden snapshots of `check --format json` for every model in models/.

#[path = "common/eval.rs"]
#[allow(dead_code)]
mod eval;
use kobuchi::exact::analysis::{Params, ProductKind, analyse};
use kobuchi::smdp::RiskMeasure;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[path = "common/handmade.rs"]
mod handmade;
use handmade::{phi_ex, robot};

#[path = "common/bin.rs"]
mod bin;
use bin::{crate_dir, json_of, kobuchi};

// ------------------------------------------------ the independent computation

struct Truth {
    states: usize,
    transitions: usize,
    w: usize,
    wp: usize,
    reach_states: usize,
    reach_w: usize,
    sat_prob: f64,
    risk: Option<f64>,
}

fn truth(n: u32, k: u32, initial: Option<&str>) -> Truth {
    let mut m = robot(n);
    if let Some(name) = initial {
        m.initial_states = vec![m.state_by_name(name).expect("state exists")];
    }
    let d = phi_ex(k);
    let params = Params {
        risk: RiskMeasure::MeanStd { lambda: 1.0 },
        gamma_r: 0.9,
        eps_prob: 1e-12,
        eps_risk: 1e-11,
        eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
        kind: ProductKind::Full,
    };
    let a = analyse(&m, &d, &params);
    let init = a.product.initial().index();
    let in_w = a.winning.states.contains(init);
    Truth {
        states: a.product.num_states(),
        transitions: a.product.num_transitions(),
        w: a.winning.states.count_ones(..),
        wp: a.winning.pairs.count_ones(..),
        reach_states: a.reachable.count_ones(..),
        reach_w: a.winning.states.intersection(&a.reachable).count(),
        sat_prob: a.reach.values[kobuchi::product::ProdState::new(init)],
        risk: in_w.then(|| a.risk.values[kobuchi::product::ProdState::new(init)]),
    }
}

fn assert_matches(j: &Value, t: &Truth) {
    assert_eq!(j["product"]["states"], t.states);
    assert_eq!(j["product"]["transitions"], t.transitions);
    assert_eq!(j["product"]["reachable_states"], t.reach_states);
    assert_eq!(j["winning"]["states"], t.w);
    assert_eq!(j["winning"]["pairs"], t.wp);
    assert_eq!(j["winning"]["reachable_states"], t.reach_w);
    let p = j["initial"]["sat_prob"]
        .as_f64()
        .expect("sat_prob is a number");
    assert!((p - t.sat_prob).abs() <= 1e-8, "{p} vs {}", t.sat_prob);
    assert_eq!(j["initial"]["in_winning"], t.risk.is_some());
    match t.risk {
        Some(r) => {
            let v = j["initial"]["risk"].as_f64().expect("risk is a number");
            assert!((v - r).abs() <= 1e-7 * r.max(1.0), "{v} vs {r}");
        }
        None => assert!(j["initial"]["risk"].is_null()),
    }
}

// ------------------------------------------------ end to end

#[test]
fn robot5_json_matches_independent_computation() {
    let j = json_of(&["check", "models/robot5.toml", "--format", "json"]);
    assert_eq!(j["initial"]["state"], "(5,5)");
    assert_eq!(j["k"], 20);
    assert_matches(&j, &truth(5, 20, None));
}

#[test]
fn overrides_k_initial_and_spec() {
    let j = json_of(&["check", "models/robot5.toml", "-k", "6", "--format", "json"]);
    assert_matches(&j, &truth(5, 6, None));
    let j = json_of(&[
        "check",
        "models/robot5.toml",
        "--initial",
        "(3,3)",
        "--format",
        "json",
    ]);
    assert_eq!(j["initial"]["state"], "(3,3)");
    assert_matches(&j, &truth(5, 20, Some("(3,3)")));
    // The same formula written differently gives the same figures.
    let j = json_of(&[
        "check",
        "models/robot5.toml",
        "--spec",
        "G !c & G F b & G F a",
        "-k",
        "4",
        "--format",
        "json",
    ]);
    let t = truth(5, 4, None);
    let p = j["initial"]["sat_prob"].as_f64().unwrap();
    assert!((p - t.sat_prob).abs() <= 1e-8);
    assert_eq!(j["winning"]["reachable_states"], t.reach_w);
}

#[test]
fn reachable_product_gives_the_same_initial_figures() {
    let a = json_of(&["check", "models/robot5.toml", "--format", "json"]);
    let b = json_of(&[
        "check",
        "models/robot5.toml",
        "--product",
        "reachable",
        "--format",
        "json",
    ]);
    assert_eq!(b["product"]["analysed"], "reachable");
    assert!(b["winning"]["states"].is_null());
    for key in ["reachable_states", "reachable_pairs"] {
        assert_eq!(a["winning"][key], b["winning"][key]);
    }
    assert_eq!(
        a["product"]["reachable_states"],
        b["product"]["reachable_states"]
    );
    assert_eq!(
        a["product"]["reachable_transitions"],
        b["product"]["reachable_transitions"]
    );
    assert_eq!(a["initial"], b["initial"]);
    // JSON keeps full precision: the risks of the two products agree within the stated
    // error bound, not to the last bit; everything else is equal.
    let (pa, pb) = (
        a["policy"].as_array().unwrap(),
        b["policy"].as_array().unwrap(),
    );
    assert_eq!(pa.len(), pb.len());
    let tol = 2.0 * a["precision"]["risk_error"].as_f64().unwrap().max(1e-9);
    for (x, y) in pa.iter().zip(pb) {
        for key in ["state", "memory", "action", "in_winning", "sat_prob"] {
            assert_eq!(x[key], y[key], "{x} vs {y}");
        }
        match (x["risk"].as_f64(), y["risk"].as_f64()) {
            (Some(r), Some(q)) => assert!((r - q).abs() <= tol * r.abs().max(1.0), "{x} vs {y}"),
            (r, q) => assert_eq!(r, q),
        }
    }
}

#[test]
fn text_output_has_summary_and_policy() {
    let out = kobuchi(&["check", "models/robot5.toml"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("winning"), "{text}");
    assert!(text.contains("initial    (5,5)"), "{text}");
    assert!(text.contains("policy π*"), "{text}");
    assert!(text.contains("UL") || text.contains("UR") || text.contains("DL"));
}

#[test]
fn output_file_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.json");
    let p = path.to_str().unwrap();
    let out = kobuchi(&["check", "models/robot5.toml", "--format", "json", "-o", p]);
    assert!(out.status.success());
    assert!(out.stdout.is_empty());
    let j: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(j["initial"]["state"], "(5,5)");
}

#[test]
fn policy_listing_names_states_memory_and_actions() {
    let j = json_of(&["check", "models/robot5.toml", "--format", "json"]);
    let policy = j["policy"].as_array().expect("policy is a list");
    assert!(!policy.is_empty());
    assert_eq!(policy[0]["state"], "(5,5)");
    for e in policy {
        assert!(["UL", "UR", "DL", "DR"].contains(&e["action"].as_str().unwrap()));
        assert!(e["memory"].is_string());
        let p = e["sat_prob"].as_f64().unwrap();
        assert!(p > 0.0 && p <= 1.0);
        assert_eq!(e["risk"].is_null(), !e["in_winning"].as_bool().unwrap());
    }
}

// ------------------------------------------------ bad input

fn assert_exit2(args: &[&str], needle: &str) {
    let out = kobuchi(args);
    assert_eq!(out.status.code(), Some(2), "kobuchi {args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(needle), "stderr of {args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_input_exits_2_with_a_diagnostic() {
    assert_exit2(
        &["check", "models/robot5.toml", "--initial", "(9,9)"],
        "(9,9)",
    );
    assert_exit2(
        &["check", "models/robot5.toml", "--spec", "G (a &"],
        "--spec:1:",
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[grid]\nsize = \"five\"\n").unwrap();
    assert_exit2(&["check", bad.to_str().unwrap()], "bad.toml:");
    // A model without [spec] needs --spec.
    let nospec = dir.path().join("nospec.toml");
    std::fs::write(
        &nospec,
        "name = \"g\"\n[grid]\nsize = 2\ninitial = \"(1,1)\"\nlabels = { a = [\"(1,1)\"] }\ndwell = { dist = \"exponential\", base = 1.0, slope = 1.0 }\n",
    )
    .unwrap();
    assert_exit2(&["check", nospec.to_str().unwrap()], "--spec");
    let out = kobuchi(&[
        "check",
        nospec.to_str().unwrap(),
        "--spec",
        "G F a",
        "-k",
        "3",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

// ------------------------------------------------ goldens

fn models() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(crate_dir().join("models"))
        .expect("models/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

/// The summary of a `check --format json` output: everything but the policy, which
/// is replaced by its length and its first rows (a reviewable snapshot; the whole
/// policy is checked by exact evaluation in `optimal_policy_attains_the_optimum`).
fn summary(out: &[u8], rows: usize) -> String {
    let mut j: Value = serde_json::from_slice(out).expect("valid JSON");
    let policy = j["policy"].as_array().cloned().unwrap_or_default();
    let obj = j.as_object_mut().unwrap();
    obj.remove("policy");
    obj.insert("policy_rows".into(), policy.len().into());
    obj.insert(
        "policy_first_rows".into(),
        Value::Array(policy.into_iter().take(rows).collect()),
    );
    serde_json::to_string_pretty(&j).unwrap()
}

#[test]
fn golden_check_summaries_for_every_model() {
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(crate_dir().join("golden/check"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        for path in models() {
            let rel = path.strip_prefix(crate_dir()).unwrap();
            let rel = rel.to_str().unwrap();
            let name = Path::new(rel).file_stem().unwrap().to_str().unwrap();
            // robot100's spec K = 20 leaves W empty (K ≥ 2N − 3 is needed; see
            // robot_worlds_need_k_of_2n_minus_3); its product is too large to snapshot at
            // a K that does not, so it is checked there instead.
            let extra: &[&str] = match name {
                "robot100" => continue,
                "robot20" => &["-k", "40"],
                _ => &[],
            };
            let mut args = vec!["check", rel, "--format", "json"];
            args.extend_from_slice(extra);
            let out = kobuchi(&args);
            assert!(
                out.status.success(),
                "{rel}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            insta::assert_snapshot!(name.to_string(), summary(&out.stdout, 4));
        }
    });
}

#[test]
fn robot5_closed_forms_are_exact() {
    // README and docs/counting.md: Pr_max(φ_ex) at (5,5) is 0 for K ≤ 8, 9/16 at K = 12
    // and 249/256 at K = 20 (dyadic, so exact in binary and in the 9-digit output).
    for (k, want) in [(8, 0.0), (12, 9.0 / 16.0), (20, 249.0 / 256.0)] {
        let ks = k.to_string();
        let j = json_of(&["check", "models/robot5.toml", "-k", &ks, "--format", "json"]);
        assert_eq!(j["initial"]["sat_prob"].as_f64(), Some(want), "K = {k}");
    }
}

#[test]
fn robot_worlds_need_k_of_2n_minus_3() {
    // robot20 at its spec's K = 20 < 2·20 − 3 has an empty winning region; at K = 40 not.
    let j = json_of(&["check", "models/robot20.toml", "--format", "json"]);
    assert_eq!(j["winning"]["states"], 0);
    assert_eq!(j["initial"]["sat_prob"].as_f64(), Some(0.0));
    let j = json_of(&[
        "check",
        "models/robot20.toml",
        "-k",
        "40",
        "--format",
        "json",
    ]);
    assert!(j["winning"]["states"].as_u64().unwrap() > 0);
}

#[test]
fn optimal_policy_attains_the_optimum() {
    // π* evaluated exactly on its induced chain (a second algorithm: linear evaluation,
    // not the optimiser) attains Pr_max everywhere and the min risk on W.
    use eval::{evaluate_risk, evaluate_safety};
    use kobuchi::exact::analysis::Analysis;
    use kobuchi::problem::{Problem, Request};
    for path in models() {
        if path.ends_with("robot100.toml") {
            continue;
        }
        for product in [ProductKind::Full, ProductKind::Reachable] {
            let req = Request {
                product,
                ..Request::default()
            };
            let p = Problem::load(&path, &req).unwrap();
            let a = Analysis::of(&p);
            let sat = evaluate_safety(&a.product, &a.policy.to_deterministic());
            let risk = evaluate_risk(
                &a.product,
                &a.policy.to_deterministic(),
                &a.succ_risk,
                a.params.gamma_r,
            );
            for s in a.reachable.ones() {
                let opt = a.reach.values[kobuchi::product::ProdState::new(s)];
                assert!(
                    (sat[s] - opt).abs() <= 1e-9,
                    "{}: state {s}: π* gives {} but Pr_max = {opt}",
                    path.display(),
                    sat[s]
                );
                if a.winning.states.contains(s) {
                    let v = a.risk.values[kobuchi::product::ProdState::new(s)];
                    assert!(
                        (risk[s] - v).abs() <= 1e-8 * v.max(1.0),
                        "{}: state {s}: risk {} vs min {v}",
                        path.display(),
                        risk[s]
                    );
                }
            }
        }
    }
}

#[test]
fn output_is_deterministic() {
    let a = kobuchi(&["check", "models/robot5.toml", "--format", "json"]);
    let b = kobuchi(&["check", "models/robot5.toml", "--format", "json"]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn a_proposition_that_is_no_label_is_an_error_listing_the_labels() {
    let out = kobuchi(&["check", "models/robot5.toml", "--spec", "G F zz", "-k", "2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("--spec:1:5: error: proposition \"zz\" is not a label of the model"),
        "{err}"
    );
    // robot5's labels are a, b, c (docs/semantics.md); none is near `zz`.
    assert!(err.contains("expected \"a\", \"b\", \"c\""), "{err}");
    assert!(!err.contains("did you mean"), "{err}");
    // A near spelling is suggested, also on a PRISM model (whose quoted propositions may
    // be expressions: `gaol` is not one either).
    let out = kobuchi(&[
        "check",
        "models/prism/walk.nm",
        "--spec",
        "F \"gaol\"",
        "-k",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("--spec:1:3: error: proposition \"gaol\""),
        "{err}"
    );
    assert!(
        err.contains("expected \"goal\", \"init\", \"never\", \"trap\""),
        "{err}"
    );
    assert!(err.contains("did you mean \"goal\"?"), "{err}");
}

/// A declared label that holds in no state (walk.nm's `never`) is a label: false
/// everywhere, with a warning; F never fails surely, G !never holds surely.
#[test]
fn a_label_that_holds_nowhere_is_false_and_warned() {
    let run = |spec: &str| {
        json_of(&[
            "check",
            "models/prism/walk.nm",
            "--spec",
            spec,
            "-k",
            "2",
            "--format",
            "json",
        ])
    };
    let j = run("F \"never\"");
    assert_eq!(j["warnings"].as_array().unwrap().len(), 1);
    assert!(j["warnings"][0].as_str().unwrap().contains("`never`"));
    for i in j["initial_states"].as_array().unwrap() {
        assert_eq!(i["sat_prob"], 0.0);
    }
    let j = run("G !\"never\"");
    for i in j["initial_states"].as_array().unwrap() {
        assert_eq!(i["sat_prob"], 1.0);
    }
}

/// The text of `check` and `evaluate` on a model with three initial states: one line
/// each and the range (golden; the values are Storm's, tests/prism_storm.rs
/// `every_initial_state_has_storms_value`).
#[test]
fn golden_texts_list_every_initial_state() {
    let dir = tempfile::tempdir().expect("temp dir");
    let policy = dir.path().join("pi.json");
    let policy = policy.to_str().unwrap();
    let base = ["models/prism/walk.nm", "--spec", "F \"goal\"", "-k", "4"];
    let mut args = vec!["check"];
    args.extend(base);
    args.extend(["--top", "3", "--save-policy", policy]);
    let check = kobuchi(&args);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let mut args = vec!["evaluate"];
    args.extend(base);
    args.extend(["--policy", policy]);
    let eval = kobuchi(&args);
    assert!(
        eval.status.success(),
        "{}",
        String::from_utf8_lossy(&eval.stderr)
    );
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(crate_dir().join("golden/check"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        insta::assert_snapshot!("walk_text", String::from_utf8_lossy(&check.stdout));
        insta::assert_snapshot!("walk_evaluate_text", String::from_utf8_lossy(&eval.stdout));
    });
}

/// Only the reachable product's own size counts against the transition limit with
/// `--product reachable`: with the limit at the size of robot5's reachable part (below
/// that of S × F), `--product full` is refused
/// and `--product reachable` gives the same initial figures as without a limit.
#[test]
fn reachable_product_counts_only_itself_against_the_limit() {
    let run = |product: &str, limit: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_kobuchi"));
        c.args(["check", "--format", "json", "--product", product])
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/robot5.toml"));
        if let Some(l) = limit {
            c.env("KOBUCHI_MAX_TRANSITIONS", l);
        }
        c.output().unwrap()
    };
    let json = |o: &Output| -> serde_json::Value {
        serde_json::from_slice(&o.stdout).expect("check prints JSON")
    };
    let free = run("reachable", None);
    assert!(free.status.success());
    let free = json(&free);
    let (full_n, reach_n) = (
        free["product"]["transitions"].as_u64().unwrap(),
        free["product"]["reachable_transitions"].as_u64().unwrap(),
    );
    assert!(reach_n < full_n, "{reach_n} < {full_n}");
    let limit = reach_n.to_string();
    let refused = run("full", Some(&limit));
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("KOBUCHI_MAX_TRANSITIONS"));
    let ok = run("reachable", Some(&limit));
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert_eq!(json(&ok)["initial"], free["initial"]);
    let below = (reach_n - 1).to_string();
    let refused = run("reachable", Some(&below));
    assert_eq!(refused.status.code(), Some(2));
}

#[test]
fn text_lists_the_top_rows_of_the_policy_and_json_all() {
    let j = json_of(&["check", "models/robot5.toml", "--format", "json"]);
    let all = j["policy"].as_array().unwrap().len();
    let rows = |args: &[&str]| {
        let out = kobuchi(args);
        let text = String::from_utf8(out.stdout).unwrap();
        let body = text
            .split("memory = automaton state)\n")
            .nth(1)
            .unwrap()
            .to_string();
        // The header line, then the rows, then perhaps the "… more rows" line.
        (body.lines().count() - 1, body)
    };
    let (n, body) = rows(&["check", "models/robot5.toml"]);
    assert_eq!(n, 20 + 1, "{body}");
    assert!(
        body.contains(&format!("… {} more rows", all - 20)),
        "{body}"
    );
    let (n, _) = rows(&["check", "models/robot5.toml", "--top", "0"]);
    assert_eq!(n, all);
    let (n, _) = rows(&["check", "models/robot5.toml", "--top", "3"]);
    assert_eq!(n, 3 + 1);
}
