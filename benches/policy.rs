//! Policy-evaluation benchmark: robot20 with φ_ex and K = 40 (672 800 product states,
//! |W| = 115 412; docs/exact.md), exact evaluation (`exact::evaluate::evaluate`) of π*
//! and of a randomised policy (uniform over W_p on W, π* elsewhere), and the witness
//! search. One timed pass prints the figures; criterion then measures each.
//! `cargo bench --bench policy -- --quick` for a short run.

use criterion::Criterion;
use kobuchi::exact::analysis::{Params, ProductKind, analyse};
use kobuchi::exact::evaluate::{evaluate_policy, witness};
use kobuchi::policy::{Rejecting, UndefinedPolicy};
#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};
use kobuchi::smdp::RiskMeasure;
use std::hint::black_box;
use std::time::{Duration, Instant};

fn main() {
    let smdp = kobuchi::smdp::grid::robot(20);
    let phi = kobuchi::ltl::parse::parse("G F a & G F b & G !c").expect("φ_ex");
    let d = kobuchi::automata::pipeline::translate(&phi, 40)
        .expect("translates")
        .dkcba;
    let params = Params {
        risk: RiskMeasure::MeanStd { lambda: 1.0 },
        gamma_r: 0.9,
        eps_prob: 1e-10,
        eps_risk: 1e-9,
        eps_eval_risk: 1e-9,
        kind: ProductKind::Full,
    };
    let a = analyse(&smdp, &d, &params);
    let p = &a.product;
    let det = a.policy.clone();
    let mut mixed = det.clone();
    for s in a.winning.states.ones() {
        let allowed: Vec<u32> = p
            .choices(ProdState(s as u32))
            .filter(|&c| a.winning.allows(c))
            .map(|c| c.0)
            .collect();
        let x = 1.0 / allowed.len() as f64;
        mixed.set(s, Some(allowed.into_iter().map(|c| (c, x)).collect()));
    }
    println!(
        "robot20, K = 40: {} product states, {} transitions, |W| = {}",
        p.num_states(),
        p.num_transitions(),
        a.winning.states.count_ones(..)
    );
    for (name, pol) in [("π*", &det), ("randomised on W_p", &mixed)] {
        let t0 = Instant::now();
        let ev = evaluate_policy(&a, pol, UndefinedPolicy::Absorbing, Rejecting::Stop).unwrap();
        println!(
            "  evaluate {name:<18} {:>9.1} ms  Pr(init) = {}  ±{:.1e}  ({} sweeps)",
            t0.elapsed().as_secs_f64() * 1e3,
            ev.sat[p.initial().index()],
            ev.sat_error(),
            ev.sat_iterations
        );
    }
    let t0 = Instant::now();
    let w = witness(p, &det);
    println!(
        "  witness of π*             {:>9.1} ms  ({} steps)",
        t0.elapsed().as_secs_f64() * 1e3,
        w.map_or(0, |x| x.0.len())
    );
    let mut c = Criterion::default()
        .sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .configure_from_args();
    c.bench_function("evaluate π* robot20 K=40", |b| {
        b.iter(|| {
            black_box(
                evaluate_policy(&a, &det, UndefinedPolicy::Absorbing, Rejecting::Stop).unwrap(),
            )
        })
    });
    c.bench_function("evaluate randomised robot20 K=40", |b| {
        b.iter(|| {
            black_box(
                evaluate_policy(&a, &mixed, UndefinedPolicy::Absorbing, Rejecting::Stop).unwrap(),
            )
        })
    });
    c.bench_function("witness π* robot20 K=40", |b| {
        b.iter(|| black_box(witness(p, &det)))
    });
    c.final_summary();
}
