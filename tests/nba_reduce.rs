//! The reductions alone, on random automata (not from formulas): each must keep the
//! language, checked on random lassos with `Nba::accepts` (a product with the lasso,
//! independent of the reductions).

use kobuchi::automata::ltl2nba::gba::{Edge, TState, Tgba};
use kobuchi::automata::ltl2nba::{degen, reduce, tgba_reduce};
use kobuchi::automata::nba::Nba;
use kobuchi::automata::{Cube, Guard};
use kobuchi::ltl::eval::Lasso;
use proptest::prelude::*;

const APS: u32 = 2;

fn arb_cube() -> impl Strategy<Value = Cube> {
    (0u64..4, 0u64..4).prop_map(|(p, n)| Cube {
        pos: p & !n,
        neg: n & !p,
    })
}

fn arb_guard() -> impl Strategy<Value = Guard> {
    proptest::collection::vec(arb_cube(), 1..3).prop_map(|cubes| Guard { cubes })
}

fn arb_nba() -> impl Strategy<Value = Nba> {
    (1usize..6).prop_flat_map(|n| {
        (
            proptest::collection::vec(any::<bool>(), n),
            proptest::collection::vec(
                proptest::collection::vec((arb_guard(), 0..n as u32), 0..4),
                n,
            ),
        )
            .prop_map(|(accepting, edges)| Nba {
                aps: (0..APS).map(|i| format!("p{i}")).collect(),
                initial: 0,
                accepting,
                edges,
            })
    })
}

fn arb_tgba() -> impl Strategy<Value = Tgba> {
    (1usize..6, 0u32..3).prop_flat_map(|(n, sets)| {
        let edge = (
            arb_guard(),
            0..n as u32,
            proptest::collection::vec(0..sets.max(1), 0..=sets as usize),
        )
            .prop_map(move |(guard, to, mut rej)| {
                rej.retain(|k| *k < sets);
                rej.sort_unstable();
                rej.dedup();
                Edge {
                    guard,
                    to: TState(to),
                    rej,
                }
            });
        proptest::collection::vec(proptest::collection::vec(edge, 0..4), n).prop_map(move |edges| {
            Tgba {
                num_sets: sets,
                edges: edges.into(),
            }
        })
    })
}

fn arb_lasso() -> impl Strategy<Value = Lasso> {
    (
        proptest::collection::vec(0u64..4, 0..4),
        proptest::collection::vec(0u64..4, 1..4),
    )
        .prop_map(|(prefix, cycle)| Lasso { prefix, cycle })
}

fn aps() -> Vec<String> {
    (0..APS).map(|i| format!("p{i}")).collect()
}

/// The plain G&O degeneralisation, levels 0..r with r accepting, no SCC awareness:
/// an independent reference for the TGBA's language.
fn plain_degen(g: &Tgba) -> Nba {
    let r = g.num_sets;
    let n = g.edges.len();
    let id = |s: usize, i: u32| (s * (r as usize + 1) + i as usize) as u32;
    let mut edges = vec![Vec::new(); n * (r as usize + 1)];
    let mut accepting = vec![false; n * (r as usize + 1)];
    for s in 0..n {
        for i in 0..=r {
            accepting[id(s, i) as usize] = i == r;
            for e in &g.edges[TState::new(s)] {
                let mut j = if i == r { 0 } else { i };
                while j < r && !e.rej.contains(&j) {
                    j += 1;
                }
                edges[id(s, i) as usize].push((e.guard.clone(), id(e.to.index(), j)));
            }
        }
    }
    Nba {
        aps: aps(),
        initial: 0,
        accepting,
        edges,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn ba_reduction_keeps_language(a in arb_nba(), ws in proptest::collection::vec(arb_lasso(), 10)) {
        let b = reduce::reduce(&a);
        prop_assert!(b.num_states() <= a.num_states().max(1));
        for w in &ws {
            prop_assert_eq!(a.accepts(w), b.accepts(w), "{:?}\n{:?}\n{:?}", w, a, b);
        }
    }

    #[test]
    fn tgba_reduction_and_degeneralisation_keep_language(
        g in arb_tgba(),
        ws in proptest::collection::vec(arb_lasso(), 10),
    ) {
        let reference = plain_degen(&g);
        let reduced = tgba_reduce::reduce(&g);
        for entry in [degen::Entry::Top, degen::Entry::Bottom] {
            for reverse in [false, true] {
                let opt = degen::Options { entry, reverse };
                let d = degen::degeneralise(&g, &aps(), opt);
                let dr = degen::degeneralise(&reduced, &aps(), opt);
                for w in &ws {
                    let want = reference.accepts(w);
                    prop_assert_eq!(d.accepts(w), want, "degen {:?} {:?}", opt, w);
                    prop_assert_eq!(dr.accepts(w), want, "reduced+degen {:?} {:?}", opt, w);
                }
            }
        }
    }
}
