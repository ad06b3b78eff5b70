//! Confidence intervals on T and interval-MDP value iteration (issue 12).
//!
//! Per successor of a pair, a Clopper–Pearson interval (exact binomial tails, so its
//! coverage is never below the nominal level, unlike Wilson's or the normal one). An
//! interval MDP is a set of states with fixed values (targets 1, rejecting 0) and, per
//! free state, pairs whose successor distributions range over {p : lo ≤ p ≤ hi, Σp = 1}.
//! [`reach_bounds`] computes sound lower and upper bounds on the maximal probability
//! of reaching the value-1 states: the lower bound iterates max_a min_p from 0 (every
//! iterate is below the least fixpoint), the upper bound max_a max_p from 1 (every
//! iterate is above it), so both are sound whenever iteration stops.
//!
//! The upper iteration from 1 alone converges to the *greatest* fixpoint, which is 1 in
//! every end component (EC) that can idle forever. So [`reach_bounds`] first collapses
//! the ECs that every transition function inside the intervals has (found by
//! [`end_components`]: strongly connected through the edges with a positive lower bound,
//! using only trusted pairs whose every possible successor — positive upper bound —
//! stays inside) and iterates the upper bound per EC over the pairs that leave it, as in
//! bounded value iteration with MEC collapsing (Brázdil et al., ATVA 2014; Ashok,
//! Křetínský, Weininger, CAV 2019). Such a set is an EC of the true MDP whenever the true
//! T lies in the intervals, so its states share one value, the best exit's; the
//! collapsed iteration from 1 stays above that value and converges to it. A pair the
//! caller does not trust (too few samples to exclude an unseen successor) never makes a
//! set an EC; if it keeps its state inside one, the upper bound there stays at 1.

use crate::graph::{Csr, tarjan};
use crate::ids::{IdVec, Offsets, id_type};
use statrs::function::beta::beta_reg;

id_type!(
    /// A state of an [`IntervalMdp`].
    IState
);
id_type!(
    /// A pair (state, action) of an [`IntervalMdp`].
    IPair
);

/// Bisection steps of the interval inversions (2^-80 < f64 resolution).
const BISECTION_STEPS: u32 = 80;

/// The two-sided Clopper–Pearson interval for `k` successes in `n` trials at error
/// level `alpha` (α/2 on each side): P(p ∉ [lo, hi]) ≤ α for every p. `n = 0` gives [0, 1].
pub fn clopper_pearson(k: u32, n: u32, alpha: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let k = k.min(n);
    let half = (alpha / 2.0).clamp(f64::MIN_POSITIVE, 0.5);
    let (kf, nf) = (f64::from(k), f64::from(n));
    // lo: I_lo(k, n−k+1) = α/2 (P(X ≥ k | lo) = α/2); I is increasing in x.
    let lo = if k == 0 {
        0.0
    } else {
        invert_increasing(|x| beta_reg(kf, nf - kf + 1.0, x), half, true)
    };
    // hi: P(X ≤ k | hi) = α/2, i.e. P(n − X ≥ n − k | 1 − hi) = α/2: hi is one minus
    // the lower end for n − k successes. Solved as I_{1−hi}(n−k, k+1) = α/2, not as
    // I_hi(k+1, n−k) = 1 − α/2, where 1 − α/2 rounds away the small levels the union
    // bound uses (at α/2 = 5·10⁻¹³ that end came out 2·10⁻⁷ too low: too narrow).
    let hi = if k == n {
        1.0
    } else {
        1.0 - invert_increasing(|x| beta_reg(nf - kf, kf + 1.0, x), half, true)
    };
    (lo, hi)
}

/// Which confidence bounds on a successor's probability the interval MDPs use.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum BoundKind {
    /// Clopper–Pearson at level α/(n(n+1)) for n samples: a union bound over the sample
    /// counts, so that the interval holds at whatever n adaptive sampling stops with.
    #[default]
    Union,
    /// The anytime-valid confidence sequence of [`mixture_cs`] at level α: valid at every
    /// n at once by construction, no union over n.
    Mixture,
}

impl BoundKind {
    /// The name the options and reports use: `union`, `mixture`.
    pub fn name(self) -> &'static str {
        match self {
            BoundKind::Union => "union",
            BoundKind::Mixture => "mixture",
        }
    }
    /// The interval on a probability with `k` successes in `n` samples at level `alpha`,
    /// valid simultaneously over all n (either construction).
    pub fn interval(self, k: u32, n: u32, alpha: f64) -> (f64, f64) {
        match self {
            BoundKind::Union => clopper_pearson(k, n, alpha / (f64::from(n) * f64::from(n + 1))),
            BoundKind::Mixture => mixture_cs(k, n, alpha),
        }
    }
}

/// A memo of [`BoundKind::interval`]: the intervals are pure functions of (kind, k, n,
/// level), each an 80-step bisection over the regularised incomplete beta function, and
/// the settling rounds ask for the same ones again and again (pairs not sampled in a
/// round keep their counts; pairs sampled to the same n share most successor counts).
/// Interior mutability, so that `&self` readers of the counts can use it.
#[derive(Clone, Debug, Default)]
pub struct IntervalMemo {
    table: std::cell::RefCell<std::collections::HashMap<MemoKey, (f64, f64)>>,
}

/// (kind, k, n, the bits of the level).
type MemoKey = (BoundKind, u32, u32, u64);

impl IntervalMemo {
    /// [`BoundKind::interval`]`(k, n, alpha)` of `kind`, computed once per arguments.
    pub fn interval(&self, kind: BoundKind, k: u32, n: u32, alpha: f64) -> (f64, f64) {
        let key = (kind, k, n, alpha.to_bits());
        if let Some(&v) = self.table.borrow().get(&key) {
            return v;
        }
        let v = kind.interval(k, n, alpha);
        self.table.borrow_mut().insert(key, v);
        v
    }
}

/// Intervals on the whole successor distribution of one pair, from its successor counts
/// `ks` (summing to `n`), holding together with probability ≥ 1 − `alpha` at every n
/// (`kind` as in [`BoundKind::interval`]): one bound per pair, not per successor. With
/// two successors p₂ = 1 − p₁, so one sequence at level α bounds both (p₂'s interval is
/// the mirror image of p₁'s); with m ≥ 3 each successor gets its own at α/m (a union
/// over the m successors, tighter than a joint Dirichlet-mixture set, whose price grows
/// as (m − 1)/2 · ln n against ½ ln n + ln m; docs/learning.md, "Guarantees"); with one
/// successor the one sequence at α. `memo` caches the per-successor intervals.
pub fn distribution_intervals(
    kind: BoundKind,
    ks: &[u32],
    n: u32,
    alpha: f64,
    memo: &IntervalMemo,
) -> Vec<(f64, f64)> {
    if let [k1, _] = *ks {
        let (lo, hi) = memo.interval(kind, k1, n, alpha);
        // Rounded outwards by an ulp of 1 (1 − x is exact only up to it).
        let mirror = (
            (1.0 - hi - f64::EPSILON).max(0.0),
            (1.0 - lo + f64::EPSILON).min(1.0),
        );
        return vec![(lo, hi), mirror];
    }
    let level = alpha / ks.len().max(1) as f64;
    ks.iter()
        .map(|&k| memo.interval(kind, k, n, level))
        .collect()
}

/// The anytime-valid confidence sequence for a Bernoulli mean from Robbins' mixture
/// martingale with a uniform prior (Robbins 1970; Howard, Ramdas, McAuliffe, Sekhon,
/// Ann. Statist. 2021, §3): with k successes in n samples, M_n(p) = B(k+1, n−k+1) /
/// (p^k (1−p)^(n−k)) is a nonnegative martingale with M_0 = 1 under the true p, so by
/// Ville's inequality P(∃n: M_n(p) ≥ 1/α) ≤ α and {p : M_n(p) < 1/α} holds for every n
/// at once. ln M_n is convex in p with its minimum (≤ 0) at k/n; the ends are found by
/// bisection, rounded outwards. `n = 0` gives [0, 1].
pub fn mixture_cs(k: u32, n: u32, alpha: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let k = k.min(n);
    let (kf, nf) = (f64::from(k), f64::from(n));
    let ln_b = statrs::function::beta::ln_beta(kf + 1.0, nf - kf + 1.0);
    let bound = (1.0 / alpha.clamp(f64::MIN_POSITIVE, 1.0)).ln();
    // ln M_n(p) − ln(1/α), with 0·ln 0 = 0.
    let excess = |p: f64| {
        let a = if k > 0 { kf * p.ln() } else { 0.0 };
        let b = if k < n {
            (nf - kf) * (1.0 - p).ln()
        } else {
            0.0
        };
        ln_b - a - b - bound
    };
    let est = kf / nf;
    // Decreasing on (0, est]: lo is where it crosses 0; −excess is increasing there.
    let lo = if k == 0 {
        0.0
    } else {
        bisect(|p| -excess(p), 0.0, (0.0, est), BISECTION_STEPS, true)
    };
    let hi = if k == n {
        1.0
    } else {
        bisect(excess, 0.0, (est, 1.0), BISECTION_STEPS, false)
    };
    (lo, hi)
}

/// The x in [0, 1] with f(x) = y for an increasing f, by bisection; the lower end of the
/// final bracket if `lower`, else its upper end (the conservative side either way).
fn invert_increasing(f: impl Fn(f64) -> f64, y: f64, lower: bool) -> f64 {
    bisect(f, y, (0.0, 1.0), BISECTION_STEPS, lower)
}

/// `steps` bisections of the bracket `(a, b)` towards f(x) = y for an increasing f; the
/// lower end of the final bracket if `lower`, else its upper end.
fn bisect(
    f: impl Fn(f64) -> f64,
    y: f64,
    (mut a, mut b): (f64, f64),
    steps: u32,
    lower: bool,
) -> f64 {
    for _ in 0..steps {
        let m = 0.5 * (a + b);
        if f(m) < y {
            a = m;
        } else {
            b = m;
        }
    }
    if lower { a } else { b }
}

/// One successor of an interval pair: the state entered and the bounds on its probability.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IEdge {
    /// The successor state (an index of the interval MDP).
    pub target: u32,
    /// Lower bound on its probability.
    pub lo: f64,
    /// Upper bound on its probability.
    pub hi: f64,
}

/// An interval MDP in CSR form: per state its pairs, per pair its successors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntervalMdp {
    /// Per state, its pairs.
    pub pair_start: Offsets<IState>,
    /// Per pair, its successors' positions in `edges`.
    pub edge_start: Offsets<IPair>,
    /// The successors.
    pub edges: Vec<IEdge>,
    /// Per state, a fixed value (1 on the target, 0 on rejecting states), or `None`.
    pub fixed: Vec<Option<f64>>,
    /// Per pair, whether its seen successors may be taken for its whole support (enough
    /// samples that an unseen one is unlikely); only trusted pairs form end components.
    pub trusted: Vec<bool>,
}

impl IntervalMdp {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.fixed.len()
    }
    /// Adds a state with a fixed value or (`None`) the given pairs, each a list of edges.
    pub fn push_state(&mut self, fixed: Option<f64>, pairs: &[Vec<IEdge>]) {
        self.push_state_trusted(fixed, pairs, &vec![true; pairs.len()]);
    }
    /// [`IntervalMdp::push_state`] with a trust flag per pair (see [`IntervalMdp::trusted`]).
    pub fn push_state_trusted(
        &mut self,
        fixed: Option<f64>,
        pairs: &[Vec<IEdge>],
        trusted: &[bool],
    ) {
        self.fixed.push(fixed);
        if fixed.is_none() {
            for (p, &t) in pairs.iter().zip(trusted) {
                self.edges.extend_from_slice(p);
                self.edge_start.close(self.edges.len());
                self.trusted.push(t);
            }
        }
        self.pair_start.close(self.edge_start.len());
    }
    /// The pairs of state `s` (indices into the per-pair arrays).
    pub fn pairs(&self, s: usize) -> std::ops::Range<usize> {
        self.pair_start.range(IState::new(s))
    }
    /// The successors of pair `p`.
    pub fn succ_of(&self, p: usize) -> &[IEdge] {
        self.succ(p)
    }
    fn succ(&self, p: usize) -> &[IEdge] {
        &self.edges[self.edge_start.range(IPair::new(p))]
    }
}

/// The extreme expectation over {p : lo ≤ p ≤ hi, Σp = 1} of per-successor values:
/// `items` holds (lo, hi, value); every successor gets its lower bound, the remaining
/// mass goes to the lowest values first (`minimise`) or the highest first. An empty
/// polytope (Σlo > 1, only when the intervals are wrong) gives the lower bounds' sum.
fn extreme_of(items: &mut [(f64, f64, f64)], minimise: bool) -> f64 {
    if minimise {
        items.sort_by(|a, b| a.2.total_cmp(&b.2));
    } else {
        items.sort_by(|a, b| b.2.total_cmp(&a.2));
    }
    let mut rem = 1.0 - items.iter().map(|x| x.0).sum::<f64>();
    let mut acc: f64 = items.iter().map(|x| x.0 * x.2).sum();
    for &(lo, hi, v) in items.iter() {
        if rem <= 0.0 {
            break;
        }
        let add = (hi - lo).min(rem).max(0.0);
        acc += add * v;
        rem -= add;
    }
    acc
}

/// [`extreme_of`] with the values `v` of the edges' targets.
fn extreme(edges: &[IEdge], v: &[f64], minimise: bool, scratch: &mut Vec<(f64, f64, f64)>) -> f64 {
    scratch.clear();
    scratch.extend(edges.iter().map(|e| (e.lo, e.hi, v[e.target as usize])));
    extreme_of(scratch, minimise)
}

/// One successor of a policy's pair in a discounted-cost interval chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostEdge {
    /// The successor state.
    pub target: u32,
    /// Bounds on its probability.
    pub lo: f64,
    /// Upper bound on its probability.
    pub hi: f64,
    /// Bounds on the cost of the step (e.g. the risk of its dwell time).
    pub cost_lo: f64,
    /// Upper bound on the cost.
    pub cost_hi: f64,
}

/// Bounds on V(s) = Σ p(s')(c(s,s') + γ V(s')) of a chain with interval probabilities
/// and interval costs (costs ≥ 0; a state without successors has V = 0): the lower bound
/// iterates min over p from 0, the upper max over p from c_max/(1 − γ), so both are
/// sound whenever iteration stops (γ < 1 makes it a contraction); `tol` is relative.
pub fn discounted_bounds(succ: &[Vec<CostEdge>], gamma: f64, tol: f64) -> (Vec<f64>, Vec<f64>) {
    let cmax = succ.iter().flatten().map(|e| e.cost_hi).fold(0.0, f64::max);
    let run = |upper: bool| {
        let start = if upper { cmax / (1.0 - gamma) } else { 0.0 };
        let mut v: Vec<f64> = succ
            .iter()
            .map(|es| if es.is_empty() { 0.0 } else { start })
            .collect();
        let mut scratch = Vec::new();
        for _ in 0..100_000 {
            let (mut delta, mut scale) = (0.0f64, 0.0f64);
            for (s, es) in succ.iter().enumerate() {
                if es.is_empty() {
                    continue;
                }
                scratch.clear();
                scratch.extend(es.iter().map(|e| {
                    let c = if upper { e.cost_hi } else { e.cost_lo };
                    (e.lo, e.hi, c + gamma * v[e.target as usize])
                }));
                let x = extreme_of(&mut scratch, !upper);
                delta = delta.max((x - v[s]).abs());
                scale = scale.max(x.abs());
                v[s] = x;
            }
            // Relative change: the remaining error is ≤ γ/(1 − γ)·delta.
            if delta <= tol * (1.0 - gamma) * scale.max(1.0) {
                break;
            }
        }
        v
    };
    (run(false), run(true))
}

/// The x ≥ 0 with f(x) = y for an increasing f with f(∞) = 1 (bracket doubled first);
/// the lower end of the final bracket if `lower`, else the upper end.
fn invert_increasing_unbounded(f: impl Fn(f64) -> f64, y: f64, lower: bool) -> f64 {
    let mut b = 1.0f64;
    while f(b) < y && b < 1e300 {
        b *= 2.0;
    }
    bisect(f, y, (0.0, b), 200, lower)
}

/// The exact two-sided interval at level `alpha` on the mean μ of an exponential
/// distribution from `n` samples summing to `sum`: sum/μ ~ Gamma(n, 1), so
/// μ ∈ [sum/G(1 − α/2), sum/G(α/2)] with G the Gamma(n, 1) quantile.
pub fn exponential_mean_interval(n: u64, sum: f64, alpha: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, f64::INFINITY);
    }
    let a = n as f64;
    let half = (alpha / 2.0).clamp(f64::MIN_POSITIVE, 0.5);
    let p = |x: f64| statrs::function::gamma::gamma_lr(a, x);
    let g_hi = invert_increasing_unbounded(p, 1.0 - half, false);
    let g_lo = invert_increasing_unbounded(p, half, true);
    (
        sum / g_hi,
        if g_lo > 0.0 {
            sum / g_lo
        } else {
            f64::INFINITY
        },
    )
}

/// Sound bounds on the maximal reachability value of every state.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    /// Lower bounds (max over pairs, min over the intervals), iterated from 0.
    pub lo: Vec<f64>,
    /// Upper bounds (max over pairs, max over the intervals), iterated from 1 with the
    /// end components collapsed.
    pub hi: Vec<f64>,
    /// Gauss–Seidel sweeps used (lower, upper).
    pub sweeps: (u32, u32),
    /// End components collapsed (of [`end_components`]).
    pub ecs: u32,
}

/// Bounds on max_σ Pr(reach the value-1 states) for every state of `m` (a state without
/// pairs and without a fixed value is a trap, value 0). Gauss–Seidel sweeps until the
/// change is ≤ `tol` or `max_sweeps`; the results are sound bounds either way.
pub fn reach_bounds(m: &IntervalMdp, tol: f64, max_sweeps: u32) -> Bounds {
    let (lo, s1) = iterate(m, false, 0.0, tol, max_sweeps);
    let ecs = end_components(m);
    let (hi, s2) = iterate_collapsed(m, &ecs, tol, max_sweeps);
    Bounds {
        lo,
        hi,
        sweeps: (s1, s2),
        ecs: ecs.count,
    }
}

/// Per pair, the extreme expectation of the state values `v` over its intervals (the
/// maximum if `upper`, else the minimum): with `v` the bounds of [`reach_bounds`], sound
/// bounds on the pair's action value.
pub fn pair_values(m: &IntervalMdp, v: &[f64], upper: bool) -> IdVec<IPair, f64> {
    let mut scratch = Vec::new();
    (0..m.trusted.len())
        .map(|p| extreme(m.succ(p), v, !upper, &mut scratch))
        .collect()
}

/// The end components every transition function inside the intervals has.
#[derive(Clone, Debug)]
pub struct EndComponents {
    /// Per state, its EC (`None`: in none).
    pub id: IdVec<IState, Option<u32>>,
    /// Per pair, whether it stays inside its state's EC (an internal pair).
    pub internal: IdVec<IPair, bool>,
    /// Number of ECs.
    pub count: u32,
}

/// The maximal sets C of free states with, per state, trusted pairs whose possible
/// successors (upper bound > 0) all lie in C and whose forced edges (lower bound > 0)
/// make C strongly connected: the classic refinement (SCCs of the graph of the pairs
/// still internal, drop pairs leaving their SCC, drop states left without one, repeat)
/// on the graph of the crate's one SCC routine.
pub fn end_components(m: &IntervalMdp) -> EndComponents {
    let n = m.num_states();
    let free = |s: usize| m.fixed[s].is_none();
    let mut cand: IdVec<IState, bool> = (0..n).map(|s| free(s) && !m.pairs(s).is_empty()).collect();
    let mut internal: IdVec<IPair, bool> = m
        .trusted
        .iter()
        .enumerate()
        .map(|(p, &t)| {
            t && m
                .succ(p)
                .iter()
                .filter(|e| e.hi > 0.0)
                .all(|e| free(e.target as usize))
        })
        .collect();
    let comp = loop {
        let g = Csr::from_fn(n, |s| {
            let pairs = if cand[IState::new(s)] {
                m.pairs(s)
            } else {
                0..0
            };
            let internal = &internal;
            pairs
                .filter(move |&p| internal[IPair::new(p)])
                .flat_map(move |p| m.succ(p).iter().filter(|e| e.lo > 0.0).map(|e| e.target))
        });
        let (comp, _) = tarjan(&g);
        let mut changed = false;
        for s in 0..n {
            let st = IState::new(s);
            if !cand[st] {
                continue;
            }
            let mut any = false;
            for p in m.pairs(s) {
                let pi = IPair::new(p);
                if !internal[pi] {
                    continue;
                }
                let inside = m
                    .succ(p)
                    .iter()
                    .filter(|e| e.hi > 0.0)
                    .all(|e| cand[IState(e.target)] && comp[e.target as usize] == comp[s]);
                if inside {
                    any = true;
                } else {
                    internal[pi] = false;
                    changed = true;
                }
            }
            if !any {
                cand[st] = false;
                changed = true;
            }
        }
        if !changed {
            break comp;
        }
    };
    // Number the ECs by their smallest state; a pair is internal only in an EC.
    let mut id: IdVec<IState, Option<u32>> = IdVec::filled(None, n);
    let mut number: std::collections::HashMap<u32, u32> = std::collections::HashMap::new();
    for s in (0..n).map(IState::new) {
        if cand[s] {
            let next = number.len() as u32;
            id[s] = Some(*number.entry(comp[s.index()]).or_insert(next));
        }
    }
    for s in (0..n).map(IState::new) {
        if id[s].is_none() {
            for p in m.pairs(s.index()) {
                internal[IPair::new(p)] = false;
            }
        }
    }
    EndComponents {
        id,
        internal,
        count: number.len() as u32,
    }
}

/// The upper bound iterated from 1 on the quotient by `ecs`: every EC is one block whose
/// value is the best over its members' pairs that are not internal (0 if it has none:
/// an EC without exit never reaches the target); other states as in [`iterate`].
fn iterate_collapsed(
    m: &IntervalMdp,
    ecs: &EndComponents,
    tol: f64,
    max_sweeps: u32,
) -> (Vec<f64>, u32) {
    let n = m.num_states();
    let mut v: Vec<f64> = (0..n)
        .map(|s| match m.fixed[s] {
            Some(x) => x,
            None if m.pairs(s).is_empty() => 0.0,
            None => 1.0,
        })
        .collect();
    // Blocks in order of their smallest state: (members, usable pairs).
    let mut blocks: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    let mut of_ec: Vec<Option<usize>> = vec![None; ecs.count as usize];
    for s in 0..n {
        if m.fixed[s].is_some() || m.pairs(s).is_empty() {
            continue;
        }
        let usable = m.pairs(s).filter(|&p| !ecs.internal[IPair::new(p)]);
        match ecs.id[IState::new(s)] {
            None => blocks.push((vec![s], usable.collect())),
            Some(c) => {
                let b = *of_ec[c as usize].get_or_insert_with(|| {
                    blocks.push((Vec::new(), Vec::new()));
                    blocks.len() - 1
                });
                blocks[b].0.push(s);
                blocks[b].1.extend(usable);
            }
        }
    }
    let mut scratch = Vec::new();
    let mut sweeps = 0;
    while sweeps < max_sweeps {
        sweeps += 1;
        let mut delta: f64 = 0.0;
        for (members, pairs) in &blocks {
            let best = pairs
                .iter()
                .map(|&p| extreme(m.succ(p), &v, false, &mut scratch))
                .fold(0.0, f64::max)
                .clamp(0.0, 1.0);
            for &s in members {
                delta = delta.max((best - v[s]).abs());
                v[s] = best;
            }
        }
        if delta <= tol {
            break;
        }
    }
    (v, sweeps)
}

fn iterate(m: &IntervalMdp, upper: bool, start: f64, tol: f64, max_sweeps: u32) -> (Vec<f64>, u32) {
    let n = m.num_states();
    let mut v: Vec<f64> = (0..n)
        .map(|s| match m.fixed[s] {
            Some(x) => x,
            None if m.pairs(s).is_empty() => 0.0,
            None => start,
        })
        .collect();
    let free: Vec<usize> = (0..n)
        .filter(|&s| m.fixed[s].is_none() && !m.pairs(s).is_empty())
        .collect();
    let mut scratch = Vec::new();
    let mut sweeps = 0;
    while sweeps < max_sweeps {
        sweeps += 1;
        let mut delta: f64 = 0.0;
        for &s in &free {
            let best = m
                .pairs(s)
                .map(|p| extreme(m.succ(p), &v, !upper, &mut scratch))
                .fold(f64::NEG_INFINITY, f64::max)
                .clamp(0.0, 1.0);
            delta = delta.max((best - v[s]).abs());
            v[s] = best;
        }
        if delta <= tol {
            break;
        }
    }
    (v, sweeps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// P(X ≥ k) and P(X ≤ k) for X ~ Bin(n, p), summed directly.
    fn tails(k: u32, n: u32, p: f64) -> (f64, f64) {
        let mut pmf = Vec::new();
        for i in 0..=n {
            let ln_c = statrs::function::gamma::ln_gamma(f64::from(n) + 1.0)
                - statrs::function::gamma::ln_gamma(f64::from(i) + 1.0)
                - statrs::function::gamma::ln_gamma(f64::from(n - i) + 1.0);
            pmf.push((ln_c + f64::from(i) * p.ln() + f64::from(n - i) * (1.0 - p).ln()).exp());
        }
        let ge: f64 = pmf[k as usize..].iter().sum();
        let le: f64 = pmf[..=k as usize].iter().sum();
        (ge, le)
    }

    #[test]
    fn clopper_pearson_endpoints_solve_the_binomial_tail_equations() {
        for &(k, n, alpha) in &[
            (3u32, 10u32, 0.05),
            (1, 40, 0.01),
            (27, 30, 0.1),
            (12, 25, 1e-4),
        ] {
            let (lo, hi) = clopper_pearson(k, n, alpha);
            assert!(lo < hi);
            let (ge, _) = tails(k, n, lo);
            let (_, le) = tails(k, n, hi);
            assert!((ge - alpha / 2.0).abs() < 1e-9, "lo {lo}: {ge}");
            assert!((le - alpha / 2.0).abs() < 1e-9, "hi {hi}: {le}");
        }
        // The small levels of the union bound, where 1 − α/2 is not representable to
        // the precision the tail needs: both ends to a relative 10⁻⁶ of the level.
        for &(k, n, alpha) in &[
            (500u32, 1000u32, 1e-12),
            (990, 1000, 1e-9),
            (5, 1000, 1e-12),
        ] {
            let (lo, hi) = clopper_pearson(k, n, alpha);
            let (ge, _) = tails(k, n, lo);
            let (_, le) = tails(k, n, hi);
            assert!(
                (ge / (alpha / 2.0) - 1.0).abs() < 1e-6,
                "k {k} lo {lo}: {ge}"
            );
            assert!(
                (le / (alpha / 2.0) - 1.0).abs() < 1e-6,
                "k {k} hi {hi}: {le}"
            );
        }
        // k = 0 has the closed form hi = 1 − (α/2)^(1/n).
        let (lo, hi) = clopper_pearson(0, 20, 0.02);
        assert_eq!(lo, 0.0);
        assert!((hi - (1.0 - 0.01f64.powf(1.0 / 20.0))).abs() < 1e-12);
        assert_eq!(clopper_pearson(5, 5, 0.1).1, 1.0);
        assert_eq!(clopper_pearson(0, 0, 0.1), (0.0, 1.0));
    }

    #[test]
    fn mixture_cs_ends_solve_the_martingale_equation() {
        for &(k, n, alpha) in &[
            (3u32, 10u32, 0.05),
            (1, 40, 0.01),
            (27, 30, 0.1),
            (120, 1000, 1e-4),
        ] {
            let (lo, hi) = mixture_cs(k, n, alpha);
            let (kf, nf) = (f64::from(k), f64::from(n));
            // The mixture written as a sum over the binomial likelihood: ∫ q^k (1−q)^(n−k) dq
            // = 1/((n+1)·C(n,k)), independent of statrs' ln_beta.
            let ln_c = statrs::function::gamma::ln_gamma(nf + 1.0)
                - statrs::function::gamma::ln_gamma(kf + 1.0)
                - statrs::function::gamma::ln_gamma(nf - kf + 1.0);
            let ln_m = |p: f64| -(nf + 1.0).ln() - ln_c - kf * p.ln() - (nf - kf) * (1.0 - p).ln();
            assert!(lo < kf / nf && kf / nf < hi);
            assert!((ln_m(lo) - (1.0 / alpha).ln()).abs() < 1e-6, "lo {lo}");
            assert!((ln_m(hi) - (1.0 / alpha).ln()).abs() < 1e-6, "hi {hi}");
        }
        assert_eq!(mixture_cs(0, 0, 0.1), (0.0, 1.0));
        // k = 0: M_n(p) = 1/((n+1)(1−p)^n) = 1/α at p = 1 − (α/(n+1))^(1/n).
        let (lo, hi) = mixture_cs(0, 20, 0.02);
        assert_eq!(lo, 0.0);
        assert!((hi - (1.0 - (0.02f64 / 21.0).powf(1.0 / 20.0))).abs() < 1e-12);
    }

    /// Every outcome (k₁, …, k_m) of n draws from `ps`, with its multinomial probability.
    fn outcomes(ps: &[f64], n: u32) -> Vec<(Vec<u32>, f64)> {
        use statrs::function::gamma::ln_gamma;
        let mut out = Vec::new();
        let mut ks = vec![0u32; ps.len()];
        fn rec(i: usize, left: u32, ks: &mut Vec<u32>, ps: &[f64], out: &mut Vec<(Vec<u32>, f64)>) {
            if i + 1 == ps.len() {
                ks[i] = left;
                let n: u32 = ks.iter().sum();
                let mut ln = ln_gamma(f64::from(n) + 1.0);
                for (&k, &p) in ks.iter().zip(ps) {
                    ln -= ln_gamma(f64::from(k) + 1.0);
                    if k > 0 {
                        ln += f64::from(k) * p.ln();
                    }
                }
                out.push((ks.clone(), ln.exp()));
                return;
            }
            for k in 0..=left {
                ks[i] = k;
                rec(i + 1, left - k, ks, ps, out);
            }
        }
        rec(0, n, &mut ks, ps, &mut out);
        out
    }

    #[test]
    fn distribution_intervals_miss_no_more_often_than_the_exact_multinomial_law_allows() {
        // At a fixed n the union kind spends α/(n(n+1)) of the pair's level; the exact
        // probability (summed over every outcome) that some successor's interval misses
        // its probability must stay below it, for two successors (one sequence at α and
        // its mirror) and three (α/3 each). The mixture's fixed-n miss is below α.
        let memo = IntervalMemo::default();
        let alpha = 0.3;
        let cases: [&[f64]; 5] = [
            &[0.3, 0.7],
            &[0.5, 0.5],
            &[0.05, 0.95],
            &[0.2, 0.3, 0.5],
            &[0.1, 0.1, 0.8],
        ];
        for ps in cases {
            for n in [1u32, 4, 9, 20, 40] {
                for (kind, allowed) in [
                    (BoundKind::Union, alpha / (f64::from(n) * f64::from(n + 1))),
                    (BoundKind::Mixture, alpha),
                ] {
                    let mut miss = 0.0;
                    let mut total = 0.0;
                    for (ks, pr) in outcomes(ps, n) {
                        total += pr;
                        let iv = distribution_intervals(kind, &ks, n, alpha, &memo);
                        if iv.iter().zip(ps).any(|(&(lo, hi), &p)| p < lo || p > hi) {
                            miss += pr;
                        }
                    }
                    assert!((total - 1.0).abs() < 1e-9);
                    assert!(
                        miss <= allowed * (1.0 + 1e-9),
                        "{kind:?} {ps:?} n {n}: {miss} > {allowed}"
                    );
                }
            }
        }
    }

    #[test]
    fn distribution_intervals_of_two_successors_are_one_sequence_and_its_mirror() {
        let memo = IntervalMemo::default();
        for kind in [BoundKind::Union, BoundKind::Mixture] {
            for &(k, n, a) in &[(3u32, 10u32, 0.05), (1, 40, 1e-4), (500, 1000, 1e-6)] {
                let iv = distribution_intervals(kind, &[k, n - k], n, a, &memo);
                // Both successors' intervals at the pair's level α, not α/2 …
                let (lo1, hi1) = kind.interval(k, n, a);
                let (lo2, hi2) = kind.interval(n - k, n, a);
                assert_eq!(iv[0], (lo1, hi1));
                // Equal up to the precision of the incomplete beta function near 1: an
                // upper end solves I_x = 1 − α/2, which at α/2 ≈ 5e-13 (Union, n = 1000)
                // is off by ≈ 2e-7 (a lower end, a small tail, is accurate).
                assert!(
                    (iv[1].0 - lo2).abs() < 1e-6,
                    "{kind:?} {k}/{n}: {:?} {lo2}",
                    iv[1]
                );
                assert!((iv[1].1 - hi2).abs() < 1e-6, "{kind:?} {k}/{n}");
                // … and so narrower than the per-successor union at α/2.
                let (l, h) = kind.interval(k, n, a / 2.0);
                assert!(hi1 - lo1 < h - l);
            }
            // Three successors: each its own at α/3.
            let iv = distribution_intervals(kind, &[2, 3, 5], 10, 0.03, &memo);
            assert_eq!(iv[1], kind.interval(3, 10, 0.01));
        }
    }

    #[test]
    fn mixture_cs_covers_at_every_n_of_simulated_sequences() {
        // Time-uniform coverage: the fraction of Bernoulli(p) sequences whose interval
        // misses p at *some* n ≤ 2000 stays below α.
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (alpha, runs) = (0.1, 400);
        for &p in &[0.5, 0.1, 0.02] {
            let mut missed = 0;
            for _ in 0..runs {
                let mut k = 0;
                for n in 1..=2000u32 {
                    k += u32::from(rng.random::<f64>() < p);
                    if n % 10 == 0 || n < 50 {
                        let (lo, hi) = mixture_cs(k, n, alpha);
                        if p < lo || p > hi {
                            missed += 1;
                            break;
                        }
                    }
                }
            }
            assert!(
                f64::from(missed) / f64::from(runs) <= alpha,
                "p {p}: {missed}/{runs}"
            );
        }
    }

    /// Samples needed for a width ≤ 0.01 (issue 21's side-by-side figure), printed with
    /// `--nocapture`; the mixture must need fewer than the union bound at every p.
    #[test]
    fn samples_to_width_side_by_side() {
        let width = |kind: BoundKind, p: f64, n: u32, a: f64| {
            let k = (p * f64::from(n)).round() as u32;
            let (lo, hi) = kind.interval(k, n, a);
            hi - lo
        };
        let need = |kind: BoundKind, p: f64, a: f64| {
            let (mut lo, mut hi) = (1u32, 1u32 << 26);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if width(kind, p, mid, a) <= 0.01 {
                    hi = mid
                } else {
                    lo = mid + 1
                }
            }
            lo
        };
        for &a in &[1e-2, 1e-6] {
            for &p in &[0.5, 0.1, 0.01] {
                let (u, m) = (need(BoundKind::Union, p, a), need(BoundKind::Mixture, p, a));
                eprintln!(
                    "alpha {a:e} p {p}: union {u}, mixture {m}, ratio {:.2}",
                    f64::from(u) / f64::from(m)
                );
                assert!(m < u);
            }
        }
    }

    #[test]
    fn extreme_matches_brute_force_over_vertices() {
        // Two free successors' masses on a grid; the third takes the rest.
        let v = [0.2, 0.9, 0.5];
        let edges = [
            IEdge {
                target: 0,
                lo: 0.1,
                hi: 0.5,
            },
            IEdge {
                target: 1,
                lo: 0.2,
                hi: 0.6,
            },
            IEdge {
                target: 2,
                lo: 0.0,
                hi: 0.4,
            },
        ];
        let (mut best_min, mut best_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let steps = 1000;
        for i in 0..=steps {
            for j in 0..=steps {
                let p0 = 0.1 + 0.4 * f64::from(i) / f64::from(steps);
                let p1 = 0.2 + 0.4 * f64::from(j) / f64::from(steps);
                let p2 = 1.0 - p0 - p1;
                if (-1e-12..=0.4 + 1e-12).contains(&p2) {
                    let e = p0 * v[0] + p1 * v[1] + p2 * v[2];
                    best_min = best_min.min(e);
                    best_max = best_max.max(e);
                }
            }
        }
        let mut scratch = Vec::new();
        assert!((extreme(&edges, &v, true, &mut scratch) - best_min).abs() < 1e-9);
        assert!((extreme(&edges, &v, false, &mut scratch) - best_max).abs() < 1e-9);
    }

    #[test]
    fn exponential_mean_interval_solves_the_gamma_tail_equations() {
        for &(n, sum, alpha) in &[(1u64, 2.0, 0.1), (10, 31.0, 0.01), (500, 480.0, 1e-6)] {
            let (lo, hi) = exponential_mean_interval(n, sum, alpha);
            let p = |mu: f64| statrs::function::gamma::gamma_lr(n as f64, sum / mu);
            // P(S ≤ sum | μ = hi) = α/2 and P(S ≥ sum | μ = lo) = α/2.
            assert!((p(hi) - alpha / 2.0).abs() < 1e-9, "{n}: {}", p(hi));
            assert!((1.0 - p(lo) - alpha / 2.0).abs() < 1e-9, "{n}: {}", p(lo));
            assert!(lo < sum / n as f64 && sum / n as f64 <= hi);
        }
    }

    #[test]
    fn discounted_bounds_with_point_intervals_solve_the_linear_system() {
        // Two states: 0 → {0: 0.3, 1: 0.7} cost 1; 1 → {0: 1} cost 2; γ = 0.9.
        // V0 = 1 + 0.9(0.3 V0 + 0.7 V1), V1 = 2 + 0.9 V0.
        let e = |t, p, c| CostEdge {
            target: t,
            lo: p,
            hi: p,
            cost_lo: c,
            cost_hi: c,
        };
        let succ = vec![vec![e(0, 0.3, 1.0), e(1, 0.7, 1.0)], vec![e(0, 1.0, 2.0)]];
        let (lo, hi) = discounted_bounds(&succ, 0.9, 1e-13);
        // Solve: V0 (1 − 0.27 − 0.567) = 1 + 1.26 ⇒ V0 = 2.26 / 0.163.
        let v0 = 2.26 / 0.163;
        let v1 = 2.0 + 0.9 * v0;
        for (v, want) in [(lo[0], v0), (hi[0], v0), (lo[1], v1), (hi[1], v1)] {
            assert!((v - want).abs() < 1e-8, "{v} vs {want}");
        }
    }
}
