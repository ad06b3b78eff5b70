//! Storm agreement: models are exported (PRISM language and explicit files), checked by
//! Storm through `tests/oracle/storm_batch.py` (one Python process per test), and
//! Storm's numbers are compared with kobuchi's at every state, matched by the exported
//! valuation. Skips with a message when no Python with stormpy is found, unless
//! `KOBUCHI_REQUIRE_ORACLES=1`.

use kobuchi::export::explicit::to_explicit;
use kobuchi::export::mdp::{ExportModel, expected_choice_rewards};
use kobuchi::export::prism::to_prism;
use kobuchi::smdp::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;

// ---------------------------------------------------------------------------------
// Oracle discovery and the batch protocol

/// The Python interpreter with stormpy, per the project's discovery order, or `None`
/// after printing why (panics instead when oracles are required).
fn python() -> Option<PathBuf> {
    let required = std::env::var("KOBUCHI_REQUIRE_ORACLES").is_ok_and(|v| v == "1");
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let candidates: Vec<PathBuf> = std::env::var_os("KOBUCHI_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([
            crate_dir.join(".venv/bin/python"),
            PathBuf::from("/work/venv/bin/python"),
        ])
        .collect();
    for py in candidates {
        if !py.exists() {
            continue;
        }
        let ok = Command::new(&py)
            .args(["-c", "import stormpy"])
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Some(py);
        }
        if required {
            panic!("{} cannot import stormpy", py.display());
        }
        eprintln!(
            "skipped: no oracle ({} cannot import stormpy)",
            py.display()
        );
        return None;
    }
    if required {
        panic!("KOBUCHI_REQUIRE_ORACLES=1 but no Python with stormpy was found");
    }
    eprintln!("skipped: no oracle (no Python with stormpy; set KOBUCHI_PYTHON)");
    None
}

/// A batch of Storm jobs sharing one temporary directory.
struct Batch {
    dir: tempfile::TempDir,
    jobs: Vec<Value>,
}

impl Batch {
    fn new() -> Batch {
        Batch {
            dir: tempfile::tempdir().expect("temp dir"),
            jobs: Vec::new(),
        }
    }
    fn write(&self, name: &str, text: &str) -> String {
        let p = self.dir.path().join(name);
        std::fs::write(&p, text).expect("write export");
        p.display().to_string()
    }
    /// A PRISM-language job; `queries` = [(name, property, restrict_avoid)].
    fn prism(&mut self, id: &str, m: &ExportModel, queries: &[(&str, String, Option<&str>)]) {
        let path = self.write(&format!("{}.prism", sanitize(id)), &to_prism(m));
        let vars: Vec<&str> = m.variables.iter().map(|v| v.name.as_str()).collect();
        self.jobs.push(json!({
            "id": id, "format": "prism", "model": path, "vars": vars,
            "queries": queries_json(queries),
        }));
    }
    /// An explicit-files job (first reward structure, if any, as transition/state rewards).
    fn explicit(&mut self, id: &str, m: &ExportModel, queries: &[(&str, String, Option<&str>)]) {
        let f = to_explicit(m);
        let base = sanitize(id);
        let tra = self.write(&format!("{base}.tra"), &f.tra);
        let lab = self.write(&format!("{base}.lab"), &f.lab);
        let (mut trew, mut srew) = (Value::Null, Value::Null);
        if let Some((name, ext, text)) = f.rewards.first() {
            let p = self.write(&format!("{base}.{name}.{ext}"), text);
            if *ext == "trew" {
                trew = json!(p);
            } else {
                srew = json!(p);
            }
        }
        self.jobs.push(json!({
            "id": id, "format": "explicit", "tra": tra, "lab": lab,
            "trew": trew, "srew": srew, "queries": queries_json(queries),
        }));
    }
    /// Runs Storm on every job; `results[id]`.
    fn run(self, py: &Path) -> Value {
        let manifest = self.dir.path().join("manifest.json");
        let out = self.dir.path().join("out.json");
        std::fs::write(&manifest, json!({ "jobs": self.jobs }).to_string()).unwrap();
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/oracle/storm_batch.py");
        let o = Command::new(py)
            .arg(&script)
            .arg(&manifest)
            .arg(&out)
            .output()
            .expect("run storm_batch.py");
        assert!(
            o.status.success(),
            "storm_batch.py failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        v["results"].clone()
    }
}

fn sanitize(id: &str) -> String {
    id.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

fn queries_json(q: &[(&str, String, Option<&str>)]) -> Value {
    Value::Array(
        q.iter()
            .map(|(n, p, r)| json!({"name": n, "property": p, "restrict_avoid": r}))
            .collect(),
    )
}

/// The values of query `name` of job `id` (panics with Storm's message on an error).
fn values<'a>(results: &'a Value, id: &str, name: &str) -> &'a serde_json::Map<String, Value> {
    let job = &results[id];
    assert!(
        job.get("error").is_none(),
        "{id}: Storm error {}",
        job["error"]
    );
    let q = &job["queries"][name];
    assert!(
        q.get("error").is_none(),
        "{id}/{name}: Storm error {}",
        q["error"]
    );
    q["values"].as_object().expect("values")
}

fn num(v: &Value) -> f64 {
    match v {
        Value::String(s) if s == "inf" => f64::INFINITY,
        v => v.as_f64().expect("number"),
    }
}

// ---------------------------------------------------------------------------------
// Independent reference computations on a base model

/// min over policies of E[Σ γ^n r(s_n, a_n)] by value iteration to 1e-13.
fn discounted_min(m: &Smdp, rew: &[f64], gamma: f64) -> Vec<f64> {
    let mut v = vec![0.0; m.num_states()];
    loop {
        let mut k = 0;
        let mut delta: f64 = 0.0;
        let next: Vec<f64> = m
            .choices
            .iter()
            .map(|cs| {
                cs.iter()
                    .map(|c| {
                        let r = rew[k];
                        k += 1;
                        r + gamma
                            * c.outcomes
                                .iter()
                                .map(|o| o.prob * v[o.target.0 as usize])
                                .sum::<f64>()
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        for (a, b) in v.iter().zip(&next) {
            delta = delta.max((a - b).abs());
        }
        v = next;
        if delta * gamma / (1.0 - gamma) < 1e-13 {
            return v;
        }
    }
}

fn random_model(rng: &mut ChaCha8Rng, name: &str) -> Smdp {
    let n = rng.random_range(1..=8usize);
    let na = rng.random_range(1..=3usize);
    let mut choices = Vec::new();
    let mut labels = Vec::new();
    for _ in 0..n {
        let mut cs = Vec::new();
        for a in 0..na {
            if a > 0 && rng.random_bool(0.3) {
                continue;
            }
            let k = rng.random_range(1..=n.min(3));
            let mut targets: Vec<u32> = (0..n as u32).collect();
            for i in 0..k {
                let j = rng.random_range(i..n);
                targets.swap(i, j);
            }
            let mut targets = targets[..k].to_vec();
            targets.sort();
            let w: Vec<f64> = (0..k).map(|_| rng.random_range(0.05..1.0)).collect();
            let total: f64 = w.iter().sum();
            cs.push(Choice {
                action: ActionId(a as u32),
                outcomes: targets
                    .iter()
                    .zip(&w)
                    .map(|(&t, &x)| Outcome {
                        target: StateId(t),
                        prob: x / total,
                        dwell: Dwell::Exponential {
                            mean: rng.random_range(0.5..10.0),
                        },
                    })
                    .collect(),
            });
        }
        choices.push(cs);
        labels.push(if rng.random_bool(0.4) {
            vec!["p0".to_string()]
        } else {
            vec![]
        });
    }
    Smdp {
        name: name.to_string(),
        states: (0..n).map(|i| format!("s{i}")).collect(),
        actions: ["a", "b", "c"][..na]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        labels,
        choices,
        initial: StateId(0),
        spec: None,
        grid: None,
    }
}

/// Base models: Storm reads the PRISM and the explicit export alike, and its discounted
/// dwell reward equals a value iteration done here on the input model.
#[test]
fn storm_reads_base_exports() {
    let Some(py) = python() else { return };
    let mut rng = ChaCha8Rng::seed_from_u64(0x5707_0001);
    let mut batch = Batch::new();
    let mut models = Vec::new();
    for i in 0..60 {
        let m = random_model(&mut rng, &format!("r{i}"));
        let dwell = expected_choice_rewards(&m, "dwell", |o| match o.dwell {
            Dwell::Exponential { mean } => mean,
            _ => unreachable!(),
        });
        let e = ExportModel::from_smdp(&m, std::slice::from_ref(&dwell));
        let mut e_all = e.clone();
        e_all.ensure_props(&["p0"]);
        e_all.initial = (0..m.num_states() as u32).collect();
        let q = [
            (
                "dwell",
                "R{\"dwell\"}min=? [ Cdiscount=0.9 ]".to_string(),
                None,
            ),
            ("reach", "Pmax=? [ F \"p0\" ]".to_string(), None),
        ];
        batch.prism(&format!("r{i}/prism"), &e_all, &q);
        // Explicit files have no reward-structure names: the one reward is the default.
        let qx = [
            ("dwell", "Rmin=? [ Cdiscount=0.9 ]".to_string(), None),
            ("reach", "Pmax=? [ F \"p0\" ]".to_string(), None),
        ];
        batch.explicit(&format!("r{i}/explicit"), &e_all, &qx);
        models.push((m, dwell));
    }
    let res = batch.run(&py);
    for (i, (m, dwell)) in models.iter().enumerate() {
        let ours = discounted_min(m, &dwell.per_choice, 0.9);
        let p = values(&res, &format!("r{i}/prism"), "dwell");
        let x = values(&res, &format!("r{i}/explicit"), "dwell");
        assert_eq!(p.len(), m.num_states(), "r{i}: Storm sees every state");
        for s in 0..m.num_states() {
            let vp = num(&p[&format!("s={s}")]);
            let vx = num(&x[&s.to_string()]);
            let tol = 1e-8 * ours[s].max(1.0);
            assert!(
                (vp - ours[s]).abs() < tol,
                "r{i} s={s}: Storm {vp}, ours {}",
                ours[s]
            );
            assert!(
                (vx - ours[s]).abs() < tol,
                "r{i} s={s}: Storm (explicit) {vx}"
            );
        }
        let rp = values(&res, &format!("r{i}/prism"), "reach");
        let rx = values(&res, &format!("r{i}/explicit"), "reach");
        for s in 0..m.num_states() {
            let (a, b) = (num(&rp[&format!("s={s}")]), num(&rx[&s.to_string()]));
            assert!(
                (a - b).abs() < 1e-9,
                "r{i} s={s}: prism {a} vs explicit {b}"
            );
        }
    }
}
