//! π_tr: Q-learning outside the learned W^∞ with the paper's reward R and discount Γ
//! (R = (1 − γ_acc) r_n and Γ = γ_acc on Acc⊗, R = 0 and Γ = γ elsewhere), ε-greedy
//! behaviour, Robbins–Monro steps α_i = 1/n_i^ω, and episodes ending on entering W^∞
//! (value 0: R is 0 there forever), on entering Acc⊗ (absorbing, value r_n in closed
//! form), or after `tr_max_steps`.

use super::config::LearnConfig;
use super::region::Region;
use super::space::{Ps, Space};
use crate::smdp::StateId;
use crate::smdp::sim::Simulator;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// The learned Q of π_tr (per product pair; 0 where never updated) and its step count.
pub struct Transient {
    /// Q(s⊗, a) per product pair.
    pub q: Vec<f64>,
    /// Simulated steps spent.
    pub transitions: u64,
}

fn greedy(space: &Space, q: &[f64], ps: Ps, rng: Option<&mut ChaCha8Rng>) -> u32 {
    let (s, qa) = space.split(ps);
    let pairs = space.model_pairs(s);
    let best = pairs
        .clone()
        .map(|mp| q[space.pp(mp, qa) as usize])
        .fold(f64::NEG_INFINITY, f64::max);
    let ties: Vec<u32> = pairs
        .filter(|&mp| q[space.pp(mp, qa) as usize] == best)
        .collect();
    match rng {
        Some(r) if ties.len() > 1 => ties[r.random_range(0..ties.len())],
        _ => ties[0],
    }
}

/// Learns π_tr on the usable states outside W^∞.
pub fn learn(
    sim: &mut impl Simulator,
    space: &Space,
    region: &Region,
    cfg: &LearnConfig,
    rng: &mut ChaCha8Rng,
) -> Transient {
    let mut q = vec![0.0; space.num_pairs()];
    let mut n = vec![0u32; space.num_pairs()];
    let outside: Vec<Ps> = space
        .allowed
        .ones()
        .map(|p| p as Ps)
        .filter(|&p| !space.rejecting(p) && !region.alive_state(p))
        .collect();
    let mut transitions = 0;
    if outside.is_empty() {
        return Transient { q, transitions };
    }
    for _ in 0..cfg.tr_episodes {
        let mut cur = outside[rng.random_range(0..outside.len())];
        sim.reset(StateId(space.split(cur).0));
        for _ in 0..cfg.tr_max_steps {
            let (s, qa) = space.split(cur);
            let mp = if rng.random::<f64>() < cfg.tr_epsilon {
                let r = space.model_pairs(s);
                r.start + rng.random_range(0..r.len() as u32)
            } else {
                greedy(space, &q, cur, Some(rng))
            };
            let (s2, _) = sim.step(space.mp_action[mp as usize]);
            transitions += 1;
            let next = space.succ(qa, s2.0);
            let (target, done) = if region.alive_state(next) {
                (0.0, true)
            } else if space.rejecting(next) {
                // R + Γ·V(Acc⊗) with V(Acc⊗) = Σ_t γ_acc^t (1 − γ_acc) r_n = r_n.
                ((1.0 - cfg.gamma_acc) * cfg.r_n + cfg.gamma_acc * cfg.r_n, true)
            } else {
                let (s3, q3) = space.split(next);
                let m = space
                    .model_pairs(s3)
                    .map(|m| q[space.pp(m, q3) as usize])
                    .fold(f64::NEG_INFINITY, f64::max);
                (cfg.gamma * m, false)
            };
            let pp = space.pp(mp, qa) as usize;
            n[pp] += 1;
            let alpha = (n[pp] as f64).powf(-cfg.tr_omega);
            q[pp] += alpha * (target - q[pp]);
            if done {
                break;
            }
            cur = next;
        }
    }
    Transient { q, transitions }
}

/// π_tr(s⊗): an argmax of the learned Q (lowest action on ties).
pub fn policy(space: &Space, tr: &Transient, ps: Ps) -> u32 {
    greedy(space, &tr.q, ps, None)
}
