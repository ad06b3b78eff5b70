//! A policy given by a function of many states at once (a learned controller in
//! Python, a neural network): the states reachable under it are asked for breadth-first,
//! one call per frontier, so a caller across a language boundary is called once per
//! BFS level and never once per state (COOL-MC's "build only what the agent reaches").

use super::ProductPolicy;
use crate::product::{ProdChoice, ProdState, Product};
use fixedbitset::FixedBitSet;

/// One state's answer: a distribution over its product choices (global choice index,
/// probability), or `None` (undefined there).
pub type Answer = Option<Vec<(u32, f64)>>;

/// The policy `decide` defines on the states of `p` reachable under it from the initial
/// state. `decide` gets each BFS frontier (non-rejecting product states, in discovery
/// order) and returns one answer per state, in the same order; rejecting states are
/// never asked (the run has failed there) and stay undefined, and so do states the
/// policy does not reach. Answers are not checked here: callers check the result with
/// [`ProductPolicy::check`]. An error of `decide`, or an answer count that differs from
/// the frontier's (reported as `Err(wrong(got, expected))`), stops the walk.
pub fn explore<E>(
    p: &Product,
    mut decide: impl FnMut(&[u32]) -> Result<Vec<Answer>, E>,
    wrong: impl Fn(usize, usize) -> E,
) -> Result<ProductPolicy, E> {
    let n = p.num_states();
    let mut pol = ProductPolicy::undefined(n);
    let mut seen = FixedBitSet::with_capacity(n);
    let mut frontier: Vec<u32> = Vec::with_capacity(p.initial_states.len());
    for s in &p.initial_states {
        if !seen.put(s.index()) {
            frontier.push(s.0);
        }
    }
    let mut next: Vec<u32> = Vec::new();
    while !frontier.is_empty() {
        frontier.retain(|&s| !p.is_rejecting(ProdState(s)));
        if frontier.is_empty() {
            break;
        }
        let answers = decide(&frontier)?;
        if answers.len() != frontier.len() {
            return Err(wrong(answers.len(), frontier.len()));
        }
        next.clear();
        for (&s, d) in frontier.iter().zip(answers) {
            let range = p.choices(ProdState(s));
            if let Some(d) = &d {
                for &(c, _) in d {
                    // Entries outside the state's choices are left for `check` to name.
                    if !range.contains(ProdChoice(c)) {
                        continue;
                    }
                    for e in p.succs(ProdChoice(c)) {
                        let t = p.succ_target[e];
                        if !seen.put(t.index()) {
                            next.push(t.0);
                        }
                    }
                }
            }
            pol.set(s as usize, d);
        }
        std::mem::swap(&mut frontier, &mut next);
    }
    Ok(pol)
}

/// The product choice of state `s` that takes the model action `action`, if enabled.
pub fn choice_of_action(p: &Product, s: u32, action: u32) -> Option<u32> {
    p.choices(ProdState(s))
        .find(|&c| p.choice_action[c].0 == action)
        .map(|c| c.0)
}
