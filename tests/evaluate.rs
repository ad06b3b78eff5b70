//! The one induced chain (`policy::chain`) and the one evaluator (`exact::evaluate`):
//! each rule for undefined and rejecting states on a handmade product, and the
//! evaluator against the independent oracle `tests/common/eval.rs` (its own chain,
//! Tarjan bottom SCCs, Gauss–Seidel) on every model in models/, for π*, a learned policy
//! and a random randomised policy.

#[path = "common/eval.rs"]
#[allow(dead_code)]
mod eval;

use kobuchi::exact::analysis::Analysis;
use kobuchi::exact::evaluate::evaluate_policy;
use kobuchi::learn::LearnerKind;
use kobuchi::policy::{ProductPolicy, Rejecting, UndefinedPolicy, chain};
use kobuchi::problem::{Problem, Request};
use kobuchi::product::Product;
#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};
use kobuchi::smdp::ActionId;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Three states: 0 (initial) with choices 0 (→ 1) and 1 (→ 0 or 2, ½ each); 1 with
/// choices 2 (→ 0) and 3 (→ 1); 2 rejecting with choice 4 (→ 2).
fn handmade() -> Product {
    Product {
        num_aut_states: 2,
        aut_sink: 1,
        model_state: vec![0, 1, 2].into(),
        aut_state: vec![0, 0, 1].into(),
        initial_states: vec![ProdState(0)],
        choice_start: vec![0, 2, 4, 5],
        choice_action: [0, 1, 0, 1, 0].into_iter().map(ActionId).collect(),
        choice_model: vec![0, 1, 0, 1, 0].into(),
        succ_start: vec![0, 1, 3, 4, 5, 6],
        succ_target: [1, 0, 2, 0, 1, 2].map(ProdState).to_vec(),
        succ_prob: vec![1.0, 0.5, 0.5, 1.0, 1.0, 1.0].into(),
    }
}

/// Per state, the (target, probability) entries of the chain.
fn entries(c: &kobuchi::policy::InducedChain) -> Vec<Vec<(u32, f64)>> {
    (0..c.num_states() as u32)
        .map(|s| {
            c.succ(ProdState(s))
                .map(|e| (c.target[e].0, c.prob[e]))
                .collect()
        })
        .collect()
}

fn only_state_0(choice: u32) -> ProductPolicy {
    ProductPolicy::from_deterministic(&[Some(ProdChoice(choice)), None, None])
}

#[test]
fn error_rule_fails_at_a_reachable_undefined_state_only() {
    let p = handmade();
    // Choice 0 leads to state 1, which is undefined.
    let e = chain(
        &p,
        &only_state_0(0),
        UndefinedPolicy::Error,
        Rejecting::Stop,
    );
    assert_eq!(e.err(), Some(ProdState(1)));
    // Choice 1 never reaches state 1: it is stopped, not an error.
    let c = chain(
        &p,
        &only_state_0(1),
        UndefinedPolicy::Error,
        Rejecting::Stop,
    )
    .unwrap();
    assert_eq!(entries(&c), vec![vec![(0, 0.5), (2, 0.5)], vec![], vec![]]);
    assert_eq!(
        c.stopped.iter().map(|s| s.0).collect::<Vec<_>>(),
        vec![1, 2]
    );
}

#[test]
fn absorbing_rule_stops_the_run() {
    let p = handmade();
    let c = chain(
        &p,
        &only_state_0(0),
        UndefinedPolicy::Absorbing,
        Rejecting::Stop,
    )
    .unwrap();
    assert_eq!(entries(&c), vec![vec![(1, 1.0)], vec![], vec![]]);
    assert_eq!(
        c.stopped.iter().map(|s| s.0).collect::<Vec<_>>(),
        vec![1, 2]
    );
    assert_eq!(c.policy.get(1), None);
    // Followed, the rejecting state is still undefined, so stopped.
    let f = chain(
        &p,
        &only_state_0(0),
        UndefinedPolicy::Absorbing,
        Rejecting::Follow,
    )
    .unwrap();
    assert_eq!(
        f.stopped.iter().map(|s| s.0).collect::<Vec<_>>(),
        vec![1, 2]
    );
}

#[test]
fn uniform_rule_takes_every_choice_with_equal_probability() {
    let p = handmade();
    let none = ProductPolicy::from_deterministic(&[None, None, None]);
    let c = chain(&p, &none, UndefinedPolicy::Uniform, Rejecting::Stop).unwrap();
    // State 0: ½·(→1) + ½·(½ →0, ½ →2), merged and sorted by target.
    assert_eq!(
        entries(&c),
        vec![
            vec![(0, 0.25), (1, 0.5), (2, 0.25)],
            vec![(0, 0.5), (1, 0.5)],
            vec![]
        ]
    );
    assert_eq!(c.stopped.iter().map(|s| s.0).collect::<Vec<_>>(), vec![2]);
    let f = chain(&p, &none, UndefinedPolicy::Uniform, Rejecting::Follow).unwrap();
    assert_eq!(entries(&f)[2], vec![(2, 1.0)]);
    assert!((f.stopped.count() == 0));
}

#[test]
fn first_choice_rule_and_followed_rejecting_states() {
    let p = handmade();
    let c = chain(
        &p,
        &only_state_0(1),
        UndefinedPolicy::FirstChoice,
        Rejecting::Follow,
    )
    .unwrap();
    assert_eq!(
        entries(&c),
        vec![vec![(0, 0.5), (2, 0.5)], vec![(0, 1.0)], vec![(2, 1.0)]]
    );
    assert!((c.stopped.count() == 0));
    assert_eq!(c.reachable_from(&[ProdState(0)]), [0, 2].map(ProdState));
    assert_eq!(c.reachable_from(&[ProdState(1)]), [0, 1, 2].map(ProdState));
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

/// The evaluator against the oracle on a deterministic policy: Pr(G ¬Acc⊗) everywhere
/// (undefined states fail in both), the risk where both define it (rejecting states
/// followed, as the oracle's Jacobi iteration does).
fn against_oracle(a: &Analysis, pol: &[Option<ProdChoice>], what: &str) {
    let p = &a.product;
    let det = ProductPolicy::from_deterministic(pol);
    let ev = evaluate_policy(a, &det, UndefinedPolicy::Absorbing, Rejecting::Stop).unwrap();
    let sat = eval::evaluate_safety(p, pol);
    for (s, &x) in sat.iter().enumerate() {
        assert!(
            close(ev.sat[s], x, 1e-9),
            "{what}: Pr at {s}: {} vs {x}",
            ev.sat[s]
        );
        assert!(ev.sat_lower[s] <= x + 1e-9 && x <= ev.sat_upper[s] + 1e-9);
    }
    let ev = evaluate_policy(a, &det, UndefinedPolicy::Absorbing, Rejecting::Follow).unwrap();
    let risk = eval::evaluate_risk(p, pol, &a.succ_risk, a.params.gamma_r);
    for (s, &x) in risk.iter().enumerate() {
        assert!(
            close(ev.risk[s], x, 1e-7),
            "{what}: risk at {s}: {} vs {x}",
            ev.risk[s]
        );
    }
}

/// A copy of `p` in which every state has one choice: the merge of `pol`'s choices
/// weighted by their probabilities (entries not merged), so that the oracle, which takes
/// deterministic policies, evaluates the randomised one.
fn flattened(p: &Product, pol: &ProductPolicy) -> (Product, Vec<Option<ProdChoice>>) {
    let mut q = p.clone();
    q.choice_start = vec![0];
    q.choice_action = Default::default();
    q.choice_model = Default::default();
    q.succ_start = vec![0];
    q.succ_target.clear();
    q.succ_prob.clear();
    let mut det = Vec::new();
    for s in 0..p.num_states() {
        let d = pol.get(s);
        det.push(d.map(|_| ProdChoice(s as u32)));
        for &(c, pc) in d.unwrap_or(&[(p.choices(ProdState(s as u32)).first().0, 1.0)]) {
            for e in p.succs(ProdChoice::new(c as usize)) {
                q.succ_target.push(p.succ_target[e]);
                q.succ_prob.push(pc * p.succ_prob[e]);
            }
        }
        q.choice_action.push(ActionId(0));
        q.choice_model.push(0);
        q.succ_start.push(q.succ_target.len() as u32);
        q.choice_start.push(q.choice_action.len() as u32);
    }
    (q, det)
}

/// A random policy: at each non-rejecting state a random nonempty subset of its
/// choices with random weights; some states left undefined.
fn random_policy(p: &Product, seed: u64) -> ProductPolicy {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dist: Vec<Option<Vec<(u32, f64)>>> = (0..p.num_states() as u32)
        .map(|s| {
            if p.is_rejecting(ProdState(s)) || rng.random_range(0..20) == 0 {
                return None;
            }
            let mut d: Vec<(u32, f64)> = Vec::new();
            for c in p.choices(ProdState(s)) {
                if rng.random_range(0..2) == 0 {
                    d.push((c.0, rng.random_range(0.1..1.0)));
                }
            }
            if d.is_empty() {
                d.push((p.choices(ProdState(s)).first().0, 1.0));
            }
            let sum: f64 = d.iter().map(|x| x.1).sum();
            d.iter_mut().for_each(|x| x.1 /= sum);
            Some(d)
        })
        .collect();
    ProductPolicy::from_dists(dist)
}

fn models() -> Vec<Problem> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut out = Vec::new();
    for f in [
        "robot5.toml",
        "queue.toml",
        "maintenance.toml",
        "robot20.toml",
    ] {
        out.push(Problem::load(&dir.join(f), &Request::default()).expect("loads"));
    }
    let rover = Request {
        spec: Some("F \"sample\" & G !\"crater\"".into()),
        k: Some(6),
        ..Request::default()
    };
    out.push(Problem::load(&dir.join("prism/rover.nm"), &rover).expect("loads"));
    out
}

#[test]
fn evaluator_agrees_with_the_oracle_on_every_model() {
    for problem in models() {
        let a = Analysis::of(&problem);
        let name = problem.smdp.name.clone();
        against_oracle(&a, &a.policy.to_deterministic(), &format!("{name}: π*"));
        // π* attains the optimum.
        let init = a.product.initial().index();
        let ev =
            evaluate_policy(&a, &a.policy, UndefinedPolicy::Absorbing, Rejecting::Stop).unwrap();
        assert!(
            close(ev.sat[init], a.sat_opt(), 1e-9),
            "{name}: π* attains Pr_max"
        );
        // A learned policy.
        let cfg = kobuchi::compare::config(&problem, LearnerKind::Shared, Some(30));
        let res = kobuchi::compare::learn_run(&problem.smdp, problem.dkcba(), &a, &cfg, 7, 0);
        let learned = kobuchi::compare::metrics::product_policy(&a, &res).to_deterministic();
        against_oracle(&a, &learned, &format!("{name}: learned"));
        // A random randomised policy, through the flattened copy.
        let pol = random_policy(&a.product, 11);
        let ev = evaluate_policy(&a, &pol, UndefinedPolicy::Absorbing, Rejecting::Stop).unwrap();
        let (q, det) = flattened(&a.product, &pol);
        let sat = eval::evaluate_safety(&q, &det);
        for (s, &x) in sat.iter().enumerate() {
            assert!(close(ev.sat[s], x, 1e-9), "{name}: randomised Pr at {s}");
        }
    }
}
