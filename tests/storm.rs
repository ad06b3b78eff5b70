//! Storm agreement: models are exported (PRISM language and explicit files), checked by
//! Storm through `tests/oracle/storm_batch.py` (one Python process per test), and
//! Storm's numbers are compared with kobuchi's at every state, matched by the exported
//! valuation. Skips with a message when no Python with stormpy is found, unless
//! `KOBUCHI_REQUIRE_ORACLES=1`.

#[path = "common/oracle.rs"]
mod oracle;

use kobuchi::export::exchange::to_explicit;
use kobuchi::export::mdp::expected_choice_rewards;
use kobuchi::export::prism::to_prism;
use kobuchi::smdp::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::Command;

// ---------------------------------------------------------------------------------
// Oracle discovery and the batch protocol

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
    fn prism(
        &mut self,
        id: &str,
        m: &kobuchi::smdp::explicit::ExplicitModel,
        queries: &[(&str, String, Option<&str>)],
    ) {
        let path = self.write(&format!("{}.prism", sanitize(id)), &to_prism(m));
        let vars: Vec<&str> = m
            .valuations
            .as_ref()
            .unwrap()
            .variables
            .iter()
            .map(String::as_str)
            .collect();
        self.jobs.push(json!({
            "id": id, "format": "prism", "model": path, "vars": vars,
            "queries": queries_json(queries),
        }));
    }
    /// A job for PRISM-language text written elsewhere (the compact product).
    fn prism_text(
        &mut self,
        id: &str,
        text: &str,
        vars: &[&str],
        queries: &[(&str, String, Option<&str>)],
    ) {
        let path = self.write(&format!("{}.prism", sanitize(id)), text);
        self.jobs.push(json!({
            "id": id, "format": "prism", "model": path, "vars": vars,
            "queries": queries_json(queries),
        }));
    }
    /// An explicit-files job (first reward structure, if any, as transition/state rewards).
    fn explicit(
        &mut self,
        id: &str,
        m: &kobuchi::smdp::explicit::ExplicitModel,
        queries: &[(&str, String, Option<&str>)],
    ) {
        let f = to_explicit(m).unwrap();
        let file = |ext: &str| &f.iter().find(|(e, _)| e == ext).unwrap().1;
        let base = sanitize(id);
        let tra = self.write(&format!("{base}.tra"), file("tra"));
        let lab = self.write(&format!("{base}.lab"), file("lab"));
        let (mut trew, mut srew) = (Value::Null, Value::Null);
        if let Some((ext, text)) = f.get(3) {
            let p = self.write(&format!("{base}.{ext}"), text);
            if ext.ends_with(".trew") {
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
    q["values"]
        .as_object()
        .unwrap_or_else(|| panic!("{id}/{name}: no values in {q}"))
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
        initial_states: vec![StateId(0)],
        empty_labels: Vec::new(),
        spec: None,
        grid: None,
    }
}

/// Base models: Storm reads the PRISM and the explicit export alike, and its discounted
/// dwell reward equals a value iteration done here on the input model.
#[test]
fn storm_reads_base_exports() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0x5707_0001);
    let mut batch = Batch::new();
    let mut models = Vec::new();
    for i in 0..60 {
        let m = random_model(&mut rng, &format!("r{i}"));
        let dwell = expected_choice_rewards(&m, "dwell", |o| match o.dwell {
            Dwell::Exponential { mean } => mean,
            _ => unreachable!(),
        });
        let e = kobuchi::export::mdp::from_smdp(&m, std::slice::from_ref(&dwell));
        let mut e_all = e.clone();
        kobuchi::export::mdp::ensure_props(&mut e_all, &["p0"]);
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

// ---------------------------------------------------------------------------------
// Products and induced chains against kobuchi's exact analysis

use kobuchi::automata::dkcba::Dkcba;
use kobuchi::exact::analysis::{Analysis, Params, ProductKind, analyse};
use kobuchi::export::mdp::{Reward, Start, expected_product_rewards};
use kobuchi::smdp::RiskMeasure;

/// Formulas over p0, p1 for the random cases.
const FORMULAS: &[&str] = &[
    "G F p0",
    "G !p1",
    "G F p0 & G F p1",
    "G (p0 -> F p1)",
    "F G p0",
    "G F p0 & G !p1",
    "p0 U p1",
    "G (p1 -> X p0)",
];

/// One product case: the model, φ, K, the analysis of the full product S × F.
struct Case {
    id: String,
    smdp: Smdp,
    phi: kobuchi::ltl::Formula,
    dkcba: Dkcba,
    a: Analysis,
    gamma_r: f64,
}

fn case(id: String, smdp: Smdp, formula: &str, k: u32, risk: RiskMeasure, gamma_r: f64) -> Case {
    let phi = kobuchi::ltl::parse::parse(formula).expect("formula");
    let dkcba = kobuchi::automata::pipeline::translate(&phi, k)
        .expect("translates")
        .dkcba;
    let params = Params {
        risk,
        gamma_r,
        eps_prob: 1e-12,
        eps_risk: 1e-12,
        eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
        kind: ProductKind::Full,
    };
    let a = analyse(&smdp, &dkcba, &params);
    Case {
        id,
        smdp,
        phi,
        dkcba,
        a,
        gamma_r,
    }
}

/// Whether the analysis has a finite risk everywhere (a risk measure may be undefined
/// for a dwell law; then only the probabilities are compared).
fn has_risk(c: &Case) -> bool {
    c.a.succ_risk.iter().all(|r| r.is_finite())
}

fn risk_reward(c: &Case) -> Vec<Reward> {
    if has_risk(c) {
        vec![expected_product_rewards(
            &c.a.product,
            "risk",
            &c.a.succ_risk,
        )]
    } else {
        vec![]
    }
}

/// The product export (every state initial) and the chain π* induces (every state).
fn exports(
    c: &Case,
) -> (
    kobuchi::smdp::explicit::ExplicitModel,
    kobuchi::smdp::explicit::ExplicitModel,
) {
    let r = risk_reward(c);
    let w = Some(&c.a.winning.states);
    let mut prod = kobuchi::export::mdp::from_product(
        &c.smdp,
        &c.a.product,
        &c.dkcba.names,
        w,
        &r,
        Start::All,
    );
    kobuchi::export::mdp::ensure_props(&mut prod, &c.phi.aps);
    // π* needs π_win, which needs the risk; without it, π_tr alone must attain sat_prob.
    let policy = &if has_risk(c) {
        c.a.policy.clone()
    } else {
        kobuchi::policy::ProductPolicy::from_deterministic(&c.a.reach.policy)
    };
    let chain = kobuchi::export::mdp::induced(
        &c.smdp,
        &c.a.product,
        &c.dkcba.names,
        w,
        policy,
        &r,
        Start::All,
    );
    (prod, chain)
}

/// Adds the Storm jobs of a case: product and chain, as PRISM language when small
/// (Storm's PRISM builder is quadratic in the number of commands), explicit otherwise.
fn add_jobs(batch: &mut Batch, c: &Case, prism: bool) {
    let (qp, qc) = queries(c, prism);
    let (prod, chain) = exports(c);
    if prism {
        batch.prism(&format!("{}/product", c.id), &prod, &qp);
        batch.prism(&format!("{}/chain", c.id), &chain, &qc);
    } else {
        batch.explicit(&format!("{}/product", c.id), &prod, &qp);
        batch.explicit(&format!("{}/chain", c.id), &chain, &qc);
    }
}

type Queries = Vec<(&'static str, String, Option<&'static str>)>;

/// The product's and the chain's queries.
fn queries(c: &Case, prism: bool) -> (Queries, Queries) {
    let g = c.gamma_r;
    let (rp, rc) = if prism {
        (
            format!("R{{\"risk\"}}min=? [ Cdiscount={g} ]"),
            format!("R{{\"risk\"}}=? [ Cdiscount={g} ]"),
        )
    } else {
        (
            format!("Rmin=? [ Cdiscount={g} ]"),
            format!("R=? [ Cdiscount={g} ]"),
        )
    };
    let mut qp = vec![("sat", "Pmax=? [ G !\"acc\" ]".to_string(), None)];
    let mut qc = vec![("sat", "P=? [ G !\"acc\" ]".to_string(), None)];
    if has_risk(c) {
        qp.push(("risk", rp, Some("acc")));
        qc.push(("risk", rc, None));
    } else {
        // Storm still computes the sure-avoid region; compare it with W.
        qp.push(("region", "Pmax=? [ G !\"acc\" ]".to_string(), Some("acc")));
    }
    (qp, qc)
}

/// Storm's value at each exported state, keyed by our valuation key (explicit jobs
/// report state indices, which are the export's own: map them through the `.sta`).
fn by_valuation(
    e: &kobuchi::smdp::explicit::ExplicitModel,
    vals: &serde_json::Map<String, Value>,
    prism: bool,
) -> std::collections::HashMap<String, f64> {
    if prism {
        vals.iter().map(|(k, v)| (k.clone(), num(v))).collect()
    } else {
        vals.iter()
            .map(|(k, v)| (e.state_name(k.parse().unwrap()), num(v)))
            .collect()
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

/// Compares Storm's results of a case with the analysis; returns the number of
/// state values compared.
fn compare(res: &Value, c: &Case, prism: bool) -> usize {
    let (prod, chain) = exports(c);
    let p = &c.a.product;
    let key_of = |i: usize| prod.state_name((i) as u32);
    let mut compared = 0;

    // Pmax[G !acc] = sat_prob at every product state.
    let sat = by_valuation(
        &prod,
        values(res, &format!("{}/product", c.id), "sat"),
        prism,
    );
    assert_eq!(
        sat.len(),
        p.num_states(),
        "{}: Storm sees every product state",
        c.id
    );
    for i in 0..p.num_states() {
        let (s, o) = (
            sat[&key_of(i)],
            c.a.reach.values[kobuchi::product::ProdState::new(i)],
        );
        assert!(
            (s - o).abs() <= 1e-8,
            "{} {}: Storm Pmax[G !acc] = {s}, ours {o}",
            c.id,
            key_of(i)
        );
        compared += 1;
    }
    // Min discounted risk on the sure-avoid region = W over W_p.
    let with_risk = has_risk(c);
    let region_query = if with_risk { "risk" } else { "region" };
    let job = &res[&format!("{}/product", c.id)]["queries"][region_query];
    assert!(job.get("error").is_none(), "{}: {}", c.id, job["error"]);
    let region: std::collections::BTreeSet<String> = job["region"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| {
            let k = k.as_str().unwrap();
            if prism {
                k.to_string()
            } else {
                prod.state_name(k.parse().unwrap())
            }
        })
        .collect();
    let w: std::collections::BTreeSet<String> = c.a.winning.states.ones().map(key_of).collect();
    assert_eq!(region, w, "{}: Storm's sure-avoid region is our W", c.id);
    if !with_risk {
        eprintln!(
            "note: {}: the risk measure is undefined (NaN) for some dwell law: risk not compared, chain of π_tr checked instead of π*",
            c.id
        );
    }
    let risk = if !with_risk {
        Default::default()
    } else {
        by_valuation(
            &prod,
            values(res, &format!("{}/product", c.id), "risk"),
            prism,
        )
    };
    for i in c.a.winning.states.ones().filter(|_| with_risk) {
        let (s, o) = (
            risk[&key_of(i)],
            c.a.risk.values[kobuchi::product::ProdState::new(i)],
        );
        assert!(
            close(s, o, 1e-8),
            "{} {}: Storm min risk {s}, ours {o}",
            c.id,
            key_of(i)
        );
        compared += 1;
    }
    // The chain of π*: it attains sat_prob everywhere and the min risk on W.
    let csat = by_valuation(
        &chain,
        values(res, &format!("{}/chain", c.id), "sat"),
        prism,
    );
    let crisk = if with_risk {
        by_valuation(
            &chain,
            values(res, &format!("{}/chain", c.id), "risk"),
            prism,
        )
    } else {
        Default::default()
    };
    for i in 0..p.num_states() {
        let k = key_of(i);
        let (s, o) = (
            csat[&k],
            c.a.reach.values[kobuchi::product::ProdState::new(i)],
        );
        assert!(
            (s - o).abs() <= 1e-8,
            "{} {k}: π* gives {s}, optimum {o}",
            c.id
        );
        compared += 1;
        if with_risk && c.a.winning.states.contains(i) {
            let (s, o) = (
                crisk[&k],
                c.a.risk.values[kobuchi::product::ProdState::new(i)],
            );
            assert!(close(s, o, 1e-8), "{} {k}: π* risk {s}, min {o}", c.id);
            compared += 1;
        }
    }
    compared
}

/// Random small models × formulas × K: the product and π*'s chain agree with Storm at
/// every state; half of the cases go through the PRISM language, half through the
/// explicit files.
#[test]
fn storm_agrees_on_random_products() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0x5707_0002);
    let mut batch = Batch::new();
    let mut cases = Vec::new();
    for i in 0..320 {
        // Local generator (arbitrary probabilities, exponential dwell) for the first
        // 240; `smdp::random::random_smdp` (every dwell family) for the rest.
        let m = if i < 240 {
            let mut m = random_model(&mut rng, &format!("r{i}"));
            for l in m.labels.iter_mut() {
                if rng.random_bool(0.3) {
                    l.push("p1".into());
                }
            }
            m
        } else {
            let n = rng.random_range(1..=6usize);
            let na = rng.random_range(1..=3usize);
            kobuchi::smdp::random::random_smdp(&mut rng, n, na, 2)
        };
        let f = FORMULAS[i % FORMULAS.len()];
        let k = rng.random_range(0..=3u32);
        let risk = RiskMeasure::MeanStd {
            lambda: rng.random_range(0.0..2.0),
        };
        let gamma = [0.5, 0.9, 0.95][i % 3];
        let c = case(format!("r{i}"), m, f, k, risk, gamma);
        add_jobs(&mut batch, &c, i % 2 == 0);
        if i % 4 == 1 {
            add_compact_job(&mut batch, &c);
        }
        cases.push(c);
    }
    let res = batch.run(&py);
    let mut compared = 0;
    let mut nonempty_w = 0;
    for (i, c) in cases.iter().enumerate() {
        compared += compare(&res, c, i % 2 == 0);
        if i % 4 == 1 {
            compared += compare_compact(&res, c);
        }
        nonempty_w += usize::from(c.a.winning.states.count_ones(..) > 0);
    }
    eprintln!(
        "{} random products, {nonempty_w} with non-empty W: {compared} state values agree with Storm",
        cases.len()
    );
    assert!(
        nonempty_w > cases.len() / 4,
        "enough cases exercise the risk check"
    );
}

/// The models in `models/` (robot100 skipped: too large for a test) with their own
/// spec: the full product S × F and π*'s chain agree with Storm at every state.
#[test]
fn storm_agrees_on_models() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| !p.ends_with("robot100.toml"))
        .collect();
    files.sort();
    let mut batch = Batch::new();
    let mut cases = Vec::new();
    for f in &files {
        let m = kobuchi::smdp::parse::load(f).expect("model loads");
        let spec = m.spec.clone().expect("models carry a spec");
        let name = m.name.clone();
        let c = case(name, m, &spec.formula, spec.k, spec.risk, spec.gamma_r);
        let small = c.a.product.num_choices() < 2000;
        add_jobs(&mut batch, &c, small);
        // Storm's PRISM builder evaluates every guard in every state: robot20's
        // 176800 product states × 1600 commands take minutes, so only the smaller ones.
        let compact = c.a.product.num_states() <= 20_000;
        if compact {
            add_compact_job(&mut batch, &c);
        }
        cases.push((c, small, compact));
    }
    assert!(
        cases.len() >= 3,
        "robot5 and the two explicit models at least"
    );
    let res = batch.run(&py);
    for (c, small, compact) in &cases {
        let n = compare(&res, c, *small)
            + if *compact {
                compare_compact(&res, c)
            } else {
                0
            };
        eprintln!(
            "{}: {} product states, |W| = {}, {n} values agree with Storm",
            c.id,
            c.a.product.num_states(),
            c.a.winning.states.count_ones(..)
        );
    }
}

/// The full product's state for "start the model in `s`": (s, δ(F_I, L(s))).
fn start_state(c: &Case, s: usize) -> usize {
    let d = &c.dkcba;
    let l = kobuchi::product::build::letter_of(&c.smdp, &d.aps, StateId(s as u32));
    let q = d.step(d.initial, l).index();
    let i = s * d.num_states() + q;
    assert_eq!(
        (
            c.a.product.model_state[kobuchi::product::ProdState::new(i)],
            c.a.product.aut_state[kobuchi::product::ProdState::new(i)]
        ),
        (s as u32, q as u32),
        "full product numbering"
    );
    i
}

/// Storm's LTL value on the base model bounds ours from above for every K, and ours is
/// non-decreasing in K (det(B,K) accepts more words as K grows) and approaches Storm's
/// on robot5, where bounded revisits are achievable.
#[test]
fn storm_ltl_bounds_bounded_synthesis() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let mut batch = Batch::new();
    // (id, model, formula, Ks)
    let mut groups: Vec<(String, Smdp, String, Vec<u32>)> = Vec::new();
    let robot = kobuchi::smdp::parse::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("models/robot5.toml"),
    )
    .unwrap();
    let f = robot.spec.as_ref().unwrap().formula.clone();
    groups.push(("robot5".into(), robot, f, vec![2, 4, 6, 8, 12, 20]));
    let mut rng = ChaCha8Rng::seed_from_u64(0x5707_0003);
    for i in 0..40 {
        let mut m = random_model(&mut rng, &format!("l{i}"));
        for l in m.labels.iter_mut() {
            if rng.random_bool(0.3) {
                l.push("p1".into());
            }
        }
        groups.push((
            format!("l{i}"),
            m,
            FORMULAS[i % FORMULAS.len()].to_string(),
            vec![0, 1, 2, 3],
        ));
    }
    let risk = RiskMeasure::MeanStd { lambda: 1.0 };
    let mut all_cases = Vec::new();
    for (id, m, f, ks) in &groups {
        let phi = kobuchi::ltl::parse::parse(f).unwrap();
        let mut e = kobuchi::export::mdp::from_smdp(m, &[]);
        kobuchi::export::mdp::ensure_props(&mut e, &phi.aps);
        e.initial = (0..m.num_states() as u32).collect();
        let prop = format!("Pmax=? [ {} ]", kobuchi::export::prism::ltl_to_prism(&phi));
        batch.prism(&format!("{id}/ltl"), &e, &[("ltl", prop, None)]);
        let cases: Vec<Case> = ks
            .iter()
            .map(|&k| case(format!("{id}/K{k}"), m.clone(), f, k, risk, 0.9))
            .collect();
        all_cases.push(cases);
    }
    let res = batch.run(&py);
    for ((id, m, f, ks), cases) in groups.iter().zip(&all_cases) {
        let storm = values(&res, &format!("{id}/ltl"), "ltl");
        let (vars, vals) = kobuchi::smdp::names::model_variables(m);
        let key = |s: usize| {
            vars.iter()
                .zip(&vals[s * vars.len()..(s + 1) * vars.len()])
                .map(|(v, x)| format!("{}={x}", v.name))
                .collect::<Vec<_>>()
                .join(",")
        };
        for s in 0..m.num_states() {
            let lt = num(&storm[&key(s)]);
            let ours: Vec<f64> = cases
                .iter()
                .map(|c| c.a.reach.values[kobuchi::product::ProdState::new(start_state(c, s))])
                .collect();
            for (k, o) in ks.iter().zip(&ours) {
                assert!(
                    *o <= lt + 1e-8,
                    "{id} {f} state {}: ours {o} at K={k} exceeds Storm's Pmax[φ] = {lt}",
                    m.states[s]
                );
            }
            for w in ours.windows(2) {
                assert!(
                    w[1] >= w[0] - 1e-9,
                    "{id} state {}: not monotone in K: {ours:?}",
                    m.states[s]
                );
            }
            if id == "robot5" && s == m.initial().0 as usize {
                eprintln!("robot5 {} Pmax[φ] (Storm) = {lt}", m.states[s]);
                for (k, o) in ks.iter().zip(&ours) {
                    eprintln!("  K = {k:2}: sat_prob = {o:.12}, gap = {:.3e}", lt - o);
                }
                let (first, last) = (lt - ours[0], lt - ours[ours.len() - 1]);
                assert!(
                    last < first || first < 1e-9,
                    "robot5: the gap to Storm does not shrink with K ({first} → {last})"
                );
            }
        }
    }
}

/// The compact PRISM product (one command per model choice, `q` updated by formulas;
/// Storm builds the product itself) of a case, every state initial.
fn add_compact_job(batch: &mut Batch, c: &Case) {
    let (prod, _) = exports(c);
    let rewards: Vec<_> = prod
        .rewards
        .iter()
        .map(|r| {
            let r = kobuchi::export::mdp::Reward {
                name: r.name.clone(),
                per_choice: r.action.clone().unwrap(),
            };
            kobuchi::export::mdp::unlift_rewards(&c.smdp, &c.a.product, &r)
        })
        .collect();
    let text = kobuchi::export::prism::product_compact(&c.smdp, &c.dkcba, &prod, &rewards);
    let vars: Vec<&str> = prod
        .valuations
        .as_ref()
        .unwrap()
        .variables
        .iter()
        .map(String::as_str)
        .collect();
    let (qp, _) = queries(c, true);
    batch.prism_text(&format!("{}/compact", c.id), &text, &vars, &qp);
}

/// Storm on the compact product gives our sat_prob at every state and our risk on W.
fn compare_compact(res: &Value, c: &Case) -> usize {
    let (prod, _) = exports(c);
    let id = format!("{}/compact", c.id);
    let sat = values(res, &id, "sat");
    assert_eq!(
        sat.len(),
        c.a.product.num_states(),
        "{id}: Storm builds S × F"
    );
    let mut n = 0;
    for i in 0..c.a.product.num_states() {
        let (s, o) = (
            num(&sat[&prod.state_name((i) as u32)]),
            c.a.reach.values[kobuchi::product::ProdState::new(i)],
        );
        assert!(
            (s - o).abs() <= 1e-8,
            "{id} {}: Storm {s}, ours {o}",
            prod.state_name((i) as u32)
        );
        n += 1;
    }
    if has_risk(c) {
        let risk = values(res, &id, "risk");
        assert_eq!(
            risk.len(),
            c.a.winning.states.count_ones(..),
            "{id}: region = W"
        );
        for i in c.a.winning.states.ones() {
            let (s, o) = (
                num(&risk[&prod.state_name((i) as u32)]),
                c.a.risk.values[kobuchi::product::ProdState::new(i)],
            );
            assert!(
                close(s, o, 1e-8),
                "{id} {}: Storm risk {s}, ours {o}",
                prod.state_name((i) as u32)
            );
            n += 1;
        }
    }
    n
}
