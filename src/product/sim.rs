//! The batched simulator of the product: N environments, each a run of the product
//! SMDP S × det(B,K) with its own ChaCha8 stream (stream i of one seed), stepped in one
//! call. It samples with the model simulator's one sampler
//! ([`crate::smdp::sim::sample_outcome`]) and keeps no model: every call borrows the
//! model and its product. Episodes end when the run enters Acc⊗ (`terminated`) or after
//! `max_steps` steps (`truncated`); with autoreset, the step after the end resets the
//! environment to the initial product state and ignores its action (Gymnasium's
//! next-step autoreset).

use super::{ProdState, Product};
use crate::smdp::sim::sample_outcome;
use crate::smdp::{ActionId, Smdp};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// An action that is not enabled where it was taken.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InvalidAction {
    /// The environment.
    pub env: usize,
    /// Its product state.
    pub state: ProdState,
    /// The action given.
    pub action: u32,
}

/// What one batched step produced, per environment.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BatchStep {
    /// The product state after the step (the initial state after a reset).
    pub state: Vec<u32>,
    /// The sojourn τ of the step (0 after a reset).
    pub dwell: Vec<f64>,
    /// Whether the step entered Acc⊗.
    pub terminated: Vec<bool>,
    /// Whether the step reached the episode's step limit (and not Acc⊗).
    pub truncated: Vec<bool>,
    /// Whether this step was a reset (its action ignored).
    pub reset: Vec<bool>,
}

impl BatchStep {
    fn resize(&mut self, n: usize) {
        self.state.resize(n, 0);
        self.dwell.resize(n, 0.0);
        self.terminated.resize(n, false);
        self.truncated.resize(n, false);
        self.reset.resize(n, false);
    }
}

/// N product runs with their random streams.
#[derive(Clone, Debug)]
pub struct BatchSim {
    initial: ProdState,
    state: Vec<ProdState>,
    rng: Vec<ChaCha8Rng>,
    elapsed: Vec<u32>,
    done: Vec<bool>,
    steps: u64,
}

/// Stream `i` of `seed`: the random stream of environment `i`.
pub(crate) fn env_rng(seed: u64, i: usize) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(i as u64);
    r
}

impl BatchSim {
    /// `n` environments in the initial state of `p`, environment i drawing from stream i
    /// of `seed`.
    pub fn new(p: &Product, n: usize, seed: u64) -> BatchSim {
        BatchSim {
            initial: p.initial(),
            state: vec![p.initial(); n],
            rng: (0..n).map(|i| env_rng(seed, i)).collect(),
            elapsed: vec![0; n],
            done: vec![false; n],
            steps: 0,
        }
    }
    /// Number of environments.
    pub fn len(&self) -> usize {
        self.state.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.state.is_empty()
    }
    /// Restarts every stream: environment i draws from stream i of `seed`.
    pub fn seed(&mut self, seed: u64) {
        for (i, r) in self.rng.iter_mut().enumerate() {
            *r = env_rng(seed, i);
        }
    }
    /// Restarts environment `i`'s stream from `seed` (stream 0).
    pub fn seed_env(&mut self, i: usize, seed: u64) {
        self.rng[i] = env_rng(seed, 0);
    }
    /// Puts environment `i` into the initial product state.
    pub fn reset_env(&mut self, i: usize) {
        self.state[i] = self.initial;
        self.elapsed[i] = 0;
        self.done[i] = false;
    }
    /// Puts every environment into the initial product state.
    pub fn reset(&mut self) {
        for i in 0..self.len() {
            self.reset_env(i);
        }
    }
    /// The current product states.
    pub fn states(&self) -> &[ProdState] {
        &self.state
    }
    /// Steps taken in the current episode, per environment.
    pub fn elapsed(&self) -> &[u32] {
        &self.elapsed
    }
    /// Model steps simulated since creation (resets not counted).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Steps every environment with its action (an action index per environment).
    /// With `autoreset`, an environment whose episode ended at its previous step is
    /// reset instead. `max_steps` truncates episodes (None: never). An action not
    /// enabled at its environment's state is an error, and no environment moves.
    pub fn step(
        &mut self,
        m: &Smdp,
        p: &Product,
        actions: &[u32],
        max_steps: Option<u32>,
        autoreset: bool,
        out: &mut BatchStep,
    ) -> Result<(), InvalidAction> {
        assert_eq!(actions.len(), self.len(), "one action per environment");
        let n = self.len();
        let mut choice = Vec::with_capacity(n);
        for (i, &a) in actions.iter().enumerate() {
            let s = self.state[i];
            if autoreset && self.done[i] {
                choice.push(None);
                continue;
            }
            let c = p.choices(s).find(|&c| p.choice_action[c] == ActionId(a));
            match c {
                Some(c) => choice.push(Some(c)),
                None => {
                    return Err(InvalidAction {
                        env: i,
                        state: s,
                        action: a,
                    });
                }
            }
        }
        out.resize(n);
        for (i, c) in choice.into_iter().enumerate() {
            let Some(c) = c else {
                self.reset_env(i);
                out.state[i] = self.initial.0;
                out.dwell[i] = 0.0;
                out.terminated[i] = false;
                out.truncated[i] = false;
                out.reset[i] = true;
                continue;
            };
            let ms = p.model_state[self.state[i]];
            let mc = &m.choices[ms as usize][p.choice_model[c] as usize];
            let (pick, tau) = sample_outcome(mc, &mut self.rng[i]);
            let e = p.succs(c).start + pick;
            debug_assert_eq!(p.outcome(c, e), pick);
            let next = p.succ_target[e];
            self.state[i] = next;
            self.elapsed[i] += 1;
            self.steps += 1;
            let term = p.is_rejecting(next);
            let trunc = !term && max_steps.is_some_and(|k| self.elapsed[i] >= k);
            self.done[i] = term || trunc;
            out.state[i] = next.0;
            out.dwell[i] = tau;
            out.terminated[i] = term;
            out.truncated[i] = trunc;
            out.reset[i] = false;
        }
        Ok(())
    }
}
