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
        let fs = corpus(name);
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

/// Formulas over 12–21 propositions stay cheap (guards are cubes, never letter lists)
/// and correct.
#[test]
fn many_propositions() {
    use kobuchi::automata::ltl2nba::{MAX_APS, try_translate_negation};
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let texts = [
        (0..6)
            .map(|i| format!("G(p{} -> F p{})", 2 * i, 2 * i + 1))
            .collect::<Vec<_>>()
            .join(" & "),
        // Six nested U: the negation nests R, whose TGBA grows exponentially with depth.
        (0..6)
            .map(|i| format!("p{i}"))
            .collect::<Vec<_>>()
            .join(" U "),
        (0..10)
            .map(|i| format!("(p{} | X p{})", 2 * i, 2 * i + 1))
            .collect::<Vec<_>>()
            .join(" & ")
            + " & G F p0",
    ];
    for text in &texts {
        let f = nba_support::read_spot(text);
        let b = translate_negation(&f);
        assert!(b.num_states() < 100, "{text}: {} states", b.num_states());
        for _ in 0..300 {
            let w = random_lasso(&mut rng, f.aps.len());
            assert_eq!(b.accepts(&w), !holds(&f.ltl, &w), "{text} on {w:?}");
        }
    }
    // More propositions than a letter has bits: an input error, not a panic.
    let wide = (0..=MAX_APS)
        .map(|i| format!("q{i}"))
        .collect::<Vec<_>>()
        .join(" & ");
    let d = kobuchi::ltl::parse::parse(&wide).expect_err("the parser rejects q64");
    assert_eq!(d.line_col(), (1, wide.find("q64").unwrap() + 1));
    // A formula built without the parser is still refused by the translator.
    let f = kobuchi::ltl::Formula {
        aps: (0..=MAX_APS).map(|i| format!("q{i}")).collect(),
        ltl: (1..=MAX_APS as u32).fold(kobuchi::ltl::Ltl::Ap(0), |a, i| {
            kobuchi::ltl::Ltl::And(Box::new(a), Box::new(kobuchi::ltl::Ltl::Ap(i)))
        }),
    };
    let err = try_translate_negation(&f).expect_err("65 propositions");
    assert_eq!(err.exit_code(), 2);
}
