//! det(B,K): the K-bounded counting determinisation of the NBA B for ¬φ read as a
//! universal co-Büchi automaton (docs/semantics.md), lazily ([`Counting`]) and materialised
//! ([`determinise`]). See docs/counting.md for the construction and its shortcut.

use super::alphabet::{Simplifier, partition_limited};
use super::dkcba::Dkcba;
use super::nba::Nba;
use super::{AutState, Cube, Guard, Letter};
use crate::ids::IdVec;
use fixedbitset::FixedBitSet;
use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::rc::Rc;

/// Largest supported K. det(B,K) has Θ(K) states already for `G F a` and its
/// minimisation is super-linear in them, so beyond this bound a translation takes
/// minutes; [`try_determinise`] rejects larger K, [`Counting::new`] clamps it.
pub const MAX_K: u32 = 10_000;

/// Most states [`try_determinise`] materialises before giving up (an input error):
/// at about 100 bytes a state plus its edges, a few hundred MB.
pub const MAX_DKCBA_STATES: usize = 2_000_000;

/// Most letter-class steps [`try_determinise`] takes in total (a class of the alphabet
/// partition of a support, and each (state, class) step, count one): the work of the
/// construction, which grows with 2^|AP| even when few states do. `GF p0 & … & GF p4`
/// at K = 10 (161 052 states) takes about 5 M.
pub const MAX_DKCBA_STEPS: usize = 16_000_000;

/// Most cubes one alphabet partition may hold in [`try_determinise`] (it can have
/// 2^|AP| classes: `F p0 & … & F p23` needs 2^24); bounds the memory of one step.
pub const MAX_PARTITION_CUBES: usize = 2_000_000;

/// A state of det(B,K): the rejecting sink `Acc_d`, or a counting function F with
/// `F[q] = -1` when no run is in `q`, else the largest number of accepting states
/// seen by a run now in `q` (at most K).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CountState {
    /// The rejecting sink `Acc_d`.
    Sink,
    /// A counting function, indexed by the states of B.
    Fn(Box<[i32]>),
}

impl CountState {
    /// The readable name: `{q1:3,q2:0}` (states at -1 omitted) or `sink`.
    pub fn name(&self) -> String {
        match self {
            CountState::Sink => "sink".to_string(),
            CountState::Fn(f) => {
                let parts: Vec<String> = f
                    .iter()
                    .enumerate()
                    .filter(|&(_, &v)| v >= 0)
                    .map(|(q, v)| format!("q{q}:{v}"))
                    .collect();
                format!("{{{}}}", parts.join(","))
            }
        }
    }
}

/// The counting function of a state name [`CountState::name`] wrote: the live states
/// of B with their counters, `(q, F(q))` in order (the others are at -1); None for
/// `sink` or a name of another form.
pub fn counters_of_name(name: &str) -> Option<Vec<(u32, i32)>> {
    let inner = name.strip_prefix('{')?.strip_suffix('}')?;
    if inner.is_empty() {
        return Some(Vec::new());
    }
    inner
        .split(',')
        .map(|part| {
            let (q, v) = part.strip_prefix('q')?.split_once(':')?;
            Some((q.parse().ok()?, v.parse().ok()?))
        })
        .collect()
}

/// det(B,K) explored on the fly: an initial state and a successor function.
#[derive(Clone, Debug)]
pub struct Counting<'a> {
    nba: &'a Nba,
    k: i32,
    universal: FixedBitSet,
}

impl<'a> Counting<'a> {
    /// det(`nba`, `k`); `k` above [`MAX_K`] is clamped.
    pub fn new(nba: &'a Nba, k: u32) -> Self {
        Counting {
            nba,
            k: k.min(MAX_K) as i32,
            universal: universal_states(nba),
        }
    }

    /// The bound K.
    pub fn k(&self) -> u32 {
        self.k as u32
    }

    /// The states of B from which B provably accepts every word (the shortcut set).
    pub fn universal(&self) -> &FixedBitSet {
        &self.universal
    }

    /// F_I: the initial state of B at `[init ∈ Acc]`, every other state at -1.
    pub fn initial(&self) -> CountState {
        let mut f = vec![-1; self.nba.num_states()];
        if let Some(v) = f.get_mut(self.nba.initial as usize) {
            *v = i32::from(self.nba.accepting[self.nba.initial as usize]);
        }
        self.close(f)
    }

    /// δ(F, σ): F'(q') = max over q -σ-> q' with F(q) ≥ 0 of F(q) + [q' ∈ Acc].
    pub fn successor(&self, s: &CountState, letter: Letter) -> CountState {
        match s {
            CountState::Sink => CountState::Sink,
            CountState::Fn(f) => {
                let edges = f
                    .iter()
                    .enumerate()
                    .filter(|&(_, &v)| v >= 0)
                    .flat_map(|(q, _)| {
                        self.nba
                            .successors(q as u32, letter)
                            .map(move |t| (q as u32, t))
                    });
                self.step_with(f, edges)
            }
        }
    }

    /// The successor of `f` along the given B edges (source, target).
    fn step_with(&self, f: &[i32], edges: impl Iterator<Item = (u32, u32)>) -> CountState {
        let mut g = vec![-1; f.len()];
        for (q, t) in edges {
            let v = f[q as usize];
            if v >= 0 {
                let w = v + i32::from(self.nba.accepting[t as usize]);
                if w > g[t as usize] {
                    g[t as usize] = w;
                }
            }
        }
        self.close(g)
    }

    /// The sink when a count exceeds K or a run sits in a universal state.
    fn close(&self, g: Vec<i32>) -> CountState {
        let dead = g
            .iter()
            .enumerate()
            .any(|(q, &v)| v > self.k || (v >= 0 && self.universal.contains(q)));
        if dead {
            CountState::Sink
        } else {
            CountState::Fn(g.into_boxed_slice())
        }
    }
}

/// A sound under-approximation of the states of B from which B accepts every word: the
/// winning region of the automaton in the Büchi game where the environment picks each
/// letter and the automaton then picks a successor (docs/counting.md).
pub fn universal_states(nba: &Nba) -> FixedBitSet {
    let n = nba.num_states();
    // moves[q][c]: targets available from q on letter class c of q's guards; `None`
    // when q's partition exceeds the step budget: q then counts as losing, which keeps
    // the result an under-approximation.
    let moves: Vec<Option<Vec<Vec<u32>>>> = (0..n)
        .map(|q| {
            let edges = &nba.edges[q];
            let guards: Vec<&Guard> = edges.iter().map(|(g, _)| g).collect();
            Some(
                partition_limited(&guards, MAX_PARTITION_CUBES)?
                    .into_iter()
                    .map(|c| c.guards.ones().map(|e| edges[e].1).collect())
                    .collect(),
            )
        })
        .collect();
    let cpre = |x: &FixedBitSet, q: usize| {
        moves[q].as_ref().is_some_and(|m| {
            m.iter()
                .all(|ts| ts.iter().any(|&t| x.contains(t as usize)))
        })
    };
    let mut z = FixedBitSet::with_capacity(n);
    z.insert_range(..);
    loop {
        let mut y = FixedBitSet::with_capacity(n);
        loop {
            let mut ny = FixedBitSet::with_capacity(n);
            for q in 0..n {
                if (nba.accepting[q] && cpre(&z, q)) || cpre(&y, q) {
                    ny.insert(q);
                }
            }
            if ny == y {
                break;
            }
            y = ny;
        }
        if y == z {
            return z;
        }
        z = y;
    }
}

/// The letter classes of a support (set of B states with F ≥ 0), each with the B edges
/// (source, target) that fire on it.
type Classes = Rc<Vec<(Vec<Cube>, Vec<(u32, u32)>)>>;

/// The reachable part of det(`nba`, `k`), unminimised. States are numbered in
/// breadth-first order from F_I (state 0); the sink is always present (last if
/// unreachable). One edge per successor, its guard the union of the letter classes
/// (induced by the guards of the B states with F ≥ 0) that lead there.
///
/// No size limit; on unchecked input use [`try_determinise`].
pub fn determinise(nba: &Nba, k: u32) -> Dkcba {
    build(nba, k, usize::MAX, usize::MAX, usize::MAX).expect("no limit")
}

/// [`determinise`] within limits: an input error (exit code 2) when `k` exceeds
/// [`MAX_K`], or the construction exceeds [`MAX_DKCBA_STATES`] states,
/// [`MAX_DKCBA_STEPS`] letter-class steps or [`MAX_PARTITION_CUBES`] in a partition.
pub fn try_determinise(nba: &Nba, k: u32) -> crate::Result<Dkcba> {
    if k > MAX_K {
        return Err(crate::Error::Input(format!(
            "-k {k} is too large: det(B,K) supports K at most {MAX_K}"
        )));
    }
    build(nba, k, MAX_DKCBA_STATES, MAX_DKCBA_STEPS, MAX_PARTITION_CUBES).map_err(|hit| {
        let what = match hit {
            Limit::States => format!("more than {MAX_DKCBA_STATES} states"),
            Limit::Steps => format!(
                "more than {MAX_DKCBA_STEPS} letter-class steps or {MAX_PARTITION_CUBES} cubes in one alphabet partition"
            ),
        };
        crate::Error::Input(format!(
            "det(B,K) for -k {k} needs {what} (B for the negated formula has {} states over {} atomic propositions); \
             use a smaller -k or a formula with fewer propositions",
            nba.num_states(),
            nba.aps.len()
        ))
    })
}

/// det(B,K) states explored between two progress reports.
const PROGRESS_EVERY: usize = 1024;

/// Which budget of [`build`] ran out.
#[derive(Debug)]
enum Limit {
    States,
    Steps,
}

/// det(`nba`, `k`) with at most `max_states` states, `max_steps` letter-class steps
/// and `max_cubes` cubes in one partition.
fn build(
    nba: &Nba,
    k: u32,
    max_states: usize,
    max_steps: usize,
    max_cubes: usize,
) -> Result<Dkcba, Limit> {
    let mut steps = 0usize;
    let progress = crate::progress::start(crate::progress::Task::Determinise { k }, None);
    let size = |states: usize, edges: &IdVec<AutState, Vec<(Guard, AutState)>>| {
        crate::progress::Detail::Size {
            states: states as u64,
            transitions: edges.iter().map(|e| e.len() as u64).sum(),
        }
    };
    let c = Counting::new(nba, k);
    let mut index: HashMap<CountState, AutState> = HashMap::new();
    let mut states: IdVec<AutState, CountState> = IdVec::default();
    let mut edges: IdVec<AutState, Vec<(Guard, AutState)>> = IdVec::default();
    let mut cache: HashMap<FixedBitSet, Classes> = HashMap::new();
    let mut simplifier = Simplifier::default();
    let mut intern = |s: CountState, states: &mut IdVec<AutState, CountState>| -> AutState {
        match index.entry(s) {
            Entry::Occupied(e) => *e.get(),
            Entry::Vacant(e) => {
                let id = states.push(e.key().clone());
                e.insert(id);
                id
            }
        }
    };
    intern(c.initial(), &mut states);
    let mut next = 0;
    while next < states.len() {
        let at = AutState::new(next);
        let s = states[at].clone();
        next += 1;
        let f = match &s {
            CountState::Sink => {
                edges.push(vec![(Guard::tt(), at)]);
                continue;
            }
            CountState::Fn(f) => f,
        };
        let mut support = FixedBitSet::with_capacity(nba.num_states());
        for (q, &v) in f.iter().enumerate() {
            if v >= 0 {
                support.insert(q);
            }
        }
        let classes = match cache.entry(support) {
            Entry::Occupied(e) => e.get().clone(),
            Entry::Vacant(e) => {
                let limit = (max_steps - steps).min(max_cubes);
                let cl = support_classes(nba, e.key(), limit).ok_or(Limit::Steps)?;
                steps += cl.len();
                e.insert(cl).clone()
            }
        };
        steps += classes.len();
        if steps > max_steps {
            return Err(Limit::Steps);
        }
        let mut out: Vec<(AutState, Vec<Cube>)> = Vec::new();
        for (cubes, fired) in classes.iter() {
            let t = intern(c.step_with(f, fired.iter().copied()), &mut states);
            match out.iter_mut().find(|(u, _)| *u == t) {
                Some((_, cs)) => cs.extend_from_slice(cubes),
                None => out.push((t, cubes.clone())),
            }
        }
        edges.push(
            out.into_iter()
                .map(|(t, cs)| (simplifier.simplify(cs), t))
                .collect(),
        );
        if states.len() > max_states {
            return Err(Limit::States);
        }
        if next.is_multiple_of(PROGRESS_EVERY) && progress.is_active() {
            progress.set(next as u64, Some(size(states.len(), &edges)));
        }
    }
    let sink = match index.get(&CountState::Sink) {
        Some(&s) => s,
        None => {
            let s = states.push(CountState::Sink);
            edges.push(vec![(Guard::tt(), s)]);
            s
        }
    };
    progress.finish(states.len() as u64, Some(size(states.len(), &edges)));
    Ok(Dkcba {
        aps: nba.aps.clone(),
        k: c.k(),
        initial: AutState(0),
        sink,
        edges,
        names: states.iter().map(CountState::name).collect(),
    })
}

/// The letter classes of `support`, or `None` when the partition needs more than
/// `limit` cubes.
fn support_classes(nba: &Nba, support: &FixedBitSet, limit: usize) -> Option<Classes> {
    let all: Vec<(u32, &Guard, u32)> = support
        .ones()
        .flat_map(|q| nba.edges[q].iter().map(move |(g, t)| (q as u32, g, *t)))
        .collect();
    let guards: Vec<&Guard> = all.iter().map(|&(_, g, _)| g).collect();
    Some(Rc::new(
        partition_limited(&guards, limit)?
            .into_iter()
            .map(|cl| {
                let fired = cl.guards.ones().map(|e| (all[e].0, all[e].2)).collect();
                (cl.cubes, fired)
            })
            .collect(),
    ))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::ltl::eval::Lasso;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const A: u64 = 1;
    const B: u64 = 2;
    const C: u64 = 4;

    fn cube(pos: u64, neg: u64) -> Guard {
        Guard::cube(Cube { pos, neg })
    }

    /// Spot's B for ¬φ_ex (φ_ex = G F a & G F b & G !c), built by hand.
    pub(crate) fn nba_not_phi_ex() -> Nba {
        Nba {
            aps: vec!["a".into(), "b".into(), "c".into()],
            initial: 0,
            accepting: vec![false, true, true, true],
            edges: vec![
                vec![
                    (cube(0, C), 0),
                    (cube(C, 0), 1),
                    (cube(0, C | A), 2),
                    (cube(0, C | B), 3),
                ],
                vec![(Guard::tt(), 1)],
                vec![(cube(0, A), 2)],
                vec![(cube(0, B), 3)],
            ],
        }
    }

    /// docs/semantics.md's meaning of det(B,K) for φ_ex on a lasso: no K+1 consecutive
    /// letters lack `a`, none lack `b`, and no letter has `c` (checked on the unrolled
    /// word u·v·v, long enough since a run of letters longer than |u|+2|v| means the
    /// whole cycle lacks the proposition).
    pub(crate) fn phi_ex_meaning(w: &Lasso, k: u32) -> bool {
        let word: Vec<u64> = w
            .prefix
            .iter()
            .chain(w.cycle.iter())
            .chain(w.cycle.iter())
            .copied()
            .collect();
        if word.iter().any(|l| l & C != 0) {
            return false;
        }
        for p in [A, B] {
            if w.cycle.iter().all(|l| l & p == 0) {
                return false;
            }
            let mut run = 0;
            for l in &word {
                run = if l & p == 0 { run + 1 } else { 0 };
                if run > k {
                    return false;
                }
            }
        }
        true
    }

    pub(crate) fn random_lasso(rng: &mut ChaCha8Rng, aps: u32, max: usize) -> Lasso {
        let np = rng.random_range(0..=max);
        let nc = rng.random_range(1..=max);
        Lasso {
            prefix: (0..np).map(|_| rng.random_range(0..1u64 << aps)).collect(),
            cycle: (0..nc).map(|_| rng.random_range(0..1u64 << aps)).collect(),
        }
    }

    /// Independent oracle: every run of B on the lasso sees at most K accepting states.
    /// Longest path (counting accepting states) in the product of B with the lasso
    /// positions, capped at K+1 (Bellman iteration, monotone and bounded).
    pub(crate) fn bounded_cobuchi_accepts(nba: &Nba, w: &Lasso, k: u32) -> bool {
        let len = w.prefix.len() + w.cycle.len();
        let letter = |i: usize| {
            if i < w.prefix.len() {
                w.prefix[i]
            } else {
                w.cycle[i - w.prefix.len()]
            }
        };
        let next = |i: usize| if i + 1 < len { i + 1 } else { w.prefix.len() };
        let n = nba.num_states();
        let cap = k as i64 + 1;
        let mut dist = vec![-1i64; n * len];
        let init = nba.initial as usize;
        dist[init * len] = i64::from(nba.accepting[init]).min(cap);
        loop {
            let mut changed = false;
            for q in 0..n {
                for i in 0..len {
                    let d = dist[q * len + i];
                    if d < 0 {
                        continue;
                    }
                    for t in nba.successors(q as u32, letter(i)) {
                        let j = t as usize * len + next(i);
                        let nd = (d + i64::from(nba.accepting[t as usize])).min(cap);
                        if nd > dist[j] {
                            dist[j] = nd;
                            changed = true;
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
        dist.iter().all(|&d| d < cap)
    }

    /// A random NBA over `aps` propositions with up to `n` states.
    pub(crate) fn random_nba(rng: &mut ChaCha8Rng, aps: u32, n: usize) -> Nba {
        let n = rng.random_range(1..=n);
        let rand_cube = |rng: &mut ChaCha8Rng| {
            let mut c = Cube::TRUE;
            for i in 0..aps {
                match rng.random_range(0..4) {
                    0 => c.pos |= 1 << i,
                    1 => c.neg |= 1 << i,
                    _ => {}
                }
            }
            c
        };
        let edges = (0..n)
            .map(|_| {
                (0..rng.random_range(0..4))
                    .map(|_| {
                        let cubes = (0..rng.random_range(1..3))
                            .map(|_| rand_cube(rng))
                            .collect();
                        (Guard { cubes }, rng.random_range(0..n as u32))
                    })
                    .collect()
            })
            .collect();
        Nba {
            aps: (0..aps).map(|i| format!("p{i}")).collect(),
            initial: 0,
            accepting: (0..n).map(|_| rng.random_range(0..3) == 0).collect(),
            edges,
        }
    }

    #[test]
    fn phi_ex_state_count_closed_form() {
        let nba = nba_not_phi_ex();
        for k in 1..=30u32 {
            let d = determinise(&nba, k);
            let expected = ((k + 1) * (k + 1) + 1) as usize;
            assert_eq!(d.num_states(), expected, "K = {k}");
            assert!(d.is_deterministic_and_complete());
        }
        assert!(determinise(&nba, 20).num_states() <= 443);
    }

    #[test]
    fn phi_ex_shortcut_sends_c_to_the_sink() {
        let nba = nba_not_phi_ex();
        let u = universal_states(&nba);
        assert_eq!(u.ones().collect::<Vec<_>>(), vec![1]);
        let c = Counting::new(&nba, 3);
        assert_eq!(c.successor(&c.initial(), C), CountState::Sink);
        assert_eq!(c.initial().name(), "{q0:0}");
        assert_eq!(c.successor(&c.initial(), B).name(), "{q0:0,q2:1}");
    }

    #[test]
    fn phi_ex_matches_semantics_on_random_lassos() {
        let nba = nba_not_phi_ex();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for k in [1u32, 2, 3, 5] {
            let d = determinise(&nba, k);
            for _ in 0..2000 {
                let mut w = random_lasso(&mut rng, 3, 8);
                // Keep c rare so that the interesting cases dominate.
                for l in w.prefix.iter_mut().chain(w.cycle.iter_mut()) {
                    if rng.random_range(0..6) != 0 {
                        *l &= !C;
                    }
                }
                assert_eq!(d.accepts(&w), phi_ex_meaning(&w, k), "K={k} {w:?}");
            }
        }
    }

    /// Materialised (symbolic letter classes) against lazy (letter by letter) against
    /// the longest-path oracle, on random NBAs.
    #[test]
    fn random_nbas_agree_with_the_bounded_cobuchi_oracle() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for case in 0..400 {
            let nba = random_nba(&mut rng, 3, 5);
            let k = rng.random_range(0..4);
            let d = determinise(&nba, k);
            assert!(d.is_deterministic_and_complete(), "case {case}");
            let lazy = Counting::new(&nba, k);
            for _ in 0..20 {
                let w = random_lasso(&mut rng, 3, 5);
                let oracle = bounded_cobuchi_accepts(&nba, &w, k);
                assert_eq!(d.accepts(&w), oracle, "case {case} K={k} {w:?} {nba:?}");
                // Lazy and materialised runs visit the same counting functions.
                let mut s = lazy.initial();
                let mut q = d.initial;
                for &l in w.prefix.iter().chain(w.cycle.iter()) {
                    assert_eq!(s.name(), d.names[q.index()]);
                    s = lazy.successor(&s, l);
                    q = d.step(q, l);
                }
            }
        }
    }

    #[test]
    fn many_propositions_stay_symbolic() {
        // B for F(!p0 & ... & !p39): the accepting state is universal, so det(B,K) is
        // F_I plus the sink, with two edges out of F_I, whatever K.
        let n = 40u32;
        let all = u64::MAX >> (64 - n);
        let nba = Nba {
            aps: (0..n).map(|i| format!("p{i}")).collect(),
            initial: 0,
            accepting: vec![false, true],
            edges: vec![
                vec![(Guard::tt(), 0), (cube(0, all), 1)],
                vec![(Guard::tt(), 1)],
            ],
        };
        let d = determinise(&nba, 5);
        assert_eq!(d.num_states(), 2);
        assert_eq!(d.edges[AutState::new(0)].len(), 2);
        assert!(d.is_deterministic_and_complete());
        let w = |l: u64| Lasso {
            prefix: vec![],
            cycle: vec![l],
        };
        assert!(d.accepts(&w(1 << 39)));
        assert!(!d.accepts(&w(0)));
    }

    /// K above [`MAX_K`] and a det(B,K) beyond the step budget are input errors; within
    /// the limits `try_determinise` builds exactly what `determinise` builds.
    #[test]
    fn limits_are_input_errors() {
        let nba = nba_not_phi_ex();
        let e = try_determinise(&nba, MAX_K + 1).expect_err("K too large");
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("-k"), "{e}");
        let d = try_determinise(&nba, 5).expect("small");
        assert_eq!(d.edges, determinise(&nba, 5).edges);
        // B for G !p0 | … | G !p23: the initial support splits 2^24 letters.
        let n = 24;
        let mut edges = vec![(1..=n).map(|i| (cube(0, 1 << (i - 1)), i)).collect()];
        edges.extend((1..=n).map(|i| vec![(cube(0, 1 << (i - 1)), i)]));
        let wide = Nba {
            aps: (0..n).map(|i| format!("p{i}")).collect(),
            initial: 0,
            accepting: (0..=n).map(|q| q > 0).collect(),
            edges,
        };
        let e = try_determinise(&wide, 1).expect_err("2^24 letter classes");
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("partition"), "{e}");
    }
}
