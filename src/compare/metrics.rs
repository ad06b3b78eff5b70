//! One run compared with the truth: the Ind^k curve and first exact episode, the
//! satisfaction probability of π̃* and the risk of π̃_win evaluated exactly on the true
//! product, the share of W states with an optimal action, posterior errors on W_p, and
//! the decision states π̃* reaches on the true product where the learner holds no sample.

use crate::automata::dkcba::Dkcba;
use crate::exact::analysis::Analysis;
use crate::exact::evaluate::{Evaluation, evaluate_policy};
use crate::learn::LearnResult;
use crate::policy::{ProductPolicy, Rejecting, UndefinedPolicy};
use crate::product::{ProdChoice, ProdState};
use crate::smdp::{Smdp, StateId};

/// The comparison of one run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunMetrics {
    /// Phase-1 episodes run.
    pub episodes: u32,
    /// Phase-1 simulated steps.
    pub transitions: u64,
    /// π_tr simulated steps.
    pub tr_transitions: u64,
    /// The first episode k with W_p^k = W_p (None: never within the budget).
    pub first_exact: Option<u32>,
    /// Phase-1 steps up to that episode.
    pub transitions_to_exact: Option<u64>,
    /// Ind^k = |W_p| / |W_p^k| for k = 0..=episodes.
    pub ind: Vec<f64>,
    /// Pr(φ_B) of π̃* at the initial state, exactly on the true product.
    #[serde(with = "super::shard::nonfinite")]
    pub sat_prob: f64,
    /// Mean of (V^π̃ − V*)/V* over reachable W states (V* > 0).
    #[serde(with = "super::shard::nonfinite")]
    pub risk_gap: f64,
    /// Share of reachable W states where π̃* takes a risk-optimal action of A_φ.
    #[serde(with = "super::shard::nonfinite")]
    pub optimal_share: f64,
    /// Mean over W_p of max_s' |T̃ − T|.
    #[serde(with = "super::shard::nonfinite")]
    pub t_error_mean: f64,
    /// Max over W_p of max_s' |T̃ − T|.
    #[serde(with = "super::shard::nonfinite")]
    pub t_error_max: f64,
    /// Mean over W_p's (pair, s') of |μ̃ − μ|/μ.
    #[serde(with = "super::shard::nonfinite")]
    pub dwell_error_mean: f64,
    /// Max of the same.
    #[serde(with = "super::shard::nonfinite")]
    pub dwell_error_max: f64,
    /// Decision states (at least two actions, not rejecting) of the true product
    /// reachable from the initial state under π̃* at which the learner holds no sample
    /// of any action ([`unsampled_decisions`], `LearnResult::sampled_states`).
    pub unsampled_decisions: u32,
    /// The first [`UNSAMPLED_EXAMPLES`] of them, in product order.
    pub unsampled_examples: Vec<NamedState>,
}

/// How many of a run's unsampled decision states [`RunMetrics`] names.
pub const UNSAMPLED_EXAMPLES: usize = 5;

/// A product state by name: the model state and the automaton state (its memory).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct NamedState {
    /// The model state's name.
    pub state: String,
    /// The automaton state's name.
    pub memory: String,
}

impl std::fmt::Display for NamedState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} [{}]", self.state, self.memory)
    }
}

/// The decision states (at least two actions, not rejecting) of the true product that
/// `policy` reaches from the initial state (following every successor of the choices it
/// makes; an undefined state stops the run) at which `res` holds no sample of any
/// action, in product order.
pub fn unsampled_decisions(
    truth: &Analysis,
    res: &LearnResult,
    policy: &ProductPolicy,
) -> Vec<ProdState> {
    let p = &truth.product;
    let mut seen = fixedbitset::FixedBitSet::with_capacity(p.num_states());
    let mut stack = vec![p.initial()];
    seen.insert(p.initial().index());
    let mut out = Vec::new();
    let sampled = res.sampled_states();
    while let Some(i) = stack.pop() {
        let decision = p.choices(i).len() >= 2 && !p.is_rejecting(i);
        if decision
            && !sampled.contains(
                res.space
                    .ps(StateId(p.model_state[i]), p.aut_state[i])
                    .index(),
            )
        {
            out.push(i);
        }
        let Some(c) = policy.choice(i.index()) else {
            continue;
        };
        for (t, pr) in p.succ_pairs(ProdChoice(c)) {
            if pr > 0.0 && !seen.put(t.index()) {
                stack.push(t);
            }
        }
    }
    out.sort_unstable();
    out
}

/// π̃* as a (deterministic) product policy on the true product.
pub fn product_policy(truth: &Analysis, res: &LearnResult) -> ProductPolicy {
    let p = &truth.product;
    let choice: Vec<Option<ProdChoice>> = p
        .states()
        .map(|i| {
            let (s, q) = (p.model_state[i], p.aut_state[i]);
            let a = res.action(s, q)?;
            p.choices(i).find(|&c| p.choice_action[c] == a)
        })
        .collect();
    ProductPolicy::from_deterministic(&choice)
}

/// The induced chain's rule for states a learned policy leaves undefined.
pub const LEARNED_UNDEFINED: UndefinedPolicy = UndefinedPolicy::Absorbing;
/// The induced chain's rule for rejecting states under a learned policy.
pub const LEARNED_REJECTING: Rejecting = Rejecting::Follow;

/// The exact evaluation of π̃* ([`product_policy`]) on the true product: states where it is undefined stop
/// the run (`UndefinedPolicy::Absorbing`: a violation, and no risk value wherever the run
/// can get there); rejecting states are followed, so that the risk is that of the
/// policy's whole run.
pub(crate) fn evaluate_learned(truth: &Analysis, policy: &ProductPolicy) -> Evaluation {
    evaluate_policy(truth, policy, LEARNED_UNDEFINED, LEARNED_REJECTING)
        .expect("the absorbing rule never fails")
}

/// Compares `res` with `truth` (the product of `smdp` and `aut`).
pub fn compare(smdp: &Smdp, aut: &Dkcba, truth: &Analysis, res: &LearnResult) -> RunMetrics {
    let p = &truth.product;
    let wp = truth.wp_size();
    let ind: Vec<f64> = res
        .phase1
        .curve
        .iter()
        .map(|&c| if c == 0 { 0.0 } else { wp as f64 / c as f64 })
        .collect();
    // Exact equality of the sets at the end; the curve is monotone and W_p ⊆ W_p^k,
    // so the first k with |W_p^k| = |W_p| is the first with equal sets.
    let mut equal = true;
    for i in p.states() {
        let (s, q) = (p.model_state[i], p.aut_state[i]);
        for c in p.choices(i) {
            if truth.winning.pairs.contains(c.index()) != res.in_wp(s, q, p.choice_action[c]) {
                equal = false;
            }
        }
    }
    let first_exact = if equal {
        res.phase1
            .curve
            .iter()
            .position(|&c| c == wp)
            .map(|k| k as u32)
    } else {
        None
    };
    let transitions_to_exact = first_exact.map(|k| res.phase1.steps_at[k as usize]);
    let policy = product_policy(truth, res);
    let ev = evaluate_learned(truth, &policy);
    let sat_prob = ev.sat[p.initial().index()];
    let v = &ev.risk;
    let (mut gap, mut ng, mut opt, mut nw) = (0.0, 0u32, 0u32, 0u32);
    for i in truth.winning.states.ones().map(ProdState::new) {
        if !truth.reachable.contains(i.index()) {
            continue;
        }
        nw += 1;
        let vstar = truth.risk.values[i];
        if vstar > 0.0 && v[i.index()].is_finite() {
            gap += (v[i.index()] - vstar) / vstar;
            ng += 1;
        }
        if let Some(c) = policy.choice(i.index()) {
            let qc = truth.risk_q(ProdChoice(c));
            if qc.is_finite() && qc <= vstar + 1e-9 * vstar.abs().max(1.0) {
                opt += 1;
            }
        }
    }
    let (mut te_sum, mut te_max, mut nt) = (0.0, 0.0f64, 0u32);
    let (mut de_sum, mut de_max, mut nd) = (0.0, 0.0f64, 0u32);
    for i in p.states() {
        let (s, q) = (p.model_state[i], p.aut_state[i]);
        for c in p.choices(i) {
            if !truth.winning.pairs.contains(c.index()) {
                continue;
            }
            let a = p.choice_action[c];
            let choice = &smdp.choices[s as usize][p.choice_model[c] as usize];
            let learned = res.t_tilde(s, q, a);
            let mut err = 0.0f64;
            for o in &choice.outcomes {
                let lt = learned
                    .iter()
                    .find(|(t, _)| *t == o.target.0)
                    .map_or(0.0, |x| x.1);
                err = err.max((lt - o.prob).abs());
                if let Some(m) = res.dwell_mean(s, q, a, o.target.0) {
                    let mu = o.dwell.mean();
                    let e = (m - mu).abs() / mu;
                    de_sum += e;
                    de_max = de_max.max(e);
                    nd += 1;
                }
            }
            for (t, lt) in &learned {
                if !choice.outcomes.iter().any(|o| o.target.0 == *t) {
                    err = err.max(*lt);
                }
            }
            te_sum += err;
            te_max = te_max.max(err);
            nt += 1;
        }
    }
    let ratio = |a: f64, n: u32| if n == 0 { 0.0 } else { a / n as f64 };
    let unsampled = unsampled_decisions(truth, res, &policy);
    RunMetrics {
        episodes: res.phase1.episodes,
        transitions: res.phase1.transitions,
        tr_transitions: res.tr_transitions,
        first_exact,
        transitions_to_exact,
        ind,
        sat_prob,
        risk_gap: ratio(gap, ng),
        optimal_share: ratio(opt as f64, nw),
        t_error_mean: ratio(te_sum, nt),
        t_error_max: te_max,
        dwell_error_mean: ratio(de_sum, nd),
        dwell_error_max: de_max,
        unsampled_decisions: unsampled.len() as u32,
        unsampled_examples: unsampled
            .iter()
            .take(UNSAMPLED_EXAMPLES)
            .map(|&i| NamedState {
                state: smdp.states[p.model_state[i] as usize].clone(),
                memory: aut.names[p.aut_state[i] as usize].clone(),
            })
            .collect(),
    }
}
