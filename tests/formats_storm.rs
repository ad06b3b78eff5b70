//! Storm agreement of the exchange formats (through `tests/oracle/formats_storm.py`):
//! Storm builds kobuchi's DRN and UMB exports of the models, their products and an
//! induced chain to the exported sizes and labels, with the same Pmax[F label] as
//! Storm finds on kobuchi's PRISM-language export of the same model (an independent
//! writer); and kobuchi reads Storm's own DRN and UMB exports of stormpy's example
//! models (DTMC, CTMC, MDP, MA) with Storm's sizes, labels and exit rates, the two
//! readers agreeing with each other. Skips without stormpy unless
//! `KOBUCHI_REQUIRE_ORACLES=1`.

#[path = "common/oracle.rs"]
mod oracle;

use kobuchi::export::mdp::{Start, model_rewards};
use kobuchi::export::prism::to_prism;
use kobuchi::formats::{drn, exit_rate, umb};
use kobuchi::smdp::explicit::{ExplicitModel, ModelType};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(py: &Path, dir: &Path, jobs: Vec<Value>) -> Value {
    let manifest = dir.join("manifest.json");
    let out = dir.join("out.json");
    std::fs::write(&manifest, json!({ "jobs": jobs }).to_string()).unwrap();
    let status = Command::new(py)
        .arg(root().join("tests/oracle/formats_storm.py"))
        .arg(&manifest)
        .arg(&out)
        .status()
        .expect("run python");
    assert!(status.success(), "formats_storm.py failed");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    v["results"].clone()
}

fn result<'a>(res: &'a Value, id: &str) -> &'a Value {
    let r = &res[id];
    assert!(
        r.get("error").is_none(),
        "{id}: Storm failed: {}",
        r["error"]
    );
    r
}

/// Labels that hold somewhere, as Storm reports them (`deadlock` dropped: Storm adds it).
fn storm_labels(r: &Value) -> BTreeMap<String, Vec<u32>> {
    r["labels"]
        .as_object()
        .unwrap()
        .iter()
        .filter(|(k, v)| *k != "deadlock" && !v.as_array().unwrap().is_empty())
        .map(|(k, v)| {
            let s = v
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as u32)
                .collect();
            (k.clone(), s)
        })
        .collect()
}

fn kobuchi_labels(m: &ExplicitModel) -> BTreeMap<String, Vec<u32>> {
    let c = kobuchi::formats::canonical(m);
    c.labels
        .into_iter()
        .filter(|(k, _)| k != "deadlock")
        .collect()
}

/// Exports of models, products and a chain: (id, export) with Storm's PRISM builder
/// used as the independent reference when the model is small.
fn exports() -> Vec<(String, kobuchi::smdp::explicit::ExplicitModel)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| !p.ends_with("robot100.toml"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let m = kobuchi::smdp::parse::load(&f).expect("model loads");
        let e = kobuchi::export::mdp::from_smdp(&m, &model_rewards(&m, None));
        out.push((format!("{}/model", m.name), e));
        let Some(spec) = m.spec.clone() else { continue };
        let phi = kobuchi::ltl::parse::parse(&spec.formula).expect("formula");
        let d = kobuchi::automata::pipeline::translate(&phi, spec.k)
            .expect("translates")
            .dkcba;
        let p = kobuchi::product::build::reachable(&m, &d);
        let mut prod =
            kobuchi::export::mdp::from_product(&m, &p, &d.names, None, &[], Start::Initial);
        kobuchi::export::mdp::ensure_props(&mut prod, &phi.aps);
        out.push((format!("{}/product", m.name), prod));
        // The chain of "always the first choice" (a policy that leaves every state free).
        let free = kobuchi::policy::ProductPolicy::undefined(p.num_states());
        let chain =
            kobuchi::export::mdp::induced(&m, &p, &d.names, None, &free, &[], Start::Initial);
        out.push((format!("{}/chain", m.name), chain));
    }
    out
}

#[test]
fn storm_builds_kobuchi_drn_and_umb() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mut jobs = Vec::new();
    let cases = exports();
    for (i, (id, e)) in cases.iter().enumerate() {
        let x = e.clone();
        let labels: Vec<&str> = e.labels.iter().map(|l| l.0.as_str()).collect();
        let base = dir.path().join(format!("m{i}"));
        let drn_path = base.with_extension("drn");
        let umb_path = base.with_extension("umb");
        std::fs::write(&drn_path, drn::to_drn(&x).unwrap()).unwrap();
        std::fs::write(&umb_path, umb::to_umb(&x).unwrap()).unwrap();
        jobs.push(json!({"id": format!("{id}/drn"), "do": "build", "format": "drn", "path": drn_path, "pmax": labels}));
        jobs.push(json!({"id": format!("{id}/umb"), "do": "build", "format": "umb", "path": umb_path, "pmax": labels}));
        if e.num_choices() < 2000 {
            let prism_path = base.with_extension("prism");
            std::fs::write(&prism_path, to_prism(e)).unwrap();
            jobs.push(json!({"id": format!("{id}/prism"), "do": "build", "format": "prism", "path": prism_path, "pmax": labels}));
        }
    }
    let res = run(&py, dir.path(), jobs);
    let mut compared = 0;
    for (id, e) in &cases {
        let x = e.clone();
        let want = kobuchi_labels(&x);
        let d = result(&res, &format!("{id}/drn"));
        let u = result(&res, &format!("{id}/umb"));
        for (what, r) in [("drn", d), ("umb", u)] {
            assert_eq!(r["states"], json!(x.num_states), "{id}/{what}: states");
            assert_eq!(r["choices"], json!(x.num_choices()), "{id}/{what}: choices");
            assert_eq!(
                r["transitions"],
                json!(x.num_transitions()),
                "{id}/{what}: transitions"
            );
            assert_eq!(storm_labels(r), want, "{id}/{what}: labels");
        }
        let reference = res
            .get(format!("{id}/prism"))
            .map(|_| result(&res, &format!("{id}/prism")));
        for l in &e.labels {
            let pd = d["pmax"][&l.0].as_f64().unwrap();
            let pu = u["pmax"][&l.0].as_f64().unwrap();
            assert!(
                (pd - pu).abs() <= 1e-9,
                "{id}: Pmax[F {}]: drn {pd} vs umb {pu}",
                l.0
            );
            if let Some(p) = reference {
                let pp = p["pmax"][&l.0].as_f64().unwrap();
                assert!(
                    (pd - pp).abs() <= 1e-9,
                    "{id}: Pmax[F {}]: drn {pd} vs prism {pp}",
                    l.0
                );
                compared += 1;
            }
        }
        eprintln!(
            "{id}: {} states, {} labels agree with Storm",
            x.num_states,
            e.labels.len()
        );
    }
    assert!(
        compared >= 6,
        "enough Pmax values compared with the PRISM export"
    );
}

/// stormpy's example models (no undefined constants among these).
const EXAMPLES: &[&str] = &[
    "dtmc/die.pm",
    "dtmc/brp-16-2.pm",
    "dtmc/leader-3-5.pm",
    "dtmc/nand-5-2.pm",
    "mdp/two_dice.nm",
    "mdp/coin2-2.nm",
    "mdp/csma2-2.nm",
    "mdp/leader3.nm",
    "mdp/maze_2.nm",
    "mdp/slipgrid.nm",
    "mdp/wlan0-2-2.nm",
    "mdp/tiny_rewards.nm",
    "ctmc/tiny.sm",
    "ctmc/cluster2.sm",
    "ctmc/polling2.sm",
    "ctmc/fms2.sm",
    "ctmc/tandem5.sm",
    "ma/simple.ma",
    "ma/hybrid_states.ma",
    "ma/stream2.ma",
    "ma/ctmc.ma",
];

#[test]
fn kobuchi_reads_storm_drn_and_umb_exports() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let files = oracle::stormpy_examples(&py);
    let dir = tempfile::tempdir().unwrap();
    let mut jobs = Vec::new();
    for (i, f) in EXAMPLES.iter().enumerate() {
        jobs.push(json!({
            "id": f, "do": "export", "path": files.join(f), "constants": "",
            "drn": dir.path().join(format!("s{i}.drn")), "umb": dir.path().join(format!("s{i}.umb")),
        }));
    }
    let res = run(&py, dir.path(), jobs);
    let mut types = std::collections::HashSet::new();
    for (i, f) in EXAMPLES.iter().enumerate() {
        let r = result(&res, f);
        let a = drn::read_drn_file(&dir.path().join(format!("s{i}.drn")))
            .unwrap_or_else(|e| panic!("{f}: {e}"));
        let b = umb::read_umb_file(&dir.path().join(format!("s{i}.umb")))
            .unwrap_or_else(|e| panic!("{f}: {e}"));
        let want_type = match f.split('/').next().unwrap() {
            "dtmc" => ModelType::Dtmc,
            "ctmc" => ModelType::Ctmc,
            "mdp" => ModelType::Mdp,
            _ => ModelType::Ma,
        };
        types.insert(f.split('/').next().unwrap());
        for (what, m) in [("drn", &a), ("umb", &b)] {
            assert_eq!(m.model_type, want_type, "{f}/{what}");
            assert_eq!(r["states"], json!(m.num_states), "{f}/{what}: states");
            assert_eq!(r["choices"], json!(m.num_choices()), "{f}/{what}: choices");
            assert_eq!(
                r["transitions"],
                json!(m.num_transitions()),
                "{f}/{what}: transitions"
            );
            assert_eq!(storm_labels(r), kobuchi_labels(m), "{f}/{what}: labels");
            let names: Vec<String> = {
                let mut v: Vec<String> = m.rewards.iter().map(|x| x.name.clone()).collect();
                v.sort();
                v
            };
            assert_eq!(
                json!(names),
                r[format!("rewards_{what}")],
                "{f}/{what}: reward structures"
            );
            if let Some(rates) = r["exit_rates"].as_array() {
                for (s, x) in rates.iter().enumerate() {
                    let want = x.as_f64().unwrap();
                    let got = exit_rate(m, s as u32);
                    // DRN keeps 10 significant digits; UMB is exact.
                    let tol = if what == "drn" { 1e-9 } else { 1e-12 } * want.abs().max(1.0);
                    if m.model_type == ModelType::Ma && !m.is_markovian(s as u32) {
                        continue; // Storm's rate of a probabilistic state is meaningless
                    }
                    assert!(
                        (got - want).abs() <= tol,
                        "{f}/{what}: exit rate of {s}: {got} vs {want}"
                    );
                }
            }
        }
        // Storm's three UMB compressions read to the same model.
        for mode in ["NO_COMPRESSION", "XZ"] {
            let other = dir.path().join(format!("s{i}.umb.{mode}"));
            let mut c = umb::read_umb_file(&other).unwrap();
            c.name = b.name.clone();
            assert_eq!(c, b, "{f}: UMB {mode}");
        }
        // The two readers agree: same structure, values to DRN's precision.
        assert_eq!(a.choice_start, b.choice_start, "{f}: choices");
        assert_eq!(a.entry_start, b.entry_start, "{f}: entries");
        assert_eq!(a.entry_target, b.entry_target, "{f}: targets");
        assert_eq!(a.initial, b.initial, "{f}: initial states");
        for (e, (x, y)) in a.entry_value.iter().zip(&b.entry_value).enumerate() {
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                "{f}: entry {e}: drn {x} vs umb {y}"
            );
        }
        // Every read model has an SMDP reading.
        for m in [&a, &b] {
            m.to_smdp(&Default::default())
                .unwrap_or_else(|e| panic!("{f}: {e}"));
        }
    }
    assert_eq!(types.len(), 4, "every model type is exercised");
}
