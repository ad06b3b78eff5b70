//! Policy files and exact policy evaluation: check's π* written as kobuchi JSON, read
//! back and evaluated (Pr = 249/256 on robot5, zero gap), a hand-edited policy that
//! moves into `c`, memoryless CSV policies, the `policies/bad/` corpus with pinned
//! diagnostics, and the evaluation checked against the oracle `tests/common/eval.rs` (a second algorithm)
//! and against the identity gap = Σ visits × local loss.

#[path = "common/eval.rs"]
#[allow(dead_code)]
mod eval;
use kobuchi::automata::dkcba::Dkcba;
use kobuchi::exact::analysis::{Analysis, Params, ProductKind, analyse};
use kobuchi::exact::evaluate::evaluate;
use kobuchi::policy::{ProductPolicy, Rejecting, UndefinedPolicy, chain, read, write};
#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};
use kobuchi::report::evaluate::{self, ReportInputs};
use kobuchi::smdp::Smdp;
use std::path::{Path, PathBuf};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Problem {
    smdp: Smdp,
    dkcba: Dkcba,
    formula: String,
    gamma_r: f64,
    a: Analysis,
}

fn problem(model: &str, kind: ProductKind) -> Problem {
    let smdp = kobuchi::smdp::parse::load(&crate_dir().join(model)).expect("model loads");
    let spec = smdp.spec.clone().expect("model has a [spec]");
    let phi = kobuchi::ltl::parse::parse(&spec.formula).expect("formula");
    let dkcba = kobuchi::automata::pipeline::translate(&phi, spec.k)
        .expect("translates")
        .dkcba;
    let params = Params {
        risk: spec.risk,
        gamma_r: spec.gamma_r,
        eps_prob: 1e-12,
        eps_risk: 1e-12,
        eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
        kind,
    };
    let a = analyse(&smdp, &dkcba, &params);
    Problem {
        smdp,
        dkcba,
        formula: spec.formula,
        gamma_r: spec.gamma_r,
        a,
    }
}

fn header(pr: &Problem) -> write::Header {
    write::Header {
        model: pr.smdp.name.clone(),
        formula: pr.formula.clone(),
        k: pr.dkcba.k,
        comment: "test".into(),
    }
}

fn inputs(pr: &Problem) -> ReportInputs<'_> {
    ReportInputs {
        smdp: &pr.smdp,
        dkcba: &pr.dkcba,
        formula: &pr.formula,
        gamma_r: pr.gamma_r,
        top: 5,
        all_states: false,
    }
}

/// π* written as kobuchi JSON for every product state, read back and resolved.
fn round_trip(pr: &Problem) -> (ProductPolicy, kobuchi::policy::Coverage, String) {
    let p = &pr.a.product;
    let pol = pr.a.policy.clone();
    let all: Vec<ProdState> = p.states().collect();
    let text = write::kobuchi_json(&pol, p, &pr.smdp, &pr.dkcba, &all, &header(pr));
    let named = read::kobuchi_json("p.json", &text).expect("reads back");
    let (back, cov) = named
        .resolve(&pr.smdp, &pr.dkcba, p, UndefinedPolicy::Error)
        .expect("resolves");
    (back, cov, text)
}

#[test]
fn optimal_policy_round_trips_and_attains_249_over_256_on_robot5() {
    for kind in [ProductKind::Full, ProductKind::Reachable] {
        let pr = problem("models/robot5.toml", kind);
        let p = &pr.a.product;
        let (back, cov, _) = round_trip(&pr);
        // Every state with a π* choice is defined, and the choices are the same.
        let expected = pr.a.policy.to_deterministic();
        assert_eq!(back.to_deterministic(), expected);
        assert_eq!(cov.filled_uniform, 0);
        back.check(p).unwrap();
        let (r, ev) = evaluate::report(&inputs(&pr), &pr.a, &back, cov);
        let init = p.initial().index();
        assert!(
            (ev.sat[init] - 249.0 / 256.0).abs() <= 1e-12,
            "{}",
            ev.sat[init]
        );
        assert_eq!(r.initial.gap, 0.0);
        assert_eq!(r.states_not_optimal, 0);
        assert_eq!(r.states_leaving_w, 0);
        // robot5's initial state is outside W (Pr_max < 1): no risk there; inside W π*
        // stays in W and its risk is the minimal risk.
        assert_eq!(r.initial.risk, None);
        assert!(pr.a.winning.states.count_ones(..) > 0);
        assert_eq!(ev.stays_in_w, pr.a.winning.states);
        for s in pr.a.winning.states.ones() {
            let (x, y) = (ev.risk[s], pr.a.risk.values[ProdState::new(s)]);
            assert!(
                (x - y).abs() <= 1e-8 * y.abs().max(1.0),
                "state {s}: risk {x} vs {y}"
            );
        }
        // A second algorithm: the oracle tests/common/eval.rs on the deterministic policy.
        let other = eval::evaluate_safety(p, &expected);
        for (s, (x, y)) in ev.sat.iter().zip(&other).enumerate() {
            assert!((x - y).abs() <= 1e-9, "state {s}: {x} vs {y}");
        }
    }
}

/// The first product state in BFS order (under π*, reachable, Pr_max > 0) with an
/// enabled action that can move into a `c` cell, and that action.
fn into_c(pr: &Problem) -> (u32, usize) {
    let (p, m) = (&pr.a.product, &pr.smdp);
    for s in pr.a.bfs_order() {
        if p.is_rejecting(s)
            || pr.a.reach.values[ProdState::new(s.index())] <= 0.0
            || pr.a.policy.choice(s.index()).is_none()
        {
            continue;
        }
        for c in p.choices(s) {
            let hits = m.choices[p.model_state[ProdState::new(s.index())] as usize]
                [p.choice_model[c] as usize]
                .outcomes
                .iter()
                .any(|o| m.labels[o.target.0 as usize].iter().any(|l| l == "c"));
            if hits {
                return (s.0, c.index());
            }
        }
    }
    panic!("no state can move into c");
}

#[test]
fn a_policy_moving_into_c_reports_the_loss_there_and_a_witness_through_it() {
    let pr = problem("models/robot5.toml", ProductKind::Reachable);
    let (p, m, d) = (&pr.a.product, &pr.smdp, &pr.dkcba);
    let (_, _, text) = round_trip(&pr);
    let (s, c) = into_c(&pr);
    let (st, mem) = (
        &m.states[p.model_state[ProdState::new(s as usize)] as usize],
        &d.names[p.aut_state[ProdState::new(s as usize)] as usize],
    );
    let old = &m.actions[p.choice_action
        [ProdChoice::new(pr.a.policy.choice(s as usize).unwrap() as usize)]
    .0 as usize];
    let new = &m.actions[p.choice_action[ProdChoice::new(c)].0 as usize];
    let q = |x: &str| serde_json::to_string(x).unwrap();
    let line = format!(
        "{{\"state\": {}, \"memory\": {}, \"action\": {}}}",
        q(st),
        q(mem),
        q(old)
    );
    assert_eq!(text.matches(&line).count(), 1, "{line}");
    let edited = text.replace(
        &line,
        &format!(
            "{{\"state\": {}, \"memory\": {}, \"action\": {}}}",
            q(st),
            q(mem),
            q(new)
        ),
    );
    let (pol, cov) = read::kobuchi_json("edited.json", &edited)
        .unwrap()
        .resolve(m, d, p, UndefinedPolicy::Error)
        .unwrap();
    let (r, ev) = evaluate::report(&inputs(&pr), &pr.a, &pol, cov);
    // The loss at s, computed from the definition with Pr_max.
    let v = &pr.a.reach.values;
    let expected_loss = v[ProdState::new(s as usize)]
        - p.succs(ProdChoice::new(c))
            .map(|e| p.succ_prob[e] * v[ProdState::new(p.succ_target[e].index())])
            .sum::<f64>();
    assert!(
        expected_loss > 1e-3,
        "moving into c loses probability ({expected_loss})"
    );
    assert!((ev.loss[s as usize] - expected_loss).abs() <= 1e-12);
    let top = &r.losing[0];
    let acts: Vec<&String> = top.action.iter().map(|a| &a.action).collect();
    assert_eq!((&top.state, &top.memory, acts), (st, mem, vec![new]));
    assert_eq!(r.states_not_optimal, 1);
    // gap at the initial state = Σ visits × loss (performance difference identity), and
    // the evaluation equals the oracle's on the deterministic edited policy.
    let init = p.initial().index();
    let gap = v[ProdState::new(init)] - ev.sat[init];
    let sum: f64 = (0..p.num_states()).map(|x| ev.visits[x] * ev.loss[x]).sum();
    assert!(
        gap > 0.0 && (gap - sum).abs() <= 1e-9,
        "gap {gap}, Σ visits × loss {sum}"
    );
    let other = eval::evaluate_safety(p, &pol.to_deterministic());
    assert!((other[init] - ev.sat[init]).abs() <= 1e-12);
    // The witness runs through s with the new action, and ends in the sink from c.
    let w = r.witness.as_ref().expect("the sink is reachable");
    let at = w
        .steps
        .iter()
        .position(|x| &x.state == st && &x.memory == mem)
        .expect("witness passes s");
    assert_eq!(w.steps[at].action.as_deref(), Some(new.as_str()));
    let last = w.steps.last().unwrap();
    assert_eq!(last.memory, d.names[d.sink.index()]);
    assert!(last.labels.iter().any(|l| l == "c"));
}

fn settings(dir: &str) -> insta::Settings {
    let mut s = insta::Settings::clone_current();
    s.set_snapshot_path(crate_dir().join(dir));
    s.set_prepend_module_to_snapshot(false);
    s
}

#[test]
fn golden_evaluation_reports() {
    let pr = problem("models/robot5.toml", ProductKind::Reachable);
    let (p, m, d) = (&pr.a.product, &pr.smdp, &pr.dkcba);
    let (pol, cov, text) = round_trip(&pr);
    let (r, _) = evaluate::report(&inputs(&pr), &pr.a, &pol, cov);
    let optimal = evaluate::to_text(&r);
    let (s, c) = into_c(&pr);
    let mut edited = pol.clone();
    edited.set_choice(s as usize, c as u32);
    let cov = kobuchi::policy::Coverage {
        rules: text.matches("\"state\"").count(),
        defined: edited.defined(),
        filled_uniform: 0,
        undefined: p.num_states() - edited.defined(),
    };
    let (r2, _) = evaluate::report(&inputs(&pr), &pr.a, &edited, cov);
    let _ = (m, d);
    settings("golden/policy").bind(|| {
        insta::assert_snapshot!("robot5_optimal", optimal);
        insta::assert_snapshot!("robot5_into_c", evaluate::to_text(&r2));
    });
}

/// Reads and resolves a policy file against a problem (format by extension).
#[allow(clippy::result_large_err)]
fn load_policy(
    pr: &Problem,
    path: &Path,
    undefined: UndefinedPolicy,
) -> Result<(ProductPolicy, kobuchi::policy::Coverage), kobuchi::Diagnostic> {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path
        .strip_prefix(crate_dir())
        .unwrap()
        .display()
        .to_string();
    let named = match read::PolicyFormat::from_path(path) {
        read::PolicyFormat::Csv => read::csv(&name, &text)?,
        _ => read::kobuchi_json(&name, &text)?,
    };
    named.resolve(&pr.smdp, &pr.dkcba, &pr.a.product, undefined)
}

#[test]
fn bad_policies_get_located_errors() {
    let robot5 = problem("models/robot5.toml", ProductKind::Reachable);
    let maintenance = problem("models/maintenance.toml", ProductKind::Reachable);
    let mut files: Vec<PathBuf> = std::fs::read_dir(crate_dir().join("policies/bad"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 10);
    settings("golden/policy_errors").bind(|| {
        for f in files {
            let stem = f.file_stem().unwrap().to_str().unwrap().to_string();
            let pr = if stem.starts_with("maintenance-") {
                &maintenance
            } else {
                &robot5
            };
            let err = if stem.starts_with("prism-") || stem.starts_with("storm-") {
                // Read against the reachable product's PRISM export.
                let p = &pr.a.product;
                let e = kobuchi::export::mdp::from_product(
                    &pr.smdp,
                    p,
                    &pr.dkcba.names,
                    None,
                    &[],
                    Start::Initial,
                );
                let text = std::fs::read_to_string(&f).unwrap();
                let name = format!("policies/bad/{}", f.file_name().unwrap().to_str().unwrap());
                if stem.starts_with("prism-") {
                    kobuchi::policy::prism::read_prism_strategy(
                        &name,
                        &text,
                        &naming(&e, p),
                        p,
                        UndefinedPolicy::Uniform,
                    )
                    .expect_err(&stem)
                } else {
                    kobuchi::policy::storm::read_storm(
                        &name,
                        &text,
                        &naming(&e, p),
                        p,
                        UndefinedPolicy::Uniform,
                    )
                    .expect_err(&stem)
                }
            } else {
                load_policy(pr, &f, UndefinedPolicy::Error).expect_err(&stem)
            };
            insta::assert_snapshot!(stem, err.to_string());
        }
    });
}

#[test]
fn undefined_states_can_be_filled_uniformly_and_are_counted() {
    let pr = problem("models/robot5.toml", ProductKind::Reachable);
    let f = crate_dir().join("policies/bad/undefined_reachable_state.json");
    let (pol, cov) = load_policy(&pr, &f, UndefinedPolicy::Uniform).unwrap();
    pol.check(&pr.a.product).unwrap();
    // (5,5) is defined in every memory; the rest reachable under it is uniform.
    assert!(cov.filled_uniform > 0);
    assert_eq!(
        cov.defined,
        (0..pr.a.product.num_states())
            .filter(
                |&s| pr.smdp.states[pr.a.product.model_state[ProdState::new(s)] as usize]
                    == "(5,5)"
            )
            .count()
    );
    let ev = evaluate(
        &pr.a,
        &chain(
            &pr.a.product,
            &pol,
            UndefinedPolicy::Absorbing,
            Rejecting::Stop,
        )
        .unwrap(),
    );
    let init = pr.a.product.initial().index();
    assert!(ev.sat[init] < pr.a.reach.values[ProdState::new(init)]);
}

#[test]
fn memoryless_csv_policy_is_lifted_to_every_memory() {
    let pr = problem("models/robot5.toml", ProductKind::Reachable);
    let m = &pr.smdp;
    // "always UL" with the state names quoted (they contain commas), and one
    // randomised state.
    let mut text = String::from("state,action,probability\n");
    for s in &m.states {
        if s == "(5,5)" {
            text.push_str("\"(5,5)\",UL,0.25\n\"(5,5)\",DR,0.75\n");
        } else {
            text.push_str(&format!("\"{s}\",UL,1\n"));
        }
    }
    let (pol, cov) = read::csv("p.csv", &text)
        .unwrap()
        .resolve(m, &pr.dkcba, &pr.a.product, UndefinedPolicy::Error)
        .unwrap();
    assert_eq!(cov.defined, pr.a.product.num_states());
    let p = &pr.a.product;
    for s in 0..p.num_states() {
        let d = pol.get(s).unwrap();
        let name = &m.states[p.model_state[ProdState::new(s)] as usize];
        let acts: Vec<(&str, f64)> = d
            .iter()
            .map(|&(c, x)| {
                (
                    m.actions[p.choice_action[ProdChoice::new(c as usize)].0 as usize].as_str(),
                    x,
                )
            })
            .collect();
        if name == "(5,5)" {
            assert_eq!(acts, vec![("UL", 0.25), ("DR", 0.75)]);
        } else {
            assert_eq!(acts, vec![("UL", 1.0)]);
        }
    }
}

// ---------------------------------------------------------------------------------
// Storm

#[path = "common/oracle.rs"]
mod oracle;

use kobuchi::export::mdp::Start;
use kobuchi::export::scheduler;

/// The scheduler naming taken from the export itself (what the readers used before
/// `policy::Naming::of`); `naming_of_the_product_is_the_exports` checks they agree.
fn naming(
    e: &kobuchi::smdp::explicit::ExplicitModel,
    p: &kobuchi::product::Product,
) -> kobuchi::policy::Naming {
    // The export's choices are the product's, in order: choice c has p's action of c.
    let num_actions = p.choice_action.iter().map(|a| a.0 + 1).max().unwrap_or(0);
    let mut actions = vec![String::new(); num_actions as usize];
    for (c, a) in p.choice_action.iter().enumerate() {
        actions[a.0 as usize] = e.choice_label[c].clone().unwrap();
    }
    kobuchi::policy::Naming {
        names: (0..e.num_states).map(|s| e.display_name(s)).collect(),
        variables: e.valuations.as_ref().unwrap().variables.clone(),
        values: (0..e.num_states)
            .flat_map(|s| e.valuation(s).iter().map(|x| x.as_int()))
            .collect(),
        actions,
    }
}

#[test]
fn naming_of_the_product_is_the_exports() {
    for (file, kind) in [
        ("models/robot5.toml", ProductKind::Reachable),
        ("models/maintenance.toml", ProductKind::Full),
    ] {
        let pr = problem(file, kind);
        let p = &pr.a.product;
        let e = kobuchi::export::mdp::from_product(
            &pr.smdp,
            p,
            &pr.dkcba.names,
            None,
            &[],
            Start::Initial,
        );
        assert_eq!(
            kobuchi::policy::Naming::of(&pr.smdp, p),
            naming(&e, p),
            "{file}"
        );
    }
}

#[test]
fn storm_scheduler_of_robot5_loads_and_evaluates_to_storms_values() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    let pr = problem("models/robot5.toml", ProductKind::Reachable);
    let p = &pr.a.product;
    let e = kobuchi::export::mdp::from_product(
        &pr.smdp,
        p,
        &pr.dkcba.names,
        Some(&pr.a.winning.states),
        &[],
        Start::Initial,
    );
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("robot5.prism");
    std::fs::write(&model, kobuchi::export::prism::to_prism(&e)).unwrap();
    let out = dir.path().join("out.json");
    let vars: Vec<&str> = e
        .valuations
        .as_ref()
        .unwrap()
        .variables
        .iter()
        .map(String::as_str)
        .collect();
    let o = std::process::Command::new(&py)
        .arg(crate_dir().join("tests/oracle/storm_scheduler.py"))
        .arg(&model)
        .arg(vars.join(","))
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let text = res["scheduler"].as_str().unwrap();
    let (pol, cov) = kobuchi::policy::storm::read_storm(
        "storm.json",
        text,
        &naming(&e, p),
        p,
        UndefinedPolicy::Error,
    )
    .expect("Storm's scheduler reads");
    assert_eq!(cov.defined, p.num_states(), "{cov:?}");
    let ev = evaluate(
        &pr.a,
        &chain(
            &pr.a.product,
            &pol,
            UndefinedPolicy::Absorbing,
            Rejecting::Stop,
        )
        .unwrap(),
    );
    let init = p.initial().index();
    assert!((ev.sat[init] - 249.0 / 256.0).abs() <= 1e-9);
    let applied = res["applied"].as_object().unwrap();
    let pmax = res["pmax"].as_object().unwrap();
    assert_eq!(pmax.len(), p.num_states());
    let mut compared = 0;
    for s in 0..p.num_states() {
        let key = e.state_name((s) as u32);
        let storm = pmax[&key].as_f64().unwrap();
        assert!(
            (storm - pr.a.reach.values[ProdState::new(s)]).abs() <= 1e-9,
            "{key}: Pmax"
        );
        if let Some(v) = applied.get(&key) {
            assert!(
                (v.as_f64().unwrap() - ev.sat[s]).abs() <= 1e-9,
                "{key}: {v} vs {}",
                ev.sat[s]
            );
            compared += 1;
        }
    }
    assert!(compared > 100, "{compared} states compared");
    // Written back as Storm JSON and read again: the same policy.
    let again = scheduler::write_storm(&pol, &e, p);
    let (pol2, _) = kobuchi::policy::storm::read_storm(
        "again.json",
        &again,
        &naming(&e, p),
        p,
        UndefinedPolicy::Error,
    )
    .unwrap();
    assert_eq!(pol, pol2);
}

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random randomised policy: per state a random non-empty subset of its choices with
/// weights in multiples of 1/8 (exact sums); about a third of the states deterministic.
fn random_policy(rng: &mut ChaCha8Rng, p: &kobuchi::product::Product) -> ProductPolicy {
    let dist: Vec<Option<Vec<(u32, f64)>>> = (0..p.num_states() as u32)
        .map(|s| {
            let r: Vec<u32> = p.choices(ProdState(s)).map(|c| c.0).collect();
            if r.len() == 1 || rng.random_bool(0.33) {
                return Some(vec![(r[rng.random_range(0..r.len())], 1.0)]);
            }
            let mut units = vec![0u32; r.len()];
            for _ in 0..8 {
                units[rng.random_range(0..r.len())] += 1;
            }
            Some(
                r.iter()
                    .zip(&units)
                    .filter(|(_, u)| **u > 0)
                    .map(|(&c, &u)| (c, u as f64 / 8.0))
                    .collect(),
            )
        })
        .collect();
    ProductPolicy::from_dists(dist)
}

/// A second algorithm: Pr(G ¬Acc⊗) as the limit of value iteration from 1 (the
/// greatest fixpoint), no graph analysis.
fn safety_from_above(p: &kobuchi::product::Product, pol: &ProductPolicy) -> Vec<f64> {
    let n = p.num_states();
    let mut x: Vec<f64> = (0..n)
        .map(|s| {
            if p.is_rejecting(ProdState(s as u32)) {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    for _ in 0..2_000_000 {
        let mut delta: f64 = 0.0;
        for s in 0..n {
            if p.is_rejecting(ProdState(s as u32)) {
                continue;
            }
            let v: f64 = pol
                .entries(s)
                .iter()
                .map(|&(c, pc)| {
                    pc * p
                        .succs(ProdChoice::new(c as usize))
                        .map(|e| p.succ_prob[e] * x[p.succ_target[e].index()])
                        .sum::<f64>()
                })
                .sum();
            delta = delta.max((x[s] - v).abs());
            x[s] = v;
        }
        if delta < 1e-15 {
            break;
        }
    }
    x
}

struct Job {
    pr: Problem,
    pol: ProductPolicy,
    id: String,
}

fn analysed(smdp: Smdp, formula: &str, k: u32, gamma_r: f64) -> Problem {
    let phi = kobuchi::ltl::parse::parse(formula).expect("formula");
    let dkcba = kobuchi::automata::pipeline::translate(&phi, k)
        .expect("translates")
        .dkcba;
    let risk = smdp
        .spec
        .as_ref()
        .map_or(kobuchi::smdp::RiskMeasure::MeanStd { lambda: 1.0 }, |s| {
            s.risk
        });
    let params = Params {
        risk,
        gamma_r,
        eps_prob: 1e-12,
        eps_risk: 1e-12,
        eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
        kind: ProductKind::Full,
    };
    let a = analyse(&smdp, &dkcba, &params);
    Problem {
        smdp,
        dkcba,
        formula: formula.into(),
        gamma_r,
        a,
    }
}

#[test]
fn randomised_policies_evaluate_to_storms_values_of_their_induced_chains() {
    let Some(py) = oracle::python("stormpy") else {
        return;
    };
    const FORMULAS: &[&str] = &[
        "G F p0",
        "G !p1",
        "G F p0 & G F p1",
        "G (p0 -> F p1)",
        "F G p0",
        "G F p0 & G !p1",
        "p0 U p1",
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(0x9017_0009);
    let mut jobs = Vec::new();
    for model in [
        "models/robot5.toml",
        "models/queue.toml",
        "models/maintenance.toml",
    ] {
        let smdp = kobuchi::smdp::parse::load(&crate_dir().join(model)).unwrap();
        let spec = smdp.spec.clone().unwrap();
        let pr = analysed(smdp, &spec.formula, spec.k, spec.gamma_r);
        for j in 0..2 {
            let pol = random_policy(&mut rng, &pr.a.product);
            let pr2 = analysed(pr.smdp.clone(), &pr.formula, pr.dkcba.k, pr.gamma_r);
            jobs.push(Job {
                pr: pr2,
                pol,
                id: format!("{model}-{j}"),
            });
        }
    }
    // A memoryless CSV policy on robot5 (randomised at the initial cell), lifted to
    // the full product.
    {
        let pr = problem("models/robot5.toml", ProductKind::Full);
        let mut text = String::from("state,action,probability\n");
        for st in &pr.smdp.states {
            let row = if st == "(5,5)" {
                "\"(5,5)\",UL,0.25\n\"(5,5)\",DR,0.75\n".to_string()
            } else {
                format!("\"{st}\",DL,1\n")
            };
            text.push_str(&row);
        }
        let (pol, _) = read::csv("p.csv", &text)
            .unwrap()
            .resolve(&pr.smdp, &pr.dkcba, &pr.a.product, UndefinedPolicy::Error)
            .unwrap();
        jobs.push(Job {
            pr,
            pol,
            id: "robot5-csv".into(),
        });
    }
    for i in 0..120 {
        let n = rng.random_range(1..=7usize);
        let na = rng.random_range(1..=3usize);
        let smdp = kobuchi::smdp::random::random_smdp(&mut rng, n, na, 2);
        let k = rng.random_range(0..=3u32);
        let pr = analysed(smdp, FORMULAS[i % FORMULAS.len()], k, [0.5, 0.9][i % 2]);
        let mut pol = random_policy(&mut rng, &pr.a.product);
        if i % 2 == 1 {
            // Randomise among the W_p choices on W: the policy stays in W there, so
            // its risk is defined and compared too.
            let w = &pr.a.winning;
            for s in w.states.ones() {
                let allowed: Vec<u32> =
                    pr.a.product
                        .choices(ProdState(s as u32))
                        .filter(|&c| w.allows(c))
                        .map(|c| c.0)
                        .collect();
                let x = 1.0 / allowed.len() as f64;
                pol.set(s, Some(allowed.into_iter().map(|c| (c, x)).collect()));
            }
        }
        jobs.push(Job {
            pr,
            pol,
            id: format!("r{i}"),
        });
    }
    let dir = tempfile::tempdir().unwrap();
    let mut manifest = Vec::new();
    for job in &jobs {
        let (pr, p) = (&job.pr, &job.pr.a.product);
        let risk = vec![kobuchi::export::mdp::expected_product_rewards(
            p,
            "risk",
            &pr.a.succ_risk,
        )];
        let m = scheduler::induced_randomised(
            &pr.smdp,
            p,
            &pr.dkcba.names,
            None,
            &job.pol,
            &risk,
            Start::All,
        );
        assert_eq!(m.num_states as usize, p.num_states());
        let f = kobuchi::export::exchange::to_explicit(&m).unwrap();
        let file = |ext: &str| &f.iter().find(|(e, _)| e == ext).unwrap().1;
        let base = dir.path().join(job.id.replace(['/', '.'], "_"));
        let w = |ext: &str, text: &str| {
            let path = format!("{}.{ext}", base.display());
            std::fs::write(&path, text).unwrap();
            path
        };
        // Storm's explicit reader rejects an empty reward file: all-zero risks go
        // without one (the risk query then reads 0).
        let srew = match f.get(3) {
            Some((ext, text)) if text.lines().count() > 1 => serde_json::json!(w(ext, text)),
            _ => serde_json::Value::Null,
        };
        manifest.push(serde_json::json!({
            "id": job.id, "format": "explicit", "tra": w("tra", file("tra")), "lab": w("lab", file("lab")),
            "trew": null, "srew": srew,
            "queries": [
                {"name": "sat", "property": "P=? [ G !\"acc\" ]", "restrict_avoid": null},
                {"name": "risk", "property": format!("R=? [ Cdiscount={} ]", pr.gamma_r), "restrict_avoid": null},
            ],
        }));
    }
    let mpath = dir.path().join("manifest.json");
    let out = dir.path().join("out.json");
    std::fs::write(&mpath, serde_json::json!({ "jobs": manifest }).to_string()).unwrap();
    let o = std::process::Command::new(&py)
        .arg(crate_dir().join("tests/oracle/storm_batch.py"))
        .arg(&mpath)
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let (mut sat_values, mut risk_values, mut with_loss) = (0, 0, 0);
    for job in &jobs {
        let (pr, p) = (&job.pr, &job.pr.a.product);
        let ev = evaluate(
            &pr.a,
            &chain(
                &pr.a.product,
                &job.pol,
                UndefinedPolicy::Absorbing,
                Rejecting::Stop,
            )
            .unwrap(),
        );
        let r = &res["results"][&job.id];
        assert!(r.get("error").is_none(), "{}: {}", job.id, r["error"]);
        let sat = r["queries"]["sat"]["values"]
            .as_object()
            .unwrap_or_else(|| panic!("{}: {}", job.id, r));
        let above = safety_from_above(p, &job.pol);
        for s in 0..p.num_states() {
            let storm = sat[&s.to_string()].as_f64().unwrap();
            assert!(
                (storm - ev.sat[s]).abs() <= 1e-9,
                "{} state {s}: Storm {storm}, kobuchi {}",
                job.id,
                ev.sat[s]
            );
            assert!(
                (above[s] - ev.sat[s]).abs() <= 1e-9,
                "{} state {s}: from above {}, kobuchi {}",
                job.id,
                above[s],
                ev.sat[s]
            );
            assert!(ev.sat_lower[s] <= ev.sat[s] && ev.sat[s] <= ev.sat_upper[s]);
            sat_values += 1;
        }
        if let Some(risk) = r["queries"]["risk"]["values"].as_object() {
            for s in ev.stays_in_w.ones() {
                let storm = risk[&s.to_string()].as_f64().unwrap();
                let tol = 1e-8 * storm.abs().max(1.0);
                assert!(
                    (storm - ev.risk[s]).abs() <= tol,
                    "{} state {s}: risk Storm {storm}, kobuchi {}",
                    job.id,
                    ev.risk[s]
                );
                risk_values += 1;
            }
        }
        // gap = Σ visits × local loss at the initial state.
        let init = p.initial().index();
        let gap = pr.a.reach.values[ProdState::new(init)] - ev.sat[init];
        let sum: f64 = (0..p.num_states()).map(|x| ev.visits[x] * ev.loss[x]).sum();
        assert!(
            (gap - sum).abs() <= 1e-8,
            "{}: gap {gap}, Σ visits × loss {sum}",
            job.id
        );
        with_loss += usize::from(gap > 1e-9);
    }
    eprintln!(
        "{} policies: {sat_values} probabilities and {risk_values} risks agree with Storm; {with_loss} with a positive gap",
        jobs.len()
    );
    assert!(
        risk_values > 300 && with_loss >= 10,
        "enough cases exercise risk and loss"
    );
}

#[test]
fn prism_strategy_lines_round_trip_on_the_product_export() {
    let pr = problem("models/robot5.toml", ProductKind::Reachable);
    let p = &pr.a.product;
    let e =
        kobuchi::export::mdp::from_product(&pr.smdp, p, &pr.dkcba.names, None, &[], Start::Initial);
    // π* written as `(x,y,q)=action` lines (and by index for every other state).
    let mut text = String::from("// strategy\n");
    for s in 0..p.num_states() {
        let act = pr.a.policy.choice(s).map_or("-".to_string(), |c| {
            e.choice_label[c as usize].clone().unwrap()
        });
        let st = if s % 2 == 0 {
            format!(
                "({})",
                e.valuation(s as u32)
                    .iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            )
        } else {
            s.to_string()
        };
        text.push_str(&format!("{st}={act}\n"));
    }
    let (pol, cov) = kobuchi::policy::prism::read_prism_strategy(
        "s.txt",
        &text,
        &naming(&e, p),
        p,
        UndefinedPolicy::Error,
    )
    .unwrap();
    assert_eq!(pol.to_deterministic(), pr.a.policy.to_deterministic());
    assert_eq!(cov.rules, p.num_states());
    let ev = evaluate(
        &pr.a,
        &chain(
            &pr.a.product,
            &pol,
            UndefinedPolicy::Absorbing,
            Rejecting::Stop,
        )
        .unwrap(),
    );
    assert!((ev.sat[p.initial().index()] - 249.0 / 256.0).abs() <= 1e-12);
}

#[test]
fn saved_optimal_policy_reads_back_on_the_other_product_kind() {
    // Saved from the reachable product (BFS order, rejecting states omitted), read
    // against the full product: the valuations of names are the same, and π* still
    // attains 249/256.
    let reach = problem("models/robot5.toml", ProductKind::Reachable);
    let text = evaluate::optimal_policy_json(&reach.a, &reach.smdp, &reach.dkcba, &header(&reach));
    let full = problem("models/robot5.toml", ProductKind::Full);
    let (pol, cov) = read::kobuchi_json("p.json", &text)
        .unwrap()
        .resolve(
            &full.smdp,
            &full.dkcba,
            &full.a.product,
            UndefinedPolicy::Error,
        )
        .unwrap();
    assert_eq!(cov.filled_uniform, 0);
    assert!(cov.undefined > 0, "unreachable states stay undefined");
    let (r, _) = evaluate::report(&inputs(&full), &full.a, &pol, cov);
    assert_eq!(r.initial.sat_prob, 0.97265625);
    assert_eq!(r.initial.gap, 0.0);
}

#[test]
#[allow(clippy::result_large_err)]
fn mangled_policy_files_never_panic() {
    // Byte-level mutations of valid files (kobuchi JSON, CSV, Storm JSON, PRISM
    // strategy): every reader returns Ok or a located error, never panics.
    let pr = problem("models/robot5.toml", ProductKind::Reachable);
    let p = &pr.a.product;
    let e =
        kobuchi::export::mdp::from_product(&pr.smdp, p, &pr.dkcba.names, None, &[], Start::Initial);
    let pol = pr.a.policy.clone();
    let few: Vec<ProdState> = p.states().take(40).collect();
    let json = write::kobuchi_json(&pol, p, &pr.smdp, &pr.dkcba, &few, &header(&pr));
    let storm: String = scheduler::write_storm(&pol, &e, p)
        .chars()
        .take(3000)
        .collect();
    let csv = "state,action,probability\n\"(5,5)\",UL,0.5\n\"(5,5)\",DR,0.5\n\"(4,5)\",UL,1\n"
        .to_string();
    let strat = "(5,5,1)=UL\n3=DR\n(5,4,5)=-\n".to_string();
    let mut rng = ChaCha8Rng::seed_from_u64(0x6e61_6e67);
    let junk = [
        '"', '{', '}', '[', ']', ',', ':', '=', '\n', '\\', 'é', '0', '-', '(', ')', 'x',
    ];
    for (i, base) in [json, csv, storm, strat].iter().enumerate() {
        for _ in 0..300 {
            let mut chars: Vec<char> = base.chars().collect();
            for _ in 0..rng.random_range(1..4) {
                let at = rng.random_range(0..chars.len());
                match rng.random_range(0..3) {
                    0 => {
                        chars.remove(at);
                    }
                    1 => chars.insert(at, junk[rng.random_range(0..junk.len())]),
                    _ => chars.truncate(at),
                }
                if chars.is_empty() {
                    break;
                }
            }
            let text: String = chars.into_iter().collect();
            let r = match i {
                0 => read::kobuchi_json("m.json", &text)
                    .and_then(|n| n.resolve(&pr.smdp, &pr.dkcba, p, UndefinedPolicy::Uniform)),
                1 => read::csv("m.csv", &text)
                    .and_then(|n| n.resolve(&pr.smdp, &pr.dkcba, p, UndefinedPolicy::Uniform)),
                2 => kobuchi::policy::storm::read_storm(
                    "m.json",
                    &text,
                    &naming(&e, p),
                    p,
                    UndefinedPolicy::Uniform,
                ),
                _ => kobuchi::policy::prism::read_prism_strategy(
                    "m.txt",
                    &text,
                    &naming(&e, p),
                    p,
                    UndefinedPolicy::Uniform,
                ),
            };
            if let Err(d) = r {
                let _ = d.to_string();
                assert!(
                    d.span.start <= d.span.end && d.span.end <= text.len(),
                    "{i}: {d:?} in {text:?}"
                );
            }
        }
    }
}

/// A policy that lingers: under "stay" the run cycles s0 → s1 → s0 (one component of
/// two product states) and leaks into `c` with probability 10⁻⁷ per round, so the
/// expected visits of s0 are 10⁷ and its loss 10⁻⁷ (Pr_max = 1 by "leave"). The
/// performance-difference identity gap = Σ visits × loss holds only if the visits are
/// solved, not iterated: a million Gauss–Seidel sweeps reach 9.5 % of them (the fuzz
/// finding in fuzz/regressions/invariant/). The self-loop variant (s0 → s0) too.
#[test]
fn expected_visits_of_a_slowly_leaking_cycle_are_exact() {
    for (name, back) in [("cycle", "s1"), ("loop", "s0")] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(format!("{name}.toml"));
        let text = format!(
            r#"name = "{name}"
initial = "s0"
actions = ["stay", "leave"]
dwell = {{ dist = "exponential", mean = 1.0 }}
[[states]]
name = "s0"
[[states]]
name = "s1"
[[states]]
name = "bad"
labels = ["c"]
[[states]]
name = "done"
[[transitions]]
from = "s0"
action = "stay"
to = "{back}"
prob = 0.9999999
[[transitions]]
from = "s0"
action = "stay"
to = "bad"
prob = 0.0000001
[[transitions]]
from = "s0"
action = "leave"
to = "done"
prob = 1.0
[[transitions]]
from = "s1"
action = "stay"
to = "s0"
prob = 1.0
[[transitions]]
from = "bad"
action = "stay"
to = "bad"
prob = 1.0
[[transitions]]
from = "done"
action = "stay"
to = "done"
prob = 1.0
[spec]
formula = "G !c"
k = 1
"#
        );
        std::fs::write(&path, text).unwrap();
        let pr = problem(path.to_str().unwrap(), ProductKind::Reachable);
        let csv = "state,action,probability\ns0,stay,1\ns1,stay,1\nbad,stay,1\ndone,stay,1\n";
        let (pol, _) = read::csv("p.csv", csv)
            .unwrap()
            .resolve(&pr.smdp, &pr.dkcba, &pr.a.product, UndefinedPolicy::Error)
            .unwrap();
        let c = chain(&pr.a.product, &pol, UndefinedPolicy::Error, Rejecting::Stop).unwrap();
        let ev = evaluate(&pr.a, &c);
        let p = &pr.a.product;
        let init = p.initial().index();
        let gap = pr.a.reach.values[ProdState::new(init)] - ev.sat[init];
        let sum: f64 = (0..p.num_states()).map(|x| ev.visits[x] * ev.loss[x]).sum();
        assert!(
            (gap - 1.0).abs() <= 1e-6,
            "{name}: the policy fails surely (gap {gap})"
        );
        // Relative 10⁻⁸: the system's condition number is about 10⁷, and 0.9999999 is
        // not exact in binary.
        assert!(
            (ev.visits[init] / 1e7 - 1.0).abs() <= 1e-8,
            "{name}: visits of s0 {}, 1/10⁻⁷ expected",
            ev.visits[init]
        );
        assert!(
            (gap - sum).abs() <= 1e-6,
            "{name}: gap {gap}, Σ visits × loss {sum}"
        );
    }
}
