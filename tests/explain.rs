//! `check`'s explanation of an empty W or an initial state outside W, end to end through
//! the binary, each claim checked against the model read directly and the bounded
//! semantics of docs/semantics.md (no K+1 consecutive letters without p for `G F p`, no
//! letter with c for `G !c`): the witness steps exist in the model with the stated
//! probabilities (the least over all actions, or π*'s action), the word of the path
//! violates the bounded specification exactly at its last letter, and the least K
//! agrees with closed forms (grid5x5: none; robot N: 2N − 3).

#[path = "common/bin.rs"]
mod bin;
use bin::{crate_dir, json_of, kobuchi};
use kobuchi::problem::{Request, load_model};
use kobuchi::smdp::Smdp;
use serde_json::Value;

const GRID: &str = "models/prism/grid5x5.prism";
const GRID_SPEC: &str = r#"G F "start" & G F "goal" & G !"trap""#;

fn model(path: &str) -> Smdp {
    load_model(&crate_dir().join(path), &Request::default()).expect("model loads")
}

/// T(t | s, a) summed over the outcomes of the choice of `a` at `s`.
fn prob(m: &Smdp, s: &str, a: &str, t: &str) -> f64 {
    let (s, t) = (m.state_by_name(s).unwrap(), m.state_by_name(t).unwrap());
    let a = m.action_by_name(a).unwrap();
    m.choice(s, a)
        .unwrap()
        .outcomes
        .iter()
        .filter(|o| o.target == t)
        .map(|o| o.prob)
        .sum()
}

/// The least T(t | s, a) over the actions `a` of `s`.
fn least_prob(m: &Smdp, s: &str, t: &str) -> f64 {
    let sid = m.state_by_name(s).unwrap();
    m.choices[sid.0 as usize]
        .iter()
        .map(|c| prob(m, s, &m.actions[c.action.0 as usize], t))
        .fold(f64::INFINITY, f64::min)
}

/// The index of the first letter of `word` at which the bounded reading of
/// `G F p1 & … & G F pn & G !bad` (docs/semantics.md) is violated: a letter with
/// `bad`, or the (K+1)-th consecutive letter without some `p`.
fn first_violation(word: &[Vec<String>], recur: &[&str], bad: &str, k: usize) -> Option<usize> {
    let mut without = vec![0usize; recur.len()];
    for (i, letter) in word.iter().enumerate() {
        if letter.iter().any(|l| l == bad) {
            return Some(i);
        }
        for (n, p) in without.iter_mut().zip(recur) {
            *n = if letter.iter().any(|l| l == p) {
                0
            } else {
                *n + 1
            };
            if *n > k {
                return Some(i);
            }
        }
    }
    None
}

fn letters(path: &[Value]) -> Vec<Vec<String>> {
    path.iter()
        .map(|e| {
            e["letter"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| l.as_str().unwrap().to_string())
                .collect()
        })
        .collect()
}

#[test]
fn grid5x5_explanation_names_the_slipping_self_loop() {
    let m = model(GRID);
    // Directly on the model: every action of every state stays put with positive
    // probability, and no label has both "start" and "goal". So under every policy,
    // K+1 stays in a row happen with positive probability from anywhere, reading K+1
    // letters without "start" or without "goal": W is empty for every K.
    for (s, name) in m.states.iter().enumerate() {
        assert!(
            least_prob(&m, name, name) > 0.0,
            "{name} has no forced self-loop"
        );
        let l = &m.labels[s];
        assert!(!(l.iter().any(|x| x == "start") && l.iter().any(|x| x == "goal")));
    }
    let k = 5;
    let j = json_of(&[
        "check", GRID, "--spec", GRID_SPEC, "-k", "5", "--format", "json",
    ]);
    assert_eq!(j["winning"]["states"], 0);
    let e = &j["explanation"];
    assert_eq!(e["empty_winning"], true);
    assert_eq!(e["initial_outside_winning"], true);
    assert_eq!(e["zero_probability"], true);
    assert_eq!(
        e["least_k"],
        serde_json::json!({"from": 6, "bound": 10, "k": null, "stopped": null})
    );
    let w = &e["witness"];
    assert_eq!(w["scope"], "every_policy");
    let path = w["path"].as_array().unwrap();
    let mut p = 1.0;
    for (i, pair) in path.windows(2).enumerate() {
        let (s, t) = (
            pair[0]["state"].as_str().unwrap(),
            pair[1]["state"].as_str().unwrap(),
        );
        assert_eq!(pair[0]["action"], Value::Null, "step {i}: any action");
        let want = least_prob(&m, s, t);
        assert_eq!(pair[0]["probability"].as_f64(), Some(want), "step {i}");
        p *= want;
    }
    assert_eq!(w["probability"].as_f64(), Some(p));
    // The slip self-loop at the initial l=0, K+1 letters without "goal".
    assert!(path.iter().all(|e| e["state"] == "l=0"));
    let word = letters(path);
    assert_eq!(
        first_violation(&word, &["start", "goal"], "trap", k),
        Some(path.len() - 1)
    );
    assert_eq!(path.len(), k + 1);
    assert_eq!(path.last().unwrap()["memory"], "sink");
    assert!(path[..k].iter().all(|e| e["memory"] != "sink"));
    assert_eq!(
        w["cycle"],
        serde_json::json!({"start": 0, "length": 1, "repeats": 5})
    );
}

#[test]
fn grid5x5_text_explains_the_empty_result() {
    let out = kobuchi(&["check", GRID, "--spec", GRID_SPEC, "-k", "5"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(crate_dir().join("golden/check"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| insta::assert_snapshot!("grid5x5_text", text));
}

#[test]
fn an_empty_policy_is_not_saved() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("pi.json");
    let out = kobuchi(&[
        "check",
        GRID,
        "--spec",
        GRID_SPEC,
        "-k",
        "5",
        "--save-policy",
        file.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    assert!(!file.exists());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("π* not written"), "{err}");
}

#[test]
fn robot20_least_k_is_2n_minus_3() {
    // models/README.md: the fastest a → b → a round trip of robot N has 2(N−1) − 1
    // letters without a, so W ≠ ∅ needs K ≥ 2N − 3 = 37 (and then holds).
    let j = json_of(&["check", "models/robot20.toml", "--format", "json"]);
    assert_eq!(j["winning"]["states"], 0);
    assert_eq!(j["explanation"]["least_k"]["k"], 37);
    let j = json_of(&[
        "check",
        "models/robot20.toml",
        "--explain-bound",
        "36",
        "--format",
        "json",
    ]);
    assert_eq!(j["explanation"]["least_k"]["k"], Value::Null);
    assert_eq!(j["explanation"]["least_k"]["bound"], 36);
}

#[test]
fn robot5_witness_follows_the_optimal_policy_into_c() {
    let m = model("models/robot5.toml");
    let j = json_of(&["check", "models/robot5.toml", "--format", "json"]);
    let e = &j["explanation"];
    assert_eq!(e["empty_winning"], false);
    assert_eq!(e["initial_outside_winning"], true);
    assert_eq!(e["least_k"], Value::Null);
    let w = &e["witness"];
    // (5,5) has no successor common to all its actions: no path is forced.
    assert_eq!(w["scope"], "optimal_policy");
    let policy = j["policy"].as_array().unwrap();
    let path = w["path"].as_array().unwrap();
    let mut p = 1.0;
    for pair in path.windows(2) {
        let (s, t) = (
            pair[0]["state"].as_str().unwrap(),
            pair[1]["state"].as_str().unwrap(),
        );
        let a = pair[0]["action"].as_str().unwrap();
        let rule = policy
            .iter()
            .find(|r| r["state"] == s && r["memory"] == pair[0]["memory"])
            .expect("the path stays where π* is listed");
        assert_eq!(rule["action"], a);
        let want = prob(&m, s, a, t);
        assert!(want > 0.0);
        assert_eq!(pair[0]["probability"].as_f64(), Some(want));
        p *= want;
    }
    assert_eq!(w["probability"].as_f64(), Some(p));
    let word = letters(path);
    assert_eq!(
        first_violation(&word, &["a", "b"], "c", 20),
        Some(path.len() - 1)
    );
    assert_eq!(path.last().unwrap()["memory"], "sink");
}

#[test]
fn nothing_to_explain_is_null() {
    // robot5 from (3,3) at K = 20: (3,3) is in W, so there is nothing to explain.
    let j = json_of(&[
        "check",
        "models/robot5.toml",
        "--initial",
        "(3,3)",
        "--format",
        "json",
    ]);
    assert_eq!(j["initial"]["in_winning"], true);
    assert_eq!(j["explanation"], Value::Null);
}

#[test]
fn validate_prints_na_over_an_empty_w_p() {
    let out = kobuchi(&[
        "validate", GRID, "--spec", GRID_SPEC, "-k", "5", "--runs", "2", "--seed", "1",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("n/a (W_p is empty)"), "{text}");
    assert!(!text.contains("Ind^k 0.0000"), "{text}");
}

#[test]
fn a_probability_short_of_one_does_not_print_as_one() {
    // robot5 at K = 100: (5,5) is outside W with Pr_max within 1e-12 of 1.
    let j = json_of(&[
        "check",
        "models/robot5.toml",
        "-k",
        "100",
        "--format",
        "json",
    ]);
    let p = j["initial"]["sat_prob"].as_f64().unwrap();
    assert_eq!(j["initial"]["in_winning"], false);
    assert!(p < 1.0 && 1.0 - p < 1e-9, "{p}");
    let out = kobuchi(&["check", "models/robot5.toml", "-k", "100"]);
    let text = String::from_utf8(out.stdout).unwrap();
    let d: f64 = format!("{:.1e}", 1.0 - p).parse().unwrap();
    let want = format!("not in W, Pr_max = 1 − {d:e},");
    assert!(text.contains(&want), "{want} not in:\n{}", &text[..600]);
}
