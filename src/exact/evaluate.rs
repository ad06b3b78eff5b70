//! Exact evaluation of a (randomised) product policy on the Markov chain it induces:
//! Pr(G ¬Acc⊗) from every state with a sound error bound, the discounted risk where
//! the policy keeps the run in W, the gaps to the optimum of [`Analysis`], the states
//! where the policy loses probability (expected visits × local loss), and the most
//! probable path into the rejecting sink (docs/policies.md).

use super::analysis::{Analysis, ProductKind};
use crate::automata::dkcba::Dkcba;
use crate::policy::{Coverage, InducedChain, ProductPolicy, Rejecting, UndefinedPolicy};
use crate::product::Product;
use crate::smdp::Smdp;
use fixedbitset::FixedBitSet;
use serde::Serialize;
use std::fmt::Write as _;

/// Sweep cap of the iterations (the result still carries its bound).
pub const MAX_SWEEPS: usize = 1_000_000;
/// Local losses below this are rounding noise, not a suboptimal action.
pub const LOSS_TOLERANCE: f64 = 1e-9;

/// The reverse adjacency of a chain: predecessor lists with the entry's probability.
struct Reverse {
    start: Vec<u32>,
    target: Vec<u32>,
    prob: Vec<f64>,
}

impl Reverse {
    fn of(chain: &InducedChain) -> Reverse {
        let n = chain.num_states();
        let mut start = vec![0u32; n + 1];
        for &t in &chain.target {
            start[t as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut target = vec![0u32; chain.target.len()];
        let mut prob = vec![0.0; chain.target.len()];
        for s in 0..n {
            for e in chain.succ(s) {
                let t = chain.target[e] as usize;
                target[fill[t] as usize] = s as u32;
                prob[fill[t] as usize] = chain.prob[e];
                fill[t] += 1;
            }
        }
        Reverse {
            start,
            target,
            prob,
        }
    }
    fn succ(&self, s: usize) -> std::ops::Range<usize> {
        self.start[s] as usize..self.start[s + 1] as usize
    }
}

/// States that can reach `from` in `rev` (reverse chain), `from` included.
fn backward(rev: &Reverse, from: &FixedBitSet) -> (FixedBitSet, Vec<u32>) {
    let mut seen = from.clone();
    let mut order: Vec<u32> = from.ones().map(|s| s as u32).collect();
    let mut head = 0;
    while head < order.len() {
        let t = order[head] as usize;
        head += 1;
        for e in rev.succ(t) {
            let s = rev.target[e];
            if !seen.put(s as usize) {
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
) -> Result<Evaluation, u32> {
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
    for s in 0..n {
        if p.is_rejecting(s as u32) {
            bad.insert(s);
        }
    }
    let rev = Reverse::of(chain);
    let (reach_bad, _) = backward(&rev, &bad);
    let mut safe = FixedBitSet::with_capacity(n);
    safe.insert_range(..);
    safe.difference_with(&reach_bad);
    // States that reach a safe state, failing ones left out (they stay at 0).
    let (_, order) = backward(&rev, &safe);
    let mut lower = vec![0.0; n];
    let mut upper = vec![0.0; n];
    for s in safe.ones() {
        lower[s] = 1.0;
        upper[s] = 1.0;
    }
    let rest: Vec<u32> = order
        .into_iter()
        .filter(|&s| !safe.contains(s as usize) && !bad.contains(s as usize))
        .collect();
    for &s in &rest {
        upper[s as usize] = 1.0;
    }
    let mut iterations = 0;
    while !rest.is_empty() && iterations < MAX_SWEEPS {
        iterations += 1;
        let (mut width, mut changed): (f64, bool) = (0.0, false);
        for &s in &rest {
            let s = s as usize;
            let (mut lo, mut up) = (0.0, 0.0);
            for e in chain.succ(s) {
                let t = chain.target[e] as usize;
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
            && d.iter().all(|&(c, _)| w.allows(c as usize))
        {
            stays.insert(s);
        }
    }
    shrink_closed(&mut stays, &rev);
    // The risk is defined where the run never stops.
    let mut defined = FixedBitSet::with_capacity(n);
    defined.insert_range(..);
    defined.difference_with(&chain.stopped);
    shrink_closed(&mut defined, &rev);
    let (risk, risk_error) = policy_risk(a, pol, &defined, gamma_r, a.params.eps_eval_risk);

    // Local loss against Pr_max, and expected visits from the initial state.
    let vstar = &a.reach.values;
    let loss: Vec<f64> = (0..n)
        .map(|s| {
            if p.is_rejecting(s as u32) {
                return 0.0;
            }
            let next: f64 = pol
                .entries(s)
                .iter()
                .map(|&(c, pc)| {
                    pc * p
                        .succs(c as usize)
                        .map(|e| p.succ_prob[e] * vstar[p.succ_target[e] as usize])
                        .sum::<f64>()
                })
                .sum();
            (vstar[s] - next).max(0.0)
        })
        .collect();
    let visits = expected_visits(p, chain, &rev, &safe, &bad);
    Evaluation {
        sat,
        sat_lower: lower,
        sat_upper: upper,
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
    let n = set.len();
    let mut dropped: Vec<u32> = (0..n as u32)
        .filter(|&s| !set.contains(s as usize))
        .collect();
    while let Some(t) = dropped.pop() {
        for e in rev.succ(t as usize) {
            let s = rev.target[e] as usize;
            if set.contains(s) {
                set.set(s, false);
                dropped.push(s as u32);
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
                        .succs(c as usize)
                        .map(|e| {
                            p.succ_prob[e]
                                * (a.succ_risk[e] + gamma_r * risk[p.succ_target[e] as usize])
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

/// Expected visits y = e_init + Pᵀy on the states outside `safe` (transient or
/// failing; a failing state, in `bad`, passes nothing on), by Gauss–Seidel in BFS order from the initial state until the relative
/// change is below 1e-14 (a ranking quantity, not a certified one).
fn expected_visits(
    p: &Product,
    chain: &InducedChain,
    rev: &Reverse,
    safe: &FixedBitSet,
    bad: &FixedBitSet,
) -> Vec<f64> {
    let n = p.num_states();
    let mut y = vec![0.0; n];
    let init = p.initial as usize;
    if safe.contains(init) {
        return y;
    }
    let mut seen = FixedBitSet::with_capacity(n);
    let mut order = vec![init];
    seen.insert(init);
    let mut head = 0;
    while head < order.len() {
        let s = order[head];
        head += 1;
        if bad.contains(s) {
            continue;
        }
        for e in chain.succ(s) {
            let t = chain.target[e] as usize;
            if !safe.contains(t) && !seen.put(t) {
                order.push(t);
            }
        }
    }
    for _ in 0..MAX_SWEEPS {
        let mut delta: f64 = 0.0;
        let mut scale: f64 = 1.0;
        for &s in &order {
            let mut x = if s == init { 1.0 } else { 0.0 };
            for e in rev.succ(s) {
                let u = rev.target[e] as usize;
                if !safe.contains(u) && !bad.contains(u) {
                    x += y[u] * rev.prob[e];
                }
            }
            delta = delta.max((x - y[s]).abs());
            scale = scale.max(x);
            y[s] = x;
        }
        if delta <= 1e-14 * scale {
            break;
        }
    }
    y
}

/// The most probable finite path under `pol` from the initial state into Acc⊗
/// (Dijkstra on −ln p over the chosen choices' successor entries): the product
/// states, the choice taken out of each but the last, and the step probabilities.
pub fn witness(p: &Product, pol: &ProductPolicy) -> Option<(Vec<u32>, Vec<u32>, Vec<f64>)> {
    use std::cmp::Ordering;
    use std::collections::BinaryHeap;
    #[derive(PartialEq)]
    struct Item(f64, u32);
    impl Eq for Item {}
    impl PartialOrd for Item {
        fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Item {
        fn cmp(&self, o: &Self) -> Ordering {
            o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
        }
    }
    let n = p.num_states();
    let mut dist = vec![f64::INFINITY; n];
    let mut from: Vec<Option<(u32, u32, f64)>> = vec![None; n];
    let mut heap = BinaryHeap::new();
    dist[p.initial as usize] = 0.0;
    heap.push(Item(0.0, p.initial));
    let mut goal = None;
    while let Some(Item(d, s)) = heap.pop() {
        if d > dist[s as usize] {
            continue;
        }
        if p.is_rejecting(s) {
            goal = Some(s);
            break;
        }
        for &(c, pc) in pol.entries(s as usize) {
            for e in p.succs(c as usize) {
                let step = pc * p.succ_prob[e];
                let t = p.succ_target[e] as usize;
                let nd = d - step.ln();
                if nd < dist[t] {
                    dist[t] = nd;
                    from[t] = Some((s, c, step));
                    heap.push(Item(nd, t as u32));
                }
            }
        }
    }
    let goal = goal?;
    let (mut states, mut choices, mut probs) = (vec![goal], Vec::new(), Vec::new());
    let mut cur = goal;
    while let Some((s, c, pr)) = from[cur as usize] {
        states.push(s);
        choices.push(c);
        probs.push(pr);
        cur = s;
    }
    states.reverse();
    choices.reverse();
    probs.reverse();
    Some((states, choices, probs))
}

// ---------------------------------------------------------------------------------
// The report

/// Significant digits of every probability and risk value the reports print (`check`'s
/// and `evaluate`'s), so that numeric noise below them does not churn snapshots.
pub const DIGITS: usize = 9;

/// `x` rounded to [`DIGITS`] significant digits (so noise below the precision does not
/// churn snapshots).
pub fn round_sig(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{:.*e}", DIGITS - 1, x).parse().unwrap_or(x)
}

/// An error bound rounded to 2 significant digits, for printing.
pub fn round2(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.1e}").parse().unwrap_or(x)
}

/// The evaluation report; field names are the stable JSON interface.
#[derive(Clone, Debug, Serialize)]
pub struct EvaluationReport {
    /// Model name.
    pub model: String,
    /// φ.
    pub formula: String,
    /// K.
    pub k: u32,
    /// `full` or `reachable`.
    pub product: &'static str,
    /// Product states.
    pub product_states: usize,
    /// How the policy file covered the product.
    pub coverage: Coverage,
    /// Product states reachable from the initial state under the policy.
    pub reachable_under_policy: usize,
    /// The initial state's figures.
    pub initial: InitialFigures,
    /// Method and error bounds.
    pub precision: EvalPrecision,
    /// Reachable states where the policy takes an action outside W_p from a W state.
    pub states_leaving_w: usize,
    /// Reachable states where the policy loses probability against Pr_max.
    pub states_not_optimal: usize,
    /// The losing states, by expected visits × local loss (largest first; at most
    /// `top` of them).
    pub losing: Vec<LosingState>,
    /// The most probable path into the rejecting sink, if there is one.
    pub witness: Option<Witness>,
    /// Per reachable state (JSON only; empty unless asked for).
    pub states: Vec<StateFigures>,
}

/// The initial state under the policy and at the optimum.
#[derive(Clone, Debug, Serialize)]
pub struct InitialFigures {
    /// Model state.
    pub state: String,
    /// Automaton state.
    pub memory: String,
    /// Pr(G ¬Acc⊗) under the policy.
    pub sat_prob: f64,
    /// Pr_max.
    pub pr_max: f64,
    /// Pr_max − sat_prob.
    pub gap: f64,
    /// Whether the policy never leaves W from here.
    pub stays_in_winning: bool,
    /// The policy's discounted risk (when it stays in W).
    pub risk: Option<f64>,
    /// The minimal risk (when in W).
    pub min_risk: Option<f64>,
    /// risk − min_risk.
    pub risk_gap: Option<f64>,
}

/// How the numbers were computed, and their bounds.
#[derive(Clone, Debug, Serialize)]
pub struct EvalPrecision {
    /// The method, in words.
    pub method: &'static str,
    /// Bound on |sat_prob − exact| over all states.
    pub sat_prob_error: f64,
    /// Sweeps.
    pub sat_prob_iterations: usize,
    /// Bound on |Pr_max − exact|.
    pub pr_max_error: f64,
    /// Bound on |risk − exact|.
    pub risk_error: f64,
    /// The induced chain's rule for states the policy leaves undefined
    /// (`policy::UndefinedPolicy`, e.g. `absorbing`).
    pub undefined_states: &'static str,
}

/// A state where the policy loses probability or leaves W.
#[derive(Clone, Debug, Serialize)]
pub struct LosingState {
    /// Model state.
    pub state: String,
    /// Automaton state.
    pub memory: String,
    /// The policy's action(s), e.g. `UL` or `UL:0.5 DR:0.5`.
    pub action: String,
    /// Expected visits from the initial state.
    pub visits: f64,
    /// Local loss v*(s) − Σ π T v*.
    pub loss: f64,
    /// visits × loss (these sum to the gap at the initial state).
    pub contribution: f64,
    /// In W but some chosen action is outside W_p.
    pub leaves_winning: bool,
    /// Pr under the policy from here.
    pub sat_prob: f64,
    /// Pr_max from here.
    pub pr_max: f64,
}

/// A path into the rejecting sink.
#[derive(Clone, Debug, Serialize)]
pub struct Witness {
    /// Probability of the path under the policy.
    pub probability: f64,
    /// The steps, the last one in the sink.
    pub steps: Vec<WitnessStep>,
}

/// One state of a witness path.
#[derive(Clone, Debug, Serialize)]
pub struct WitnessStep {
    /// Model state.
    pub state: String,
    /// Automaton state.
    pub memory: String,
    /// Labels of the model state.
    pub labels: Vec<String>,
    /// The action taken next (none at the last step).
    pub action: Option<String>,
    /// Probability of the step to the next state.
    pub prob: Option<f64>,
}

/// Figures of one product state.
#[derive(Clone, Debug, Serialize)]
pub struct StateFigures {
    /// Model state.
    pub state: String,
    /// Automaton state.
    pub memory: String,
    /// Pr under the policy.
    pub sat_prob: f64,
    /// Pr_max.
    pub pr_max: f64,
    /// The policy's risk, where it stays in W.
    pub risk: Option<f64>,
}

/// What the report needs besides the analysis and the evaluation.
pub struct ReportInputs<'a> {
    /// The model.
    pub smdp: &'a Smdp,
    /// det(B,K).
    pub dkcba: &'a Dkcba,
    /// φ as written.
    pub formula: &'a str,
    /// γ_r.
    pub gamma_r: f64,
    /// Losing states to list.
    pub top: usize,
    /// Whether to list every reachable state's figures.
    pub all_states: bool,
}

/// The action(s) of `pol` at `s` as text.
pub fn action_text(p: &Product, smdp: &Smdp, pol: &ProductPolicy, s: usize) -> String {
    match pol.get(s) {
        None => "-".into(),
        Some([(c, _)]) => smdp.actions[p.choice_action[*c as usize].0 as usize].clone(),
        Some(d) => d
            .iter()
            .map(|&(c, pr)| {
                format!(
                    "{}:{}",
                    smdp.actions[p.choice_action[c as usize].0 as usize],
                    round_sig(pr)
                )
            })
            .collect::<Vec<_>>()
            .join(" "),
    }
}

/// Evaluates `pol` against the analysis `a` and builds the report.
pub fn report(
    inp: &ReportInputs,
    a: &Analysis,
    pol: &ProductPolicy,
    coverage: Coverage,
) -> (EvaluationReport, Evaluation) {
    let ev = evaluate_policy(a, pol, UndefinedPolicy::Absorbing, Rejecting::Stop)
        .expect("the absorbing rule never fails");
    let r = build_report(inp, a, pol, coverage, &ev);
    (r, ev)
}

fn build_report(
    inp: &ReportInputs,
    a: &Analysis,
    pol: &ProductPolicy,
    coverage: Coverage,
    ev: &Evaluation,
) -> EvaluationReport {
    let (p, m, d) = (&a.product, inp.smdp, inp.dkcba);
    let name = |s: usize| {
        (
            m.states[p.model_state[s] as usize].clone(),
            d.names[p.aut_state[s] as usize].clone(),
        )
    };
    // States reachable under the policy, BFS order.
    let n = p.num_states();
    let mut seen = FixedBitSet::with_capacity(n);
    let mut order = vec![p.initial as usize];
    seen.insert(p.initial as usize);
    let mut head = 0;
    while head < order.len() {
        let s = order[head];
        head += 1;
        if p.is_rejecting(s as u32) {
            continue;
        }
        for &(c, _) in pol.entries(s) {
            for e in p.succs(c as usize) {
                let t = p.succ_target[e] as usize;
                if !seen.put(t) {
                    order.push(t);
                }
            }
        }
    }
    let leaves = |s: usize| {
        a.winning.states.contains(s)
            && pol
                .get(s)
                .is_some_and(|d| d.iter().any(|&(c, _)| !a.winning.allows(c as usize)))
    };
    let states_leaving_w = order.iter().filter(|&&s| leaves(s)).count();
    let states_not_optimal = order
        .iter()
        .filter(|&&s| ev.loss[s] > LOSS_TOLERANCE)
        .count();
    let mut losing: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&s| ev.loss[s] > LOSS_TOLERANCE || leaves(s))
        .collect();
    let contribution = |s: usize| ev.visits[s] * ev.loss[s];
    // Largest contribution first; ties by BFS position (stable sort).
    losing.sort_by(|&x, &y| contribution(y).total_cmp(&contribution(x)));
    let losing = losing
        .into_iter()
        .take(inp.top)
        .map(|s| {
            let (state, memory) = name(s);
            LosingState {
                state,
                memory,
                action: action_text(p, m, pol, s),
                visits: round_sig(ev.visits[s]),
                loss: round_sig(ev.loss[s]),
                contribution: round_sig(contribution(s)),
                leaves_winning: leaves(s),
                sat_prob: round_sig(ev.sat[s]),
                pr_max: round_sig(a.reach.values[s]),
            }
        })
        .collect();
    let witness = witness(p, pol).map(|(states, choices, probs)| Witness {
        probability: round_sig(probs.iter().product()),
        steps: states
            .iter()
            .enumerate()
            .map(|(i, &s)| {
                let (state, memory) = name(s as usize);
                WitnessStep {
                    state,
                    memory,
                    labels: m.labels[p.model_state[s as usize] as usize].clone(),
                    action: choices
                        .get(i)
                        .map(|&c| m.actions[p.choice_action[c as usize].0 as usize].clone()),
                    prob: probs.get(i).map(|&x| round_sig(x)),
                }
            })
            .collect(),
    });
    let init = p.initial as usize;
    let (state, memory) = name(init);
    let in_w = a.winning.states.contains(init);
    let stays = ev.stays_in_w.contains(init);
    let risk = stays.then(|| round_sig(ev.risk[init]));
    let min_risk = in_w.then(|| round_sig(a.risk.values[init]));
    let states = if inp.all_states {
        order
            .iter()
            .map(|&s| {
                let (state, memory) = name(s);
                StateFigures {
                    state,
                    memory,
                    sat_prob: round_sig(ev.sat[s]),
                    pr_max: round_sig(a.reach.values[s]),
                    risk: ev.stays_in_w.contains(s).then(|| round_sig(ev.risk[s])),
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    EvaluationReport {
        model: m.name.clone(),
        formula: inp.formula.to_string(),
        k: d.k,
        product: match a.kind {
            ProductKind::Full => "full",
            ProductKind::Reachable => "reachable",
        },
        product_states: n,
        coverage,
        reachable_under_policy: order.len(),
        initial: InitialFigures {
            state,
            memory,
            sat_prob: round_sig(ev.sat[init]),
            pr_max: round_sig(a.reach.values[init]),
            gap: round_sig(a.reach.values[init] - ev.sat[init]),
            stays_in_winning: stays,
            risk,
            min_risk,
            risk_gap: match (stays, in_w) {
                (true, true) => Some(round_sig(ev.risk[init] - a.risk.values[init])),
                _ => None,
            },
        },
        precision: EvalPrecision {
            method: "induced chain; graph precomputation, then Gauss–Seidel interval iteration (sound bounds)",
            sat_prob_error: round2(ev.sat_error()),
            sat_prob_iterations: ev.sat_iterations,
            pr_max_error: round2(a.reach.error_bound()),
            risk_error: round2(ev.risk_error),
            undefined_states: ev.undefined.name(),
        },
        states_leaving_w,
        states_not_optimal,
        losing,
        witness,
        states,
    }
}

/// The report as pretty JSON (final newline).
pub fn to_json(r: &EvaluationReport) -> String {
    let mut s = serde_json::to_string_pretty(r).expect("report serialises");
    s.push('\n');
    s
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{v}"))
}

/// The report as text: summary, the top losing states, the witness.
pub fn to_text(r: &EvaluationReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "model      {}", r.model);
    let _ = writeln!(s, "formula    {}   K = {}", r.formula, r.k);
    let _ = writeln!(
        s,
        "policy     {} rules, {} of {} product states defined ({}), {} filled uniformly, {} reachable under the policy",
        r.coverage.rules,
        r.coverage.defined,
        r.product_states,
        r.product,
        r.coverage.filled_uniform,
        r.reachable_under_policy
    );
    let i = &r.initial;
    let _ = writeln!(
        s,
        "initial    {} [{}]: Pr = {} (Pr_max = {}, gap = {})",
        i.state, i.memory, i.sat_prob, i.pr_max, i.gap
    );
    let _ = writeln!(
        s,
        "risk       {} (min = {}, gap = {}){}",
        opt(i.risk),
        opt(i.min_risk),
        opt(i.risk_gap),
        if i.stays_in_winning {
            ""
        } else if i.min_risk.is_none() {
            "; the initial state is not in W: no risk value"
        } else {
            "; the policy can leave W: no risk value"
        }
    );
    let _ = writeln!(
        s,
        "precision  Pr ± {:e} ({} sweeps), Pr_max ± {:e}, risk ± {:e}; undefined states {}",
        r.precision.sat_prob_error,
        r.precision.sat_prob_iterations,
        r.precision.pr_max_error,
        r.precision.risk_error,
        r.precision.undefined_states
    );
    let _ = writeln!(
        s,
        "losing     {} reachable states not optimal, {} leave W",
        r.states_not_optimal, r.states_leaving_w
    );
    if !r.losing.is_empty() {
        let _ = writeln!(s, "\ntop losing states (expected visits × local loss)");
        let w0 = r
            .losing
            .iter()
            .map(|e| e.state.chars().count())
            .max()
            .unwrap_or(0)
            .max(5);
        let w1 = r
            .losing
            .iter()
            .map(|e| e.memory.chars().count())
            .max()
            .unwrap_or(0)
            .max(6);
        let w2 = r
            .losing
            .iter()
            .map(|e| e.action.chars().count())
            .max()
            .unwrap_or(0)
            .max(6);
        let _ = writeln!(
            s,
            "  {:<w0$}  {:<w1$}  {:<w2$}  {:<12}  {:<12}  {:<12}  {:<12}  leaves W",
            "state", "memory", "action", "visits", "loss", "contribution", "Pr_max"
        );
        for e in &r.losing {
            let _ = writeln!(
                s,
                "  {:<w0$}  {:<w1$}  {:<w2$}  {:<12}  {:<12}  {:<12}  {:<12}  {}",
                e.state,
                e.memory,
                e.action,
                e.visits,
                e.loss,
                e.contribution,
                e.pr_max,
                if e.leaves_winning { "yes" } else { "no" }
            );
        }
    }
    match &r.witness {
        None => {
            let _ = writeln!(
                s,
                "\nwitness    none: the policy never reaches the rejecting sink"
            );
        }
        Some(w) => {
            let _ = writeln!(
                s,
                "\nwitness    most probable path into the rejecting sink ({} steps, probability {})",
                w.steps.len() - 1,
                w.probability
            );
            for st in &w.steps {
                let labels = if st.labels.is_empty() {
                    String::new()
                } else {
                    format!(" {{{}}}", st.labels.join(", "))
                };
                match (&st.action, st.prob) {
                    (Some(a), Some(pr)) => {
                        let _ =
                            writeln!(s, "  {} [{}]{labels} --{a} ({pr})-->", st.state, st.memory);
                    }
                    _ => {
                        let _ = writeln!(s, "  {} [{}]{labels}", st.state, st.memory);
                    }
                }
            }
        }
    }
    s
}

/// π* of an analysis as kobuchi policy JSON (what `--save-policy` writes): the
/// reachable product states in BFS order from the initial state, rejecting states left
/// out (they need no action).
pub fn optimal_policy_json(
    a: &Analysis,
    smdp: &Smdp,
    d: &Dkcba,
    header: &crate::policy::write::Header,
) -> String {
    let states: Vec<u32> = a
        .bfs_order()
        .into_iter()
        .filter(|&s| !a.product.is_rejecting(s))
        .collect();
    crate::policy::write::kobuchi_json(&a.policy, &a.product, smdp, d, &states, header)
}
