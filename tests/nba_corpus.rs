//! The literature corpora: every automaton for ¬φ is checked against the evaluator on
//! random lassos, and the per-corpus state sums must not exceed LTL2BA 1.3's
//! (298 / 59 / 121, /work/shared/formulas/README.md).

mod nba_support;

use kobuchi::automata::ltl2nba::translate_negation;
use kobuchi::ltl::eval::Lasso;
use nba_support::{corpus, holds};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_lasso(rng: &mut ChaCha8Rng, naps: usize) -> Lasso {
    let mask = if naps >= 64 {
        u64::MAX
    } else {
        (1u64 << naps) - 1
    };
    let pl = rng.random_range(0..5);
    let cl = rng.random_range(1..5);
    Lasso {
        prefix: (0..pl).map(|_| rng.random::<u64>() & mask).collect(),
        cycle: (0..cl).map(|_| rng.random::<u64>() & mask).collect(),
    }
}

#[test]
fn corpus_sizes_and_semantics() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut over = Vec::new();
    for (name, ltl2ba) in [("dac", 298), ("eh", 59), ("sb", 121)] {
        let Some(fs) = corpus(name) else {
            println!("skipped: corpus {name} not found");
            continue;
        };
        let mut states = 0;
        let mut edges = 0;
        for (text, f) in &fs {
            let b = translate_negation(f);
            states += b.num_states();
            edges += b.num_edges();
            println!(
                "{name}: {:3} states {:3} edges  !({text})",
                b.num_states(),
                b.num_edges()
            );
            for _ in 0..200 {
                let w = random_lasso(&mut rng, f.aps.len());
                assert_eq!(b.accepts(&w), !holds(&f.ltl, &w), "{text} on {w:?}");
            }
        }
        println!("{name}: total {states} states, {edges} edges (LTL2BA {ltl2ba})");
        if states > ltl2ba {
            over.push(format!("{name}: {states} > LTL2BA's {ltl2ba}"));
        }
    }
    assert!(over.is_empty(), "{over:?}");
}
