//! PRODUCT stage: the product SMDP S × det(B,K) (docs/semantics.md: the automaton reads the
//! label of the state being entered; the initial product state of a model initial
//! state s_I is (s_I, δ(F_I, L(s_I))), one per model initial state), in CSR form, full or restricted to its reachable part.
//! Every product state projects back to (model state, automaton state).

pub mod build;
pub(crate) mod ids;
pub mod pred;
pub mod sim;
pub mod values;

pub use ids::{
    ChoiceRange, ChoiceSet, ChoiceVec, IdSet, IdVec, Idx, ProdChoice, ProdState, StateSet, StateVec,
};
pub use pred::Predecessors;
pub use values::{EntryValues, PerEntry};

use crate::ids::IdGroups;
use crate::smdp::{ActionId, StateId};

/// Which product a stage works on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ProductKind {
    /// S × F, state `s·|F| + q` (every automaton state).
    Full,
    /// Only the part reachable from the initial product states (same values there).
    Reachable,
}

impl ProductKind {
    /// `full` or `reachable`, as the CLI and the reports spell it.
    pub fn name(self) -> &'static str {
        match self {
            ProductKind::Full => "full",
            ProductKind::Reachable => "reachable",
        }
    }
}

/// A product SMDP in compressed sparse row form.
///
/// State `i` is the pair (`model_state[i]`, `aut_state[i]`); its choices are
/// `choice_start[i]..choice_start[i+1]`; choice `c` takes action `choice_action[c]`
/// (the model choice `smdp.choices[model_state[i]][choice_model[c]]`) and its
/// successors are `succ_start[c]..succ_start[c+1]`, successor `e` going to
/// `succ_target[e]` with probability `succ_prob[e]`, being outcome
/// `e − succ_start[c]` of the model choice ([`Product::outcome`]; for dwell times and
/// risk). The probabilities are interned ([`EntryValues`]); docs/exact.md, "Memory
/// layout", gives the bytes per state, choice and transition.
#[derive(Clone, Debug, PartialEq)]
pub struct Product {
    /// Number of automaton states |F| (sink included).
    pub num_aut_states: u32,
    /// The automaton's rejecting sink Acc_d; product states on it form Acc⊗.
    pub aut_sink: u32,
    /// Model-state projection of each product state.
    pub model_state: StateVec<u32>,
    /// Automaton-state projection of each product state.
    pub aut_state: StateVec<u32>,
    /// The initial product states, one per model initial state in the model's order
    /// (never empty; the first is the one learning and simulation start from).
    pub initial_states: Vec<ProdState>,
    /// Per state, start of its choices (length = states + 1).
    pub choice_start: Vec<u32>,
    /// Action of each choice (interned: one byte per choice up to 256 actions).
    pub choice_action: values::Interned<ActionId>,
    /// Index of each choice in the model state's choice list (interned likewise).
    pub choice_model: values::Interned<u32>,
    /// Per choice, start of its successors (length = choices + 1).
    pub succ_start: Vec<u32>,
    /// Successor product state of each successor entry.
    pub succ_target: Vec<ProdState>,
    /// Probability of each successor entry.
    pub succ_prob: EntryValues,
}

impl Product {
    /// The first initial product state (that of the model's first initial state s_I).
    pub fn initial(&self) -> ProdState {
        self.initial_states[0]
    }
    /// Number of product states.
    pub fn num_states(&self) -> usize {
        self.model_state.len()
    }
    /// Number of choices (state-action pairs).
    pub fn num_choices(&self) -> usize {
        self.choice_action.len()
    }
    /// Number of successor entries (transitions).
    pub fn num_transitions(&self) -> usize {
        self.succ_target.len()
    }
    /// The product states in order.
    pub fn states(&self) -> impl DoubleEndedIterator<Item = ProdState> + ExactSizeIterator + use<> {
        (0..self.num_states() as u32).map(ProdState)
    }
    /// The choices of state `s`.
    #[inline]
    pub fn choices(&self, s: ProdState) -> ChoiceRange {
        ChoiceRange::new(
            self.choice_start[s.index()],
            self.choice_start[s.index() + 1],
        )
    }
    /// The successor entries of choice `c`.
    #[inline]
    pub fn succs(&self, c: ProdChoice) -> std::ops::Range<usize> {
        self.succ_start[c.index()] as usize..self.succ_start[c.index() + 1] as usize
    }
    /// The (target, probability) pairs of choice `c`.
    #[inline]
    pub fn succ_pairs(&self, c: ProdChoice) -> impl Iterator<Item = (ProdState, f64)> + '_ {
        self.succs(c)
            .map(|e| (self.succ_target[e], self.succ_prob.get(e)))
    }
    /// The index of the model outcome behind successor entry `e` of choice `c`
    /// (both builders keep every outcome, in the model's order).
    #[inline]
    pub fn outcome(&self, c: ProdChoice, e: usize) -> usize {
        e - self.succ_start[c.index()] as usize
    }
    /// The enabled actions as an action mask, row-major (states × `num_actions`, 1 =
    /// enabled), as Gymnasium's masks are.
    pub fn action_mask(&self, num_actions: usize) -> Vec<i8> {
        let mut m = vec![0i8; self.num_states() * num_actions];
        for s in self.states() {
            for c in self.choices(s) {
                m[s.index() * num_actions + self.choice_action[c].0 as usize] = 1;
            }
        }
        m
    }
    /// Whether state `s` is in Acc⊗ (its automaton state is the sink).
    #[inline]
    pub fn is_rejecting(&self, s: ProdState) -> bool {
        self.aut_state[s] == self.aut_sink
    }
    /// States reachable from the initial ones in BFS order (the initial states first,
    /// successors in choice order): the one reachability routine, and a stable order
    /// for listings.
    pub(crate) fn bfs_order(&self) -> Vec<ProdState> {
        let mut seen = StateSet::with_capacity(self.num_states());
        let mut order = Vec::with_capacity(self.initial_states.len());
        for &s in &self.initial_states {
            if !seen.put(s) {
                order.push(s);
            }
        }
        let mut head = 0;
        while head < order.len() {
            let s = order[head];
            head += 1;
            for c in self.choices(s) {
                for &t in &self.succ_target[self.succs(c)] {
                    if !seen.put(t) {
                        order.push(t);
                    }
                }
            }
        }
        order
    }
    /// The set of states reachable from the initial ones.
    pub fn reachable(&self) -> StateSet {
        let mut seen = StateSet::with_capacity(self.num_states());
        for s in self.bfs_order() {
            seen.insert(s);
        }
        seen
    }
    /// The state owning each choice (the inverse of `choice_start`).
    pub(crate) fn choice_owner(&self) -> ChoiceVec<ProdState> {
        let mut owner = ChoiceVec::with_capacity(self.num_choices());
        for s in self.states() {
            for _ in self.choices(s) {
                owner.push(s);
            }
        }
        owner
    }
}

/// The product state of a pair (model state, automaton state): per model state its
/// product states sorted by automaton state, searched by bisection. 4 bytes per product
/// state and per model state, where a dense S × F table takes 4 per pair of S × F.
#[derive(Clone, Debug)]
pub struct PairIndex {
    states: IdGroups<StateId, ProdState>,
}

impl PairIndex {
    /// The index of `p`, whose model has `num_model_states` states.
    pub fn new(p: &Product, num_model_states: usize) -> PairIndex {
        let mut states = IdGroups::from_keyed(num_model_states, || {
            p.states().map(|i| (StateId(p.model_state[i]), i))
        });
        for s in states.indices() {
            states[s].sort_unstable_by_key(|&i| p.aut_state[i]);
        }
        PairIndex { states }
    }
    /// The product state (s, q) of `p` (the product this index was made for), if any.
    pub fn get(&self, p: &Product, s: u32, q: u32) -> Option<ProdState> {
        let bucket = self.states.get(StateId(s))?;
        bucket
            .binary_search_by_key(&q, |&i| p.aut_state[i])
            .ok()
            .map(|k| bucket[k])
    }
}
