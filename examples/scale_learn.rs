//! Learning at scale, through the library: `cargo run --release --example scale_learn --
//! N K RUNS [SEED] [shared|paper] [full|reachable]` runs `RUNS` validation runs of the
//! robot world of size N with det(B,K) of φ_ex (as `kobuchi validate --runs RUNS` would
//! with `-k K`) and prints the per-run figures, their medians and the simulated steps/s.

use kobuchi::compare;
use kobuchi::exact::analysis::Analysis;
use kobuchi::learn::{LearnerKind, ProductKind};
use kobuchi::problem::{Problem, Request};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let n: u32 = arg(0, "20").parse().expect("N");
    let k: u32 = arg(1, "40").parse().expect("K");
    let runs: u32 = arg(2, "4").parse().expect("RUNS");
    let seed: u64 = arg(3, "1").parse().expect("SEED");
    let learner = match arg(4, "shared").as_str() {
        "paper" => LearnerKind::Paper,
        _ => LearnerKind::Shared,
    };
    let product = match arg(5, "full").as_str() {
        "reachable" => ProductKind::Reachable,
        _ => ProductKind::Full,
    };
    let req = Request {
        k: Some(k),
        product,
        ..Request::default()
    };
    let problem = Problem::from_smdp(kobuchi::smdp::grid::robot(n), &format!("robot{n}"), &req)
        .expect("problem");
    let t0 = Instant::now();
    let truth = Analysis::of(&problem);
    let t_exact = t0.elapsed().as_secs_f64();
    let cfg = compare::config(&problem, learner, None);
    let t1 = Instant::now();
    let v = compare::validate(&problem.smdp, problem.dkcba(), truth, &cfg, runs, seed);
    let t_runs = t1.elapsed().as_secs_f64();
    let opt = v.truth.sat_opt();
    let mut steps = 0u64;
    let mut optimal = 0;
    for (r, m) in v.runs.iter().enumerate() {
        steps += m.transitions + m.tr_transitions;
        let ok = (m.sat_prob - opt).abs() <= 1e-6;
        optimal += ok as u32;
        println!(
            "run {r}: episodes {} first_exact {:?} transitions_to_exact {:?} phase1 {} tr {} sat {:.9} {} risk_gap {:.4}",
            m.episodes,
            m.first_exact,
            m.transitions_to_exact,
            m.transitions,
            m.tr_transitions,
            m.sat_prob,
            if ok { "opt" } else { "SUBOPT" },
            m.risk_gap
        );
    }
    let f = |g: &dyn Fn(&compare::RunMetrics) -> Option<f64>| {
        median(v.runs.iter().filter_map(g).collect())
    };
    println!(
        "robot{n} K={k} {learner:?} {product:?} seed {seed}: {runs} runs; exact {t_exact:.3} s; runs {t_runs:.3} s wall ({} threads); total {:.3} s",
        rayon::current_num_threads(),
        t_exact + t_runs
    );
    println!(
        "  steps {steps}, {:.3e} steps/s; median episodes to exact {}, median transitions to exact {}; reached {}/{runs}; optimal sat {optimal}/{runs} (Pr_max {opt:.9})",
        steps as f64 / t_runs,
        f(&|m| m.first_exact.map(|x| x as f64)),
        f(&|m| m.transitions_to_exact.map(|x| x as f64)),
        v.runs.iter().filter(|m| m.first_exact.is_some()).count()
    );
}
