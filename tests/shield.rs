//! Shields (`exact::shield`, `check --save-shield`): the winning shield against W and
//! W_p recomputed here as the greatest fixpoint on the product's CSR; the threshold
//! shield's values against Pr_max; the file the CLI writes against the library.

#[path = "common/bin.rs"]
mod bin;
use bin::{crate_dir, kobuchi};
use kobuchi::exact::analysis::Analysis;
use kobuchi::exact::shield::shield;
use kobuchi::problem::{Problem, Request};
use kobuchi::product::{ProdState, Product};

fn problem(model: &str) -> Problem {
    Problem::load(&crate_dir().join(model), &Request::default()).expect("loads")
}

/// W by the plain fixpoint of docs/semantics.md: drop states with no choice whose
/// successors all stay, until nothing changes.
fn greatest_fixpoint(p: &Product) -> Vec<bool> {
    let mut w: Vec<bool> = p.states().map(|s| !p.is_rejecting(s)).collect();
    loop {
        let mut changed = false;
        for s in p.states() {
            if w[s.index()]
                && !p
                    .choices(s)
                    .any(|c| p.succ_pairs(c).all(|(t, _)| w[t.index()]))
            {
                w[s.index()] = false;
                changed = true;
            }
        }
        if !changed {
            return w;
        }
    }
}

#[test]
fn winning_shield_is_a_phi_on_w() {
    for model in [
        "models/robot5.toml",
        "models/maintenance.toml",
        "models/queue.toml",
    ] {
        let pr = problem(model);
        let a = Analysis::of(&pr);
        let p = &a.product;
        let w = greatest_fixpoint(p);
        let sh = shield(&a, None).unwrap();
        for s in p.states() {
            let want: Vec<u32> = if w[s.index()] {
                p.choices(s)
                    .filter(|&c| p.succ_pairs(c).all(|(t, _)| w[t.index()]))
                    .map(|c| p.choice_action[c].0)
                    .collect()
            } else {
                Vec::new()
            };
            let got: Vec<u32> = sh.actions(s).iter().map(|a| a.0).collect();
            assert_eq!(got, want, "{model}: state {}", s.0);
            assert!(sh.entries(s).all(|e| sh.value[e] == 1.0));
        }
        assert!(w.iter().any(|&b| b), "{model}: W is not empty");
    }
}

#[test]
fn threshold_shield_values_and_extremes() {
    let pr = problem("models/robot5.toml");
    let a = Analysis::of(&pr);
    let p = &a.product;
    let w = greatest_fixpoint(p);
    let all = shield(&a, Some(1.0)).unwrap();
    let tight = shield(&a, Some(0.0)).unwrap();
    let win = shield(&a, None).unwrap();
    let mut outside = 0;
    for s in p.states().filter(|&s| !p.is_rejecting(s)) {
        // λ = 1 allows every enabled action.
        assert_eq!(all.entries(s).len(), p.choices(s).len());
        // The value of an action: Σ T · Pr_max of its successors, 1 on W_p.
        for e in all.entries(s) {
            let c = all.choice[e];
            let q: f64 = p.succ_pairs(c).map(|(t, pr)| pr * a.reach.values[t]).sum();
            let want = if p.succ_pairs(c).all(|(t, _)| w[t.index()]) {
                1.0
            } else {
                q
            };
            assert!((all.value[e] - want).abs() <= 1e-12, "state {}", s.0);
        }
        if w[s.index()] {
            // λ = 0 on W is A_φ.
            assert_eq!(tight.actions(s), win.actions(s));
        } else if p.choices(s).next().is_some() {
            // λ = 0 outside W: the actions attaining Pr_max (within its precision).
            outside += 1;
            let best = tight.entries(s).map(|e| tight.value[e]).fold(0.0, f64::max);
            assert!((best - a.reach.values[s]).abs() <= 2.0 * a.reach.error_bound() + 1e-12);
            assert!(!tight.entries(s).is_empty());
        }
    }
    assert!(outside > 0, "robot5 has states outside W");
    assert!(shield(&a, Some(1.5)).is_err() && shield(&a, Some(-0.1)).is_err());
}

#[test]
fn save_shield_writes_the_library_shield() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("shield.json");
    let f = file.display().to_string();
    let out = kobuchi(&[
        "check",
        "models/robot5.toml",
        "--save-shield",
        &f,
        "-o",
        "/dev/null",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let pr = problem("models/robot5.toml");
    let a = Analysis::of(&pr);
    let sh = shield(&a, None).unwrap();
    assert_eq!(v["kind"], "winning");
    assert_eq!(v["allowed_pairs"], sh.choice.len());
    for st in v["states"].as_array().unwrap() {
        let s = ProdState(st["index"].as_u64().unwrap() as u32);
        let names: Vec<&str> = st["actions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["action"].as_str().unwrap())
            .collect();
        let want: Vec<&str> = sh
            .actions(s)
            .iter()
            .map(|x| pr.smdp.actions[x.0 as usize].as_str())
            .collect();
        assert_eq!(names, want);
        assert_eq!(st["in_w"], a.winning.states.contains(s.index()));
    }
    // A threshold outside [0, 1] is an input error, and nothing is written.
    let bad = dir.path().join("bad.json");
    let b = bad.display().to_string();
    let out = kobuchi(&[
        "check",
        "models/robot5.toml",
        "--save-shield",
        &b,
        "--shield-threshold",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected a number in [0, 1]"));
    assert!(!bad.exists());
}
