//! Minimal discounted dwell-time risk inside W over the winning choices A_φ
//! (docs/semantics.md): Q(s,a) = Σ T(s'|s,a)·(Risk(s,a,s') + γ_r·min_{a'∈A_φ(s')} Q(s',a')),
//! by value iteration with the contraction bound γ_r/(1−γ_r)·residual, and an LP
//! cross-check; π_win = argmin Q.

use super::winning::Winning;
use crate::ids::{IdGroups, IdVec, id_type};
use crate::product::values::Interner;
use crate::product::{EntryValues, PerEntry, ProdChoice, ProdState, Product, StateVec};
use crate::smdp::{Dwell, RiskMeasure, Smdp};

id_type!(
    /// A strongly connected component of the graph that `scc_gauss_seidel` sweeps in order.
    Component
);

/// Iteration cap of the value iteration (γ_r close to 1 converges slowly).
pub(crate) const MAX_ITERATIONS: usize = 10_000_000;

/// Risk(s,a,s') = f(D(·|s,a,s')) for every successor entry of the product, computed
/// once per model outcome and interned ([`EntryValues`]: the same `f64`s, one or two
/// bytes per entry when the model has few distinct risks).
pub fn succ_risk(p: &Product, smdp: &Smdp, m: RiskMeasure) -> EntryValues {
    succ_risk_with(p, smdp, |d| m.apply(d))
}

/// [`succ_risk`] with any function of the dwell distribution.
pub fn succ_risk_with(p: &Product, smdp: &Smdp, f: impl Fn(&Dwell) -> f64) -> EntryValues {
    // Per model state, per choice, the code of its first outcome's risk, flattened.
    let mut start: Vec<Vec<usize>> = Vec::with_capacity(smdp.num_states());
    let mut flat: Vec<u32> = Vec::new();
    let mut table = Interner::default();
    for cs in &smdp.choices {
        let mut st = Vec::with_capacity(cs.len());
        for c in cs {
            st.push(flat.len());
            for o in &c.outcomes {
                let code = table.code(f(&o.dwell));
                flat.push(code);
            }
        }
        start.push(st);
    }
    let mut out = table.entries(p.num_transitions());
    for s in p.states() {
        let ms = p.model_state[s] as usize;
        for c in p.choices(s) {
            let base = start[ms][p.choice_model[c] as usize];
            for e in p.succs(c) {
                out.push_code(flat[base + p.outcome(c, e)]);
            }
        }
    }
    out.shrink_to_fit();
    out
}

/// Minimal discounted risk values, Q-values and π_win on W.
#[derive(Clone, Debug, PartialEq)]
pub struct RiskResult {
    /// V*(s) = min over A_φ(s) of Q on W; NaN outside W.
    pub values: StateVec<f64>,
    /// π_win: an argmin choice of Q on W (the first one on ties); `None` outside W.
    pub policy: StateVec<Option<ProdChoice>>,
    /// Last sup-norm change of the value iteration; |values − V*| ≤ γ_r/(1−γ_r)·residual.
    pub residual: f64,
    /// Sweeps of the value iteration.
    pub iterations: usize,
}

impl RiskResult {
    /// The error bound of `values`: γ_r/(1−γ_r)·residual.
    pub fn error_bound(&self, gamma_r: f64) -> f64 {
        gamma_r / (1.0 - gamma_r) * self.residual
    }
}

/// Q(s,c) = Σ T·(Risk + γ_r·v) of choice `c` under values `v` (with `v` =
/// [`RiskResult::values`]: the Q-value the policy π_win was chosen by, bit for bit;
/// meaningful on W_p). Not stored per choice: 8 bytes per choice of the product.
#[inline]
pub fn q_value<R: PerEntry + ?Sized>(
    p: &Product,
    c: ProdChoice,
    risk: &R,
    gamma_r: f64,
    v: &StateVec<f64>,
) -> f64 {
    p.succs(c)
        .map(|e| p.succ_prob.get(e) * (risk.at(e) + gamma_r * v[p.succ_target[e]]))
        .sum()
}

/// Min discounted risk on W over W_p choices by (Jacobi) value iteration from 0, until
/// γ_r/(1−γ_r)·residual ≤ `eps` (or the residual is down to rounding noise; the
/// result's bound tells which); `risk` is per successor entry ([`succ_risk`]).
pub fn min_risk<R: PerEntry + Sync + ?Sized>(
    p: &Product,
    w: &Winning,
    risk: &R,
    gamma_r: f64,
    eps: f64,
) -> RiskResult {
    use rayon::prelude::*;
    let n = p.num_states();
    let states: Vec<ProdState> = w.states.ones().map(ProdState::new).collect();
    let mut v = StateVec::filled(f64::NAN, n);
    for &s in &states {
        v[s] = 0.0;
    }
    let factor = if gamma_r < 1.0 {
        gamma_r / (1.0 - gamma_r)
    } else {
        f64::INFINITY
    };
    let sweep = |v: &StateVec<f64>| -> Vec<f64> {
        let body = |&s: &ProdState| {
            p.choices(s)
                .filter(|&c| w.allows(c))
                .map(|c| q_value(p, c, risk, gamma_r, v))
                .fold(f64::INFINITY, f64::min)
        };
        if states.len() >= 1 << 14 {
            states.par_iter().map(body).collect()
        } else {
            states.iter().map(body).collect()
        }
    };
    let mut residual = f64::INFINITY;
    let mut iterations = 0;
    while !states.is_empty() && iterations < MAX_ITERATIONS {
        iterations += 1;
        let next = sweep(&v);
        residual = 0.0;
        let mut scale: f64 = 1.0;
        for (&s, &x) in states.iter().zip(&next) {
            residual = residual.max((x - v[s]).abs());
            scale = scale.max(x.abs());
            v[s] = x;
        }
        // Below a few ulps of the values the residual is rounding noise: stop there
        // (the reported bound then says what was reached) rather than spin.
        if factor * residual <= eps || residual <= 4.0 * f64::EPSILON * scale {
            break;
        }
    }
    if states.is_empty() {
        residual = 0.0;
    }
    let policy = argmin(p, w, &states, risk, gamma_r, &v);
    RiskResult {
        values: v,
        policy,
        residual,
        iterations,
    }
}

/// π_win under values `v`: per state of `states` the first allowed choice of least Q.
fn argmin<R: PerEntry + ?Sized>(
    p: &Product,
    w: &Winning,
    states: &[ProdState],
    risk: &R,
    gamma_r: f64,
    v: &StateVec<f64>,
) -> StateVec<Option<ProdChoice>> {
    let mut policy = StateVec::filled(None, p.num_states());
    for &s in states {
        let mut best = f64::INFINITY;
        for c in p.choices(s) {
            if w.allows(c) {
                let q = q_value(p, c, risk, gamma_r, v);
                if q < best {
                    best = q;
                    policy[s] = Some(c);
                }
            }
        }
    }
    policy
}

/// Min discounted risk on W over W_p choices like [`min_risk`], by Gauss–Seidel sweeps
/// per strongly connected component of W's graph (W_p choices only), the components
/// solved bottom-up: an acyclic part is exact in one pass, and inside a component a
/// sweep in descending state order follows the (counter-increasing) transitions
/// backwards, so it contracts by about γ_r^L per sweep on cycles of length L instead
/// of γ_r. Sound bound: the error of a component is at most γ_r/(1−γ_r)·Δ (Δ its last
/// sweep's change) plus γ_r times the largest error of a component it leads to, and it
/// stops once that is ≤ `eps` (or Δ is rounding noise; [`RiskResult::error_bound`]
/// reports the largest bound reached). `iterations` is the most sweeps any component needed.
pub fn min_risk_scc<R: PerEntry + ?Sized>(
    p: &Product,
    w: &Winning,
    risk: &R,
    gamma_r: f64,
    eps: f64,
) -> RiskResult {
    let states: Vec<ProdState> = w.states.ones().map(ProdState::new).collect();
    if let Some(r) = risk.constant().filter(|_| (0.0..1.0).contains(&gamma_r)) {
        return constant_risk(p, w, &states, risk, r, gamma_r);
    }
    let allowed = |s: ProdState| p.choices(s).filter(|&c| w.allows(c));
    let (v, bound, sweeps) = scc_gauss_seidel(p, &states, allowed, true, risk, gamma_r, eps);
    let policy = argmin(p, w, &states, risk, gamma_r, &v);
    let residual = if gamma_r > 0.0 && gamma_r < 1.0 {
        bound * (1.0 - gamma_r) / gamma_r
    } else {
        bound
    };
    RiskResult {
        values: v,
        policy,
        residual,
        iterations: sweeps,
    }
}

/// The min risk when every entry's risk is the same `r` (a model without dwell times:
/// every dwell is 1): W_p's choices stay in W and their probabilities sum to 1, so
/// V* = r/(1−γ_r) on W, in closed form, no sweep (docs/exact.md, "When the risk is
/// computed"); π_win is the first argmin of Q under these values, as in [`min_risk`],
/// and the bound is that of one Bellman step, |TV − V|/(1−γ_r) (the rounding of the
/// sums of probabilities).
fn constant_risk<R: PerEntry + ?Sized>(
    p: &Product,
    w: &Winning,
    states: &[ProdState],
    risk: &R,
    r: f64,
    gamma_r: f64,
) -> RiskResult {
    let v = r / (1.0 - gamma_r);
    let mut values = StateVec::filled(f64::NAN, p.num_states());
    for &s in states {
        values[s] = v;
    }
    let mut policy = StateVec::filled(None, p.num_states());
    let mut bellman: f64 = 0.0;
    for &s in states {
        let mut best = f64::INFINITY;
        for c in p.choices(s).filter(|&c| w.allows(c)) {
            let q = q_value(p, c, risk, gamma_r, &values);
            if q < best {
                best = q;
                policy[s] = Some(c);
            }
        }
        bellman = bellman.max((best - v).abs());
    }
    RiskResult {
        values,
        policy,
        // error_bound = γ/(1−γ)·residual = |TV − V|/(1−γ).
        residual: if gamma_r > 0.0 {
            bellman / gamma_r
        } else {
            0.0
        },
        iterations: 0,
    }
}

/// Components solved between two progress reports.
const PROGRESS_EVERY: usize = 1024;

/// Solves V(s) = opt_{c ∈ choices(s)} Σ T·(Risk + γ·V) on `states` (min over the
/// choices if `minimise`, else the single choice), bottom SCC first, Gauss–Seidel
/// inside each. Successors outside `states` read NaN. Returns (values, error bound,
/// most sweeps of a component).
fn scc_gauss_seidel<I: Iterator<Item = ProdChoice>, R: PerEntry + ?Sized>(
    p: &Product,
    states: &[ProdState],
    choices: impl Fn(ProdState) -> I,
    minimise: bool,
    risk: &R,
    gamma: f64,
    eps: f64,
) -> (StateVec<f64>, f64, usize) {
    let n = p.num_states();
    let mut v = StateVec::filled(f64::NAN, n);
    if states.is_empty() {
        return (v, 0.0, 0);
    }
    let mut local = StateVec::filled(u32::MAX, n);
    for (i, &s) in states.iter().enumerate() {
        local[s] = i as u32;
        v[s] = 0.0;
    }
    let mut g = crate::graph::Csr {
        start: Vec::with_capacity(states.len() + 1),
        adj: Vec::new(),
    };
    g.start.push(0);
    for &s in states {
        for c in choices(s) {
            for &t in &p.succ_target[p.succs(c)] {
                let t = local[t];
                if t != u32::MAX {
                    g.adj.push(t);
                }
            }
        }
        g.start.push(g.adj.len() as u32);
    }
    let (comp, count) = crate::graph::tarjan(&g);
    let comp: Vec<Component> = comp.into_iter().map(Component).collect();
    // Members per component, each in descending state order.
    let members: IdGroups<Component, ProdState> = IdGroups::from_keyed(count as usize, || {
        (0..states.len()).rev().map(|i| (comp[i], states[i]))
    });
    let factor = if gamma < 1.0 {
        gamma / (1.0 - gamma)
    } else {
        f64::INFINITY
    };
    let update = |v: &StateVec<f64>, s: ProdState| -> f64 {
        let mut best = if minimise { f64::INFINITY } else { f64::NAN };
        for c in choices(s) {
            let x = q_value(p, c, risk, gamma, v);
            best = if minimise { best.min(x) } else { x };
        }
        best
    };
    // Error bound per component: B = γ/(1−γ)·Δ + γ·(largest B of a component below).
    let mut cbound: IdVec<Component, f64> = IdVec::filled(0.0, members.len());
    let mut most = 0usize;
    let progress = crate::progress::start(crate::progress::Task::Risk, Some(count as u64));
    for c in members.indices() {
        if c.index().is_multiple_of(PROGRESS_EVERY) {
            progress.set(c.index() as u64, None);
        }
        let ms = &members[c];
        let mut below: f64 = 0.0;
        let mut self_loop = false;
        for &s in ms {
            let i = local[s];
            for &t in g.succ(i) {
                let ct = comp[t as usize];
                if ct != c {
                    below = below.max(cbound[ct]);
                } else {
                    self_loop = true;
                }
            }
        }
        if ms.len() == 1 && !self_loop {
            // Exact given the components below: its error is at most γ times theirs.
            v[ms[0]] = update(&v, ms[0]);
            cbound[c] = gamma * below;
            most = most.max(1);
            continue;
        }
        let mut sweeps = 0;
        let mut delta = f64::INFINITY;
        while sweeps < MAX_ITERATIONS {
            sweeps += 1;
            delta = 0.0;
            let mut scale: f64 = 1.0;
            for &s in ms {
                let x = update(&v, s);
                delta = delta.max((x - v[s]).abs());
                scale = scale.max(x.abs());
                v[s] = x;
            }
            // Either rule keeps the bound ≤ eps given the components below are within
            // it; the second leaves room for a chain of components after this one.
            let own = factor * delta;
            if own + gamma * below <= eps
                || own <= (1.0 - gamma) * eps
                || delta <= 4.0 * f64::EPSILON * scale
            {
                break;
            }
        }
        cbound[c] = factor * delta + gamma * below;
        most = most.max(sweeps);
    }
    progress.finish(count as u64, None);
    // A second, global bound from one Bellman step: |V − V*| ≤ |TV − V|/(1−γ); it is
    // the tighter one when rounding noise, not the stopping rule, limits a chain of
    // components.
    let mut bellman: f64 = 0.0;
    for &s in states {
        bellman = bellman.max((update(&v, s) - v[s]).abs());
    }
    let bound = cbound
        .iter()
        .cloned()
        .fold(0.0, f64::max)
        .min(bellman / (1.0 - gamma).max(0.0));
    (v, bound, most)
}

/// Min discounted risk on W by linear programming (good_lp + clarabel): maximise Σ V
/// subject to V(s) ≤ Σ T·(Risk + γ_r·V) for every W_p choice. NaN outside W.
pub fn min_risk_lp<R: PerEntry + ?Sized>(
    p: &Product,
    w: &Winning,
    risk: &R,
    gamma_r: f64,
) -> crate::Result<StateVec<f64>> {
    use good_lp::{Expression, Solution, SolverModel, clarabel, variable};
    let n = p.num_states();
    let mut out = StateVec::filled(f64::NAN, n);
    let states: Vec<ProdState> = w.states.ones().map(ProdState::new).collect();
    if states.is_empty() {
        return Ok(out);
    }
    let (vars, var_of) = super::reach::state_vars(n, &states, || variable().min(0.0));
    let var = |s: ProdState| var_of[s].expect("W state has a variable");
    let objective: Expression = states.iter().map(|&s| var(s)).sum();
    let mut model = super::reach::tight(vars.maximise(objective).using(clarabel));
    for &s in &states {
        for c in p.choices(s) {
            if !w.allows(c) {
                continue;
            }
            let mut rhs = Expression::with_capacity(p.succs(c).len());
            let mut constant = 0.0;
            for e in p.succs(c) {
                constant += p.succ_prob[e] * risk.at(e);
                rhs.add_mul(p.succ_prob[e] * gamma_r, var(p.succ_target[e]));
            }
            rhs += constant;
            model.add_constraint(Expression::from(var(s)).leq(rhs));
        }
    }
    let sol = model
        .solve()
        .map_err(|e| crate::Error::Failed(format!("LP for min risk: {e}")))?;
    for &s in &states {
        out[s] = sol.value(var(s));
    }
    Ok(out)
}

/// The combined policy π*: π_win on W, π_tr outside.
pub fn combined(
    w: &Winning,
    tr: &StateVec<Option<ProdChoice>>,
    win: &StateVec<Option<ProdChoice>>,
) -> StateVec<Option<ProdChoice>> {
    tr.indices()
        .map(|s| {
            if w.states.contains(s.index()) {
                win[s]
            } else {
                tr[s]
            }
        })
        .collect()
}
