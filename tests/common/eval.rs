//! Test oracle: the former `exact::eval`, an independent evaluation of a given memoryless
//! product policy on the Markov chain it induces (its own chain, Tarjan bottom SCCs and
//! Gauss–Seidel), kept to check `exact::evaluate` against.

use fixedbitset::FixedBitSet;
use kobuchi::graph::{Csr, tarjan};
use kobuchi::product::{ProdChoice, ProdState, Product};

/// The successor entries of choice `c`, read off the raw CSR arrays.
fn succs(p: &Product, c: usize) -> std::ops::Range<usize> {
    p.succ_start[c] as usize..p.succ_start[c + 1] as usize
}

/// Whether `c` is a choice of state `s`, read off the raw CSR arrays.
fn owns(p: &Product, s: usize, c: usize) -> bool {
    (p.choice_start[s] as usize..p.choice_start[s + 1] as usize).contains(&c)
}

/// The target state of successor entry `e`.
fn succ_state(p: &Product, e: usize) -> usize {
    p.succ_target[e].index()
}

/// Half-width to which [`evaluate_safety`] iterates.
pub const SAFETY_PRECISION: f64 = 1e-13;
/// Relative precision to which [`evaluate_risk`] iterates.
pub const RISK_PRECISION: f64 = 1e-12;
const MAX_SWEEPS: usize = 10_000_000;

/// Pr(G ¬Acc⊗) from every state of the chain induced by `policy` (`policy[s]` is a
/// choice of `s`; a state with `None` counts as failing, value 0).
///
/// Graph analysis first: bottom SCCs free of Acc⊗ have value 1, states that cannot
/// reach them 0, states that cannot reach a 0-state 1; the rest (no end components
/// left) by interval iteration to a half-width of [`SAFETY_PRECISION`].
pub fn evaluate_safety(p: &Product, policy: &[Option<ProdChoice>]) -> Vec<f64> {
    let n = p.num_states();
    let chosen =
        |s: usize| -> Option<usize> { policy[s].map(|c| c.index()).filter(|&c| owns(p, s, c)) };
    let mut bad = FixedBitSet::with_capacity(n);
    for s in 0..n {
        if p.is_rejecting(ProdState::new(s)) || chosen(s).is_none() {
            bad.insert(s);
        }
    }
    let mut g = Csr {
        start: Vec::with_capacity(n + 1),
        adj: Vec::new(),
    };
    g.start.push(0);
    for s in 0..n {
        if !bad.contains(s)
            && let Some(c) = chosen(s)
        {
            g.adj.extend(succs(p, c).map(|e| succ_state(p, e) as u32));
        }
        g.start.push(g.adj.len() as u32);
    }
    let (comp, count) = tarjan(&g);
    // A component is bottom iff no edge leaves it; bad states have no edges but are
    // excluded explicitly.
    let mut leaves = FixedBitSet::with_capacity(count as usize);
    for s in 0..n {
        if bad.contains(s) {
            leaves.insert(comp[s] as usize);
        }
        for &t in g.succ(s as u32) {
            if comp[t as usize] != comp[s] {
                leaves.insert(comp[s] as usize);
            }
        }
    }
    let good = set_of(n, (0..n).filter(|&s| !leaves.contains(comp[s] as usize)));
    reach_in_chain(p, &g, &chosen, &good)
}

/// Pr(F `target`) from every state of the chain induced by `policy` (a state without a
/// valid choice is absorbing). Same method and precision as [`evaluate_safety`].
pub fn evaluate_reach(
    p: &Product,
    policy: &[Option<ProdChoice>],
    target: &FixedBitSet,
) -> Vec<f64> {
    let n = p.num_states();
    let chosen =
        |s: usize| -> Option<usize> { policy[s].map(|c| c.index()).filter(|&c| owns(p, s, c)) };
    let mut g = Csr {
        start: Vec::with_capacity(n + 1),
        adj: Vec::new(),
    };
    g.start.push(0);
    for s in 0..n {
        if !target.contains(s)
            && let Some(c) = chosen(s)
        {
            g.adj.extend(succs(p, c).map(|e| succ_state(p, e) as u32));
        }
        g.start.push(g.adj.len() as u32);
    }
    reach_in_chain(p, &g, &chosen, target)
}

/// Probability of reaching `target` in the chain `g` (edges of the chosen choices;
/// target and failing states have none): 0/1 by graph analysis, the rest (which has
/// no bottom component) by Gauss–Seidel interval iteration.
fn reach_in_chain(
    p: &Product,
    g: &Csr,
    chosen: &dyn Fn(usize) -> Option<usize>,
    target: &FixedBitSet,
) -> Vec<f64> {
    let n = p.num_states();
    let rev = g.reverse();
    let reach_good = backward(&rev, target);
    let zero = set_of(n, (0..n).filter(|&s| !reach_good.contains(s)));
    let reach_zero = backward(&rev, &zero);
    let mut lower = vec![0.0; n];
    let mut upper = vec![0.0; n];
    let mut rest = Vec::new();
    for s in 0..n {
        if !reach_zero.contains(s) {
            lower[s] = 1.0;
            upper[s] = 1.0;
        } else if !zero.contains(s) {
            upper[s] = 1.0;
            rest.push(s as u32);
        }
    }
    // Gauss–Seidel in backward-BFS order from the value-1 states.
    let ones = set_of(n, (0..n).filter(|&s| lower[s] == 1.0));
    let order = bfs_order(&rev, &ones, &rest);
    for _ in 0..MAX_SWEEPS {
        if order.is_empty() {
            break;
        }
        let mut width: f64 = 0.0;
        let mut changed = false;
        for &s in &order {
            let c = chosen(s as usize).expect("a state with edges has a choice");
            let (mut lo, mut up) = (0.0, 0.0);
            for e in succs(p, c) {
                let t = succ_state(p, e);
                lo += p.succ_prob[e] * lower[t];
                up += p.succ_prob[e] * upper[t];
            }
            changed |= lower[s as usize] != lo || upper[s as usize] != up;
            lower[s as usize] = lo;
            upper[s as usize] = up;
            width = width.max(up - lo);
        }
        if width <= 2.0 * SAFETY_PRECISION || !changed {
            break;
        }
    }
    lower
        .iter()
        .zip(&upper)
        .map(|(l, u)| 0.5 * (l + u))
        .collect()
}

/// E[Σ γ_r^n Risk(s_n, a_n, s_{n+1})] from every state under `policy` (`risk` per
/// successor entry), by value iteration until γ_r/(1−γ_r)·residual is at most
/// [`RISK_PRECISION`] relative to the largest value. NaN where the policy is undefined
/// somewhere the chain can go.
pub fn evaluate_risk<R: kobuchi::product::PerEntry + ?Sized>(
    p: &Product,
    policy: &[Option<ProdChoice>],
    risk: &R,
    gamma_r: f64,
) -> Vec<f64> {
    let n = p.num_states();
    let chosen: Vec<Option<usize>> = (0..n)
        .map(|s| policy[s].map(|c| c.index()).filter(|&c| owns(p, s, c)))
        .collect();
    let mut v: Vec<f64> = chosen
        .iter()
        .map(|c| if c.is_some() { 0.0 } else { f64::NAN })
        .collect();
    let factor = gamma_r / (1.0 - gamma_r);
    let mut next = v.clone();
    for _ in 0..MAX_SWEEPS {
        let mut residual: f64 = 0.0;
        let mut scale: f64 = 1.0;
        for s in 0..n {
            if let Some(c) = chosen[s] {
                let x: f64 = succs(p, c)
                    .map(|e| p.succ_prob[e] * (risk.at(e) + gamma_r * v[succ_state(p, e)]))
                    .sum();
                residual = residual.max((x - v[s]).abs());
                scale = scale.max(x.abs());
                next[s] = x;
            }
        }
        std::mem::swap(&mut v, &mut next);
        if factor * residual <= RISK_PRECISION * scale || residual <= 4.0 * f64::EPSILON * scale {
            break;
        }
    }
    v
}

/// A bit set of capacity `n` (a collected one would only be as long as its largest member).
fn set_of(n: usize, members: impl Iterator<Item = usize>) -> FixedBitSet {
    let mut b = FixedBitSet::with_capacity(n);
    b.extend(members);
    b
}

fn backward(rev: &Csr, from: &FixedBitSet) -> FixedBitSet {
    let mut seen = FixedBitSet::with_capacity(rev.len());
    seen.union_with(from);
    let mut stack: Vec<u32> = from.ones().map(|s| s as u32).collect();
    while let Some(t) = stack.pop() {
        for &s in rev.succ(t) {
            if !seen.put(s as usize) {
                stack.push(s);
            }
        }
    }
    seen
}

fn bfs_order(rev: &Csr, from: &FixedBitSet, rest: &[u32]) -> Vec<u32> {
    let mut wanted = FixedBitSet::with_capacity(rev.len());
    for &s in rest {
        wanted.insert(s as usize);
    }
    let mut order = Vec::with_capacity(rest.len());
    let mut queue: Vec<u32> = from.ones().map(|s| s as u32).collect();
    let mut head = 0;
    while head < queue.len() {
        let t = queue[head];
        head += 1;
        for &s in rev.succ(t) {
            if wanted.contains(s as usize) {
                wanted.set(s as usize, false);
                order.push(s);
                queue.push(s);
            }
        }
    }
    order.extend(wanted.ones().map(|s| s as u32));
    order
}
