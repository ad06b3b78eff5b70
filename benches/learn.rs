//! Learning benchmarks on robot5 (issue 4's targets). First the 50-run validations of
//! both learners, timed once and printed with their figures (median/worst episodes and
//! transitions, steps per second, wall time); then criterion timings of one run.
//! `cargo bench --bench learn`.

use criterion::{Criterion, criterion_group};
use kobuchi::compare::{self, Report};
use kobuchi::exact::analysis::Analysis;
use kobuchi::learn::{LearnerKind, ProductKind};
use kobuchi::problem::Problem;
use std::hint::black_box;
use std::time::Instant;

fn robot5() -> Problem {
    Problem::running_example().expect("robot5")
}

fn fifty_runs(p: &Problem, kind: LearnerKind, product: ProductKind, episodes: Option<u32>) {
    let truth = Analysis::of_kind(p, product);
    let cfg = compare::config(p, kind, episodes);
    let t = Instant::now();
    let v = compare::validate(&p.smdp, p.dkcba(), truth, &cfg, 50, 1);
    let wall = t.elapsed().as_secs_f64();
    let rep = Report::new("robot5", kind, &v.truth, &v.runs, 1);
    let steps: u64 = v
        .runs
        .iter()
        .map(|r| r.transitions + r.tr_transitions)
        .sum();
    println!("== {kind:?} learner, {product:?} product, 50 runs ==");
    print!("{}", kobuchi::report::Render::text(&rep));
    println!(
        "  wall {wall:.2} s on {} threads; {steps} simulated steps, {:.3e} steps/s",
        rayon::current_num_threads(),
        steps as f64 / wall
    );
}

fn single_run(c: &mut Criterion) {
    let p = robot5();
    let truth = Analysis::of_kind(&p, ProductKind::Full);
    let cfg = compare::config(&p, LearnerKind::Shared, None);
    let mut g = c.benchmark_group("learn");
    g.sample_size(10);
    g.bench_function("robot5_shared_full_one_run", |b| {
        b.iter(|| black_box(compare::learn_run(&p.smdp, p.dkcba(), &truth, &cfg, 1, 0)))
    });
    g.finish();
}

criterion_group!(benches, single_run);

fn main() {
    let p = robot5();
    fifty_runs(&p, LearnerKind::Shared, ProductKind::Full, None);
    fifty_runs(&p, LearnerKind::Paper, ProductKind::Reachable, Some(12_000));
    benches();
    Criterion::default().configure_from_args().final_summary();
}
