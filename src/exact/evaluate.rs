//! Exact evaluation of a (randomised) product policy on the Markov chain it induces:
//! Pr(G ¬Acc⊗) from every state with a sound error bound, the discounted risk where
//! the policy keeps the run in W, the gaps to the optimum of [`Analysis`], the states
//! where the policy loses probability (expected visits × local loss), and the most
//! probable path into the rejecting sink (docs/policies.md).

use super::analysis::Analysis;
use crate::ids::IdGroups;
use crate::policy::graph::PolicyGraph;
use crate::policy::{InducedChain, ProductPolicy, Rejecting, UndefinedPolicy};
use crate::product::{ProdChoice, ProdState, Product, StateSet, StateVec};
use fixedbitset::FixedBitSet;

/// Sweep cap of the iterations (the result still carries its bound).
pub(crate) const MAX_SWEEPS: usize = 1_000_000;
/// Local losses below this are rounding noise, not a suboptimal action.
pub(crate) const LOSS_TOLERANCE: f64 = 1e-9;

/// The reverse adjacency of a chain: per state its predecessors with the entry's
/// probability (in increasing predecessor order).
pub(crate) type Reverse = IdGroups<ProdState, (ProdState, f64)>;

fn reverse(p: &Product, chain: &InducedChain) -> Reverse {
    IdGroups::from_keyed(chain.num_states(), || {
        p.states().flat_map(move |s| {
            chain
                .succ(s)
                .map(move |e| (chain.target[e], (s, chain.prob[e])))
        })
    })
}

/// States that can reach `from` in `rev` (reverse chain), `from` included.
fn backward(rev: &Reverse, from: &StateSet) -> (StateSet, Vec<ProdState>) {
    let mut seen = from.clone();
    let mut order: Vec<ProdState> = from.iter().collect();
    let mut head = 0;
    while head < order.len() {
        let t = order[head];
        head += 1;
        for &(s, _) in &rev[t] {
            if !seen.put(s) {
                order.push(s);
            }
        }
    }
    (seen, order)
}

/// The numbers of a policy evaluation, per product state.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Pr(G ¬Acc⊗) under the policy: the midpoint of the bounds.
    pub sat: Vec<f64>,
    /// Sound lower bound.
    pub sat_lower: Vec<f64>,
    /// Sound upper bound.
    pub sat_upper: Vec<f64>,
    /// Gauss–Seidel sweeps of the interval iteration.
    pub sat_iterations: usize,
    /// States from which the policy never leaves W (all reachable states in W, every
    /// chosen action a W_p pair).
    pub stays_in_w: FixedBitSet,
    /// Discounted risk where the run never stops (a superset of `stays_in_w`, which is
    /// where reports show it); NaN elsewhere.
    pub risk: Vec<f64>,
    /// |risk − exact| ≤ this bound (γ_r/(1−γ_r)·residual).
    pub risk_error: f64,
    /// Expected number of visits from the initial state (transient and failing
    /// states; states the run stays in forever are left 0: they lose nothing).
    pub visits: Vec<f64>,
    /// Local probability loss against Pr_max: v*(s) − Σ_c π(c|s) Σ T·v*; 0 where the
    /// policy is undefined and the state is rejecting.
    pub loss: Vec<f64>,
    /// The rule the chain used for states the policy leaves undefined.
    pub undefined: UndefinedPolicy,
}

impl Evaluation {
    /// The largest half-width of the satisfaction intervals.
    pub fn sat_error(&self) -> f64 {
        self.sat_lower
            .iter()
            .zip(&self.sat_upper)
            .map(|(l, u)| (u - l) / 2.0)
            .fold(0.0, f64::max)
    }
}

/// Evaluates `pol` on the analysed product, on the chain [`crate::policy::chain`] builds
/// with the caller's rules for undefined and rejecting states (see there); precisions
/// from the analysis' parameters (`eps_prob`, `eps_eval_risk`, from `problem::Settings`).
/// Errors (only under [`UndefinedPolicy::Error`]) with the first undefined state the
/// run can reach.
pub fn evaluate_policy(
    a: &Analysis,
    pol: &ProductPolicy,
    undefined: UndefinedPolicy,
    rejecting: Rejecting,
) -> Result<Evaluation, ProdState> {
    let chain = crate::policy::chain(&a.product, pol, undefined, rejecting)?;
    Ok(evaluate(a, &chain))
}

/// Evaluates the induced chain `chain` of a policy on the analysed product.
///
/// Pr(G ¬Acc⊗): a rejecting or stopped state fails (value 0); graph precomputation
/// (states that cannot reach a failing one: value 1; states that cannot reach those:
/// value 0), then Gauss–Seidel interval iteration on the rest to a half-width of
/// `eps_prob`. The discounted risk on every state whose run never stops (NaN
/// elsewhere), by Gauss–Seidel to γ_r/(1−γ_r)·residual ≤ `eps_eval_risk`.
pub fn evaluate(a: &Analysis, chain: &InducedChain) -> Evaluation {
    let p = &a.product;
    let pol = &chain.policy;
    let (gamma_r, eps) = (a.params.gamma_r, a.params.eps_prob);
    let n = p.num_states();
    let mut bad = chain.stopped.clone();
    for s in p.states() {
        if p.is_rejecting(s) {
            bad.insert(s);
        }
    }
    let rev = reverse(p, chain);
    let (reach_bad, _) = backward(&rev, &bad);
    let mut safe = StateSet::full(n);
    safe.difference_with(&reach_bad);
    // States that reach a safe state, failing ones left out (they stay at 0).
    let (_, order) = backward(&rev, &safe);
    let mut lower = StateVec::filled(0.0, n);
    let mut upper = StateVec::filled(0.0, n);
    for s in safe.iter() {
        lower[s] = 1.0;
        upper[s] = 1.0;
    }
    let rest: Vec<ProdState> = order
        .into_iter()
        .filter(|&s| !safe.contains(s) && !bad.contains(s))
        .collect();
    for &s in &rest {
        upper[s] = 1.0;
    }
    let mut iterations = 0;
    while !rest.is_empty() && iterations < MAX_SWEEPS {
        iterations += 1;
        let (mut width, mut changed): (f64, bool) = (0.0, false);
        for &s in &rest {
            let (mut lo, mut up) = (0.0, 0.0);
            for e in chain.succ(s) {
                let t = chain.target[e];
                lo += chain.prob[e] * lower[t];
                up += chain.prob[e] * upper[t];
            }
            let up = up.min(1.0);
            changed |= lo != lower[s] || up != upper[s];
            lower[s] = lo.max(lower[s]);
            upper[s] = up.min(upper[s]);
            width = width.max(upper[s] - lower[s]);
        }
        if width <= 2.0 * eps || !changed {
            break;
        }
    }
    let sat: Vec<f64> = lower
        .iter()
        .zip(&upper)
        .map(|(l, u)| 0.5 * (l + u))
        .collect();

    // Where the run stays in W: the largest X ⊆ W with every support successor in X.
    let w = &a.winning;
    let mut stays = FixedBitSet::with_capacity(n);
    for s in w.states.ones() {
        if let Some(d) = pol.get(s)
            && d.iter().all(|&(c, _)| w.allows(ProdChoice(c)))
        {
            stays.insert(s);
        }
    }
    shrink_closed(&mut stays, &rev);
    // The risk is defined where the run never stops.
    let mut defined = FixedBitSet::with_capacity(n);
    defined.insert_range(..);
    defined.difference_with(chain.stopped.bits());
    shrink_closed(&mut defined, &rev);
    let (risk, risk_error) = policy_risk(a, pol, &defined, gamma_r, a.params.eps_eval_risk);

    // Local loss against Pr_max, and expected visits from the initial state.
    let vstar = &a.reach.values;
    let loss: Vec<f64> = p
        .states()
        .map(|s| {
            if p.is_rejecting(s) {
                return 0.0;
            }
            let next: f64 = pol
                .entries(s.index())
                .iter()
                .map(|&(c, pc)| {
                    pc * p
                        .succ_pairs(ProdChoice(c))
                        .map(|(t, pr)| pr * vstar[t])
                        .sum::<f64>()
                })
                .sum();
            (vstar[s] - next).max(0.0)
        })
        .collect();
    let visits = super::visits::expected_visits(p, chain, &rev, &safe, &bad);
    Evaluation {
        sat,
        sat_lower: lower.into_raw(),
        sat_upper: upper.into_raw(),
        sat_iterations: iterations,
        stays_in_w: stays,
        risk,
        risk_error,
        visits,
        loss,
        undefined: chain.undefined,
    }
}

/// Removes from `set` every state with a chain successor outside it, to the fixpoint.
fn shrink_closed(set: &mut FixedBitSet, rev: &Reverse) {
    let mut dropped: Vec<ProdState> = rev
        .indices()
        .filter(|&s| !set.contains(s.index()))
        .collect();
    while let Some(t) = dropped.pop() {
        for &(s, _) in &rev[t] {
            if set.contains(s.index()) {
                set.set(s.index(), false);
                dropped.push(s);
            }
        }
    }
}

/// The discounted risk of `pol` on `members` (closed under the chain), NaN elsewhere,
/// by in-place Gauss–Seidel (the sweep operator is a γ_r-contraction in the sup norm,
/// so γ_r/(1−γ_r)·residual bounds the error); with that bound.
fn policy_risk(
    a: &Analysis,
    pol: &ProductPolicy,
    members: &FixedBitSet,
    gamma_r: f64,
    eps_risk: f64,
) -> (Vec<f64>, f64) {
    let p = &a.product;
    let members: Vec<usize> = members.ones().collect();
    let mut risk = vec![f64::NAN; p.num_states()];
    for &s in &members {
        risk[s] = 0.0;
    }
    let factor = gamma_r / (1.0 - gamma_r);
    let mut residual = if members.is_empty() {
        0.0
    } else {
        f64::INFINITY
    };
    let mut sweeps = 0;
    while !members.is_empty() && sweeps < MAX_SWEEPS {
        sweeps += 1;
        residual = 0.0;
        let mut scale: f64 = 1.0;
        for &s in &members {
            let x: f64 = pol
                .entries(s)
                .iter()
                .map(|&(c, pc)| {
                    pc * p
                        .succs(ProdChoice(c))
                        .map(|e| {
                            p.succ_prob[e]
                                * (a.succ_risk[e] + gamma_r * risk[p.succ_target[e].index()])
                        })
                        .sum::<f64>()
                })
                .sum();
            residual = residual.max((x - risk[s]).abs());
            scale = scale.max(x.abs());
            risk[s] = x;
        }
        if factor * residual <= eps_risk || residual <= 4.0 * f64::EPSILON * scale {
            break;
        }
    }
    (risk, factor * residual)
}

/// The most probable finite path under `pol` from the initial state into Acc⊗: the
/// product states, the choice taken out of each but the last, and the step
/// probabilities. petgraph's A* with a zero estimate (Dijkstra) on −ln p over
/// [`PolicyGraph`], the product under `pol` without a copy; each step takes the most
/// probable edge between its two states. Where several paths are equally probable,
/// which one is returned is petgraph's choice.
pub fn witness(
    p: &Product,
    pol: &ProductPolicy,
) -> Option<(Vec<ProdState>, Vec<ProdChoice>, Vec<f64>)> {
    use petgraph::visit::IntoEdges;
    let g = PolicyGraph::new(p, pol);
    let (_, states) = petgraph::algo::astar(
        g,
        p.initial().0,
        |s| p.is_rejecting(ProdState(s)),
        |e| -e.prob.ln(),
        |_| 0.0,
    )?;
    let (mut choices, mut probs) = (Vec::new(), Vec::new());
    for w in states.windows(2) {
        let best = g
            .edges(w[0])
            .filter(|e| e.target == w[1])
            .reduce(|a, b| if b.prob > a.prob { b } else { a })
            .expect("A*'s path follows edges");
        choices.push(ProdChoice(best.choice));
        probs.push(best.prob);
    }
    Some((states.into_iter().map(ProdState).collect(), choices, probs))
}
