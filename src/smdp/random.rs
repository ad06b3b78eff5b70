//! Small random SMDPs for tests elsewhere (export/Storm agreement, product, learning):
//! random supports, dyadic probabilities that sum to exactly 1, random dwell families
//! with dyadic parameters (so they print exactly), random labels over `p0, p1, …`.

use rand::{Rng, RngExt};

use super::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};

/// Probabilities are multiples of 1/`PROB_UNITS` (a power of two: sums are exact).
pub const PROB_UNITS: u32 = 64;

/// Largest number of successors of one choice.
pub const MAX_SUPPORT: usize = 3;

/// A random SMDP named `random` with states `s0…`, actions `a0…`, propositions
/// `p0…p{num_aps-1}` (each state carries each with probability ½), initial `s0`, no
/// spec. Every state enables a non-empty random subset of the actions; each choice has
/// 1..=3 distinct successors with probabilities in multiples of 1/64 summing to 1.
/// Every action is enabled in some state. `num_states` and `num_actions` are raised
/// to at least 1. Same RNG state → same model.
pub fn random_smdp<R: Rng + ?Sized>(
    rng: &mut R,
    num_states: usize,
    num_actions: usize,
    num_aps: usize,
) -> Smdp {
    let (n, m) = (num_states.max(1), num_actions.max(1));
    let aps: Vec<String> = (0..num_aps).map(|i| format!("p{i}")).collect();
    let labels = (0..n)
        .map(|_| {
            aps.iter()
                .filter(|_| rng.random_bool(0.5))
                .cloned()
                .collect()
        })
        .collect();
    let mut choices: Vec<Vec<Choice>> = (0..n)
        .map(|_| {
            let mut enabled: Vec<usize> = (0..m).filter(|_| rng.random_bool(0.7)).collect();
            if enabled.is_empty() {
                enabled.push(rng.random_range(0..m));
            }
            enabled
                .into_iter()
                .map(|a| Choice {
                    action: ActionId(a as u32),
                    outcomes: random_outcomes(rng, n),
                })
                .collect()
        })
        .collect();
    // Every action is enabled somewhere (model files reject unused actions).
    for a in 0..m {
        let action = ActionId(a as u32);
        if !choices.iter().flatten().any(|c| c.action == action) {
            let s = rng.random_range(0..n);
            let outcomes = random_outcomes(rng, n);
            choices[s].push(Choice { action, outcomes });
            choices[s].sort_by_key(|c| c.action);
        }
    }
    Smdp {
        name: "random".to_string(),
        states: (0..n).map(|i| format!("s{i}")).collect(),
        actions: (0..m).map(|i| format!("a{i}")).collect(),
        labels,
        choices,
        initial_states: vec![StateId(0)],
        empty_labels: Vec::new(),
        spec: None,
        grid: None,
    }
}

/// 1..=min(3, n) distinct targets, sorted, with dyadic probabilities summing to 1.
fn random_outcomes<R: Rng + ?Sized>(rng: &mut R, n: usize) -> Vec<Outcome> {
    let size = rng.random_range(1..=MAX_SUPPORT.min(n));
    let mut targets: Vec<u32> = Vec::with_capacity(size);
    while targets.len() < size {
        let t = rng.random_range(0..n as u32);
        if !targets.contains(&t) {
            targets.push(t);
        }
    }
    targets.sort_unstable();
    // size − 1 distinct cut points in 1..PROB_UNITS split the units into positive parts.
    let mut cuts: Vec<u32> = Vec::with_capacity(size + 1);
    while cuts.len() < size - 1 {
        let c = rng.random_range(1..PROB_UNITS);
        if !cuts.contains(&c) {
            cuts.push(c);
        }
    }
    cuts.push(0);
    cuts.push(PROB_UNITS);
    cuts.sort_unstable();
    targets
        .into_iter()
        .zip(cuts.windows(2))
        .map(|(t, w)| Outcome {
            target: StateId(t),
            prob: f64::from(w[1] - w[0]) / f64::from(PROB_UNITS),
            dwell: random_dwell(rng),
        })
        .collect()
}

/// A uniformly chosen family with parameters on a grid of dyadic values.
pub fn random_dwell<R: Rng + ?Sized>(rng: &mut R) -> Dwell {
    let family = rng.random_range(0..7u32);
    let k = rng.random_range(1..=4u32);
    // j/4 for j in lo..=hi.
    let mut q = |lo: u32, hi: u32| f64::from(rng.random_range(lo..=hi)) / 4.0;
    match family {
        0 => Dwell::Exponential { mean: q(2, 32) },
        1 => Dwell::Gamma {
            shape: q(2, 16),
            scale: q(1, 8),
        },
        2 => Dwell::Erlang { k, rate: q(2, 16) },
        3 => Dwell::Deterministic { value: q(0, 20) },
        4 => {
            let low = q(0, 12);
            Dwell::Uniform {
                low,
                high: low + q(2, 12),
            }
        }
        5 => Dwell::LogNormal {
            mu: q(0, 10) - 1.0,
            sigma: q(1, 5),
        },
        _ => Dwell::Weibull {
            shape: q(2, 12),
            scale: q(2, 20),
        },
    }
}
