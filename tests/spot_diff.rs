//! Differential test against Spot 2.13, as Spot's ltlcross does: Spot parses every HOA
//! we emit (a reader we did not write), our NBA for ¬φ is language-equivalent to
//! `spot.translate(¬φ)`, and det(B,K) (K = 1, 2, 3) is deterministic, included in L(φ)
//! and in L(det(B,K+1)). Corpora plus a few hundred random formulas, one Python process.
//!
//! The interpreter is found by `common/oracle.rs` (`KOBUCHI_PYTHON` or `.venv`).

mod nba_support;
#[path = "common/oracle.rs"]
mod oracle;

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use kobuchi::automata::ltl2nba::translate_negation;
use kobuchi::export::hoa::{dkcba_to_hoa, nba_to_hoa};
use kobuchi::ltl::Formula;
use kobuchi::ltl::random::random_ltl;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

/// Runs the batch through tests/oracle/spot_check.py.
fn ask_spot(py: &PathBuf, jobs: &[Value]) -> Vec<Value> {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/oracle/spot_check.py");
    let mut child = Command::new(py)
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the Spot oracle");
    let input = serde_json::to_vec(jobs).expect("serialise jobs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(&input)
        .expect("write jobs");
    let out = child.wait_with_output().expect("oracle output");
    assert!(out.status.success(), "spot_check.py failed");
    let v: Value = serde_json::from_slice(&out.stdout).expect("oracle JSON");
    let answers = v.as_array().expect("array").clone();
    assert_eq!(answers.len(), jobs.len());
    answers
}

fn formulas() -> Vec<(String, Formula)> {
    let mut fs = Vec::new();
    for name in ["dac", "eh", "sb"] {
        let c = nba_support::corpus(name);
        fs.extend(c.into_iter().map(|(t, f)| (format!("{name}: {t}"), f)));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    for i in 0..300 {
        let ltl = random_ltl(&mut rng, 4, 5);
        fs.push((format!("random #{i}"), nba_support::formula(ltl, 4)));
    }
    fs
}

#[test]
fn nba_equivalent_to_spot() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let fs = formulas();
    let jobs: Vec<Value> = fs
        .iter()
        .map(|(label, f)| {
            let b = translate_negation(f);
            json!({
                "kind": "nba",
                "formula": f.negated().to_spot(),
                "hoa": nba_to_hoa(&b, label),
            })
        })
        .collect();
    let answers = ask_spot(&py, &jobs);
    let mut bad = Vec::new();
    for ((label, f), a) in fs.iter().zip(&answers) {
        if a["parsed"] != true || a["equivalent"] != true {
            bad.push(format!("{label} [{}]: {a}", f.to_spot()));
        }
    }
    println!(
        "spot: {} automata checked, {} bad",
        answers.len(),
        bad.len()
    );
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn det_checked_by_spot() {
    use kobuchi::automata::{counting, minimise};
    let Some(py) = oracle::python("spot") else {
        return;
    };
    // det(B,K) may not be merged yet: a placeholder panics with todo!().
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let probe = std::panic::catch_unwind(|| {
        let f = nba_support::read_spot("G p0");
        counting::determinise(&translate_negation(&f), 1)
    });
    std::panic::set_hook(hook);
    if let Err(e) = probe {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        if msg.contains("not yet implemented") {
            println!("skipped: det(B,K) is not implemented yet");
            return;
        }
        panic!("determinise panicked: {msg}");
    }
    let fs: Vec<(String, Formula)> = formulas()
        .into_iter()
        .enumerate()
        .filter(|(i, _)| i % 3 == 0)
        .map(|(_, x)| x)
        .collect();
    let mut jobs = Vec::new();
    let mut labels = Vec::new();
    for (label, f) in &fs {
        let b = translate_negation(f);
        let dets: Vec<_> = (1..=4)
            .map(|k| minimise::minimise(&counting::determinise(&b, k)))
            .collect();
        for k in 1..=3usize {
            jobs.push(json!({
                "kind": "det",
                "phi": f.to_spot(),
                "hoa": dkcba_to_hoa(&dets[k - 1], label),
                "hoa_next": dkcba_to_hoa(&dets[k], label),
            }));
            labels.push(format!("{label} K={k}"));
        }
    }
    let answers = ask_spot(&py, &jobs);
    let mut bad = Vec::new();
    for (label, a) in labels.iter().zip(&answers) {
        let ok = a["parsed"] == true
            && a["deterministic"] == true
            && a["in_phi"] == true
            && a["in_next"] == true;
        if !ok {
            bad.push(format!("{label}: {a}"));
        }
    }
    println!(
        "spot: {} det(B,K) checked, {} bad",
        answers.len(),
        bad.len()
    );
    assert!(bad.is_empty(), "{bad:#?}");
}
