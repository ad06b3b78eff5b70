//! Direct evaluation of LTL on ultimately periodic words u·v^ω, written from the
//! semantics (not via automata), as the independent oracle for translation tests.
//!
//! The word u·v^ω has only |u|+|v| distinct suffixes, so it is a finite graph of
//! positions `0..|u|+|v|` where the successor of the last position is the loop start
//! `|u|`. Every subformula is evaluated on all positions, bottom-up; `X` reads the
//! successor, and the other temporal operators are the least (`U`, `F`, `M`) or
//! greatest (`R`, `G`, `W`) fixpoints of their one-step unfoldings on that graph.
//! Owner: LTL front end.

use super::Ltl;

/// A letter: bit `i` set iff proposition `i` holds.
pub type Letter = u64;

/// The ultimately periodic word `prefix · cycle^ω`; `cycle` is never empty.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lasso {
    /// The finite prefix u.
    pub prefix: Vec<Letter>,
    /// The repeated part v (non-empty).
    pub cycle: Vec<Letter>,
}

impl Lasso {
    /// The lasso `prefix · cycle^ω`; an empty `cycle` is replaced by the empty letter
    /// so that the word stays infinite.
    pub fn new(prefix: Vec<Letter>, mut cycle: Vec<Letter>) -> Self {
        if cycle.is_empty() {
            cycle.push(0);
        }
        Lasso { prefix, cycle }
    }

    /// The same word written as briefly as this form allows: the cycle cut to its
    /// shortest period, then prefix letters that repeat the cycle's last letter
    /// folded into it (`a; b; cycle{b; b}` → `a; cycle{b}`).
    pub fn shortened(mut self) -> Lasso {
        let n = self.cycle.len();
        if let Some(p) = (1..n)
            .find(|&p| n.is_multiple_of(p) && (p..n).all(|i| self.cycle[i] == self.cycle[i - p]))
        {
            self.cycle.truncate(p);
        }
        while let (Some(&u), Some(&v)) = (self.prefix.last(), self.cycle.last()) {
            if u != v {
                break;
            }
            self.prefix.pop();
            self.cycle.rotate_right(1);
        }
        self
    }

    /// Number of distinct positions, |u| + |v|.
    pub fn len(&self) -> usize {
        self.prefix.len() + self.cycle.len()
    }

    /// Always false: a lasso has at least one cycle letter (kept for clippy's
    /// `len_without_is_empty`; an empty `cycle` is treated as one empty letter).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The letter at position `i` of the infinite word (any `i`, not only `< len`).
    pub fn letter(&self, i: usize) -> Letter {
        if i < self.prefix.len() {
            self.prefix[i]
        } else if self.cycle.is_empty() {
            0
        } else {
            self.cycle[(i - self.prefix.len()) % self.cycle.len()]
        }
    }
}

/// Whether `prefix · cycle^ω` satisfies `f`.
pub fn eval(f: &Ltl, word: &Lasso) -> bool {
    eval_all(f, word)[0]
}

/// The truth value of `f` at every position `0..|u|+|v|` of `word` (position `i` is
/// the suffix starting at letter `i`).
pub(crate) fn eval_all(f: &Ltl, word: &Lasso) -> Vec<bool> {
    let positions = Positions::of(word);
    positions.eval(f)
}

/// The position graph of a lasso: letters and successor of every position.
struct Positions {
    letters: Vec<Letter>,
    loop_start: usize,
}

impl Positions {
    fn of(word: &Lasso) -> Self {
        let mut letters = word.prefix.clone();
        if word.cycle.is_empty() {
            letters.push(0);
        } else {
            letters.extend_from_slice(&word.cycle);
        }
        Positions {
            letters,
            loop_start: word.prefix.len(),
        }
    }

    fn n(&self) -> usize {
        self.letters.len()
    }

    fn succ(&self, i: usize) -> usize {
        if i + 1 < self.n() {
            i + 1
        } else {
            self.loop_start
        }
    }

    fn eval(&self, f: &Ltl) -> Vec<bool> {
        use Ltl::*;
        let n = self.n();
        let pointwise = |a: &Ltl, b: &Ltl, op: fn(bool, bool) -> bool| {
            let (va, vb) = (self.eval(a), self.eval(b));
            (0..n).map(|i| op(va[i], vb[i])).collect()
        };
        match f {
            True => vec![true; n],
            False => vec![false; n],
            Ap(p) => self
                .letters
                .iter()
                .map(|&l| l.checked_shr(*p).is_some_and(|x| x & 1 == 1))
                .collect(),
            Not(a) => self.eval(a).into_iter().map(|x| !x).collect(),
            And(a, b) => pointwise(a, b, |x, y| x && y),
            Or(a, b) => pointwise(a, b, |x, y| x || y),
            Implies(a, b) => pointwise(a, b, |x, y| !x || y),
            Equiv(a, b) => pointwise(a, b, |x, y| x == y),
            Xor(a, b) => pointwise(a, b, |x, y| x != y),
            Next(a) => {
                let va = self.eval(a);
                (0..n).map(|i| va[self.succ(i)]).collect()
            }
            // F a = μZ. a ∨ X Z
            Finally(a) => {
                let va = self.eval(a);
                self.fixpoint(false, |i, next| va[i] || next)
            }
            // G a = νZ. a ∧ X Z
            Globally(a) => {
                let va = self.eval(a);
                self.fixpoint(true, |i, next| va[i] && next)
            }
            // a U b = μZ. b ∨ (a ∧ X Z)
            Until(a, b) => {
                let (va, vb) = (self.eval(a), self.eval(b));
                self.fixpoint(false, |i, next| vb[i] || (va[i] && next))
            }
            // a W b = νZ. b ∨ (a ∧ X Z)
            WeakUntil(a, b) => {
                let (va, vb) = (self.eval(a), self.eval(b));
                self.fixpoint(true, |i, next| vb[i] || (va[i] && next))
            }
            // a R b = νZ. b ∧ (a ∨ X Z)
            Release(a, b) => {
                let (va, vb) = (self.eval(a), self.eval(b));
                self.fixpoint(true, |i, next| vb[i] && (va[i] || next))
            }
            // a M b = μZ. b ∧ (a ∨ X Z)
            StrongRelease(a, b) => {
                let (va, vb) = (self.eval(a), self.eval(b));
                self.fixpoint(false, |i, next| vb[i] && (va[i] || next))
            }
        }
    }

    /// The least (`init = false`) or greatest (`init = true`) fixpoint of
    /// `Z(i) = step(i, Z(succ i))` over all positions, by Kleene iteration from
    /// all-false resp. all-true. `step` is monotone in its second argument, so the
    /// iteration only moves one way and stops after at most `n + 1` sweeps.
    fn fixpoint(&self, init: bool, step: impl Fn(usize, bool) -> bool) -> Vec<bool> {
        let n = self.n();
        let mut z = vec![init; n];
        loop {
            let mut changed = false;
            // Backward sweeps propagate along the prefix in one pass.
            for i in (0..n).rev() {
                let v = step(i, z[self.succ(i)]);
                if v != z[i] {
                    z[i] = v;
                    changed = true;
                }
            }
            if !changed {
                return z;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::Ltl::*;

    fn ap(i: u32) -> Ltl {
        Ap(i)
    }
    fn w(prefix: &[Letter], cycle: &[Letter]) -> Lasso {
        Lasso::new(prefix.to_vec(), cycle.to_vec())
    }
    const A: Letter = 1;
    const B: Letter = 2;
    const C: Letter = 4;

    #[test]
    fn shortened_words_are_the_same_word() {
        let long = w(&[A, B, B], &[C, B, C, B]);
        let short = long.clone().shortened();
        assert_eq!(short, w(&[A, B], &[B, C]));
        // Same letter at every position of the first 40.
        assert!((0..40).all(|i| long.letter(i) == short.letter(i)));
        assert_eq!(w(&[], &[A, A, A]).shortened(), w(&[], &[A]));
    }

    #[test]
    fn constants_and_props() {
        let word = w(&[A | C], &[B]);
        assert!(eval(&True, &word));
        assert!(!eval(&False, &word));
        assert!(eval(&ap(0), &word));
        assert!(!eval(&ap(1), &word));
        assert!(eval(&ap(2), &word));
        // Propositions beyond the 64 bits of a letter never hold.
        assert!(!eval(&ap(64), &word));
        assert!(!eval(&ap(200), &word));
    }

    #[test]
    fn boolean_connectives() {
        let word = w(&[A], &[0]);
        let (a, b) = (ap(0), ap(1));
        assert!(eval(&Ltl::lnot(b.clone()), &word));
        assert!(!eval(&Ltl::and(a.clone(), b.clone()), &word));
        assert!(eval(&Ltl::or(a.clone(), b.clone()), &word));
        assert!(!eval(&Ltl::implies(a.clone(), b.clone()), &word));
        assert!(eval(&Ltl::implies(b.clone(), a.clone()), &word));
        assert!(!eval(&Ltl::equiv(a.clone(), b.clone()), &word));
        assert!(eval(&Ltl::equiv(b.clone(), Ltl::lnot(a.clone())), &word));
        assert!(eval(&Ltl::xor(a.clone(), b.clone()), &word));
        assert!(!eval(&Ltl::xor(a.clone(), a), &word));
    }

    #[test]
    fn next_reads_successor_and_wraps() {
        // a ; (b c)^ω : positions 0:a 1:b 2:c 1:b ...
        let word = w(&[A], &[B, C]);
        let xb = Ltl::next(ap(1));
        assert_eq!(eval_all(&xb, &word), vec![true, false, true]);
        // X X X b: a b c b → b at position 3, which is position 1 again.
        let xxxb = Ltl::next(Ltl::next(Ltl::next(ap(1))));
        assert!(eval(&xxxb, &word));
        let xxxc = Ltl::next(Ltl::next(Ltl::next(ap(2))));
        assert!(!eval(&xxxc, &word));
        // single-letter cycle: X wraps to itself
        let word = w(&[], &[A]);
        assert!(eval(&Ltl::next(Ltl::next(ap(0))), &word));
    }

    #[test]
    fn finally_and_globally() {
        let word = w(&[0, 0], &[0, A]);
        assert!(eval(&Ltl::finally(ap(0)), &word));
        assert!(!eval(&Ltl::globally(ap(0)), &word));
        assert!(eval(&Ltl::globally(Ltl::finally(ap(0))), &word));
        assert!(!eval(&Ltl::finally(Ltl::globally(ap(0))), &word));
        let word = w(&[0, B], &[A]);
        assert!(eval(&Ltl::finally(Ltl::globally(ap(0))), &word));
        assert!(!eval(&Ltl::globally(Ltl::finally(ap(1))), &word));
        assert!(eval(&Ltl::finally(ap(1)), &word));
        // F never reached inside the loop
        let word = w(&[A], &[0]);
        assert!(!eval(&Ltl::globally(Ltl::finally(ap(0))), &word));
        assert!(eval(&Ltl::finally(ap(0)), &word));
    }

    #[test]
    fn until_family() {
        let (a, b) = (ap(0), ap(1));
        // a a b ∅^ω
        let word = w(&[A, A, B], &[0]);
        assert!(eval(&Ltl::until(a.clone(), b.clone()), &word));
        assert!(eval(&Ltl::weak_until(a.clone(), b.clone()), &word));
        // a^ω: U fails (b never), W holds
        let word = w(&[], &[A]);
        assert!(!eval(&Ltl::until(a.clone(), b.clone()), &word));
        assert!(eval(&Ltl::weak_until(a.clone(), b.clone()), &word));
        // a ∅ b: both fail (a breaks before b)
        let word = w(&[A, 0, B], &[B]);
        assert!(!eval(&Ltl::until(a.clone(), b.clone()), &word));
        assert!(!eval(&Ltl::weak_until(a.clone(), b.clone()), &word));
        // b immediately
        let word = w(&[B], &[0]);
        assert!(eval(&Ltl::until(a.clone(), b.clone()), &word));
        assert!(eval(&Ltl::until(False, b), &word));
    }

    #[test]
    fn release_family() {
        let (a, b) = (ap(0), ap(1));
        // b b (a b) ∅^ω : R and M hold (b up to and including the a)
        let word = w(&[B, B, A | B], &[0]);
        assert!(eval(&Ltl::release(a.clone(), b.clone()), &word));
        assert!(eval(&Ltl::strong_release(a.clone(), b.clone()), &word));
        // b b a: the release point must carry b too
        let word = w(&[B, B, A], &[0]);
        assert!(!eval(&Ltl::release(a.clone(), b.clone()), &word));
        assert!(!eval(&Ltl::strong_release(a.clone(), b.clone()), &word));
        // b^ω: R holds, M fails
        let word = w(&[], &[B]);
        assert!(eval(&Ltl::release(a.clone(), b.clone()), &word));
        assert!(!eval(&Ltl::strong_release(a.clone(), b.clone()), &word));
        // b holds in the prefix, fails later without a
        let word = w(&[B, B], &[0]);
        assert!(!eval(&Ltl::release(a, b), &word));
    }

    #[test]
    fn nested_until_in_loop() {
        let (a, b, c) = (ap(0), ap(1), ap(2));
        // G (a U b) on (a a b)^ω holds; on (a a c)^ω fails.
        let g_aub = Ltl::globally(Ltl::until(a.clone(), b.clone()));
        assert!(eval(&g_aub, &w(&[], &[A, A, B])));
        assert!(!eval(&g_aub, &w(&[], &[A, A, C])));
        // a U (b U c): a a b b c
        let nested = Ltl::until(a.clone(), Ltl::until(b.clone(), c.clone()));
        assert!(eval(&nested, &w(&[A, A, B, B], &[C])));
        assert!(!eval(&nested, &w(&[A, A, B, 0], &[C])));
        // (a U b) U c where the loop alternates: loop (a, b) never meets c → false
        let left = Ltl::until(Ltl::until(a.clone(), b.clone()), c.clone());
        assert!(!eval(&left, &w(&[], &[A, B])));
        assert!(eval(&left, &w(&[A, B], &[C])));
        // G F (a & X b) needs an a directly followed by b inside the loop, across
        // the wrap-around from the last cycle letter to the first.
        let gf = Ltl::globally(Ltl::finally(Ltl::and(a.clone(), Ltl::next(b.clone()))));
        assert!(eval(&gf, &w(&[A], &[B, 0, A])));
        assert!(!eval(&gf, &w(&[A, B], &[0, A])));
        // F G with a loop of period 2 needs every loop letter
        let fg = Ltl::finally(Ltl::globally(Ltl::or(a, b)));
        assert!(eval(&fg, &w(&[0, 0], &[A, B])));
        assert!(!eval(&fg, &w(&[A, B], &[A, 0])));
    }

    #[test]
    fn phi_ex() {
        // G F a & G F b & G !c
        let phi = Ltl::and(
            Ltl::and(
                Ltl::globally(Ltl::finally(ap(0))),
                Ltl::globally(Ltl::finally(ap(1))),
            ),
            Ltl::globally(Ltl::lnot(ap(2))),
        );
        assert!(eval(&phi, &w(&[0], &[A, 0, B])));
        assert!(!eval(&phi, &w(&[C], &[A, B])));
        assert!(!eval(&phi, &w(&[A], &[B])));
        assert!(eval(&phi, &w(&[], &[A | B])));
    }

    #[test]
    fn empty_cycle_is_one_empty_letter() {
        let word = Lasso::new(vec![A], vec![]);
        assert_eq!(word.cycle, vec![0]);
        assert!(eval(&Ltl::finally(Ltl::globally(Ltl::lnot(ap(0)))), &word));
        let raw = Lasso {
            prefix: vec![A],
            cycle: vec![],
        };
        assert!(eval(&Ltl::next(Ltl::globally(Ltl::lnot(ap(0)))), &raw));
        assert_eq!(raw.letter(5), 0);
    }
}

/// Property tests: a second evaluator written from the textbook definitions
/// (quantifiers over positions of the infinite word, bounded by the period), and the
/// usual LTL identities checked through [`eval`] — these also test `nnf`.
#[cfg(test)]
mod props {
    use super::*;
    use crate::ltl::nnf::{is_nnf, negate, nnf};
    use crate::ltl::random::strategies::{arb_lasso, arb_ltl};
    use proptest::prelude::*;

    /// The textbook semantics at position `i` of the infinite word: `F`, `G`, `U`, …
    /// quantify over positions `j ≥ i`; since the suffix at `j` equals the one at
    /// `j - |v|` once `j - |v| ≥ max(i, |u|)`, positions up to
    /// `max(i, |u|) + |v|` suffice as witnesses.
    fn holds(f: &Ltl, w: &Lasso, i: usize) -> bool {
        use Ltl::*;
        let (u, v) = (w.prefix.len(), w.cycle.len());
        let i = if i >= u { u + (i - u) % v } else { i };
        let horizon = i.max(u) + v;
        let h = |g: &Ltl, j: usize| holds(g, w, j);
        match f {
            True => true,
            False => false,
            Ap(p) => w.letter(i).checked_shr(*p).is_some_and(|x| x & 1 == 1),
            Not(a) => !h(a, i),
            And(a, b) => h(a, i) && h(b, i),
            Or(a, b) => h(a, i) || h(b, i),
            Implies(a, b) => !h(a, i) || h(b, i),
            Equiv(a, b) => h(a, i) == h(b, i),
            Xor(a, b) => h(a, i) != h(b, i),
            Next(a) => h(a, i + 1),
            Finally(a) => (i..horizon).any(|j| h(a, j)),
            Globally(a) => (i..horizon).all(|j| h(a, j)),
            // ∃j ≥ i. b(j) ∧ ∀k ∈ [i, j). a(k)
            Until(a, b) => (i..horizon).any(|j| h(b, j) && (i..j).all(|k| h(a, k))),
            // ∀j ≥ i. b(j) ∨ ∃k ∈ [i, j). a(k)
            Release(a, b) => (i..horizon).all(|j| h(b, j) || (i..j).any(|k| h(a, k))),
            // a U b, or a at every position
            WeakUntil(a, b) => {
                (i..horizon).any(|j| h(b, j) && (i..j).all(|k| h(a, k)))
                    || (i..horizon).all(|j| h(a, j))
            }
            // ∃j ≥ i. a(j) ∧ ∀k ∈ [i, j]. b(k)
            StrongRelease(a, b) => (i..horizon).any(|j| h(a, j) && (i..=j).all(|k| h(b, k))),
        }
    }

    fn same(f: &Ltl, g: &Ltl, w: &Lasso) -> bool {
        eval(f, w) == eval(g, w)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]

        #[test]
        fn fixpoints_agree_with_textbook_semantics(f in arb_ltl(3, 4), w in arb_lasso(3)) {
            let all = eval_all(&f, &w);
            for (i, &v) in all.iter().enumerate() {
                prop_assert_eq!(v, holds(&f, &w, i), "position {}", i);
            }
        }

        #[test]
        fn derived_operators(f in arb_ltl(3, 3), g in arb_ltl(3, 3), w in arb_lasso(3)) {
            use Ltl::*;
            let not = Ltl::lnot;
            // F f ≡ true U f
            prop_assert!(same(&Ltl::finally(f.clone()), &Ltl::until(True, f.clone()), &w));
            // G f ≡ ¬F¬f
            prop_assert!(same(&Ltl::globally(f.clone()), &not(Ltl::finally(not(f.clone()))), &w));
            // f W g ≡ (f U g) | G f
            prop_assert!(same(
                &Ltl::weak_until(f.clone(), g.clone()),
                &Ltl::or(Ltl::until(f.clone(), g.clone()), Ltl::globally(f.clone())),
                &w
            ));
            // f R g ≡ ¬(¬f U ¬g)
            prop_assert!(same(
                &Ltl::release(f.clone(), g.clone()),
                &not(Ltl::until(not(f.clone()), not(g.clone()))),
                &w
            ));
            // f M g ≡ g U (f & g)
            prop_assert!(same(
                &Ltl::strong_release(f.clone(), g.clone()),
                &Ltl::until(g.clone(), Ltl::and(f.clone(), g.clone())),
                &w
            ));
            // f U g ≡ g | (f & X (f U g))  (expansion law)
            prop_assert!(same(
                &Ltl::until(f.clone(), g.clone()),
                &Ltl::or(g.clone(), Ltl::and(f.clone(), Ltl::next(Ltl::until(f.clone(), g.clone())))),
                &w
            ));
            // ¬X f ≡ X ¬f
            prop_assert!(same(&not(Ltl::next(f.clone())), &Ltl::next(not(f.clone())), &w));
            // f -> g ≡ ¬f | g ; f <-> g ≡ ¬(f xor g)
            prop_assert!(same(&Ltl::implies(f.clone(), g.clone()), &Ltl::or(not(f.clone()), g.clone()), &w));
            prop_assert!(same(&Ltl::equiv(f.clone(), g.clone()), &not(Ltl::xor(f, g)), &w));
        }

        #[test]
        fn nnf_preserves_and_negate_complements(f in arb_ltl(3, 5), w in arb_lasso(3)) {
            let n = nnf(&f);
            prop_assert!(is_nnf(&n));
            prop_assert_eq!(eval(&n, &w), eval(&f, &w));
            let m = negate(&f);
            prop_assert!(is_nnf(&m));
            prop_assert_eq!(eval(&m, &w), !eval(&f, &w));
        }
    }
}
