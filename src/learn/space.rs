//! The learner's index of the product S × F: product states `s·|F| + q`, model pairs
//! (s,a) in CSR order, product pairs `mp·|F| + q`, and the automaton step on the label
//! of the state being entered. Built from the simulator's structure and the automaton,
//! never from T.

use crate::automata::AutState;
use crate::automata::dkcba::Dkcba;
use crate::smdp::sim::Simulator;
use crate::smdp::{ActionId, StateId};
use fixedbitset::FixedBitSet;

/// Product state index `s·|F| + q`.
pub type Ps = u32;

/// The learner's view of the product's states and pairs.
#[derive(Clone, Debug)]
pub struct Space {
    /// Number of model states.
    pub ns: u32,
    /// Number of automaton states.
    pub nq: u32,
    /// The automaton's sink Acc_d.
    pub sink: u32,
    /// The bound K of det(B, K).
    pub k: u32,
    /// The initial product state (s_I, δ(F_I, L(s_I))).
    pub initial: Ps,
    /// Per model state, start of its model pairs (length ns + 1).
    pub mp_start: Vec<u32>,
    /// Action of each model pair.
    pub mp_action: Vec<ActionId>,
    /// Model state of each model pair.
    pub mp_state: Vec<u32>,
    /// `delta[q·ns + s']` = δ(q, L(s')).
    delta: Vec<u32>,
    /// Preimages: for (s', q'), the q with δ(q, L(s')) = q', CSR over `s'·nq + q'`.
    pre_start: Vec<u32>,
    pre_list: Vec<u32>,
    /// Product states the learner may use (all, or the reachable part).
    pub allowed: FixedBitSet,
}

/// The letter (bitmask over `aps`) of a label set.
pub fn letter_of_labels(aps: &[String], labels: &[String]) -> u64 {
    aps.iter()
        .enumerate()
        .filter(|(_, p)| labels.iter().any(|l| l == *p))
        .fold(0u64, |acc, (i, _)| acc | (1u64 << i))
}

impl Space {
    /// The full space S × F of `sim` and `aut`.
    pub fn new(sim: &impl Simulator, aut: &Dkcba) -> Space {
        let ns = sim.num_states() as u32;
        let nq = aut.num_states() as u32;
        let letters: Vec<u64> = (0..ns)
            .map(|s| letter_of_labels(&aut.aps, sim.labels(StateId(s))))
            .collect();
        let mut delta = vec![0u32; (nq * ns) as usize];
        for q in 0..nq {
            for s in 0..ns {
                delta[(q * ns + s) as usize] = aut.step(AutState(q), letters[s as usize]).0;
            }
        }
        let mut pre_start = vec![0u32; (ns * nq + 1) as usize];
        for q in 0..nq {
            for s in 0..ns {
                let t = delta[(q * ns + s) as usize];
                pre_start[(s * nq + t) as usize + 1] += 1;
            }
        }
        for i in 1..pre_start.len() {
            pre_start[i] += pre_start[i - 1];
        }
        let mut fill = pre_start.clone();
        let mut pre_list = vec![0u32; (ns * nq) as usize];
        for q in 0..nq {
            for s in 0..ns {
                let t = delta[(q * ns + s) as usize];
                let slot = &mut fill[(s * nq + t) as usize];
                pre_list[*slot as usize] = q;
                *slot += 1;
            }
        }
        let mut mp_start = vec![0u32];
        let mut mp_action = Vec::new();
        let mut mp_state = Vec::new();
        for s in 0..ns {
            for &a in sim.enabled(StateId(s)) {
                mp_action.push(a);
                mp_state.push(s);
            }
            mp_start.push(mp_action.len() as u32);
        }
        let s0 = sim.initial().0;
        let q0 = delta[(aut.initial.0 * ns + s0) as usize];
        let mut allowed = FixedBitSet::with_capacity((ns * nq) as usize);
        allowed.insert_range(..);
        Space {
            k: aut.k,
            ns,
            nq,
            sink: aut.sink.0,
            initial: s0 * nq + q0,
            mp_start,
            mp_action,
            mp_state,
            delta,
            pre_start,
            pre_list,
            allowed,
        }
    }
    /// Restricts the usable product states to those `keep` returns true for.
    pub fn restrict(&mut self, keep: impl Fn(u32, u32) -> bool) {
        for ps in 0..self.num_states() as u32 {
            let (s, q) = self.split(ps);
            self.allowed.set(ps as usize, keep(s, q));
        }
    }
    /// Number of product states |S|·|F|.
    pub fn num_states(&self) -> usize {
        (self.ns * self.nq) as usize
    }
    /// Number of model pairs.
    pub fn num_model_pairs(&self) -> usize {
        self.mp_action.len()
    }
    /// Number of product pairs.
    pub fn num_pairs(&self) -> usize {
        self.mp_action.len() * self.nq as usize
    }
    /// The product state (s, q).
    #[inline]
    pub fn ps(&self, s: u32, q: u32) -> Ps {
        s * self.nq + q
    }
    /// (model state, automaton state) of `ps`.
    #[inline]
    pub fn split(&self, ps: Ps) -> (u32, u32) {
        (ps / self.nq, ps % self.nq)
    }
    /// Whether `ps` is in Acc⊗.
    #[inline]
    pub fn rejecting(&self, ps: Ps) -> bool {
        ps % self.nq == self.sink
    }
    /// The model pairs of model state `s`.
    #[inline]
    pub fn model_pairs(&self, s: u32) -> std::ops::Range<u32> {
        self.mp_start[s as usize]..self.mp_start[s as usize + 1]
    }
    /// Product pair of model pair `mp` at automaton state `q`.
    #[inline]
    pub fn pp(&self, mp: u32, q: u32) -> u32 {
        mp * self.nq + q
    }
    /// (model pair, automaton state) of product pair `pp`.
    #[inline]
    pub fn split_pair(&self, pp: u32) -> (u32, u32) {
        (pp / self.nq, pp % self.nq)
    }
    /// Product state of product pair `pp`.
    #[inline]
    pub fn pair_state(&self, pp: u32) -> Ps {
        let (mp, q) = self.split_pair(pp);
        self.ps(self.mp_state[mp as usize], q)
    }
    /// The product successor of automaton state `q` when entering model state `s2`.
    #[inline]
    pub fn succ(&self, q: u32, s2: u32) -> Ps {
        s2 * self.nq + self.delta[(q * self.ns + s2) as usize]
    }
    /// The q with δ(q, L(s2)) = q2.
    #[inline]
    pub fn pre(&self, s2: u32, q2: u32) -> &[u32] {
        let i = (s2 * self.nq + q2) as usize;
        &self.pre_list[self.pre_start[i] as usize..self.pre_start[i + 1] as usize]
    }
}

/// A set of `u32` below a bound with O(1) insert, remove and uniform sampling.
#[derive(Clone, Debug)]
pub struct IndexSet {
    items: Vec<u32>,
    pos: Vec<u32>,
}

impl IndexSet {
    /// The empty set over 0..n.
    pub fn new(n: usize) -> Self {
        IndexSet {
            items: Vec::new(),
            pos: vec![u32::MAX; n],
        }
    }
    /// Inserts `x`.
    pub fn insert(&mut self, x: u32) {
        if self.pos[x as usize] == u32::MAX {
            self.pos[x as usize] = self.items.len() as u32;
            self.items.push(x);
        }
    }
    /// Removes `x`.
    pub fn remove(&mut self, x: u32) {
        let p = self.pos[x as usize];
        if p != u32::MAX {
            let last = *self.items.last().expect("non-empty");
            self.items[p as usize] = last;
            self.pos[last as usize] = p;
            self.items.pop();
            self.pos[x as usize] = u32::MAX;
        }
    }
    /// Whether `x` is in the set.
    pub fn contains(&self, x: u32) -> bool {
        self.pos[x as usize] != u32::MAX
    }
    /// The members (in no particular but deterministic order).
    pub fn items(&self) -> &[u32] {
        &self.items
    }
    /// Number of members.
    pub fn len(&self) -> usize {
        self.items.len()
    }
    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}
