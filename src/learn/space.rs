//! The learner's index of the product S × F: product states `s·|F| + q`, model pairs
//! (s,a) in CSR order, product pairs `mp·|F| + q`, and the automaton step on the label
//! of the state being entered. Built from the simulator's structure and the automaton,
//! never from T.

use crate::automata::AutState;
use crate::automata::dkcba::Dkcba;
use crate::ids::{IdGroups, IdRange, IdSet, IdVec, Idx, id_type, indices};
use crate::smdp::sim::Simulator;
use crate::smdp::{ActionId, StateId};

id_type!(
    /// A product state `s·|F| + q` of a [`Space`].
    Ps
);
id_type!(
    /// A model pair (s, a) of a [`Space`], numbered in CSR order.
    ModelPair
);
id_type!(
    /// A product pair `mp·|F| + q` of a [`Space`].
    ProdPair
);
id_type!(
    /// The key of an observation: a model pair for the shared learner, a product pair
    /// for the paper's.
    PairKey
);

impl From<ModelPair> for PairKey {
    #[inline]
    fn from(mp: ModelPair) -> PairKey {
        PairKey(mp.0)
    }
}

impl From<ProdPair> for PairKey {
    #[inline]
    fn from(pp: ProdPair) -> PairKey {
        PairKey(pp.0)
    }
}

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
    pub mp_start: IdVec<StateId, ModelPair>,
    /// Action of each model pair.
    pub mp_action: IdVec<ModelPair, ActionId>,
    /// Model state of each model pair.
    pub mp_state: IdVec<ModelPair, StateId>,
    /// `step[(s', q)]` = δ(q, L(s')), at the position of the product state (s', q).
    step: IdVec<Ps, u32>,
    /// Preimages: for the product state (s', q'), the q with δ(q, L(s')) = q'.
    pre: IdGroups<Ps, u32>,
    /// Product states the learner may use (all, or the reachable part).
    pub allowed: IdSet<Ps>,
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
        let ps = |s: u32, q: u32| Ps(s * nq + q);
        let mut step = IdVec::filled(0u32, (ns * nq) as usize);
        for s in 0..ns {
            let letter = letter_of_labels(&aut.aps, sim.labels(StateId(s)));
            for q in 0..nq {
                step[ps(s, q)] = aut.step(AutState(q), letter).0;
            }
        }
        let delta = &step;
        let pre = IdGroups::from_keyed(step.len(), || {
            (0..nq).flat_map(move |q| (0..ns).map(move |s| (ps(s, delta[ps(s, q)]), q)))
        });
        let mut mp_start = IdVec::from(vec![ModelPair(0)]);
        let mut mp_action = IdVec::default();
        let mut mp_state = IdVec::default();
        for s in 0..ns {
            for &a in sim.enabled(StateId(s)) {
                mp_action.push(a);
                mp_state.push(StateId(s));
            }
            mp_start.push(ModelPair::new(mp_action.len()));
        }
        let s0 = sim.initial();
        let allowed = IdSet::full(step.len());
        let mut space = Space {
            k: aut.k,
            ns,
            nq,
            sink: aut.sink.0,
            initial: Ps(0),
            mp_start,
            mp_action,
            mp_state,
            step,
            pre,
            allowed,
        };
        space.initial = space.succ(aut.initial.0, s0);
        space
    }
    /// Restricts the usable product states to those `keep` returns true for.
    pub fn restrict(&mut self, keep: impl Fn(u32, u32) -> bool) {
        for ps in indices::<Ps>(self.num_states()) {
            let (s, q) = self.split(ps);
            self.allowed.set(ps, keep(s.0, q));
        }
    }
    /// Number of product states |S|·|F|.
    pub fn num_states(&self) -> usize {
        self.step.len()
    }
    /// Number of model pairs.
    pub fn num_model_pairs(&self) -> usize {
        self.mp_action.len()
    }
    /// The model pairs in order.
    pub fn all_model_pairs(&self) -> IdRange<ModelPair> {
        indices(self.num_model_pairs())
    }
    /// Number of product pairs.
    pub fn num_pairs(&self) -> usize {
        self.mp_action.len() * self.nq as usize
    }
    /// The product state (s, q).
    #[inline]
    pub fn ps(&self, s: StateId, q: u32) -> Ps {
        Ps(s.0 * self.nq + q)
    }
    /// (model state, automaton state) of `ps`.
    #[inline]
    pub fn split(&self, ps: Ps) -> (StateId, u32) {
        (StateId(ps.0 / self.nq), ps.0 % self.nq)
    }
    /// Whether `ps` is in Acc⊗.
    #[inline]
    pub fn rejecting(&self, ps: Ps) -> bool {
        ps.0 % self.nq == self.sink
    }
    /// The model pairs of model state `s`.
    #[inline]
    pub fn model_pairs(&self, s: StateId) -> IdRange<ModelPair> {
        IdRange::new(self.mp_start[s], self.mp_start[StateId(s.0 + 1)])
    }
    /// Product pair of model pair `mp` at automaton state `q`.
    #[inline]
    pub fn pp(&self, mp: ModelPair, q: u32) -> ProdPair {
        ProdPair(mp.0 * self.nq + q)
    }
    /// The observation key of model pair `mp` at automaton state `q`: the model pair
    /// itself when observations are per model pair, else the product pair.
    #[inline]
    pub fn key(&self, per_model_pair: bool, mp: ModelPair, q: u32) -> PairKey {
        if per_model_pair {
            mp.into()
        } else {
            self.pp(mp, q).into()
        }
    }
    /// (model pair, automaton state) of product pair `pp`.
    #[inline]
    pub fn split_pair(&self, pp: ProdPair) -> (ModelPair, u32) {
        (ModelPair(pp.0 / self.nq), pp.0 % self.nq)
    }
    /// Product state of product pair `pp`.
    #[inline]
    pub fn pair_state(&self, pp: ProdPair) -> Ps {
        let (mp, q) = self.split_pair(pp);
        self.ps(self.mp_state[mp], q)
    }
    /// The product successor of automaton state `q` when entering model state `s2`.
    #[inline]
    pub fn succ(&self, q: u32, s2: StateId) -> Ps {
        self.ps(s2, self.step[self.ps(s2, q)])
    }
    /// The q with δ(q, L(s2)) = q2.
    #[inline]
    pub fn pre(&self, s2: StateId, q2: u32) -> &[u32] {
        &self.pre[self.ps(s2, q2)]
    }
}

/// A set of typed indices below a bound with O(1) insert, remove and uniform sampling.
#[derive(Clone, Debug)]
pub struct IndexSet<I> {
    items: Vec<I>,
    pos: IdVec<I, Option<u32>>,
}

impl<I: Idx> IndexSet<I> {
    /// The empty set over 0..n.
    pub fn new(n: usize) -> Self {
        IndexSet {
            items: Vec::new(),
            pos: IdVec::filled(None, n),
        }
    }
    /// Inserts `x`.
    pub fn insert(&mut self, x: I) {
        if self.pos[x].is_none() {
            self.pos[x] = Some(self.items.len() as u32);
            self.items.push(x);
        }
    }
    /// Removes `x`.
    pub fn remove(&mut self, x: I) {
        if let Some(p) = self.pos[x].take() {
            let last = self.items.pop().expect("non-empty");
            if last.index() != x.index() {
                self.items[p as usize] = last;
                self.pos[last] = Some(p);
            }
        }
    }
    /// Whether `x` is in the set.
    pub fn contains(&self, x: I) -> bool {
        self.pos[x].is_some()
    }
    /// The members (in no particular but deterministic order).
    pub fn items(&self) -> &[I] {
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
