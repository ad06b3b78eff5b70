//! The whole exact analysis of `check --product reachable` through the library, timed
//! per phase with the peak RSS: `cargo run --release --example scale_check -- N K
//! [old]` for robot N with det(B,K) of φ_ex. Prints the reachable size, W, Pr_max at
//! the initial state and its risk; `old` also times the Jacobi risk iteration and the
//! Jacobi policy evaluation it replaces, and checks both agree.

#[path = "../tests/common/eval.rs"]
#[allow(dead_code)]
mod eval;
use eval::evaluate_risk;
use kobuchi::exact::reach::max_reach;
use kobuchi::exact::risk::{min_risk, min_risk_scc, succ_risk};
use kobuchi::exact::winning::winning;
use kobuchi::product::build::{reachable_within, transition_limit};
use std::time::Instant;

fn vm_hwm_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn timed<T>(name: &str, f: impl FnOnce() -> T) -> T {
    let t0 = Instant::now();
    let out = f();
    println!(
        "  {name:<26} {:>9.3} s   peak RSS so far {:>8.1} MB",
        t0.elapsed().as_secs_f64(),
        vm_hwm_mb()
    );
    out
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let n: u32 = a.first().map_or(40, |x| x.parse().expect("N"));
    let k: u32 = a.get(1).map_or(120, |x| x.parse().expect("K"));
    let old = a.get(2).is_some_and(|x| x == "old");
    let smdp = kobuchi::smdp::grid::robot(n);
    let spec = smdp.spec.clone().expect("spec");
    let phi = kobuchi::ltl::parse::parse(&spec.formula).expect("formula");
    let t_all = Instant::now();
    let d = timed("translate", || {
        kobuchi::automata::pipeline::translate(&phi, k)
            .expect("det(B,K)")
            .dkcba
    });
    let p = timed("reachable product", || {
        reachable_within(&smdp, &d, transition_limit()).expect("within the limit")
    });
    let w = timed("winning region", || winning(&p));
    let r = timed("max probability", || max_reach(&p, &w, 1e-10));
    let risk = timed("risk per transition", || succ_risk(&p, &smdp, spec.risk));
    let mr = timed("min risk (SCC Gauss-Seidel)", || {
        min_risk_scc(&p, &w, &risk, spec.gamma_r, 1e-9)
    });
    let pol = kobuchi::exact::risk::combined(&w, &r.policy, &mr.policy);
    let total = t_all.elapsed().as_secs_f64();
    println!(
        "robot{n} K={k}: {} states, {} transitions, |F| = {}, |W| = {}; Pr_max(init) = {:.9} (±{:.1e}, {} sweeps); V*(init) = {:.9} (±{:.1e}, {} sweeps); policy on {} states",
        p.num_states(),
        p.num_transitions(),
        d.num_states(),
        w.states.count_ones(..),
        r.values[kobuchi::product::ProdState::new(p.initial().index())],
        r.error_bound(),
        r.iterations,
        mr.values[kobuchi::product::ProdState::new(p.initial().index())],
        mr.error_bound(spec.gamma_r),
        mr.iterations,
        pol.iter().filter(|x| x.is_some()).count()
    );
    println!(
        "  interned: probabilities {} distinct, {} B per entry; risks {} distinct, {} B per entry (0 distinct: plain f64)",
        p.succ_prob.distinct(),
        p.succ_prob.entry_bytes(),
        risk.distinct(),
        risk.entry_bytes()
    );
    println!(
        "  total {total:.3} s, peak RSS {:.1} MB, {} threads",
        vm_hwm_mb(),
        rayon::current_num_threads()
    );
    if old {
        let j = timed("min risk (Jacobi, old)", || {
            min_risk(&p, &w, &risk, spec.gamma_r, 1e-9)
        });
        let diff = w
            .states
            .ones()
            .map(|s| {
                (j.values[kobuchi::product::ProdState::new(s)]
                    - mr.values[kobuchi::product::ProdState::new(s)])
                .abs()
            })
            .fold(0.0, f64::max);
        println!(
            "  Jacobi: {} sweeps; max |Jacobi − SCC| on W = {diff:.2e}; same π_win: {}",
            j.iterations,
            j.policy == mr.policy
        );
        let e1 = timed("min risk (SCC) again", || {
            min_risk_scc(&p, &w, &risk, spec.gamma_r, 1e-10).values
        });
        let e2 = timed("evaluate_risk (Jacobi)", || {
            evaluate_risk(&p, &mr.policy, &risk, spec.gamma_r)
        });
        let diff = w
            .states
            .ones()
            .map(|s| (e1[kobuchi::product::ProdState::new(s)] - e2[s]).abs())
            .fold(0.0, f64::max);
        println!("  policy evaluation: max difference on W = {diff:.2e}");
    }
}
