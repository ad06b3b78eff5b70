//! Why a result is empty or zero: when W is empty, or the initial product state lies
//! outside W (Pr_max < 1, possibly 0), the least K up to a bound whose W is not empty
//! ([`super::sweep::least_k_nonempty_winning`]) and a witness — a path from the initial
//! product state into the rejecting sink Acc⊗ (det(B,K)'s counters overflow) that has
//! positive probability under every policy when one exists (each step is a successor
//! of every action of its state), else under π*. Its final stretch, when it returns
//! to a model state, is reported as the cycle that drives the counters up.
//! Rendered by `report::check` (docs/exact.md, "Explanations").

use super::analysis::Analysis;
use super::sweep::least_k_nonempty_winning;
use crate::automata::nba::Nba;
use crate::product::{ProdChoice, ProdState, Product, StateVec};
use crate::smdp::Smdp;
use std::collections::HashMap;

/// Why an explanation was made (several may hold).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reasons {
    /// W is empty.
    pub empty_winning: bool,
    /// The initial product state is outside W.
    pub initial_outside_winning: bool,
    /// Pr_max at the initial product state is 0.
    pub zero_probability: bool,
}

/// The least K with W ≠ ∅, searched in `from..=bound`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LeastK {
    /// The smallest K searched (the analysed K + 1).
    pub from: u32,
    /// The largest K searched.
    pub bound: u32,
    /// The least K in `from..=bound` whose W is not empty, if any.
    pub k: Option<u32>,
    /// Why the search could not run (a product too large for some K), if so.
    pub stopped: Option<String>,
}

/// Under which policies the witness path has positive probability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// Every policy: each step's target is a successor of every action of its state.
    EveryPolicy,
    /// The optimal policy π* (no path is forced under every policy).
    OptimalPolicy,
}

/// One step of a witness: from `path[i]` to `path[i + 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// π*'s choice ([`Scope::OptimalPolicy`]); `None`: any action.
    pub choice: Option<ProdChoice>,
    /// The step's probability: its minimum over the actions of the state
    /// ([`Scope::EveryPolicy`]) or under π*'s action.
    pub prob: f64,
}

/// The cycle at the end of a witness: `path[start..start + len]` traversed `repeats`
/// times, ending where it began (on model states).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cycle {
    /// Index in the path of the cycle's first state.
    pub start: usize,
    /// Steps per traversal.
    pub len: usize,
    /// Traversals in the path.
    pub repeats: usize,
}

/// A path into Acc⊗ with positive probability.
#[derive(Clone, Debug, PartialEq)]
pub struct Witness {
    /// Under which policies it has positive probability.
    pub scope: Scope,
    /// Product states, from the initial one to a rejecting one.
    pub path: Vec<ProdState>,
    /// `steps[i]` leads from `path[i]` to `path[i + 1]`.
    pub steps: Vec<Step>,
    /// The product of the step probabilities (a lower bound over every policy in
    /// [`Scope::EveryPolicy`]).
    pub probability: f64,
    /// The repeated model-state cycle the path ends with, if it ends with one.
    pub cycle: Option<Cycle>,
}

/// Why the analysis came out empty or below 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    /// What is explained.
    pub reasons: Reasons,
    /// The least K with W ≠ ∅ (only when W is empty).
    pub least_k: Option<LeastK>,
    /// A path into Acc⊗ (absent when the initial state is in W).
    pub witness: Option<Witness>,
}

/// The default bound of the least-K search at `k`: 2K (at least K + 1, at most
/// [`crate::automata::counting::MAX_K`]).
pub(crate) fn default_bound(k: u32) -> u32 {
    k.saturating_mul(2)
        .max(k.saturating_add(1))
        .min(crate::automata::counting::MAX_K)
}

/// The explanation of `a` (the analysis of `smdp` with det(`nba`, K)), or `None` when
/// W is not empty and the initial product state is in it. The least-K search runs up
/// to `bound` (nothing is searched when `bound` ≤ K).
pub(crate) fn explain(
    smdp: &Smdp,
    nba: &Nba,
    k: u32,
    a: &Analysis,
    bound: u32,
) -> Option<Explanation> {
    let p = &a.product;
    let init = p.initial();
    let reasons = Reasons {
        empty_winning: a.winning.states.is_clear(),
        initial_outside_winning: !a.winning.states.contains(init.index()),
        zero_probability: a.reach.values[init] == 0.0,
    };
    if !reasons.empty_winning && !reasons.initial_outside_winning {
        return None;
    }
    let least_k = reasons.empty_winning.then(|| {
        let from = k.saturating_add(1);
        let (found, stopped) = if from > bound {
            (None, None)
        } else {
            match least_k_nonempty_winning(smdp, nba, from, bound, a.kind) {
                Ok(found) => (found, None),
                Err(e) => (None, Some(e.to_string())),
            }
        };
        LeastK {
            from,
            bound,
            k: found,
            stopped,
        }
    });
    let witness = reasons
        .initial_outside_winning
        .then(|| witness(a))
        .flatten();
    Some(Explanation {
        reasons,
        least_k,
        witness,
    })
}

/// The shortest forced path into Acc⊗ (every policy), else the shortest under π*.
fn witness(a: &Analysis) -> Option<Witness> {
    let p = &a.product;
    let forced = shortest_to_sink(p, |s| forced_steps(p, s));
    let (scope, (path, steps)) = match forced {
        Some(found) => (Scope::EveryPolicy, found),
        None => (
            Scope::OptimalPolicy,
            shortest_to_sink(p, |s| {
                let Some(c) = a.policy.choice(s.index()).map(ProdChoice) else {
                    return Vec::new();
                };
                merged(p, c)
                    .into_iter()
                    .map(|(t, prob)| {
                        (
                            t,
                            Step {
                                choice: Some(c),
                                prob,
                            },
                        )
                    })
                    .collect()
            })?,
        ),
    };
    let probability = steps.iter().map(|s| s.prob).product();
    let cycle = final_cycle(p, &path);
    Some(Witness {
        scope,
        path,
        steps,
        probability,
        cycle,
    })
}

/// The successors of choice `c` with their probabilities, outcomes onto one product
/// state summed, in first-seen order.
fn merged(p: &Product, c: ProdChoice) -> Vec<(ProdState, f64)> {
    let mut out: Vec<(ProdState, f64)> = Vec::new();
    for (t, prob) in p.succ_pairs(c) {
        if prob <= 0.0 {
            continue;
        }
        match out.iter_mut().find(|(u, _)| *u == t) {
            Some((_, q)) => *q += prob,
            None => out.push((t, prob)),
        }
    }
    out
}

/// The states every choice of `s` reaches with positive probability, with the least
/// such probability over the choices (none when `s` has no choice).
fn forced_steps(p: &Product, s: ProdState) -> Vec<(ProdState, Step)> {
    let mut choices = p.choices(s);
    let Some(first) = choices.next() else {
        return Vec::new();
    };
    let mut common: Vec<(ProdState, f64)> = merged(p, first);
    for c in choices {
        let succ: HashMap<ProdState, f64> = merged(p, c).into_iter().collect();
        common.retain_mut(|(t, prob)| match succ.get(t) {
            Some(&q) => {
                *prob = prob.min(q);
                true
            }
            None => false,
        });
    }
    common
        .into_iter()
        .map(|(t, prob)| (t, Step { choice: None, prob }))
        .collect()
}

/// Breadth-first search from the initial state along `next` to the nearest rejecting
/// state: the path and its steps. Only the parent of each state is kept (4 bytes per
/// product state); a step is found again on the way back as the first entry of
/// `next(parent)` into the state, the entry that discovered it.
fn shortest_to_sink(
    p: &Product,
    next: impl Fn(ProdState) -> Vec<(ProdState, Step)>,
) -> Option<(Vec<ProdState>, Vec<Step>)> {
    let mut parent: StateVec<u32> = StateVec::filled(u32::MAX, p.num_states());
    let mut queue = std::collections::VecDeque::from([p.initial()]);
    let mut seen = crate::product::StateSet::with_capacity(p.num_states());
    seen.insert(p.initial());
    while let Some(s) = queue.pop_front() {
        if p.is_rejecting(s) {
            let (mut path, mut steps) = (vec![s], Vec::new());
            let mut at = s;
            while parent[at] != u32::MAX {
                let from = ProdState(parent[at]);
                let (_, step) = next(from)
                    .into_iter()
                    .find(|&(t, _)| t == at)
                    .expect("the entry that discovered the state");
                path.push(from);
                steps.push(step);
                at = from;
            }
            path.reverse();
            steps.reverse();
            return Some((path, steps));
        }
        for (t, _) in next(s) {
            if !seen.put(t) {
                parent[t] = s.0;
                queue.push_back(t);
            }
        }
    }
    None
}

/// Longest cycle period [`final_cycle`] looks for.
const MAX_PERIOD: usize = 8;

/// The repeated model-state cycle of `path` covering the most steps (periods up to
/// [`MAX_PERIOD`], the shorter period on ties): `path[start..]` periodic for
/// `len · repeats` steps, at least two traversals or one self-loop.
fn final_cycle(p: &Product, path: &[ProdState]) -> Option<Cycle> {
    let model: Vec<u32> = path.iter().map(|&s| p.model_state[s]).collect();
    let mut best: Option<Cycle> = None;
    for len in 1..=MAX_PERIOD.min(model.len().saturating_sub(1)) {
        // run = consecutive i with model[i] == model[i + len], ending at i.
        let mut run = 0usize;
        for i in 0..model.len() - len {
            run = if model[i] == model[i + len] {
                run + 1
            } else {
                0
            };
            let end_run = i + len + 1 >= model.len() || model[i + 1] != model[i + 1 + len];
            if run == 0 || !end_run {
                continue;
            }
            // path[i + 1 - run ..= i + len] has period len: run + len - 1 steps.
            let repeats = run.div_ceil(len);
            let start = i + 1 - run;
            let better = best.is_none_or(|b| repeats * len > b.repeats * b.len);
            if (repeats >= 2 || len == 1) && better {
                best = Some(Cycle {
                    start,
                    len,
                    repeats,
                });
            }
        }
    }
    best
}
