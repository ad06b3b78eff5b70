//! MODEL stage: semi-Markov decision processes — states with labels, actions,
//! transition probabilities T(s'|s,a) and dwell-time distributions D(·|s,a,s') —
//! loaded from TOML model files (explicit or `grid`). Depends on `diag` only.

pub mod dwell;
pub mod grid;
pub mod parse;
pub mod random;
pub mod risk;
pub mod sim;
pub mod write;

pub use dwell::Dwell;
pub use risk::RiskMeasure;

/// Index of a model state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StateId(pub u32);

/// Index of an action name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ActionId(pub u32);

/// One possible outcome of a choice: successor, probability, dwell distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The successor s'.
    pub target: StateId,
    /// T(s'|s,a) > 0.
    pub prob: f64,
    /// D(·|s,a,s').
    pub dwell: Dwell,
}

/// An enabled action of a state with its outcome distribution (probabilities sum to 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// The action taken.
    pub action: ActionId,
    /// Outcomes, sorted by target, one per distinct target.
    pub outcomes: Vec<Outcome>,
}

/// The specification a model file may carry, so `kobuchi check MODEL` needs nothing else.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// The LTL formula φ (Spot syntax).
    pub formula: String,
    /// Counter bound K of det(B,K).
    pub k: u32,
    /// Risk measure f applied to D(·|s,a,s').
    pub risk: RiskMeasure,
    /// Discount γ_r of the risk value.
    pub gamma_r: f64,
}

/// Grid geometry kept for pictures (only for models generated from a `grid` section).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GridInfo {
    /// Number of columns (x = 1..=width, 1 = left).
    pub width: u32,
    /// Number of rows (y = 1..=height, 1 = top).
    pub height: u32,
}

/// A semi-Markov decision process.
#[derive(Clone, Debug, PartialEq)]
pub struct Smdp {
    /// Model name (from the file, or the file stem).
    pub name: String,
    /// State names, index = [`StateId`].
    pub states: Vec<String>,
    /// Action names, index = [`ActionId`].
    pub actions: Vec<String>,
    /// Labels of each state (sorted, deduplicated proposition names).
    pub labels: Vec<Vec<String>>,
    /// Enabled choices of each state, sorted by action; never empty.
    pub choices: Vec<Vec<Choice>>,
    /// The initial state s_I.
    pub initial: StateId,
    /// The specification, if the file gives one.
    pub spec: Option<Spec>,
    /// Grid geometry, for grid models; `states[(y-1)*width + (x-1)]` is `(x,y)`.
    pub grid: Option<GridInfo>,
}

impl Smdp {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.states.len()
    }
    /// The state called `name`.
    pub fn state_by_name(&self, name: &str) -> Option<StateId> {
        self.states
            .iter()
            .position(|s| s == name)
            .map(|i| StateId(i as u32))
    }
    /// The choice of `s` for action `a`, if enabled.
    pub fn choice(&self, s: StateId, a: ActionId) -> Option<&Choice> {
        self.choices[s.0 as usize].iter().find(|c| c.action == a)
    }
    /// All proposition names used by some label, sorted.
    pub fn propositions(&self) -> Vec<String> {
        let mut all: Vec<String> = self.labels.iter().flatten().cloned().collect();
        all.sort();
        all.dedup();
        all
    }
}
