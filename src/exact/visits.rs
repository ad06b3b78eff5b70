//! Expected visits of the transient states of a policy's induced chain, from the
//! initial state: the y with y = e_init + Qᵀy, Q the chain restricted to the states
//! outside `safe` (those that reach a failing state), a failing state passing nothing
//! on. A ranking quantity for the explanation of where a policy loses value, not a
//! certified one.
//!
//! Solved component by component in topological order (graph::tarjan): the acyclic
//! part in one pass; a component of at most [`DENSE_MAX`] states by Gaussian elimination
//! (exact up to rounding, whatever its mixing time); a larger one by Gauss–Seidel with
//! the self-loop solved in place, to a relative change below 1e-14 or [`MAX_SWEEPS`]
//! sweeps. A plain Gauss–Seidel over all states needs a number of sweeps that grows
//! like 1/(1 − ρ) (ρ the spectral radius of Q): a state that stays with probability
//! 1 − 10⁻⁹ took a million sweeps (fuzz/regressions/invariant/).

use super::evaluate::{MAX_SWEEPS, Reverse};
use crate::graph::{Csr, tarjan};
use crate::policy::InducedChain;
use crate::product::{ProdState, Product, StateSet, StateVec};

/// Largest component solved by elimination (m³/3 operations: 8.7·10⁴ at 64).
pub(crate) const DENSE_MAX: usize = 64;

/// The expected visits of every product state (0 on `safe` and on states the initial
/// one does not reach); `bad` holds the failing states.
pub(crate) fn expected_visits(
    p: &Product,
    chain: &InducedChain,
    rev: &Reverse,
    safe: &StateSet,
    bad: &StateSet,
) -> Vec<f64> {
    let n = p.num_states();
    let mut y = StateVec::filled(0.0, n);
    let init = p.initial();
    if safe.contains(init) {
        return y.into_raw();
    }
    let order = transient_from(init, chain, safe, bad);
    // Local numbering of the transient states, and the chain among them.
    let mut local = StateVec::filled(u32::MAX, n);
    for (i, &s) in order.iter().enumerate() {
        local[s] = i as u32;
    }
    let g = Csr::from_fn(order.len(), |i| {
        let s = order[i];
        let succ = chain.succ(s).map(|e| local[chain.target[e]]);
        let passes = !bad.contains(s);
        succ.filter(|&t| passes && t != u32::MAX)
            .collect::<Vec<_>>()
    });
    let (comp, count) = tarjan(&g);
    let mut members: Vec<Vec<ProdState>> = vec![Vec::new(); count as usize];
    for (i, &c) in comp.iter().enumerate() {
        members[c as usize].push(order[i]);
    }
    // Tarjan numbers sinks first: the highest number has no predecessor component.
    for c in (0..count as usize).rev() {
        let in_c = |u: ProdState| comp[local[u] as usize] as usize == c;
        let flow = |s: ProdState, y: &StateVec<f64>| -> f64 {
            let mut x = if s == init { 1.0 } else { 0.0 };
            for &(u, prob) in &rev[s] {
                if local[u] != u32::MAX && !bad.contains(u) && !in_c(u) {
                    x += y[u] * prob;
                }
            }
            x
        };
        let b: Vec<f64> = members[c].iter().map(|&s| flow(s, &y)).collect();
        let m = &members[c];
        let inner = |s: ProdState| {
            rev[s]
                .iter()
                .filter(|&&(u, _)| local[u] != u32::MAX && !bad.contains(u) && in_c(u))
        };
        if m.len() == 1 {
            let s = m[0];
            let stay: f64 = inner(s).map(|&(_, pr)| pr).sum();
            y[s] = b[0] / (1.0 - stay);
        } else if m.len() <= DENSE_MAX {
            let pos = |u: ProdState| m.iter().position(|&v| v == u).expect("member");
            let mut a = vec![vec![0.0; m.len()]; m.len()];
            for (i, &s) in m.iter().enumerate() {
                a[i][i] = 1.0;
                for &(u, pr) in inner(s) {
                    a[i][pos(u)] -= pr;
                }
            }
            for (&s, x) in m.iter().zip(solve_dense(a, b)) {
                y[s] = x;
            }
        } else {
            gauss_seidel(m, &b, &mut y, |s| inner(s).copied());
        }
    }
    y.into_raw()
}

/// The states outside `safe` that the initial state reaches without passing through a
/// failing state (failing states themselves included), in BFS order.
fn transient_from(
    init: ProdState,
    chain: &InducedChain,
    safe: &StateSet,
    bad: &StateSet,
) -> Vec<ProdState> {
    let mut seen = StateSet::with_capacity(chain.num_states());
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
            let t = chain.target[e];
            if !safe.contains(t) && !seen.put(t) {
                order.push(t);
            }
        }
    }
    order
}

/// y_C = b + (inner edges) y_C on one large component, self-loops solved in place.
fn gauss_seidel<I: Iterator<Item = (ProdState, f64)>>(
    members: &[ProdState],
    b: &[f64],
    y: &mut StateVec<f64>,
    inner: impl Fn(ProdState) -> I,
) {
    for _ in 0..MAX_SWEEPS {
        let (mut delta, mut scale): (f64, f64) = (0.0, 0.0);
        for (&s, &bs) in members.iter().zip(b) {
            let (mut x, mut stay) = (bs, 0.0);
            for (u, pr) in inner(s) {
                if u == s {
                    stay += pr;
                } else {
                    x += y[u] * pr;
                }
            }
            let x = x / (1.0 - stay);
            delta = delta.max((x - y[s]).abs());
            scale = scale.max(x);
            y[s] = x;
        }
        if delta <= 1e-14 * scale {
            break;
        }
    }
}

/// The solution of a x = b by Gaussian elimination with partial pivoting (a is
/// I − Qᵀ on a transient component: non-singular). Hand-written: nalgebra would be a
/// direct dependency for these 25 lines.
fn solve_dense(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let m = b.len();
    for k in 0..m {
        let piv = (k..m)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .expect("k < m");
        a.swap(k, piv);
        b.swap(k, piv);
        for i in k + 1..m {
            let f = a[i][k] / a[k][k];
            if f != 0.0 {
                let (above, below) = a.split_at_mut(i);
                for (x, &y) in below[0][k..].iter_mut().zip(&above[k][k..]) {
                    *x -= f * y;
                }
                b[i] -= f * b[k];
            }
        }
    }
    let mut x = vec![0.0; m];
    for k in (0..m).rev() {
        let s: f64 = (k + 1..m).map(|j| a[k][j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::solve_dense;

    #[test]
    fn elimination_solves_a_known_system() {
        // (I − Qᵀ) for the 2-cycle 0 → 1 (p = 0.9), 1 → 0 (p = 0.5): visits from 0 are
        // 1/(1 − 0.45) and 0.9/(1 − 0.45), by the geometric series of returns.
        let a = vec![vec![1.0, -0.5], vec![-0.9, 1.0]];
        let x = solve_dense(a, vec![1.0, 0.0]);
        assert!((x[0] - 1.0 / 0.55).abs() < 1e-12, "{x:?}");
        assert!((x[1] - 0.9 / 0.55).abs() < 1e-12, "{x:?}");
    }
}
