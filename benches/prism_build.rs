//! Explicit-state build of stormpy's example PRISM files at sizes of 10^3–10^5 states
//! (csma, wlan, firewire, leader, crowds; `benches/prism_storm.py` compares with
//! Storm's sparse builder at 10^5–10^6 states). One timed pass per case
//! prints states, transitions, time and peak memory; criterion then measures each.
//! `cargo bench --bench prism_build -- --quick` for a short run.

use criterion::Criterion;
use kobuchi::prism::{BuildOptions, build_str, parse_consts};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

const CASES: &[(&str, &str)] = &[
    ("mdp/csma2_2.nm", ""),
    ("mdp/wlan0_collide.nm", "COL=2,TRANS_TIME_MAX=315"),
    ("mdp/firewire.nm", "delay=36,fast=0.5"),
    ("mdp/leader4.nm", ""),
    ("dtmc/crowds-5-5.pm", ""),
];

fn examples() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(".venv/lib/python3.11/site-packages/stormpy/examples/files");
    d.is_dir().then_some(d)
}

fn vm_hwm_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let Some(dir) = examples() else {
        println!("skipped: no stormpy examples under .venv");
        return;
    };
    let mut c = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for (file, consts) in CASES {
        let text = std::fs::read_to_string(dir.join(file)).expect("example file");
        let consts = parse_consts(consts).expect("constants");
        for valuations in [true, false] {
            let opts = BuildOptions {
                valuations,
                ..BuildOptions::default()
            };
            let t0 = Instant::now();
            let b = build_str(file, &text, &consts, &opts).expect("builds");
            let dt = t0.elapsed();
            println!(
                "{file} valuations={valuations}: {} states, {} transitions, {:.1} ms, peak RSS {:.0} MB",
                b.model.num_states,
                b.model.num_transitions(),
                dt.as_secs_f64() * 1000.0,
                vm_hwm_mb()
            );
        }
        let opts = BuildOptions::default();
        c.bench_function(&format!("prism_build/{file}"), |bch| {
            bch.iter(|| black_box(build_str(file, &text, &consts, &opts).expect("builds")))
        });
    }
    c.final_summary();
}
