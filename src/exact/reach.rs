//! Maximal probability of reaching W, i.e. of staying out of Acc⊗ forever
//! (Pr_max(G ¬Acc⊗), docs/semantics.md), with a policy π_tr that attains it.
//!
//! Graph precomputation fixes the states that cannot reach W (value 0) and those that
//! reach it almost surely (Prob1E, value 1). On the remaining "maybe" states the
//! maximal end components are collapsed, after which interval iteration from below
//! (0) and above (1) converges to the same fixpoint; the result carries both bounds.
//! The policy picks, per collapsed block, the best exit and, inside a MEC, an
//! attractor towards the state owning it, so it never idles in an end component.

use super::graph::{can_reach, prob1e};
use super::mec::mecs;
use super::winning::Winning;
use crate::ids::{IdGroups, IdSet, id_type};
use crate::product::StateSet;
use crate::product::{Predecessors, ProdChoice, ProdState, Product, StateVec};
use crate::progress::Detail;
use fixedbitset::FixedBitSet;

/// Iteration cap of the interval iteration; the result still carries sound bounds.
pub(crate) const MAX_ITERATIONS: usize = 1_000_000;

/// Maximal reachability probabilities of W with an attaining memoryless policy.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachResult {
    /// The value per product state: the midpoint of `lower` and `upper`.
    pub values: StateVec<f64>,
    /// Sound lower bound per state.
    pub lower: StateVec<f64>,
    /// Sound upper bound per state.
    pub upper: StateVec<f64>,
    /// π_tr: a product choice per state (a W_p choice on W; `None` only for a state
    /// without choices).
    pub policy: StateVec<Option<ProdChoice>>,
    /// Sweeps of the interval iteration.
    pub iterations: usize,
}

impl ReachResult {
    /// The largest half-width of the intervals: |values − true value| ≤ this bound.
    pub fn error_bound(&self) -> f64 {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(l, u)| (u - l) / 2.0)
            .fold(0.0, f64::max)
    }
}

/// The qualitative split of the states before any numbers.
pub(crate) struct Split {
    /// Value 1: W and the almost-sure region of W.
    pub one: FixedBitSet,
    /// Value strictly between 0 and 1 possible (can reach W, not almost surely).
    pub maybe: FixedBitSet,
    /// A ranked choice for states of `one` outside W.
    pub one_choice: StateVec<Option<ProdChoice>>,
}

pub(crate) fn split(p: &Product, pred: &Predecessors, target: &FixedBitSet) -> Split {
    let can = can_reach(pred, target);
    let one = prob1e(p, pred, target, &can);
    let mut maybe = can;
    maybe.difference_with(&one.states);
    Split {
        one: one.states,
        maybe,
        one_choice: one.choice,
    }
}

id_type!(
    /// A block of [`Blocks`]: one state or one MEC.
    Block
);
id_type!(
    /// A maximal end component (its number in `mecs`' numbering).
    Mec
);

/// Blocks of the collapsed maybe part: singletons and MECs, in backward-BFS order
/// from the value-1 states (good for Gauss–Seidel), each with its exit choices.
struct Blocks {
    members: IdGroups<Block, ProdState>,
    exits: IdGroups<Block, ProdChoice>,
    /// MEC id of each product state (or `u32::MAX`).
    mec_id: StateVec<u32>,
}

impl Blocks {
    fn new(p: &Product, pred: &Predecessors, s: &Split) -> Blocks {
        let n = p.num_states();
        let m = mecs(p, &s.maybe);
        let owner = &pred.owner;
        // Backward BFS from `one` over maybe states; unreached maybe states cannot exist
        // (every maybe state reaches W), but append any for safety.
        let mut order: Vec<ProdState> = Vec::with_capacity(s.maybe.count_ones(..));
        let mut seen = StateSet::with_capacity(n);
        let mut queue: Vec<ProdState> = s.one.ones().map(ProdState::new).collect();
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head];
            head += 1;
            for &c in pred.of(t) {
                let o = owner[c];
                if s.maybe.contains(o.index()) && !seen.put(o) {
                    order.push(o);
                    queue.push(o);
                }
            }
        }
        for x in s.maybe.ones().map(ProdState::new) {
            if !seen.contains(x) {
                order.push(x);
            }
        }
        let mut b = Blocks {
            members: IdGroups::default(),
            exits: IdGroups::default(),
            mec_id: StateVec::default(),
        };
        let mec_members: IdGroups<Mec, ProdState> = IdGroups::from_keyed(m.count as usize, || {
            s.maybe
                .ones()
                .map(ProdState::new)
                .filter(|&x| m.id[x] != u32::MAX)
                .map(|x| (Mec(m.id[x]), x))
        });
        let mut mec_done: IdSet<Mec> = IdSet::with_capacity(mec_members.len());
        for &x in &order {
            let id = m.id[x];
            let group: Vec<ProdState> = if id == u32::MAX {
                vec![x]
            } else if mec_done.put(Mec(id)) {
                continue;
            } else {
                mec_members[Mec(id)].to_vec()
            };
            for &y in &group {
                b.members.push(y);
                for c in p.choices(y) {
                    if !m.internal.contains(c) {
                        b.exits.push(c);
                    }
                }
            }
            b.members.close();
            b.exits.close();
        }
        b.mec_id = m.id;
        b
    }
    fn len(&self) -> usize {
        self.members.len()
    }
    fn members(&self, b: usize) -> &[ProdState] {
        &self.members[Block::new(b)]
    }
    fn exits(&self, b: usize) -> &[ProdChoice] {
        &self.exits[Block::new(b)]
    }
}

#[inline]
fn expect(p: &Product, c: ProdChoice, x: &StateVec<f64>) -> f64 {
    p.succ_pairs(c).map(|(t, pr)| pr * x[t]).sum()
}

/// Max probability of reaching W (= of G ¬Acc⊗) by interval iteration after MEC
/// collapse, stopped when every interval is at most `2·eps` wide, so that `values`
/// is within `eps` of the true value; and the attaining policy π_tr.
pub fn max_reach(p: &Product, w: &Winning, eps: f64) -> ReachResult {
    max_reach_with(p, &Predecessors::new(p), w, eps)
}

/// [`max_reach`] with a precomputed predecessor relation.
pub(crate) fn max_reach_with(
    p: &Product,
    pred: &Predecessors,
    w: &Winning,
    eps: f64,
) -> ReachResult {
    let mut r = max_reach_target_with(p, pred, &w.states, eps);
    for x in w.states.ones().map(ProdState::new) {
        r.policy[x] = p.choices(x).find(|&c| w.allows(c));
    }
    r
}

/// Max probability of reaching any `target` set, as [`max_reach`] (which is this with
/// target W). Unlike W's complement, the complement of an arbitrary target may hold
/// end components; they are collapsed, and the policy never idles in them. On the
/// target the policy is the state's first choice.
pub fn max_reach_target(p: &Product, target: &FixedBitSet, eps: f64) -> ReachResult {
    max_reach_target_with(p, &Predecessors::new(p), target, eps)
}

/// [`max_reach_target`] with a precomputed predecessor relation.
pub(crate) fn max_reach_target_with(
    p: &Product,
    pred: &Predecessors,
    target: &FixedBitSet,
    eps: f64,
) -> ReachResult {
    let s = split(p, pred, target);
    let n = p.num_states();
    let mut lower = StateVec::filled(0.0, n);
    let mut upper = StateVec::filled(0.0, n);
    for x in s.one.ones().map(ProdState::new) {
        lower[x] = 1.0;
        upper[x] = 1.0;
    }
    for x in s.maybe.ones().map(ProdState::new) {
        upper[x] = 1.0;
    }
    let blocks = Blocks::new(p, pred, &s);
    let mut iterations = 0;
    let progress = crate::progress::start(crate::progress::Task::Reach, None);
    let mut last_width = 0.0;
    while blocks.len() > 0 && iterations < MAX_ITERATIONS {
        iterations += 1;
        let mut width: f64 = 0.0;
        let mut changed = false;
        for b in 0..blocks.len() {
            let (mut lo, mut up) = (0.0f64, 0.0f64);
            for &c in blocks.exits(b) {
                lo = lo.max(expect(p, c, &lower));
                up = up.max(expect(p, c, &upper));
            }
            for &x in blocks.members(b) {
                changed |= lower[x] != lo || upper[x] != up;
                lower[x] = lo;
                upper[x] = up;
            }
            width = width.max(up - lo);
        }
        last_width = width;
        progress.set(iterations as u64, Some(Detail::Width(width)));
        // A sweep that changes nothing is a floating-point fixpoint: the bounds are final.
        if width <= 2.0 * eps || !changed {
            break;
        }
    }
    progress.finish(iterations as u64, Some(Detail::Width(last_width)));
    let values: StateVec<f64> = lower
        .iter()
        .zip(&upper)
        .map(|(l, u)| 0.5 * (l + u))
        .collect();
    let Split {
        one, one_choice, ..
    } = s;
    let policy = extract(p, pred, target, &one, one_choice, &blocks, &values);
    ReachResult {
        values,
        lower,
        upper,
        policy,
        iterations,
    }
}

/// π_tr from converged values: target → first choice; Prob1E → its ranked choice;
/// maybe → best exit of the block (a MEC's other members walk to the exit's state
/// by internal choices, by backward search); value-0 states → their first choice.
/// The policy is written into `one_choice` (Prob1E's ranked choices), so that no
/// second per-state vector is allocated at the analysis's memory peak.
fn extract(
    p: &Product,
    pred: &Predecessors,
    target: &FixedBitSet,
    one: &FixedBitSet,
    one_choice: StateVec<Option<ProdChoice>>,
    blocks: &Blocks,
    values: &StateVec<f64>,
) -> StateVec<Option<ProdChoice>> {
    let n = p.num_states();
    let owner = &pred.owner;
    let mut policy = one_choice;
    for x in p.states() {
        let ranked = one.contains(x.index()) && !target.contains(x.index());
        if !(ranked && policy[x].is_some()) {
            policy[x] = p.choices(x).next();
        }
    }
    for b in 0..blocks.len() {
        let mut best: Option<(f64, ProdChoice)> = None;
        for &c in blocks.exits(b) {
            let v = expect(p, c, values);
            if best.is_none_or(|(bv, _)| v > bv) {
                best = Some((v, c));
            }
        }
        let Some((_, c)) = best else { continue };
        let exit_state = owner[c];
        policy[exit_state] = Some(c);
        let members = blocks.members(b);
        if members.len() == 1 {
            continue;
        }
        let id = blocks.mec_id[exit_state];
        let mut done = StateSet::with_capacity(n);
        done.insert(exit_state);
        let mut queue = vec![exit_state];
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head];
            head += 1;
            for &pc in pred.of(t) {
                let o = owner[pc];
                if blocks.mec_id[o] == id
                    && !done.contains(o)
                    && p.succ_target[p.succs(pc)]
                        .iter()
                        .all(|&t| blocks.mec_id[t] == id)
                {
                    done.insert(o);
                    policy[o] = Some(pc);
                    queue.push(o);
                }
            }
        }
    }
    policy
}

/// Max reachability probabilities of W by linear programming (good_lp + clarabel):
/// minimise Σ x over the maybe states subject to x(s) ≥ Σ T·x for every choice,
/// 0 ≤ x ≤ 1, with the qualitative 0/1 states fixed. The cross-check of [`max_reach`].
pub fn max_reach_lp(p: &Product, w: &Winning) -> crate::Result<StateVec<f64>> {
    max_reach_lp_target(p, &w.states)
}

/// [`max_reach_lp`] for any target set.
pub fn max_reach_lp_target(p: &Product, target: &FixedBitSet) -> crate::Result<StateVec<f64>> {
    use good_lp::{Expression, Solution, SolverModel, clarabel, variable};
    let pred = Predecessors::new(p);
    let s = split(p, &pred, target);
    let n = p.num_states();
    let mut result = StateVec::filled(0.0, n);
    for x in s.one.ones().map(ProdState::new) {
        result[x] = 1.0;
    }
    let maybe: Vec<ProdState> = s.maybe.ones().map(ProdState::new).collect();
    if maybe.is_empty() {
        return Ok(result);
    }
    let (vars, var_of) = state_vars(n, &maybe, || variable().min(0.0).max(1.0));
    let objective: Expression = maybe
        .iter()
        .map(|&x| var_of[x].expect("maybe state has a variable"))
        .sum();
    let mut model = tight(vars.minimise(objective).using(clarabel));
    for &x in &maybe {
        let vx = var_of[x].expect("maybe state has a variable");
        for c in p.choices(x) {
            let mut rhs = Expression::with_capacity(p.succs(c).len());
            for (t, pr) in p.succ_pairs(c) {
                match var_of[t] {
                    Some(vt) => rhs.add_mul(pr, vt),
                    None => rhs += pr * result[t],
                }
            }
            model.add_constraint(Expression::from(vx).geq(rhs));
        }
    }
    let sol = model
        .solve()
        .map_err(|e| crate::Error::Failed(format!("LP for max reachability: {e}")))?;
    for &x in &maybe {
        let v = sol.value(var_of[x].expect("maybe state has a variable"));
        result[x] = v.clamp(0.0, 1.0);
    }
    Ok(result)
}

/// One LP variable per state of `states`, as `def` defines it; `None` elsewhere.
pub(crate) fn state_vars(
    n: usize,
    states: &[ProdState],
    def: impl Fn() -> good_lp::VariableDefinition,
) -> (
    good_lp::ProblemVariables,
    StateVec<Option<good_lp::Variable>>,
) {
    let mut vars = good_lp::ProblemVariables::new();
    let mut var_of = StateVec::filled(None, n);
    for &x in states {
        var_of[x] = Some(vars.add(def()));
    }
    (vars, var_of)
}

/// `model` at the tolerances of the LP cross-checks (1e-11, at most 500 iterations).
pub(crate) fn tight(
    mut model: good_lp::solvers::clarabel::ClarabelProblem,
) -> good_lp::solvers::clarabel::ClarabelProblem {
    model
        .settings()
        .tol_gap_abs(1e-11)
        .tol_gap_rel(1e-11)
        .tol_feas(1e-11)
        .max_iter(500);
    model
}
