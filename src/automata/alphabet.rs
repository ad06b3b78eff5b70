//! Partitions of the alphabet 2^AP induced by a set of guards, computed on cubes (never
//! letter by letter, so 64 propositions cost no more than 4), and a small guard
//! simplifier used when classes are merged into one edge.

use super::{Cube, Guard};
use fixedbitset::FixedBitSet;
use std::collections::HashMap;

/// A class of letters on which every guard of the partitioned set is constant: a union
/// of pairwise disjoint cubes, and the indices of the guards that contain it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Class {
    /// Pairwise disjoint cubes whose union is the class.
    pub cubes: Vec<Cube>,
    /// `guards[j]` iff guard `j` holds on every letter of the class (else on none).
    pub guards: FixedBitSet,
}

/// Iterates over the single-bit masks of `m`, lowest first.
fn bits(mut m: u64) -> impl Iterator<Item = u64> {
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let b = m & m.wrapping_neg();
            m &= !b;
            b
        })
    })
}

/// The coarsest partition of 2^AP on which every guard in `guards` is constant.
///
/// Classes are returned in a deterministic order (first appearance during refinement);
/// together they cover every letter, including the letters no guard accepts.
pub(crate) fn partition(guards: &[&Guard]) -> Vec<Class> {
    partition_limited(guards, usize::MAX).expect("no limit")
}

/// [`partition`], or `None` as soon as the refinement holds more than `limit` cubes (a
/// budget: the partition can have 2^|AP| classes).
pub(crate) fn partition_limited(guards: &[&Guard], limit: usize) -> Option<Vec<Class>> {
    let n = guards.len();
    let mut atoms: Vec<(Cube, FixedBitSet)> = vec![(Cube::TRUE, FixedBitSet::with_capacity(n))];
    for (j, g) in guards.iter().enumerate() {
        for &d in &g.cubes {
            let mut next = Vec::with_capacity(atoms.len() + 4);
            for (c, mut sig) in atoms.drain(..) {
                if sig.contains(j) || c.and(d).is_none() {
                    next.push((c, sig));
                } else if c.implies(d) {
                    sig.insert(j);
                    next.push((c, sig));
                } else {
                    // c \ d as disjoint cubes: fix d's missing literals one at a time.
                    let mut rem = c;
                    for b in bits(d.pos & !c.pos) {
                        next.push((
                            Cube {
                                pos: rem.pos,
                                neg: rem.neg | b,
                            },
                            sig.clone(),
                        ));
                        rem.pos |= b;
                    }
                    for b in bits(d.neg & !c.neg) {
                        next.push((
                            Cube {
                                pos: rem.pos | b,
                                neg: rem.neg,
                            },
                            sig.clone(),
                        ));
                        rem.neg |= b;
                    }
                    sig.insert(j);
                    next.push((rem, sig));
                }
            }
            if next.len() > limit {
                return None;
            }
            atoms = next;
        }
    }
    let mut index: HashMap<FixedBitSet, usize> = HashMap::new();
    let mut classes: Vec<Class> = Vec::new();
    for (c, sig) in atoms {
        match index.get(&sig) {
            Some(&i) => classes[i].cubes.push(c),
            None => {
                index.insert(sig.clone(), classes.len());
                classes.push(Class {
                    cubes: vec![c],
                    guards: sig,
                });
            }
        }
    }
    Some(classes)
}

/// Whether every letter of `c` satisfies some cube of `cubes`: split `c` on a variable
/// of a compatible but not implied cube until every branch is implied by one cube or
/// compatible with none (depth bounded by the variables occurring in `cubes`).
pub fn cube_covered(c: Cube, cubes: &[Cube]) -> bool {
    match split_cube(c, cubes) {
        CubeSplit::Implied => true,
        CubeSplit::Disjoint => false,
        CubeSplit::Halves(compat, hi, lo) => cube_covered(hi, &compat) && cube_covered(lo, &compat),
    }
}

/// How a cube stands against a list of cubes.
pub(crate) enum CubeSplit {
    /// One of the cubes implies it.
    Implied,
    /// It meets none of them.
    Disjoint,
    /// The cubes it meets, and its two halves on a variable one of those fixes and it
    /// leaves free (that variable true, then false).
    Halves(Vec<Cube>, Cube, Cube),
}

/// `c` against `cubes`: the step of a Shannon expansion of `c ∧ ¬⋁cubes`.
pub(crate) fn split_cube(c: Cube, cubes: &[Cube]) -> CubeSplit {
    let mut compat: Vec<Cube> = Vec::new();
    for &d in cubes {
        if c.implies(d) {
            return CubeSplit::Implied;
        }
        if c.and(d).is_some() {
            compat.push(d);
        }
    }
    if compat.is_empty() {
        return CubeSplit::Disjoint;
    }
    // A variable that some compatible cube fixes and `c` leaves free.
    let fixed = c.pos | c.neg;
    let free = compat
        .iter()
        .map(|d| (d.pos | d.neg) & !fixed)
        .find(|m| *m != 0)
        .expect("a compatible cube that is not implied fixes a free variable");
    let bit = free & free.wrapping_neg();
    let hi = Cube {
        pos: c.pos | bit,
        neg: c.neg,
    };
    let lo = Cube {
        pos: c.pos,
        neg: c.neg | bit,
    };
    CubeSplit::Halves(compat, hi, lo)
}

/// A guard equivalent to the disjunction of `cubes`, smaller when possible: each cube
/// is enlarged by dropping literals while the disjunction still covers it, then cubes
/// covered by the others are removed; the result is sorted.
pub(crate) fn simplify_cubes(mut cubes: Vec<Cube>) -> Guard {
    cubes.sort_unstable();
    cubes.dedup();
    if cubes.contains(&Cube::TRUE) {
        return Guard::tt();
    }
    if cubes.len() > MERGE_ABOVE {
        // Many cubes (a partition of 2^AP can have exponentially many): first merge
        // pairs `c ∧ x`, `c ∧ ¬x` into `c` (linear), and skip the quadratic passes
        // below if that does not shrink the set enough.
        cubes = merge_adjacent(cubes);
        if cubes.contains(&Cube::TRUE) {
            return Guard::tt();
        }
        if cubes.len() > MERGE_ABOVE {
            return Guard { cubes };
        }
    }
    // Expand: drop a literal when the larger cube is still inside the union.
    let original = cubes.clone();
    for c in cubes.iter_mut() {
        for i in 0..64 {
            let b = 1u64 << i;
            if (c.pos | c.neg) & b == 0 {
                continue;
            }
            let larger = Cube {
                pos: c.pos & !b,
                neg: c.neg & !b,
            };
            if cube_covered(larger, &original) {
                *c = larger;
            }
        }
    }
    cubes.sort_unstable();
    cubes.dedup();
    // Irredundant: drop cubes that the remaining ones cover (largest cubes kept first).
    cubes.sort_by_key(|c| std::cmp::Reverse((c.pos | c.neg).count_zeros()));
    let mut i = cubes.len();
    while i > 0 {
        i -= 1;
        let c = cubes[i];
        let others: Vec<Cube> = cubes
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, &d)| d)
            .collect();
        if cube_covered(c, &others) {
            cubes.remove(i);
        }
    }
    cubes.sort_unstable();
    Guard { cubes }
}

/// Above this many cubes [`simplify_cubes`] merges adjacent cubes before (or
/// instead of) its quadratic expand and irredundant passes.
const MERGE_ABOVE: usize = 128;

/// The union of `cubes` with pairs differing in the polarity of one literal replaced
/// by their merge, to a fixpoint; sorted. Each merge removes a cube, so the work is
/// O(n · 64) hash look-ups.
fn merge_adjacent(cubes: Vec<Cube>) -> Vec<Cube> {
    let mut set: std::collections::HashSet<Cube> = cubes.iter().copied().collect();
    let mut work = cubes;
    while let Some(c) = work.pop() {
        if !set.contains(&c) {
            continue;
        }
        let lits = c.pos | c.neg;
        for i in 0..64 {
            let b = 1u64 << i;
            if lits & b == 0 {
                continue;
            }
            let flip = Cube {
                pos: c.pos ^ b,
                neg: c.neg ^ b,
            };
            if set.contains(&flip) {
                set.remove(&c);
                set.remove(&flip);
                let m = Cube {
                    pos: c.pos & !b,
                    neg: c.neg & !b,
                };
                if set.insert(m) {
                    work.push(m);
                }
                break;
            }
        }
    }
    let mut out: Vec<Cube> = set.into_iter().collect();
    out.sort_unstable();
    out
}

/// [`simplify_cubes`] with a memo: det(B,K) repeats the same few unions of letter
/// classes on many edges.
#[derive(Debug, Default)]
pub(crate) struct Simplifier {
    memo: HashMap<Vec<Cube>, Guard>,
}

impl Simplifier {
    /// The simplified guard of the disjunction of `cubes`.
    pub fn simplify(&mut self, cubes: Vec<Cube>) -> Guard {
        if let Some(g) = self.memo.get(&cubes) {
            return g.clone();
        }
        let g = simplify_cubes(cubes.clone());
        self.memo.insert(cubes, g.clone());
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_guard(rng: &mut ChaCha8Rng, aps: u32) -> Guard {
        let n = rng.random_range(0..3);
        let cubes = (0..n)
            .map(|_| {
                let mut c = Cube::TRUE;
                for i in 0..aps {
                    match rng.random_range(0..3) {
                        0 => c.pos |= 1 << i,
                        1 => c.neg |= 1 << i,
                        _ => {}
                    }
                }
                c
            })
            .collect();
        Guard { cubes }
    }

    /// Checked letter by letter over 4 propositions: classes are disjoint, cover the
    /// alphabet, every guard is constant on each class, and no two classes agree on
    /// every guard (coarsest).
    #[test]
    fn partition_is_exact_on_all_letters() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..500 {
            let gs: Vec<Guard> = (0..rng.random_range(0..5))
                .map(|_| random_guard(&mut rng, 4))
                .collect();
            let refs: Vec<&Guard> = gs.iter().collect();
            let classes = partition(&refs);
            let mut sigs = std::collections::HashSet::new();
            for c in &classes {
                assert!(sigs.insert(c.guards.clone()), "classes not coarsest");
            }
            for letter in 0u64..16 {
                let owners: Vec<&Class> = classes
                    .iter()
                    .filter(|c| c.cubes.iter().any(|q| q.matches(letter)))
                    .collect();
                assert_eq!(
                    owners.len(),
                    1,
                    "letter {letter} in {} classes",
                    owners.len()
                );
                let hits = owners[0].cubes.iter().filter(|q| q.matches(letter)).count();
                assert_eq!(hits, 1, "cubes of a class overlap");
                for (j, g) in gs.iter().enumerate() {
                    assert_eq!(g.matches(letter), owners[0].guards.contains(j));
                }
            }
        }
    }

    #[test]
    fn covering_agrees_with_letters() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..1000 {
            let c = random_guard(&mut rng, 4)
                .cubes
                .first()
                .copied()
                .unwrap_or(Cube::TRUE);
            let mut cover = Vec::new();
            for _ in 0..rng.random_range(0..4) {
                cover.extend(random_guard(&mut rng, 4).cubes);
            }
            let by_letters =
                (0u64..16).all(|l| !c.matches(l) || cover.iter().any(|d| d.matches(l)));
            assert_eq!(cube_covered(c, &cover), by_letters, "{c:?} {cover:?}");
        }
    }

    #[test]
    fn simplify_finds_the_short_forms() {
        let c = |pos, neg| Cube { pos, neg };
        // !b | !a&b | a&b&c = !a | !b | c
        let g = simplify_cubes(vec![c(0, 2), c(2, 1), c(7, 0)]);
        assert_eq!(g.cubes.len(), 3);
        assert!(g.cubes.iter().all(|q| (q.pos | q.neg).count_ones() == 1));
        // a | !a = true
        assert!(simplify_cubes(vec![c(1, 0), c(0, 1)]).is_true());
    }

    #[test]
    fn simplify_preserves_the_function() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..500 {
            let mut cubes = Vec::new();
            for _ in 0..rng.random_range(0..4) {
                cubes.extend(random_guard(&mut rng, 4).cubes);
            }
            let g = Guard {
                cubes: cubes.clone(),
            };
            let s = simplify_cubes(cubes);
            assert!(s.cubes.len() <= g.cubes.len().max(1));
            for letter in 0u64..16 {
                assert_eq!(g.matches(letter), s.matches(letter));
            }
        }
    }

    /// Above `MERGE_ABOVE` cubes (random subsets of the 2^9 minterms, and random
    /// cubes), the merged guard is the same function, checked on all 512 letters.
    #[test]
    fn many_cubes_merge_to_the_same_function() {
        let mut rng = ChaCha8Rng::seed_from_u64(10);
        let full = (1u64 << 9) - 1;
        for round in 0..60 {
            let cubes: Vec<Cube> = if round % 2 == 0 {
                (0..=full)
                    .filter(|_| rng.random_range(0..10) < 8)
                    .map(|m| Cube {
                        pos: m,
                        neg: full & !m,
                    })
                    .collect()
            } else {
                (0..200)
                    .flat_map(|_| random_guard(&mut rng, 9).cubes)
                    .collect()
            };
            let g = Guard {
                cubes: cubes.clone(),
            };
            let s = simplify_cubes(cubes);
            for letter in 0..=full {
                assert_eq!(g.matches(letter), s.matches(letter), "letter {letter}");
            }
        }
        // All 2^9 minterms: the whole alphabet.
        let all = (0..=full).map(|m| Cube {
            pos: m,
            neg: full & !m,
        });
        assert!(simplify_cubes(all.collect()).is_true());
    }
}
