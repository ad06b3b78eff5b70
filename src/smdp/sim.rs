//! The simulator interface: the only view of a model the learner gets. Owner: learning.
//!
//! A learner holds a `&mut impl Simulator` and never an [`Smdp`]: it can ask which
//! states exist, their labels and enabled actions (the structure an agent sees), put the
//! system into a state and take an action, but it cannot read T or D. The one
//! implementation, [`ModelSimulator`], owns the true model privately.

use super::{ActionId, Choice, Dwell, Smdp, StateId};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What a learner may do with the system: observe structure, reset, and act.
pub trait Simulator {
    /// Number of model states.
    fn num_states(&self) -> usize;
    /// Number of action names.
    fn num_actions(&self) -> usize;
    /// The initial state s_I.
    fn initial(&self) -> StateId;
    /// The labels L(s) (sorted proposition names).
    fn labels(&self, s: StateId) -> &[String];
    /// The actions enabled in `s`, sorted; never empty.
    fn enabled(&self, s: StateId) -> &[ActionId];
    /// The current state.
    fn current(&self) -> StateId;
    /// Puts the system into state `s`.
    fn reset(&mut self, s: StateId);
    /// Takes action `a` in the current state: the successor and the dwell time spent.
    /// `a` must be enabled in the current state (a learner bug otherwise; it panics).
    fn step(&mut self, a: ActionId) -> (StateId, f64);
    /// Number of steps simulated since creation.
    fn steps(&self) -> u64;
}

/// A simulator backed by a known [`Smdp`] (kept private) and a seeded ChaCha8 stream.
pub struct ModelSimulator {
    smdp: Smdp,
    enabled: Vec<Vec<ActionId>>,
    rng: ChaCha8Rng,
    current: StateId,
    steps: u64,
}

impl ModelSimulator {
    /// A simulator of `smdp` starting in its initial state, drawing from `seed`.
    pub fn new(smdp: Smdp, seed: u64) -> Self {
        let enabled = smdp
            .choices
            .iter()
            .map(|cs| cs.iter().map(|c| c.action).collect())
            .collect();
        let current = smdp.initial();
        ModelSimulator {
            smdp,
            enabled,
            rng: ChaCha8Rng::seed_from_u64(seed),
            current,
            steps: 0,
        }
    }
}

impl Simulator for ModelSimulator {
    fn num_states(&self) -> usize {
        self.smdp.num_states()
    }
    fn num_actions(&self) -> usize {
        self.smdp.actions.len()
    }
    fn initial(&self) -> StateId {
        self.smdp.initial()
    }
    fn labels(&self, s: StateId) -> &[String] {
        &self.smdp.labels[s.0 as usize]
    }
    fn enabled(&self, s: StateId) -> &[ActionId] {
        &self.enabled[s.0 as usize]
    }
    fn current(&self) -> StateId {
        self.current
    }
    fn reset(&mut self, s: StateId) {
        self.current = s;
    }
    fn step(&mut self, a: ActionId) -> (StateId, f64) {
        let choice = self
            .smdp
            .choice(self.current, a)
            .expect("the learner takes only enabled actions");
        let (pick, tau) = sample_outcome(choice, &mut self.rng);
        let o = &choice.outcomes[pick];
        self.current = o.target;
        self.steps += 1;
        (o.target, tau)
    }
    fn steps(&self) -> u64 {
        self.steps
    }
}

/// One step of `choice`: the index of the outcome drawn (one uniform number against the
/// cumulative probabilities) and its dwell time — the one sampler of every simulator
/// (this one and the product's batched `product::sim::BatchSim`).
pub fn sample_outcome(choice: &Choice, rng: &mut ChaCha8Rng) -> (usize, f64) {
    let u: f64 = rng.random();
    let mut acc = 0.0;
    let mut pick = choice.outcomes.len() - 1;
    for (i, o) in choice.outcomes.iter().enumerate() {
        acc += o.prob;
        if u < acc {
            pick = i;
            break;
        }
    }
    (pick, sample_dwell(&choice.outcomes[pick].dwell, rng))
}

/// One dwell time drawn from `d` (the model's seeded sampler).
fn sample_dwell(d: &Dwell, rng: &mut ChaCha8Rng) -> f64 {
    d.sample(rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::smdp::{Choice, Outcome};

    fn coin() -> Smdp {
        let out = |t, p, m| Outcome {
            target: StateId(t),
            prob: p,
            dwell: Dwell::Exponential { mean: m },
        };
        Smdp {
            name: "coin".into(),
            states: vec!["s0".into(), "s1".into()],
            actions: vec!["go".into()],
            labels: vec![vec![], vec!["a".into()]],
            choices: vec![
                vec![Choice {
                    action: ActionId(0),
                    outcomes: vec![out(0, 0.3, 2.0), out(1, 0.7, 5.0)],
                }],
                vec![Choice {
                    action: ActionId(0),
                    outcomes: vec![out(1, 1.0, 1.0)],
                }],
            ],
            initial_states: vec![StateId(0)],
            empty_labels: Vec::new(),
            spec: None,
            grid: None,
        }
    }

    #[test]
    fn frequencies_and_dwell_means_match_the_model() {
        let mut sim = ModelSimulator::new(coin(), 7);
        let n = 40_000;
        let (mut hits, mut t0, mut t1) = (0u32, 0.0, 0.0);
        for _ in 0..n {
            sim.reset(StateId(0));
            let (s, tau) = sim.step(ActionId(0));
            if s == StateId(1) {
                hits += 1;
                t1 += tau;
            } else {
                t0 += tau;
            }
        }
        let p = hits as f64 / n as f64;
        // Binomial standard error ≈ 0.0023: 5 sigma.
        assert!((p - 0.7).abs() < 0.012, "p = {p}");
        assert!((t1 / hits as f64 - 5.0).abs() < 0.15);
        assert!((t0 / (n - hits) as f64 - 2.0).abs() < 0.1);
        assert_eq!(sim.steps(), n as u64);
    }

    #[test]
    fn same_seed_same_stream() {
        let run = |seed| {
            let mut sim = ModelSimulator::new(coin(), seed);
            (0..50)
                .map(|_| {
                    sim.reset(StateId(0));
                    sim.step(ActionId(0))
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }
}
