//! Phase 2: value iteration for the risk on the learned model over A_φ,
//! Q̃(s⊗,a) = Σ_s' T̃(s'|s,a) (R̃isk(s,a,s') + γ_r min_{a' ∈ A_φ(s⊗')} Q̃(s⊗',a')),
//! and π̃_win = an argmin (docs/semantics.md). T̃ is the predictive over the seen successors;
//! a successor outside W^∞ (possible only with the paper's learner before it has
//! converged) counts with value 0; pairs never sampled are used only when a state has
//! no sampled alive pair.

use super::data::Observations;
use super::region::Region;
use super::space::{ModelPair, PairKey, Ps, Space};
use crate::ids::{IdGroups, IdVec, id_type};
use crate::smdp::RiskMeasure;

/// π̃_win and Ṽ on W^∞ (per product state; `None`/NaN elsewhere).
pub struct Plan {
    /// The model pair chosen per product state in W^∞.
    pub choice: IdVec<Ps, Option<ModelPair>>,
    /// Ṽ per product state.
    pub value: IdVec<Ps, f64>,
    /// Sweeps until convergence.
    pub sweeps: u32,
}

id_type!(
    /// A row of the planning CSR: one state of `states`.
    StateRow
);
id_type!(
    /// A pair of the planning CSR.
    PlanPair
);

struct Edge {
    next: Ps,
    prob: f64,
    risk: f64,
}

/// Runs value iteration on the usable states of W^∞.
pub fn plan(
    space: &Space,
    region: &Region,
    obs: &Observations<PairKey>,
    per_model_pair: bool,
    risk: RiskMeasure,
    gamma_r: f64,
) -> Plan {
    let n = space.num_states();
    let states: Vec<Ps> = space
        .allowed
        .iter()
        .filter(|&p| region.alive_state(p))
        .collect();
    // CSR: per state its alive sampled pairs, per pair its edges.
    let mut pairs: IdGroups<StateRow, (ModelPair, PlanPair)> = IdGroups::default();
    let mut edges: IdGroups<PlanPair, Edge> = IdGroups::default();
    for &ps in &states {
        let (s, q) = space.split(ps);
        let alive: Vec<ModelPair> = space
            .model_pairs(s)
            .filter(|&mp| region.alive_pair(space.pp(mp, q)))
            .collect();
        let key = |mp: ModelPair| space.key(per_model_pair, mp, q);
        let sampled: Vec<ModelPair> = alive
            .iter()
            .copied()
            .filter(|&mp| obs.total(key(mp)) > 0)
            .collect();
        let use_pairs = if sampled.is_empty() { alive } else { sampled };
        for mp in use_pairs {
            let k = key(mp);
            for (s2, p) in obs.t_tilde(k) {
                let r = obs.d_tilde(k, s2).map_or(0.0, |d| d.risk(risk));
                edges.push(Edge {
                    next: space.succ(q, s2),
                    prob: p,
                    risk: r,
                });
            }
            let pair = edges.close();
            pairs.push((mp, pair));
        }
        pairs.close();
    }
    let mut value = IdVec::filled(f64::NAN, n);
    for &ps in &states {
        value[ps] = 0.0;
    }
    let v_of = |value: &IdVec<Ps, f64>, p: Ps| {
        let v = value[p];
        if v.is_nan() { 0.0 } else { v }
    };
    let mut sweeps = 0;
    let mut choice = IdVec::filled(None, n);
    loop {
        sweeps += 1;
        let mut delta: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for (i, &ps) in pairs.indices().zip(&states) {
            let mut best = f64::INFINITY;
            let mut arg = None;
            for &(mp, j) in &pairs[i] {
                let qv: f64 = edges[j]
                    .iter()
                    .map(|e| e.prob * (e.risk + gamma_r * v_of(&value, e.next)))
                    .sum();
                if qv < best {
                    best = qv;
                    arg = Some(mp);
                }
            }
            let best = if best.is_finite() { best } else { 0.0 };
            delta = delta.max((best - value[ps]).abs());
            scale = scale.max(best.abs());
            value[ps] = best;
            choice[ps] = arg;
        }
        if delta <= 1e-12 * scale.max(1.0) || sweeps >= 100_000 {
            break;
        }
    }
    Plan {
        choice,
        value,
        sweeps,
    }
}
