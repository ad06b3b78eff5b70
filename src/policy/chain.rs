//! The Markov chain a [`ProductPolicy`] induces on a [`Product`]: the one builder behind
//! the exact evaluation (`exact::evaluate`), `export --policy` and the scheduler export.
//!
//! Per product state one merged distribution Σ_c π(c|s)·T(·|c) over product states (CSR,
//! `u32` targets, entries sorted by target). Two rules, both chosen by the caller, say
//! what happens where the policy gives no distribution:
//!
//! - [`UndefinedPolicy`] for a state the policy leaves undefined: a located error
//!   (`Error`, only for states reachable from the initial state: others are
//!   [stopped](InducedChain::stopped)), the uniform distribution over its choices
//!   (`Uniform`), no successors (`Absorbing`: the run stops there), or its first
//!   choice (`FirstChoice`, what the π* chain export has always written);
//! - [`Rejecting`] for a rejecting state (in Acc⊗): the run stops there (`Stop`), or
//!   its distribution (the policy's, or per the undefined rule) is followed (`Follow`).
//!
//! A stopped state has no successor entries. The evaluator counts a run that stops as
//! a violation (Pr(G ¬Acc⊗) = 0 there, a sound lower bound); an exchange format, which
//! needs a distribution per state, writes a stopped state as a self-loop.

use super::ProductPolicy;
use crate::ids::Offsets;
use crate::product::{ProdChoice, ProdState, Product, StateSet};

/// What to do at a state the policy leaves undefined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UndefinedPolicy {
    /// A (located) error naming the first such state reachable from the initial state
    /// under the policy (the default of policy files).
    #[default]
    Error,
    /// The uniform distribution over the state's choices.
    Uniform,
    /// No successors: the run stops there (counted as a violation by the evaluator,
    /// a self-loop in exports).
    Absorbing,
    /// The state's first product choice.
    FirstChoice,
}

impl UndefinedPolicy {
    /// The rule's name as reports print it.
    pub(crate) fn name(self) -> &'static str {
        match self {
            UndefinedPolicy::Error => "error",
            UndefinedPolicy::Uniform => "uniform",
            UndefinedPolicy::Absorbing => "absorbing",
            UndefinedPolicy::FirstChoice => "first-choice",
        }
    }
}

/// What to do at a rejecting product state (in Acc⊗).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejecting {
    /// The run has failed: the chain stops there.
    Stop,
    /// Follow the state's distribution like any other state's.
    Follow,
}

impl Rejecting {
    /// The rule's name as reports print it.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Rejecting::Stop => "stopped",
            Rejecting::Follow => "followed",
        }
    }
}

/// The chain a policy induces on a product, over all product states.
#[derive(Clone, Debug)]
pub struct InducedChain {
    /// Entry range of each state.
    pub start: Offsets<ProdState>,
    /// Successor of each entry.
    pub target: Vec<ProdState>,
    /// Probability of each entry.
    pub prob: Vec<f64>,
    /// States without successor entries (rejecting under [`Rejecting::Stop`], or
    /// undefined under [`UndefinedPolicy::Absorbing`] or, unreachable, `Error`).
    pub stopped: StateSet,
    /// The distribution followed at each state not stopped (the policy's, or the one the
    /// undefined rule gave it); `None` at stopped states.
    pub policy: ProductPolicy,
    /// The rule used for undefined states.
    pub undefined: UndefinedPolicy,
}

impl InducedChain {
    /// Number of states (those of the product).
    pub fn num_states(&self) -> usize {
        self.start.len()
    }
    /// The entries of state `s`.
    #[inline]
    pub fn succ(&self, s: ProdState) -> std::ops::Range<usize> {
        self.start.range(s)
    }
    /// The states reachable from `roots` (included), in sorted order.
    pub fn reachable_from(&self, roots: &[ProdState]) -> Vec<ProdState> {
        let mut seen = StateSet::with_capacity(self.num_states());
        let mut stack: Vec<ProdState> = Vec::new();
        for &r in roots {
            if !seen.put(r) {
                stack.push(r);
            }
        }
        while let Some(s) = stack.pop() {
            for e in self.succ(s) {
                let t = self.target[e];
                if !seen.put(t) {
                    stack.push(t);
                }
            }
        }
        seen.iter().collect()
    }
}

/// The chain `pol` induces on `p`, with `undefined` for states `pol` leaves undefined
/// and `rejecting` for rejecting states. Errors (only under [`UndefinedPolicy::Error`])
/// with the first undefined, non-rejecting state reachable from the initial state.
pub fn chain(
    p: &Product,
    pol: &ProductPolicy,
    undefined: UndefinedPolicy,
    rejecting: Rejecting,
) -> Result<InducedChain, ProdState> {
    let n = p.num_states();
    let mut policy = pol.clone();
    if undefined == UndefinedPolicy::Error {
        super::complete(&mut policy, p, UndefinedPolicy::Error)?;
    }
    let mut stopped = StateSet::with_capacity(n);
    for ps in p.states() {
        let s = ps.index();
        if rejecting == Rejecting::Stop && p.is_rejecting(ps) {
            policy.set(s, None);
            stopped.insert(ps);
            continue;
        }
        if policy.is_defined(s) {
            continue;
        }
        let r = p.choices(ps);
        match undefined {
            UndefinedPolicy::Error | UndefinedPolicy::Absorbing => {
                stopped.insert(ps);
            }
            UndefinedPolicy::Uniform => {
                let w = 1.0 / r.len() as f64;
                policy.set(s, Some(r.map(|c| (c.0, w)).collect()));
            }
            UndefinedPolicy::FirstChoice => policy.set_choice(s, r.first().0),
        }
    }
    let mut start = Offsets::with_capacity(n);
    let (mut target, mut prob) = (Vec::new(), Vec::new());
    let mut acc: Vec<(ProdState, f64)> = Vec::new();
    for s in 0..n {
        acc.clear();
        for &(c, pc) in policy.entries(s) {
            for (t, pr) in p.succ_pairs(ProdChoice(c)) {
                acc.push((t, pc * pr));
            }
        }
        acc.sort_by_key(|x| x.0);
        let first = target.len();
        for &(t, x) in &acc {
            if target.len() > first && *target.last().expect("nonempty") == t {
                *prob.last_mut().expect("nonempty") += x;
            } else {
                target.push(t);
                prob.push(x);
            }
        }
        start.close(target.len());
    }
    Ok(InducedChain {
        start,
        target,
        prob,
        stopped,
        policy,
        undefined,
    })
}
