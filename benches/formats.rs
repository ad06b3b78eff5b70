//! Exchange-format benchmark: writing and reading DRN and UMB for the product of robot20
//! with φ_ex (K = 20, reachable part) as an `ExplicitModel`. One timed pass prints the
//! sizes and times; criterion then measures each phase.
//! `cargo bench --bench formats -- --quick` for a short run.

use criterion::Criterion;
use kobuchi::automata::pipeline::translate;
use kobuchi::export::mdp::Start;
use kobuchi::formats::{drn, umb};
use kobuchi::ltl::parse::parse;
use kobuchi::product::build::reachable;
use kobuchi::smdp::explicit::ExplicitModel;
use kobuchi::smdp::grid::robot;
use std::hint::black_box;
use std::time::Instant;

fn product_model() -> ExplicitModel {
    let smdp = robot(20);
    let phi = parse("G F a & G F b & G !c").expect("φ_ex parses");
    let d = translate(&phi, 20).expect("translates").dkcba;
    let p = reachable(&smdp, &d);
    kobuchi::export::mdp::from_product(&smdp, &p, &d.names, None, &[], Start::Initial)
}

fn main() {
    let m = product_model();
    let t = Instant::now();
    let text = drn::to_drn(&m).unwrap();
    let drn_write = t.elapsed();
    let t = Instant::now();
    let back = drn::read_drn("m.drn", &text).unwrap();
    let drn_read = t.elapsed();
    let t = Instant::now();
    let bytes = umb::to_umb(&m).unwrap();
    let umb_write = t.elapsed();
    let t = Instant::now();
    let back2 = umb::read_umb("m.umb", &bytes).unwrap();
    let umb_read = t.elapsed();
    assert_eq!(back.num_transitions(), back2.num_transitions());
    println!(
        "robot20 product: {} states, {} transitions; DRN {} bytes (write {drn_write:?}, read {drn_read:?}); \
         UMB {} bytes (write {umb_write:?}, read {umb_read:?})",
        m.num_states,
        m.num_transitions(),
        text.len(),
        bytes.len()
    );
    let mut c = Criterion::default().configure_from_args();
    c.bench_function("drn_write", |b| {
        b.iter(|| drn::to_drn(black_box(&m)).unwrap())
    });
    c.bench_function("drn_read", |b| {
        b.iter(|| drn::read_drn("m.drn", black_box(&text)).unwrap())
    });
    c.bench_function("umb_write", |b| {
        b.iter(|| umb::to_umb(black_box(&m)).unwrap())
    });
    c.bench_function("umb_read", |b| {
        b.iter(|| umb::read_umb("m.umb", black_box(&bytes)).unwrap())
    });
    c.final_summary();
}
