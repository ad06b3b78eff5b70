//! Scale benchmarks (issue 11): one shared-learner run on robot5/10/20 (K = 20, 20, 40)
//! and the exact analysis of robot40 with K = 120 on its reachable product
//! (`reachable_within`, W, Pr_max, risk per transition, `min_risk_scc`).
//! `cargo bench --bench scale -- --quick` for a short run; figures in docs/learning.md
//! and docs/exact.md (and `examples/scale_learn`, `examples/scale_check`,
//! `benches/storm_compare.sh` for the one-shot figures with peak memory).

use criterion::{Criterion, criterion_group};
use kobuchi::automata::dkcba::Dkcba;
use kobuchi::compare;
use kobuchi::exact::analysis::Params;
use kobuchi::exact::reach::max_reach;
use kobuchi::exact::risk::{min_risk_scc, succ_risk};
use kobuchi::exact::winning::winning;
use kobuchi::learn::{LearnConfig, LearnerKind, ProductKind};
use kobuchi::problem::Settings;
use kobuchi::product::build::{reachable_within, transition_limit};
use kobuchi::smdp::Smdp;
use std::hint::black_box;
use std::time::Duration;

fn problem(n: u32, k: u32) -> (Smdp, Dkcba) {
    let smdp = kobuchi::smdp::grid::robot(n);
    let spec = smdp.spec.clone().expect("robot has a spec");
    let phi = kobuchi::ltl::parse::parse(&spec.formula).expect("φ_ex");
    let d = kobuchi::automata::pipeline::translate(&phi, k)
        .expect("det(B,K)")
        .dkcba;
    (smdp, d)
}

fn learner(c: &mut Criterion) {
    let mut g = c.benchmark_group("learn_shared_one_run");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for (n, k) in [(5, 20), (10, 20), (20, 40)] {
        let (smdp, d) = problem(n, k);
        let spec = smdp.spec.clone().expect("spec");
        let settings = Settings {
            risk: spec.risk,
            gamma_r: spec.gamma_r,
            ..Settings::default()
        };
        let truth = kobuchi::exact::analysis::analyse(
            &smdp,
            &d,
            &Params::new(&settings, ProductKind::Full),
        );
        let cfg = LearnConfig::for_settings(LearnerKind::Shared, &settings);
        g.bench_function(format!("robot{n}_k{k}"), |b| {
            b.iter(|| black_box(compare::learn_run(&smdp, &d, &truth, &cfg, 1, 0)))
        });
    }
    g.finish();
}

fn check(c: &mut Criterion) {
    let (smdp, d) = problem(40, 120);
    let spec = smdp.spec.clone().expect("spec");
    let mut g = c.benchmark_group("check_reachable");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("robot40_k120", |b| {
        b.iter(|| {
            let p = reachable_within(&smdp, &d, transition_limit()).expect("fits");
            let w = winning(&p);
            let r = max_reach(&p, &w, 1e-10);
            let risk = succ_risk(&p, &smdp, spec.risk);
            let v = min_risk_scc(&p, &w, &risk, spec.gamma_r, 1e-9);
            black_box((
                r.values[kobuchi::product::ProdState::new(p.initial().index())],
                v.iterations,
            ))
        })
    });
    g.finish();
}

criterion_group!(benches, learner, check);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
