//! Exact-analysis benchmark on the robot worlds robot20 and robot100 with
//! φ_ex = G F a & G F b & G !c, K = 20 (SEMANTICS.md): product build (full and
//! reachable), winning fixpoint, max probability, min risk. One timed pass per world
//! prints the figures (time, transitions per second, peak memory from VmHWM, reset
//! between phases through /proc/self/clear_refs); criterion then measures each phase.
//! `cargo bench --bench exact -- --quick` for a short run.

use criterion::Criterion;
use kobuchi::automata::dkcba::Dkcba;
use kobuchi::automata::{Cube, Guard};
use kobuchi::exact::reach::max_reach;
use kobuchi::exact::risk::{min_risk, succ_risk_with};
use kobuchi::exact::winning::winning;
use kobuchi::product::build::{full, reachable};
use kobuchi::smdp::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};
use std::hint::black_box;
use std::time::{Duration, Instant};

const K: u32 = 20;
const GAMMA_R: f64 = 0.9;

/// det(B,K) of φ_ex written from its meaning: counters of letters since the last `a`
/// and the last `b`, sink beyond K or on `c`; (K+1)² + 1 states.
fn phi_ex(k: u32) -> Dkcba {
    let r = k + 1;
    let sink = r * r;
    let mut edges = Vec::new();
    for q in 0..sink {
        let (i, j) = (q % r, q / r);
        let mut out = Vec::new();
        for letter in 0..8u64 {
            let cube = Guard::cube(Cube {
                pos: letter,
                neg: !letter & 7,
            });
            let (a, b, c) = (letter & 1 != 0, letter & 2 != 0, letter & 4 != 0);
            let i2 = if a { 0 } else { i + 1 };
            let j2 = if b { 0 } else { j + 1 };
            let t = if c || i2 > k || j2 > k {
                sink
            } else {
                i2 + j2 * r
            };
            out.push((cube, t));
        }
        edges.push(out);
    }
    edges.push(vec![(Guard::tt(), sink)]);
    let mut names: Vec<String> = (0..sink)
        .map(|q| format!("({},{})", q % r, q / r))
        .collect();
    names.push("sink".into());
    Dkcba {
        aps: ["a", "b", "c"].map(String::from).to_vec(),
        k,
        initial: 0,
        sink,
        edges,
        names,
    }
}

/// The N×N robot world of SEMANTICS.md.
fn robot(n: u32) -> Smdp {
    let m = n.div_ceil(2) as i64;
    let idx = |x: i64, y: i64| ((y - 1) * n as i64 + (x - 1)) as u32;
    let dirs: [((i64, i64), (i64, i64)); 4] = [
        ((0, -1), (-1, 0)),
        ((0, -1), (1, 0)),
        ((0, 1), (-1, 0)),
        ((0, 1), (1, 0)),
    ];
    let (mut states, mut labels, mut choices) = (Vec::new(), Vec::new(), Vec::new());
    for y in 1..=n as i64 {
        for x in 1..=n as i64 {
            states.push(format!("({x},{y})"));
            let mut l = Vec::new();
            if (x, y) == (1, 1) {
                l.push("a".to_string());
            }
            if (x, y) == (n as i64, 1) {
                l.push("b".to_string());
            }
            if (x, y) == (m, n as i64) || (x, y) == (n as i64, m) {
                l.push("c".to_string());
            }
            labels.push(l);
            let mean = 1.0 + 10.0 * (x - m).abs().max((y - m).abs()) as f64;
            let inside = |(dx, dy): (i64, i64)| {
                (1..=n as i64).contains(&(x + dx)) && (1..=n as i64).contains(&(y + dy))
            };
            let mut cs = Vec::new();
            for (ai, &(d1, d2)) in dirs.iter().enumerate() {
                let mut outs = match (inside(d1), inside(d2)) {
                    (true, true) => vec![
                        (idx(x + d1.0, y + d1.1), 0.5),
                        (idx(x + d2.0, y + d2.1), 0.5),
                    ],
                    (true, false) => vec![(idx(x + d1.0, y + d1.1), 1.0)],
                    (false, true) => vec![(idx(x + d2.0, y + d2.1), 1.0)],
                    (false, false) => vec![(idx(x, y), 1.0)],
                };
                outs.sort_by_key(|o| o.0);
                cs.push(Choice {
                    action: ActionId(ai as u32),
                    outcomes: outs
                        .into_iter()
                        .map(|(t, p)| Outcome {
                            target: StateId(t),
                            prob: p,
                            dwell: Dwell::Exponential { mean },
                        })
                        .collect(),
                });
            }
            choices.push(cs);
        }
    }
    Smdp {
        name: format!("robot{n}"),
        states,
        actions: ["UL", "UR", "DL", "DR"].map(String::from).to_vec(),
        labels,
        choices,
        initial: StateId(idx(n as i64, n as i64)),
        spec: None,
        grid: None,
    }
}

fn mean_plus_std(d: &Dwell) -> f64 {
    match *d {
        Dwell::Exponential { mean } => 2.0 * mean,
        _ => f64::NAN,
    }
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

fn phase<T>(name: &str, transitions: usize, f: impl FnOnce() -> T) -> T {
    reset_hwm();
    let t0 = Instant::now();
    let out = f();
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "  {name:<22} {:>9.3} ms  {:>8.1} M transitions/s  peak RSS {:>8.1} MB",
        dt * 1e3,
        transitions as f64 / dt / 1e6,
        vm_hwm_mb()
    );
    out
}

fn figures(n: u32, k: u32) {
    let m = robot(n);
    let d = phi_ex(k);
    println!("robot{n}, K = {k}, det(B,K) {} states", d.num_states());
    let p = phase("full product build", 0, || full(&m, &d));
    let tr = p.num_transitions();
    println!(
        "  full product: {} states, {} choices, {} transitions",
        p.num_states(),
        p.num_choices(),
        tr
    );
    let w = phase("winning fixpoint", tr, || winning(&p));
    println!(
        "  |W| = {}, |W_p| = {}",
        w.states.count_ones(..),
        w.pairs.count_ones(..)
    );
    let r = phase("max probability", tr, || max_reach(&p, &w, 1e-9));
    println!(
        "  max-prob iterations {}, error bound {:.1e}, Pr_max(initial) = {:.9}",
        r.iterations,
        r.error_bound(),
        r.values[p.initial as usize]
    );
    let risk = phase("risk per transition", tr, || {
        succ_risk_with(&p, &m, mean_plus_std)
    });
    let v = phase("min risk", tr, || min_risk(&p, &w, &risk, GAMMA_R, 1e-9));
    println!(
        "  min-risk iterations {}, error bound {:.1e}",
        v.iterations,
        v.error_bound(GAMMA_R)
    );
    drop((p, w, r, risk, v));
    let rp = phase("reachable product", 0, || reachable(&m, &d));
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
    let risk = succ_risk_with(&p, &m, mean_plus_std);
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
