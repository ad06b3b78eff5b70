//! Shared by the nba_* tests: a direct LTL evaluator on lassos (written from the
//! semantics, independent of the automata code), proptest strategies, and a tiny reader
//! for the Spot-syntax corpora.
#![allow(dead_code)]

use kobuchi::ltl::eval::Lasso;
use kobuchi::ltl::{Formula, Ltl};
use proptest::prelude::*;

/// `sat[i]`: the suffix from position i satisfies f (positions 0..|u|+|v|; after the
/// last one comes position |u|).
pub fn sat(f: &Ltl, w: &Lasso) -> Vec<bool> {
    let (u, n) = (w.prefix.len(), w.prefix.len() + w.cycle.len());
    let letter = |i: usize| if i < u { w.prefix[i] } else { w.cycle[i - u] };
    let nx = |i: usize| if i + 1 < n { i + 1 } else { u };
    // Least (until-like) or greatest (release-like) fixpoint of x = now | (keep & x')
    // resp. x = now & (stop | x').
    let lfp = |now: &[bool], keep: &[bool]| {
        let mut x = vec![false; n];
        for _ in 0..=n {
            x = (0..n).map(|i| now[i] || (keep[i] && x[nx(i)])).collect();
        }
        x
    };
    let gfp = |now: &[bool], stop: &[bool]| {
        let mut x = vec![true; n];
        for _ in 0..=n {
            x = (0..n).map(|i| now[i] && (stop[i] || x[nx(i)])).collect();
        }
        x
    };
    let all = vec![true; n];
    let none = vec![false; n];
    use Ltl::*;
    match f {
        True => all,
        False => none,
        Ap(p) => (0..n).map(|i| letter(i) >> p & 1 == 1).collect(),
        Not(a) => sat(a, w).iter().map(|b| !b).collect(),
        And(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x && y),
        Or(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x || y),
        Implies(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| !x || y),
        Equiv(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x == y),
        Xor(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x != y),
        Next(a) => {
            let s = sat(a, w);
            (0..n).map(|i| s[nx(i)]).collect()
        }
        Finally(a) => lfp(&sat(a, w), &all),
        Globally(a) => gfp(&sat(a, w), &none),
        Until(a, b) => lfp(&sat(b, w), &sat(a, w)),
        // a W b = (a U b) | G a
        WeakUntil(a, b) => {
            let (sa, sb) = (sat(a, w), sat(b, w));
            let b_or_a = zip(&sb, &sa, |x, y| x || y);
            gfp(&b_or_a, &sb)
        }
        // a R b: b holds up to and including the first a, or forever
        Release(a, b) => gfp(&sat(b, w), &sat(a, w)),
        // a M b = a R b with the a required
        StrongRelease(a, b) => {
            let (sa, sb) = (sat(a, w), sat(b, w));
            lfp(&zip(&sa, &sb, |x, y| x && y), &sb)
        }
    }
}

fn zip(a: &[bool], b: &[bool], f: impl Fn(bool, bool) -> bool) -> Vec<bool> {
    a.iter().zip(b).map(|(x, y)| f(*x, *y)).collect()
}

pub fn holds(f: &Ltl, w: &Lasso) -> bool {
    sat(f, w)[0]
}

pub fn formula(ltl: Ltl, naps: u32) -> Formula {
    Formula {
        aps: (0..naps).map(|i| format!("p{i}")).collect(),
        ltl,
    }
}

pub fn arb_ltl(naps: u32) -> impl Strategy<Value = Ltl> {
    let leaf = prop_oneof![
        1 => Just(Ltl::True),
        1 => Just(Ltl::False),
        8 => (0..naps).prop_map(Ltl::Ap),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            2 => inner.clone().prop_map(Ltl::lnot),
            2 => inner.clone().prop_map(Ltl::next),
            2 => inner.clone().prop_map(Ltl::finally),
            2 => inner.clone().prop_map(Ltl::globally),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::and(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::or(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::implies(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::equiv(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::xor(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::until(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::release(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::weak_until(a, b)),
            1 => (inner.clone(), inner).prop_map(|(a, b)| Ltl::strong_release(a, b)),
        ]
    })
}

pub fn arb_lasso(naps: u32) -> impl Strategy<Value = Lasso> {
    let letter = 0u64..(1u64 << naps);
    (
        proptest::collection::vec(letter.clone(), 0..4),
        proptest::collection::vec(letter, 1..4),
    )
        .prop_map(|(prefix, cycle)| Lasso { prefix, cycle })
}

/// Parses one formula with the crate's parser (Spot syntax); panics on bad input.
pub fn read_spot(s: &str) -> Formula {
    kobuchi::ltl::parse::parse(s).unwrap_or_else(|d| panic!("{d}"))
}

/// The formulas of the crate's corpus file `formulas/literature/<name>.ltl`.
///
/// # Panics
/// When the file is missing (the corpora are part of the crate).
pub fn corpus(name: &str) -> Vec<(String, Formula)> {
    let local = format!(
        "{}/formulas/literature/{name}.ltl",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&local).unwrap_or_else(|e| panic!("{local}: {e}"));
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| (l.to_string(), read_spot(l)))
        .collect()
}
