//! Translation benchmark: every formula of each literature corpus, negated, through
//! `translate_negation`. Prints the per-corpus state sums once, then times each corpus.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "../tests/nba_support/mod.rs"]
#[allow(unused_imports)]
mod nba_support;

use kobuchi::automata::ltl2nba::translate_negation;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("translate");
    for name in ["dac", "eh", "sb"] {
        let fs = nba_support::corpus(name);
        let (mut states, mut edges) = (0, 0);
        for (_, f) in &fs {
            let b = translate_negation(f);
            states += b.num_states();
            edges += b.num_edges();
        }
        println!(
            "{name}: {} formulas, {states} states, {edges} edges",
            fs.len()
        );
        group.bench_function(name, |b| {
            b.iter(|| {
                for (_, f) in &fs {
                    black_box(translate_negation(black_box(f)));
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
