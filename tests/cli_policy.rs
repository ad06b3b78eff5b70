//! `kobuchi evaluate`, `kobuchi sweep`, `check --save-policy` and `export --policy=FILE`
//! end to end through the binary (issue 9's "done when"): π* saved and evaluated gives
//! 249/256 with zero gap; a bad policy exits 2 with a located error; the sweep prints
//! and plots the curve; the exported chain of a saved π* equals π*'s own chain.

use serde_json::Value;

#[path = "common/bin.rs"]
mod bin;
use bin::kobuchi;

fn ok(args: &[&str]) -> String {
    let o = kobuchi(args);
    assert!(
        o.status.success(),
        "kobuchi {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn saved_optimal_policy_evaluates_to_249_over_256_with_zero_gap() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.json");
    let p = p.to_str().unwrap();
    ok(&["check", "models/robot5.toml", "--save-policy", p]);
    for product in ["reachable", "full"] {
        let out = ok(&[
            "evaluate",
            "models/robot5.toml",
            "--policy",
            p,
            "--product",
            product,
            "--format",
            "json",
        ]);
        let v: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["initial"]["sat_prob"].as_f64(), Some(249.0 / 256.0));
        assert_eq!(v["initial"]["gap"].as_f64(), Some(0.0));
        assert_eq!(v["states_not_optimal"].as_u64(), Some(0));
        assert!(v["states"].as_array().unwrap().len() > 100);
    }
    let text = ok(&["evaluate", "models/robot5.toml", "--policy", p]);
    assert!(
        text.contains("Pr = 0.97265625 (Pr_max = 0.97265625, gap = 0)"),
        "{text}"
    );
    // The chain the saved π* induces has one state per state reachable under it
    // (rejecting states absorbing), and each row is a distribution.
    let v: Value = serde_json::from_str(&ok(&[
        "evaluate",
        "models/robot5.toml",
        "--policy",
        p,
        "--format",
        "json",
    ]))
    .unwrap();
    let b = ok(&[
        "export",
        "models/robot5.toml",
        &format!("--policy={p}"),
        "--to",
        "explicit",
    ]);
    let tra: Vec<&str> = b
        .split("==> ")
        .find(|x| x.contains(".tra <=="))
        .unwrap()
        .lines()
        .skip(1)
        .collect();
    let n: u64 = tra[0].split_whitespace().next().unwrap().parse().unwrap();
    assert_eq!(Some(n), v["reachable_under_policy"].as_u64());
    let mut sums = vec![0.0; n as usize];
    for row in &tra[1..] {
        let f: Vec<&str> = row.split_whitespace().collect();
        sums[f[0].parse::<usize>().unwrap()] += f[2].parse::<f64>().unwrap();
    }
    assert!(sums.iter().all(|x| (x - 1.0).abs() < 1e-12));
}

#[test]
fn bad_policy_exits_2_with_a_located_error() {
    let o = kobuchi(&[
        "evaluate",
        "models/robot5.toml",
        "--policy",
        "policies/bad/unknown_action.json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(
        err.starts_with("policies/bad/unknown_action.json:5:35: error: unknown action `LEFT`"),
        "{err}"
    );
    let o = kobuchi(&[
        "evaluate",
        "models/robot5.toml",
        "--policy",
        "policies/bad/undefined_reachable_state.json",
        "--undefined",
        "uniform",
    ]);
    assert!(o.status.success());
    let o = kobuchi(&[
        "evaluate",
        "models/robot5.toml",
        "--policy",
        "no/such/file.json",
    ]);
    // A missing input file is bad input (exit 2); a file not written is exit 1.
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn sweep_prints_and_plots_the_curve() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("sweep.svg");
    let out = ok(&[
        "sweep",
        "models/robot5.toml",
        "-k",
        "1..30",
        "--step",
        "3",
        "--format",
        "json",
        "--plots",
        dir.path().to_str().unwrap(),
    ]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let pts = v["points"].as_array().unwrap();
    let ks: Vec<u64> = pts.iter().map(|p| p["k"].as_u64().unwrap()).collect();
    assert_eq!(ks, vec![1, 4, 7, 10, 13, 16, 19, 22, 25, 28, 30]);
    for p in pts {
        if p["k"].as_u64().unwrap() <= 8 {
            assert_eq!(p["pr_max"].as_f64(), Some(0.0));
        }
    }
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let o = kobuchi(&["sweep", "models/robot5.toml", "--k", "9..3"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn learned_policy_is_saved_and_evaluated() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("l.json");
    let p = p.to_str().unwrap();
    ok(&[
        "learn",
        "models/robot5.toml",
        "--episodes",
        "300",
        "--save-policy",
        p,
    ]);
    let v: Value = serde_json::from_str(&ok(&[
        "evaluate",
        "models/robot5.toml",
        "--policy",
        p,
        "--undefined",
        "uniform",
        "--format",
        "json",
    ]))
    .unwrap();
    let (sat, max) = (
        v["initial"]["sat_prob"].as_f64().unwrap(),
        v["initial"]["pr_max"].as_f64().unwrap(),
    );
    assert!(sat <= max + 1e-12 && v["coverage"]["rules"].as_u64().unwrap() > 0);
}

#[test]
fn validate_reports_external_policies_beside_the_learned_runs() {
    // π* from `check`, handed to `validate --policy`, is evaluated on validate's own
    // exact analysis: 249/256 with zero gap, next to the learned runs.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.json");
    let p = p.to_str().unwrap();
    ok(&["check", "models/robot5.toml", "--save-policy", p]);
    let text = ok(&[
        "validate",
        "models/robot5.toml",
        "--runs",
        "2",
        "--policy",
        p,
    ]);
    assert!(text.contains("W_p^k = W_p in"), "{text}");
    assert!(text.contains("evaluated exactly"), "{text}");
    let j: Value = serde_json::from_str(&ok(&[
        "validate",
        "models/robot5.toml",
        "--runs",
        "2",
        "--policy",
        p,
        "--format",
        "json",
    ]))
    .unwrap();
    assert_eq!(j["validation"]["runs"], 2);
    let init = &j["policies"][0]["initial"];
    assert_eq!(init["sat_prob"].as_f64(), Some(249.0 / 256.0));
    assert_eq!(init["gap"].as_f64(), Some(0.0));
}
