//! Random formulas and random lasso words for property tests, in the spirit of
//! Spot's `randltl`: every operator of [`Ltl`] can appear. Seed the generator
//! explicitly (e.g. `ChaCha8Rng::seed_from_u64`) for reproducible cases.

use super::Ltl;
use super::eval::{Lasso, Letter};
use rand::{Rng, RngExt};

/// Relative weights of node kinds, like `randltl`'s priorities: propositions are
/// drawn more often than constants so that formulas are rarely trivial.
const AP_WEIGHT: u32 = 4;
const CONST_WEIGHT: u32 = 1; // each of true, false
const OP_WEIGHT: u32 = 1; // each of the 13 operators

/// A random formula over propositions `0..num_aps` whose tree has depth at most
/// `depth` (a leaf has depth 0; every operator adds one). With `num_aps == 0` only
/// the constants appear at the leaves.
pub fn random_ltl(rng: &mut impl Rng, num_aps: u32, depth: u32) -> Ltl {
    let ap_w = if num_aps > 0 { AP_WEIGHT } else { 0 };
    let leaf_w = ap_w + 2 * CONST_WEIGHT;
    let op_w = if depth > 0 { 13 * OP_WEIGHT } else { 0 };
    let pick = rng.random_range(0..leaf_w + op_w);
    if pick < ap_w {
        return Ltl::Ap(rng.random_range(0..num_aps));
    }
    if pick < ap_w + CONST_WEIGHT {
        return Ltl::True;
    }
    if pick < leaf_w {
        return Ltl::False;
    }
    let op = (pick - leaf_w) / OP_WEIGHT;
    let d = depth - 1;
    let sub = |rng: &mut _| random_ltl(rng, num_aps, d);
    match op {
        0 => Ltl::lnot(sub(rng)),
        1 => Ltl::next(sub(rng)),
        2 => Ltl::finally(sub(rng)),
        3 => Ltl::globally(sub(rng)),
        _ => {
            let a = sub(rng);
            let b = sub(rng);
            match op {
                4 => Ltl::and(a, b),
                5 => Ltl::or(a, b),
                6 => Ltl::implies(a, b),
                7 => Ltl::equiv(a, b),
                8 => Ltl::xor(a, b),
                9 => Ltl::until(a, b),
                10 => Ltl::release(a, b),
                11 => Ltl::weak_until(a, b),
                _ => Ltl::strong_release(a, b),
            }
        }
    }
}

/// A random letter over propositions `0..num_aps` (all subsets equally likely).
pub(crate) fn random_letter(rng: &mut impl Rng, num_aps: u32) -> Letter {
    let bits: u64 = rng.random();
    if num_aps >= 64 {
        bits
    } else {
        bits & ((1u64 << num_aps) - 1)
    }
}

/// A random lasso with a prefix of `0..=max_prefix` letters and a cycle of
/// `1..=max(max_cycle, 1)` letters over propositions `0..num_aps`.
pub fn random_lasso(
    rng: &mut impl Rng,
    num_aps: u32,
    max_prefix: usize,
    max_cycle: usize,
) -> Lasso {
    let np = rng.random_range(0..=max_prefix);
    let nc = rng.random_range(1..=max_cycle.max(1));
    let prefix = (0..np).map(|_| random_letter(rng, num_aps)).collect();
    let cycle = (0..nc).map(|_| random_letter(rng, num_aps)).collect();
    Lasso { prefix, cycle }
}

/// Depth of a formula tree: 0 for a leaf, one more than the deepest child otherwise.
pub fn depth(f: &Ltl) -> u32 {
    f.children().iter().map(|c| depth(c) + 1).max().unwrap_or(0)
}

/// proptest strategies for unit tests in this crate.
#[cfg(test)]
pub(crate) mod strategies {
    use super::*;
    use proptest::prelude::*;

    /// Random formulas over `num_aps` propositions of depth ≤ `depth`, shrinkable.
    pub fn arb_ltl(num_aps: u32, depth: u32) -> impl Strategy<Value = Ltl> {
        let leaf = prop_oneof![
            4 => (0..num_aps.max(1)).prop_map(Ltl::Ap),
            1 => Just(Ltl::True),
            1 => Just(Ltl::False),
        ];
        leaf.prop_recursive(depth, 64, 2, |inner| {
            let i2 = || (inner.clone(), inner.clone());
            prop_oneof![
                inner.clone().prop_map(Ltl::lnot),
                inner.clone().prop_map(Ltl::next),
                inner.clone().prop_map(Ltl::finally),
                inner.clone().prop_map(Ltl::globally),
                i2().prop_map(|(a, b)| Ltl::and(a, b)),
                i2().prop_map(|(a, b)| Ltl::or(a, b)),
                i2().prop_map(|(a, b)| Ltl::implies(a, b)),
                i2().prop_map(|(a, b)| Ltl::equiv(a, b)),
                i2().prop_map(|(a, b)| Ltl::xor(a, b)),
                i2().prop_map(|(a, b)| Ltl::until(a, b)),
                i2().prop_map(|(a, b)| Ltl::release(a, b)),
                i2().prop_map(|(a, b)| Ltl::weak_until(a, b)),
                i2().prop_map(|(a, b)| Ltl::strong_release(a, b)),
            ]
        })
    }

    /// Random lassos over `num_aps` propositions, prefix ≤ 4 and cycle 1..=4 letters.
    pub fn arb_lasso(num_aps: u32) -> impl Strategy<Value = Lasso> {
        let letter = 0..(1u64 << num_aps);
        (
            proptest::collection::vec(letter.clone(), 0..=4),
            proptest::collection::vec(letter, 1..=4),
        )
            .prop_map(|(prefix, cycle)| Lasso { prefix, cycle })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn depth_and_aps_bounded_and_all_kinds_appear() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut seen = std::collections::BTreeSet::new();
        for _ in 0..2000 {
            let f = random_ltl(&mut rng, 3, 4);
            assert!(depth(&f) <= 4);
            collect_kinds(&f, &mut seen);
        }
        // 3 leaf kinds + 13 operators
        assert_eq!(seen.len(), 16, "{seen:?}");
        let mut max_ap = 0;
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..500 {
            let f = random_ltl(&mut rng, 2, 3);
            max_ap = max_ap.max(max_ap_of(&f));
        }
        assert_eq!(max_ap, 1);
        for _ in 0..100 {
            let f = random_ltl(&mut rng, 0, 3);
            assert_eq!(max_ap_of(&f), 0);
            assert!(!has_ap(&f));
        }
    }

    fn kind(f: &Ltl) -> String {
        let s = format!("{f:?}");
        s.split('(').next().unwrap_or_default().to_string()
    }
    fn collect_kinds(f: &Ltl, seen: &mut std::collections::BTreeSet<String>) {
        seen.insert(kind(f));
        for c in f.children() {
            collect_kinds(c, seen);
        }
    }
    fn max_ap_of(f: &Ltl) -> u32 {
        match f {
            Ltl::Ap(i) => *i,
            _ => f.children().iter().map(|c| max_ap_of(c)).max().unwrap_or(0),
        }
    }
    fn has_ap(f: &Ltl) -> bool {
        matches!(f, Ltl::Ap(_)) || f.children().iter().any(|c| has_ap(c))
    }

    #[test]
    fn lassos_within_bounds_and_reproducible() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..500 {
            let w = random_lasso(&mut rng, 3, 3, 4);
            assert!(w.prefix.len() <= 3);
            assert!((1..=4).contains(&w.cycle.len()));
            assert!(w.prefix.iter().chain(&w.cycle).all(|&l| l < 8));
        }
        let w = random_lasso(&mut rng, 2, 0, 0);
        assert!(w.prefix.is_empty() && w.cycle.len() == 1);
        let a: Vec<_> = {
            let mut r = ChaCha8Rng::seed_from_u64(99);
            (0..20).map(|_| random_ltl(&mut r, 4, 5)).collect()
        };
        let b: Vec<_> = {
            let mut r = ChaCha8Rng::seed_from_u64(99);
            (0..20).map(|_| random_ltl(&mut r, 4, 5)).collect()
        };
        assert_eq!(a, b);
    }
}
