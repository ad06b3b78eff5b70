//! PAC guarantees (issue 12) checked by coverage against the exact truth: on robot5,
//! queue, maintenance and random models, R = 200 certified runs at δ ∈ {0.1, 0.01} must
//! state true facts (W_p^k = W_p, the exact Pr(φ) of the learned policy and the exact
//! Pr_max inside the intervals) in ≥ (1 − δ)·R runs; the same check, given intervals
//! halved about their estimates, must fail on some model. The interval value iteration
//! with point intervals is compared with the exact analysis.

#[path = "common/eval.rs"]
#[allow(dead_code)]
mod eval;
use eval::evaluate_safety;
use kobuchi::compare::coverage::{CoverageReport, coverage_runs};
use kobuchi::exact::analysis::Analysis;
use kobuchi::learn::interval::{IEdge, IntervalMdp, reach_bounds};
use kobuchi::learn::{LearnConfig, LearnerKind};
use kobuchi::problem::{Problem, Request};
use kobuchi::product::Product;
#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};
use kobuchi::smdp::Smdp;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

struct Case {
    name: String,
    problem: Problem,
}

fn model(file: &str) -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(file);
    let problem = Problem::load(&path, &Request::default()).expect("model loads");
    Case {
        name: problem.smdp.name.clone(),
        problem,
    }
}

/// Random models with a non-empty winning region and the initial state outside it (so
/// the interval value iteration has work to do), the first such from a fixed seed.
fn random_case(seed: u64) -> Case {
    let req = Request {
        spec: Some("G F p0 & G !p1".to_string()),
        k: Some(3),
        ..Request::default()
    };
    for s in seed.. {
        let mut rng = ChaCha8Rng::seed_from_u64(s);
        let smdp = kobuchi::smdp::random::random_smdp(&mut rng, 6, 2, 2);
        let problem = Problem::from_smdp(smdp, "random", &req).expect("translates");
        let t = Analysis::of(&problem);
        let init_in_w = t.winning.states.contains(t.product.initial().index());
        if t.w_size() > 0 && !init_in_w && t.sat_opt() > 0.0 {
            return Case {
                name: format!("random{s}"),
                problem,
            };
        }
    }
    unreachable!("the seed range is unbounded")
}

/// The smallest non-zero transition probability: the p_min a user of the model knows.
fn pmin_of(m: &Smdp) -> f64 {
    m.choices
        .iter()
        .flatten()
        .flat_map(|c| c.outcomes.iter().map(|o| o.prob))
        .filter(|&p| p > 0.0)
        .fold(1.0, f64::min)
}

fn config(c: &Case, confidence: f64) -> LearnConfig {
    let mut cfg: LearnConfig = kobuchi::compare::config(&c.problem, LearnerKind::Shared, None);
    cfg.confidence = Some(confidence);
    cfg.pmin = Some(pmin_of(&c.problem.smdp));
    cfg.tr_episodes = 1000; // keep each of the 200 runs cheap
    cfg
}

fn measure(c: &Case, truth: &Analysis, confidence: f64, shrink: f64, seed: u64) -> CoverageReport {
    let cfg = config(c, confidence);
    let (smdp, aut) = (&c.problem.smdp, c.problem.dkcba());
    let runs = coverage_runs(smdp, aut, truth, &cfg, 200, seed, shrink).expect("confidence");
    let rep = CoverageReport::new(&c.name, &cfg, truth, &runs, shrink);
    eprintln!(
        "{} 1-δ={} shrink={}: covered {}/{} (W_p {} T {} sat {} prmax {}), sat width {:.4}, prmax width {:.4}, episodes {:.1}, steps learn {:.0} certify {:.0}",
        rep.model,
        confidence,
        shrink,
        rep.covered_runs,
        rep.runs,
        rep.wp_equal_runs,
        rep.t_covered_runs,
        rep.sat_covered_runs,
        rep.pr_max_covered_runs,
        rep.sat_width_mean,
        rep.pr_max_width_mean,
        rep.episodes_mean,
        rep.learn_steps_mean,
        rep.certify_steps_mean
    );
    eprintln!(
        "    risk covered {:?}, mean max rel. width {:?}",
        rep.risk_covered_runs, rep.risk_rel_width_max_mean
    );
    rep
}

fn cases() -> Vec<Case> {
    vec![
        model("robot5.toml"),
        model("queue.toml"),
        model("maintenance.toml"),
        random_case(9_001),
        random_case(77_777),
    ]
}

#[test]
fn coverage_is_at_least_the_confidence_and_halved_intervals_are_caught() {
    let mut caught = Vec::new();
    for (i, c) in cases().iter().enumerate() {
        let truth = Analysis::of(&c.problem);
        for (j, &conf) in [0.9, 0.99].iter().enumerate() {
            let seed = 1_000 + 10 * i as u64 + j as u64;
            let rep = measure(c, &truth, conf, 1.0, seed);
            assert!(
                rep.coverage >= conf,
                "{}: coverage {} < {conf}",
                c.name,
                rep.coverage
            );
            // The risk bounds assume exponential dwell times: true of the robot only,
            // and then part of `coverage`.
            assert_eq!(rep.risk_assumption_holds, c.name.starts_with("robot"));
        }
        let bad = measure(c, &truth, 0.9, 0.5, 5_000 + i as u64);
        if bad.coverage < 0.9 {
            caught.push(c.name.clone());
        }
    }
    assert!(
        !caught.is_empty(),
        "halved intervals were not caught on any model"
    );
}

/// The product as an interval MDP with point intervals: W states value 1, Acc⊗ 0.
fn point_imdp(p: &Product, truth: &Analysis, policy: Option<&[Option<ProdChoice>]>) -> IntervalMdp {
    let mut m = IntervalMdp::default();
    for s in 0..p.num_states() {
        if truth.winning.states.contains(s) {
            m.push_state(Some(1.0), &[]);
        } else if p.is_rejecting(ProdState(s as u32)) {
            m.push_state(Some(0.0), &[]);
        } else {
            let pairs: Vec<Vec<IEdge>> = p
                .choices(ProdState(s as u32))
                .filter(|&c| policy.is_none_or(|pol| pol[s] == Some(c)))
                .map(|c| {
                    p.succs(c)
                        .map(|e| IEdge {
                            target: p.succ_target[e].0,
                            lo: p.succ_prob[e],
                            hi: p.succ_prob[e],
                        })
                        .collect()
                })
                .collect();
            m.push_state(None, &pairs);
        }
    }
    m
}

#[test]
fn interval_iteration_with_point_intervals_is_the_exact_analysis() {
    for c in cases() {
        let truth = Analysis::of(&c.problem);
        let p = &truth.product;
        // Pr_max: against the exact interval iteration of exact::reach.
        let b = reach_bounds(&point_imdp(p, &truth, None), 1e-14, 10_000_000);
        for s in 0..p.num_states() {
            let v = truth.reach.values[ProdState::new(s)];
            assert!(b.lo[s] <= v + 1e-9 && v <= b.hi[s] + 1e-9, "{} {s}", c.name);
            assert!(
                b.hi[s] - b.lo[s] <= 1e-9,
                "{} {s}: {:?}",
                c.name,
                (b.lo[s], b.hi[s])
            );
        }
        // A fixed policy (the first choice everywhere, W's first winning choice inside
        // W): against the oracle's evaluation of the chain.
        let policy: Vec<Option<ProdChoice>> = p
            .states()
            .map(|s| {
                let mut cs = p.choices(s);
                let first = cs.clone().next();
                if truth.winning.states.contains(s.index()) {
                    cs.find(|&c| truth.winning.pairs.contains(c.index()))
                } else {
                    first
                }
            })
            .collect();
        let exact = evaluate_safety(p, &policy);
        let b = reach_bounds(&point_imdp(p, &truth, Some(&policy)), 1e-14, 10_000_000);
        for (s, &x) in exact.iter().enumerate() {
            assert!((b.lo[s] - x).abs() <= 1e-9, "{} {s}", c.name);
            assert!((b.hi[s] - x).abs() <= 1e-9, "{} {s}", c.name);
        }
    }
}

/// The table of docs/learning.md, "Guarantees" (slow; run with `cargo test --release
/// --test pac -- --ignored --nocapture guarantee_table`): robot N with K = max(20, 2N−3)
/// (robot20 needs K ≥ 37 for W ≠ ∅), with and without p_min, with and without ε.
#[test]
#[ignore]
fn guarantee_table() {
    let sizes: Vec<(u32, u32)> = std::env::var("PAC_TABLE")
        .unwrap_or_else(|_| "5:50,10:20,20:4".into())
        .split(',')
        .map(|x| {
            let (n, r) = x.split_once(':').expect("N:R");
            (n.parse().expect("N"), r.parse().expect("R"))
        })
        .collect();
    eprintln!(
        "| model | 1−δ | p_min | ε | runs | episodes | certify steps | width Pr(φ) | width Pr_max | stop ε/budget | coverage |"
    );
    for (n, runs) in sizes {
        let req = Request {
            k: Some(20.max(2 * n - 3)),
            ..Request::default()
        };
        let problem = Problem::from_smdp(kobuchi::smdp::grid::robot(n), &format!("robot{n}"), &req)
            .expect("robot translates");
        let truth = Analysis::of(&problem);
        for (conf, pmin, eps) in [
            (0.9, Some(0.5), None),
            (0.99, Some(0.5), None),
            (0.9, None, None),
            (0.99, None, None),
            (0.99, None, Some(0.05)),
        ] {
            let mut cfg = kobuchi::compare::config(&problem, LearnerKind::Shared, None);
            cfg.confidence = Some(conf);
            cfg.pmin = pmin;
            cfg.epsilon = eps;
            cfg.tr_episodes = 1000;
            let rs = coverage_runs(&problem.smdp, problem.dkcba(), &truth, &cfg, runs, 7, 1.0)
                .expect("confidence");
            let rep = CoverageReport::new(&problem.smdp.name, &cfg, &truth, &rs, 1.0);
            eprintln!(
                "| robot{n} (K={}) | {conf} | {} | {} | {runs} | {:.1} | {:.0} | {:.4} | {:.4} | {}/{} | {}/{} |",
                20.max(2 * n - 3),
                pmin.map_or("–".into(), |p| p.to_string()),
                eps.map_or("–".into(), |e: f64| e.to_string()),
                rep.episodes_mean,
                rep.certify_steps_mean,
                rep.sat_width_mean,
                rep.pr_max_width_mean,
                rep.stopped_by_epsilon,
                rep.stopped_by_budget,
                rep.covered_runs,
                rep.runs
            );
        }
    }
}

/// Certification with ε runs the refinement rounds (issue 21: only the pairs with a share
/// of the width at the initial state are sampled, in proportion to it, capped at the
/// budget). On models the sampling rule was not shaped on — two random models from fresh
/// seeds and the maintenance model — R = 100 runs at δ = 0.1 with each bound must cover
/// in ≥ 90 % of runs; no run may pass the budget by more than the support threshold of every pair; the
/// same seed must give the same certificate.
#[test]
fn refined_certificates_cover_within_the_budget_with_both_bounds() {
    use kobuchi::learn::interval::BoundKind;
    let cases = [
        random_case(31_337),
        random_case(4_242),
        model("maintenance.toml"),
    ];
    for (i, c) in cases.iter().enumerate() {
        let truth = Analysis::of(&c.problem);
        for (j, bound) in [BoundKind::Union, BoundKind::Mixture]
            .into_iter()
            .enumerate()
        {
            let mut cfg = config(c, 0.9);
            cfg.epsilon = Some(0.02);
            cfg.certify_budget = 200_000;
            cfg.bound = bound;
            let (smdp, aut) = (&c.problem.smdp, c.problem.dkcba());
            let seed = 9_000 + 10 * i as u64 + j as u64;
            let runs = coverage_runs(smdp, aut, &truth, &cfg, 100, seed, 1.0).expect("confidence");
            let rep = CoverageReport::new(&c.name, &cfg, &truth, &runs, 1.0);
            let rounds: u32 = runs.iter().map(|r| r.cert.rounds).max().unwrap_or(0);
            eprintln!(
                "{} {}: covered {}/{}, sat width {:.4}, prmax width {:.4}, certify steps {:.0}, max rounds {rounds}",
                c.name,
                bound.name(),
                rep.covered_runs,
                rep.runs,
                rep.sat_width_mean,
                rep.pr_max_width_mean,
                rep.certify_steps_mean
            );
            assert!(
                rep.coverage >= 0.9,
                "{} {}: coverage {}",
                c.name,
                bound.name(),
                rep.coverage
            );
            // Refinement rounds never pass the budget; only the support threshold of
            // the pairs of newly seen free states (at most every model pair) may.
            let m_pairs: u64 = smdp.choices.iter().map(|c| c.len() as u64).sum();
            for r in &runs {
                let slack = u64::from(r.cert.support_samples) * m_pairs;
                assert!(
                    r.cert.steps <= cfg.certify_budget + slack,
                    "{} steps",
                    r.cert.steps
                );
            }
            let again = coverage_runs(smdp, aut, &truth, &cfg, 3, seed, 1.0).expect("confidence");
            for (a, b) in again.iter().zip(&runs) {
                assert_eq!(a.cert, b.cert, "{}: not deterministic", c.name);
            }
        }
    }
}
