//! Exact-analysis benchmark on the robot worlds robot20 and robot100 (`smdp::grid`) with
//! φ_ex = G F a & G F b & G !c, K = 20 (docs/semantics.md): product build (full and
//! reachable), winning fixpoint, max probability, min risk. One timed pass per world
//! prints the figures (time, transitions per second, peak memory from VmHWM, reset
//! between phases through /proc/self/clear_refs); criterion then measures each phase.
//! `cargo bench --bench exact -- --quick` for a short run.

use criterion::Criterion;
use kobuchi::automata::dkcba::Dkcba;
use kobuchi::automata::pipeline::translate;
use kobuchi::exact::reach::max_reach;
use kobuchi::exact::risk::{min_risk, succ_risk};
use kobuchi::exact::winning::winning;
use kobuchi::ltl::parse::parse;
use kobuchi::product::build::{full, reachable};
#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};
use kobuchi::smdp::RiskMeasure;
use kobuchi::smdp::grid::robot;
use std::hint::black_box;
use std::time::{Duration, Instant};

const K: u32 = 20;
const GAMMA_R: f64 = 0.9;
const PHI_EX: &str = "G F a & G F b & G !c";
const RISK: RiskMeasure = RiskMeasure::MeanStd { lambda: 1.0 };

/// det(B,K) of φ_ex through the real pipeline (negate, NBA, count, minimise).
fn phi_ex(k: u32) -> Dkcba {
    let phi = parse(PHI_EX).expect("φ_ex parses");
    translate(&phi, k).expect("translates").dkcba
}

fn vm_hwm_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn reset_hwm() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// Runs `f` once, timed, with the peak-RSS counter reset first; prints the figures,
/// the rate counted in `transitions(&result)` successor entries.
fn phase<T>(name: &str, f: impl FnOnce() -> T, transitions: impl Fn(&T) -> usize) -> T {
    reset_hwm();
    let t0 = Instant::now();
    let out = f();
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "  {name:<22} {:>9.3} ms  {:>8.1} M transitions/s  peak RSS {:>8.1} MB",
        dt * 1e3,
        transitions(&out) as f64 / dt / 1e6,
        vm_hwm_mb()
    );
    out
}

fn figures(n: u32, k: u32) {
    let m = robot(n);
    let d = phi_ex(k);
    println!("robot{n}, K = {k}, det(B,K) {} states", d.num_states());
    let p = phase(
        "full product build",
        || full(&m, &d),
        |p| p.num_transitions(),
    );
    let tr = p.num_transitions();
    println!(
        "  full product: {} states, {} choices, {} transitions",
        p.num_states(),
        p.num_choices(),
        tr
    );
    let w = phase("winning fixpoint", || winning(&p), |_| tr);
    println!(
        "  |W| = {}, |W_p| = {}",
        w.states.count_ones(..),
        w.pairs.count_ones(..)
    );
    let r = phase("max probability", || max_reach(&p, &w, 1e-9), |_| tr);
    println!(
        "  max-prob iterations {}, error bound {:.1e}, Pr_max(initial) = {:.9}",
        r.iterations,
        r.error_bound(),
        r.values[ProdState::new(p.initial().index())]
    );
    let risk = phase("risk per transition", || succ_risk(&p, &m, RISK), |_| tr);
    let v = phase(
        "min risk",
        || min_risk(&p, &w, &risk, GAMMA_R, 1e-9),
        |v| {
            // Entries touched: W_p successors, once per sweep.
            let per_sweep: usize = w
                .pairs
                .ones()
                .map(|c| p.succs(ProdChoice::new(c)).len())
                .sum();
            per_sweep * v.iterations
        },
    );
    println!(
        "  min-risk iterations {}, error bound {:.1e}",
        v.iterations,
        v.error_bound(GAMMA_R)
    );
    drop((p, w, r, risk, v));
    let rp = phase(
        "reachable product",
        || reachable(&m, &d),
        |p| p.num_transitions(),
    );
    println!(
        "  reachable product: {} states, {} transitions",
        rp.num_states(),
        rp.num_transitions()
    );
}

fn criterion_benches(c: &mut Criterion, n: u32) {
    let m = robot(n);
    let d = phi_ex(K);
    let p = full(&m, &d);
    let w = winning(&p);
    let risk = succ_risk(&p, &m, RISK);
    let mut g = c.benchmark_group(format!("robot{n}"));
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("full_product", |b| b.iter(|| black_box(full(&m, &d))));
    g.bench_function("reachable_product", |b| {
        b.iter(|| black_box(reachable(&m, &d)))
    });
    g.bench_function("winning", |b| b.iter(|| black_box(winning(&p))));
    g.bench_function("max_reach", |b| {
        b.iter(|| black_box(max_reach(&p, &w, 1e-9)))
    });
    g.bench_function("min_risk", |b| {
        b.iter(|| black_box(min_risk(&p, &w, &risk, GAMMA_R, 1e-9)))
    });
    g.finish();
}

fn main() {
    for n in [20, 100] {
        figures(n, K);
    }
    // With K = 20 no round trip between a = (1,1) and b = (N,1) fits (it takes 2(N−1)
    // letters), so W is empty on robot20 and robot100; K = 40 gives robot20 a
    // non-trivial W for the numeric phases.
    figures(20, 40);
    let mut c = Criterion::default().configure_from_args();
    for n in [20, 100] {
        criterion_benches(&mut c, n);
    }
    c.final_summary();
}
