//! Building the product, full (S × F) or reachable from the initial states.
//!
//! The automaton reads the label of the state being entered, so the automaton part of
//! a successor depends only on (automaton state, target model state). Both builders
//! first tabulate that function over the distinct letters of the model (a few), then
//! fill the flat CSR arrays in one pass without touching guards again.

use super::{ProdState, Product};
use crate::automata::Letter;
use crate::automata::dkcba::Dkcba;
use crate::progress;
use crate::smdp::{Smdp, StateId};

/// The automaton letter of model state `s`: bit `i` set iff `aps[i]` is in its label.
/// Label propositions the automaton does not know are ignored.
pub fn letter_of(smdp: &Smdp, aps: &[String], s: StateId) -> Letter {
    let label = &smdp.labels[s.0 as usize];
    aps.iter()
        .enumerate()
        .filter(|(_, ap)| label.iter().any(|l| l == *ap))
        .fold(0, |acc, (i, _)| acc | (1u64 << i))
}

/// Automaton propositions that no model label contains; they are false everywhere
/// (`kobuchi check` warns about them).
pub(crate) fn missing_aps(smdp: &Smdp, d: &Dkcba) -> Vec<String> {
    let props = smdp.propositions();
    d.aps
        .iter()
        .filter(|ap| !props.contains(ap))
        .cloned()
        .collect()
}

/// δ(q, L(t)) for every automaton state q and model state t, as a flat table.
struct AutStep {
    /// Letter class of each model state.
    class: Vec<u32>,
    /// `next[q * classes + class]`.
    next: Vec<u32>,
    classes: usize,
}

impl AutStep {
    fn new(smdp: &Smdp, d: &Dkcba) -> Self {
        let mut letters: Vec<Letter> = Vec::new();
        let class = (0..smdp.num_states())
            .map(|s| {
                let l = letter_of(smdp, &d.aps, StateId(s as u32));
                match letters.iter().position(|&x| x == l) {
                    Some(i) => i as u32,
                    None => {
                        letters.push(l);
                        (letters.len() - 1) as u32
                    }
                }
            })
            .collect();
        let classes = letters.len();
        let mut next = Vec::with_capacity(d.num_states() * classes);
        for q in d.edges.indices() {
            for &l in &letters {
                next.push(d.step(q, l).0);
            }
        }
        AutStep {
            class,
            next,
            classes,
        }
    }
    #[inline]
    fn step(&self, q: u32, t: u32) -> u32 {
        self.next[q as usize * self.classes + self.class[t as usize] as usize]
    }
}

/// The model's choices flattened once: per model state its choices, per choice its
/// outcomes (target, probability), so the product loops touch only flat arrays.
struct FlatModel {
    choice_start: Vec<u32>,
    action: Vec<u32>,
    out_start: Vec<u32>,
    target: Vec<u32>,
    /// The code of each outcome's probability in `probs`.
    prob: Vec<u32>,
    /// The distinct outcome probabilities.
    probs: super::values::Interner,
    /// The code of each choice's action in `actions`.
    action_code: Vec<u32>,
    /// The distinct actions.
    actions: super::values::Interner<crate::smdp::ActionId>,
    /// The numbers 0..(most choices of a state), each its own code.
    positions: super::values::Interner<u32>,
}

impl FlatModel {
    fn new(smdp: &Smdp) -> Self {
        let mut m = FlatModel {
            choice_start: vec![0],
            action: Vec::new(),
            out_start: vec![0],
            target: Vec::new(),
            prob: Vec::new(),
            probs: Default::default(),
            action_code: Vec::new(),
            actions: Default::default(),
            positions: Default::default(),
        };
        for cs in &smdp.choices {
            for (ci, c) in cs.iter().enumerate() {
                m.action.push(c.action.0);
                let code = m.actions.code(c.action);
                m.action_code.push(code);
                m.positions.code(ci as u32);
                for o in &c.outcomes {
                    m.target.push(o.target.0);
                    let code = m.probs.code(o.prob);
                    m.prob.push(code);
                }
                m.out_start.push(to_u32(m.target.len()));
            }
            m.choice_start.push(to_u32(m.action.len()));
        }
        m
    }
    fn choices(&self, s: u32) -> std::ops::Range<usize> {
        self.choice_start[s as usize] as usize..self.choice_start[s as usize + 1] as usize
    }
    fn outcomes(&self, c: usize) -> std::ops::Range<usize> {
        self.out_start[c] as usize..self.out_start[c + 1] as usize
    }
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).expect("product too large for u32 indices (more than 4·10⁹ entries)")
}

/// Default bound on the transitions of S × F that the analyses will build: about
/// 43 bytes each at peak (robot100, K = 20: 35 M transitions, 1.5 GB), so ~4.3 GB.
/// `KOBUCHI_MAX_TRANSITIONS` overrides it; the CSR layout never allows more than 2^32.
pub(crate) const MAX_PRODUCT_TRANSITIONS: u64 = 100_000_000;

/// Refuses, with an input error naming the sizes, a product S × F whose transitions
/// exceed [`MAX_PRODUCT_TRANSITIONS`] (or `KOBUCHI_MAX_TRANSITIONS`), so a too large
/// model ends with a message rather than an aborted allocation. This is the bound for
/// [`full`]; the reachable product counts only itself ([`reachable_within`]).
pub(crate) fn check_size(smdp: &Smdp, d: &Dkcba) -> crate::Result<()> {
    let outcomes: u64 = smdp
        .choices
        .iter()
        .flatten()
        .map(|c| c.outcomes.len() as u64)
        .sum();
    let entries = outcomes as u128 * d.num_states() as u128;
    let limit = transition_limit();
    if entries > limit as u128 {
        return Err(crate::Error::Input(format!(
            "the product S × F would have {entries} transitions ({} model states × {} automaton states), more than the limit of {limit}; try --product reachable, which builds only the part reachable from the initial state (or set KOBUCHI_MAX_TRANSITIONS to raise the limit, up to 2^32 - 1)",
            smdp.num_states(),
            d.num_states()
        )));
    }
    Ok(())
}

/// The size check for a product of kind `kind`: [`check_size`] for the full product
/// (nothing built: `None`); for the reachable one an exploration by [`reachable_within`]
/// against [`transition_limit`] (only the reachable part counts), whose product is
/// returned so that the analysis need not build it again.
pub(crate) fn check_size_for(
    smdp: &Smdp,
    d: &Dkcba,
    kind: super::ProductKind,
) -> crate::Result<Option<Product>> {
    match kind {
        super::ProductKind::Full => check_size(smdp, d).map(|()| None),
        super::ProductKind::Reachable => reachable_within(smdp, d, transition_limit()).map(Some),
    }
}

/// The full product S × F: state `i` is (`i / |F|`, `i % |F|`), i.e. `s * |F| + q`.
///
/// Every array position is known in advance (state `s·|F|+q` repeats the layout of
/// model state `s`), so the model states are filled in parallel (rayon) into disjoint
/// slices; the result does not depend on the number of threads.
pub fn full(smdp: &Smdp, d: &Dkcba) -> Product {
    use rayon::prelude::*;
    let nf = d.num_states();
    let ns = smdp.num_states();
    let step = AutStep::new(smdp, d);
    let m = FlatModel::new(smdp);
    let n = ns * nf;
    let total_choices = m.action.len() * nf;
    let total_succ = m.target.len() * nf;
    to_u32(total_succ);
    to_u32(n);
    let mut model_state = vec![0u32; n];
    let mut aut_state = vec![0u32; n];
    let mut choice_start = vec![0u32; n + 1];
    let mut choice_action = vec![crate::smdp::ActionId(0); total_choices];
    let mut choice_model = vec![0u32; total_choices];
    let mut succ_start = vec![0u32; total_choices + 1];
    let mut succ_target = vec![ProdState(0); total_succ];
    // One chunk of every array per model state.
    let mut chunks = Vec::with_capacity(ns);
    {
        let (mut ms, mut aq, mut cs) = (
            &mut model_state[..],
            &mut aut_state[..],
            &mut choice_start[..n],
        );
        let (mut ca, mut cm, mut ss) = (
            &mut choice_action[..],
            &mut choice_model[..],
            &mut succ_start[..total_choices],
        );
        let mut st = &mut succ_target[..];
        for s in 0..ns as u32 {
            let cr = m.choices(s);
            let nc = cr.len() * nf;
            let no = (m.out_start[cr.end] - m.out_start[cr.start]) as usize * nf;
            let (a, r) = std::mem::take(&mut ms).split_at_mut(nf);
            ms = r;
            let (b, r) = std::mem::take(&mut aq).split_at_mut(nf);
            aq = r;
            let (c, r) = std::mem::take(&mut cs).split_at_mut(nf);
            cs = r;
            let (e, r) = std::mem::take(&mut ca).split_at_mut(nc);
            ca = r;
            let (f, r) = std::mem::take(&mut cm).split_at_mut(nc);
            cm = r;
            let (g, r) = std::mem::take(&mut ss).split_at_mut(nc);
            ss = r;
            let (h, r) = std::mem::take(&mut st).split_at_mut(no);
            st = r;
            chunks.push((s, a, b, c, e, f, g, h));
        }
    }
    let nf32 = nf as u32;
    let progress = progress::start(progress::Task::Product, Some(ns as u64));
    chunks
        .into_par_iter()
        .for_each(|(s, ms, aq, cs, ca, cm, ss, st)| {
            if s as usize % PROGRESS_EVERY == PROGRESS_EVERY - 1 {
                progress.add(PROGRESS_EVERY as u64);
            }
            let cr = m.choices(s);
            let nc = cr.len();
            let first_out = m.out_start[cr.start] as usize;
            let no = m.out_start[cr.end] as usize - first_out;
            let c_base = cr.start * nf;
            let e_base = first_out * nf;
            for q in 0..nf {
                ms[q] = s;
                aq[q] = q as u32;
                cs[q] = (c_base + q * nc) as u32;
                for (ci, c) in cr.clone().enumerate() {
                    let lc = q * nc + ci;
                    ca[lc] = crate::smdp::ActionId(m.action[c]);
                    cm[lc] = ci as u32;
                    let off = m.out_start[c] as usize - first_out;
                    ss[lc] = (e_base + q * no + off) as u32;
                    for (oi, o) in m.outcomes(c).enumerate() {
                        let le = q * no + off + oi;
                        let t = m.target[o];
                        st[le] = ProdState(t * nf32 + step.step(q as u32, t));
                    }
                }
            }
        });
    choice_start[n] = total_choices as u32;
    succ_start[total_choices] = total_succ as u32;
    // State s·|F| + q repeats model state s's outcomes, q = 0..|F|.
    let mut succ_prob = m.probs.clone().entries(total_succ);
    for s in 0..ns as u32 {
        let cr = m.choices(s);
        let outs = m.out_start[cr.start] as usize..m.out_start[cr.end] as usize;
        for _ in 0..nf {
            for o in outs.clone() {
                succ_prob.push_code(m.prob[o]);
            }
        }
    }
    progress.finish(ns as u64, Some(size(n, total_succ)));
    let initial_states = smdp
        .initial_states
        .iter()
        .map(|s| ProdState(s.0 * nf32 + step.step(d.initial.0, s.0)))
        .collect();
    Product {
        num_aut_states: nf32,
        aut_sink: d.sink.0,
        model_state: model_state.into(),
        aut_state: aut_state.into(),
        initial_states,
        choice_start,
        choice_action: choice_action.into(),
        choice_model: choice_model.into(),
        succ_start,
        succ_target,
        succ_prob,
    }
}

/// The transition limit in force: `KOBUCHI_MAX_TRANSITIONS` if set (and a number),
/// else [`MAX_PRODUCT_TRANSITIONS`]; never more than 2^32 − 1 (the CSR index width).
pub fn transition_limit() -> u64 {
    std::env::var("KOBUCHI_MAX_TRANSITIONS")
        .ok()
        .and_then(|v| v.trim().parse::<u64>().ok())
        .unwrap_or(MAX_PRODUCT_TRANSITIONS)
        .min(u32::MAX as u64)
}

/// The part of S × F reachable from the pairs (s_I, δ(F_I, L(s_I))) of the model's
/// initial states s_I, numbered in BFS order (states 0, 1, … are the initial states,
/// in the model's order); choices and successors in model order.
///
/// Panics only past 2^32 entries; callers facing user input use [`reachable_within`].
pub fn reachable(smdp: &Smdp, d: &Dkcba) -> Product {
    match explore(smdp, d, u32::MAX as u64, DENSE_INDEX_MAX) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

/// [`reachable`], explored on the fly: only the reachable part's own transitions count
/// against `limit` (see [`transition_limit`]), so a product whose S × F is far beyond
/// the limit is analysed as long as its reachable part is not. Exceeding the limit is an
/// input error naming it (the exploration stops there, before allocating more).
pub fn reachable_within(smdp: &Smdp, d: &Dkcba, limit: u64) -> crate::Result<Product> {
    explore(smdp, d, limit.min(u32::MAX as u64), DENSE_INDEX_MAX)
}

/// Largest |S|·|F| for which the (s, q) → index map is a dense array (4 bytes per pair
/// of S × F, 256 MB here); beyond it a hash map over the reachable pairs only.
const DENSE_INDEX_MAX: usize = 1 << 26;

/// The (s·|F| + q) → product index map of the exploration.
enum Index {
    Dense(Vec<u32>),
    Hashed(std::collections::HashMap<u64, u32, std::hash::BuildHasherDefault<MulHasher>>),
}

/// A multiplicative hasher for the `u64` keys of [`Index`] (keys are distinct integers;
/// no adversary chooses them).
#[derive(Default)]
struct MulHasher(u64);

impl std::hash::Hasher for MulHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0 ^ x)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .rotate_left(29);
    }
}

impl Index {
    fn new(pairs: usize, dense_max: usize) -> Index {
        if pairs <= dense_max {
            Index::Dense(vec![u32::MAX; pairs])
        } else {
            Index::Hashed(Default::default())
        }
    }
    /// The index of `key`, or `fresh` (which is then recorded) if it has none yet.
    #[inline]
    fn get_or_insert(&mut self, key: u64, fresh: u32) -> (u32, bool) {
        match self {
            Index::Dense(v) => {
                let slot = &mut v[key as usize];
                if *slot == u32::MAX {
                    *slot = fresh;
                    (fresh, true)
                } else {
                    (*slot, false)
                }
            }
            Index::Hashed(h) => {
                let mut new = false;
                let i = *h.entry(key).or_insert_with(|| {
                    new = true;
                    fresh
                });
                (i, new)
            }
        }
    }
}

fn explore(smdp: &Smdp, d: &Dkcba, limit: u64, dense_max: usize) -> crate::Result<Product> {
    let nf = d.num_states();
    let nf64 = nf as u64;
    let step = AutStep::new(smdp, d);
    let m = FlatModel::new(smdp);
    let mut index = Index::new(smdp.num_states().saturating_mul(nf), dense_max);
    let mut p = Product {
        num_aut_states: nf as u32,
        aut_sink: d.sink.0,
        model_state: Default::default(),
        aut_state: Default::default(),
        initial_states: Vec::with_capacity(smdp.initial_states.len()),
        choice_start: vec![0],
        choice_action: m.actions.clone().entries(0),
        choice_model: m.positions.clone().entries(0),
        succ_start: vec![0],
        succ_target: Vec::new(),
        succ_prob: m.probs.clone().entries(0),
    };
    for s0 in &smdp.initial_states {
        let q0 = step.step(d.initial.0, s0.0);
        let fresh = p.model_state.len() as u32;
        let (i, new) = index.get_or_insert(s0.0 as u64 * nf64 + q0 as u64, fresh);
        if new {
            p.model_state.push(s0.0);
            p.aut_state.push(q0);
        }
        p.initial_states.push(ProdState(i));
    }
    let mut head = ProdState(0);
    let progress = progress::start(progress::Task::Product, None);
    while head.index() < p.model_state.len() {
        let (s, q) = (p.model_state[head], p.aut_state[head]);
        head.0 += 1;
        if head.index().is_multiple_of(PROGRESS_EVERY) {
            let found = size(p.model_state.len(), p.succ_target.len());
            progress.set(head.index() as u64, Some(found));
        }
        let cr = m.choices(s);
        let adding = (m.out_start[cr.end] - m.out_start[cr.start]) as u64;
        if p.succ_target.len() as u64 + adding > limit {
            return Err(crate::Error::Input(format!(
                "the reachable product has more than {limit} transitions (the limit; {} states explored so far, {} model states × {nf} automaton states in S × F); set KOBUCHI_MAX_TRANSITIONS to raise it, up to 2^32 - 1",
                p.model_state.len(),
                smdp.num_states(),
            )));
        }
        for (ci, c) in cr.enumerate() {
            // Position ci has code ci (the positions were interned in order).
            p.choice_action.push_code(m.action_code[c]);
            p.choice_model.push_code(ci as u32);
            for o in m.outcomes(c) {
                let t = m.target[o];
                let q2 = step.step(q, t);
                let fresh = p.model_state.len() as u32;
                let (i, new) = index.get_or_insert(t as u64 * nf64 + q2 as u64, fresh);
                if new {
                    p.model_state.push(t);
                    p.aut_state.push(q2);
                }
                p.succ_target.push(ProdState(i));
                p.succ_prob.push_code(m.prob[o]);
            }
            p.succ_start.push(p.succ_target.len() as u32);
        }
        p.choice_start.push(p.choice_action.len() as u32);
    }
    let found = size(p.model_state.len(), p.succ_target.len());
    progress.finish(p.model_state.len() as u64, Some(found));
    p.succ_prob.shrink_to_fit();
    p.choice_action.shrink_to_fit();
    p.choice_model.shrink_to_fit();
    Ok(p)
}

/// Product states (or model states of the full product) between two progress reports.
const PROGRESS_EVERY: usize = 4096;

/// A product's size as progress reports it.
fn size(states: usize, transitions: usize) -> progress::Detail {
    progress::Detail::Size {
        states: states as u64,
        transitions: transitions as u64,
    }
}

/// The product of `kind`.
pub fn build(smdp: &Smdp, d: &Dkcba, kind: super::ProductKind) -> Product {
    match kind {
        super::ProductKind::Full => full(smdp, d),
        super::ProductKind::Reachable => reachable(smdp, d),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot_phi(n: u32, k: u32) -> (Smdp, Dkcba) {
        let phi = crate::ltl::parse::parse(crate::smdp::grid::PHI_EX).expect("φ_ex");
        let d = crate::automata::pipeline::translate(&phi, k)
            .expect("det(B,K)")
            .dkcba;
        (crate::smdp::grid::robot(n), d)
    }

    /// A full product far beyond the limit whose reachable part fits: the limit counts
    /// only the explored transitions, it is exact (limit = size passes, size − 1 fails),
    /// and the result is the reachable product of [`reachable`].
    #[test]
    fn reachable_within_counts_only_the_reachable_part() {
        let (m, d) = robot_phi(6, 12);
        let r = reachable(&m, &d);
        let n = r.num_transitions() as u64;
        let full_size = full(&m, &d).num_transitions() as u64;
        assert!(full_size > 4 * n, "full {full_size}, reachable {n}");
        assert_eq!(reachable_within(&m, &d, n).expect("fits"), r);
        let e = reachable_within(&m, &d, n - 1).expect_err("one too many");
        assert!(e.to_string().contains("KOBUCHI_MAX_TRANSITIONS"), "{e}");
        assert!(reachable_within(&m, &d, full_size).is_ok());
    }

    /// The hashed (s, q) index used for huge S × F builds the same product as the dense
    /// one.
    #[test]
    fn hashed_index_builds_the_same_product() {
        for (n, k) in [(5, 20), (6, 12), (3, 2)] {
            let (m, d) = robot_phi(n, k);
            let dense = explore(&m, &d, u64::MAX, usize::MAX).expect("dense");
            let hashed = explore(&m, &d, u64::MAX, 0).expect("hashed");
            assert_eq!(dense, hashed, "robot{n}, K = {k}");
        }
    }
}
