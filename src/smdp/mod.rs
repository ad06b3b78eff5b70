//! MODEL stage: semi-Markov decision processes — states with labels, actions,
//! transition probabilities T(s'|s,a) and dwell-time distributions D(·|s,a,s') —
//! loaded from TOML model files (explicit or `grid`). Depends on `diag`, and on `ltl`
//! to check the formula of a `[spec]`.

pub mod csr;
pub mod dwell;
pub mod explicit;
pub mod grid;
pub mod names;
pub mod parse;
pub mod random;
pub mod risk;
pub mod sim;
pub mod write;

pub use dwell::Dwell;
pub use risk::RiskMeasure;

/// The one tolerance on Σ probabilities = 1 of every reader (TOML, PRISM, DRN,
/// explicit `.tra`, UMB, policies): Storm's default precision (`--precision 1e-6`).
/// A merged outcome above 1 by at most this much is clamped to 1 (docs/models.md).
pub const SUM_TOLERANCE: f64 = 1e-6;

/// The one state whose flag is set, if exactly one is.
fn only(flags: impl Iterator<Item = bool>) -> Option<StateId> {
    let mut found = flags.enumerate().filter(|(_, f)| *f).map(|(i, _)| i);
    match (found.next(), found.next()) {
        (Some(i), None) => Some(StateId(i as u32)),
        _ => None,
    }
}

/// The `var=value` parts of a state name `x=1,y=2` (or `x=1&y=2`), white space
/// removed, sorted; `None` unless every part is one `=`.
fn valuation_parts(name: &str) -> Option<Vec<&str>> {
    let mut parts: Vec<&str> = name.split([',', '&']).collect();
    if !parts
        .iter()
        .all(|p| p.split('=').count() == 2 && !p.starts_with('=') && !p.ends_with('='))
    {
        return None;
    }
    parts.sort_unstable();
    Some(parts)
}

/// Largest counter bound `k` a `[spec]` may give: det(B,K) grows at least linearly in
/// K (K = 10 000 already takes ~40 s for `G F a`), so larger values are an input error.
pub const MAX_SPEC_K: u32 = 10_000;

/// Index of a model state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StateId(pub u32);

impl crate::ids::Idx for StateId {
    #[inline]
    fn new(i: usize) -> Self {
        StateId(i as u32)
    }
    #[inline]
    fn index(self) -> usize {
        self.0 as usize
    }
}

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
    /// The initial states, distinct, in the order the file gives them (never empty); the
    /// first is s_I, where learning and simulation start (docs/models.md, "Several
    /// initial states").
    pub initial_states: Vec<StateId>,
    /// Labels the model file declares that hold in no state (PRISM `label`s, DRN,
    /// UMB and `.lab` labels), sorted: a formula may name them (false everywhere).
    pub empty_labels: Vec<String>,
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
    /// The first initial state s_I (where learning and simulation start).
    pub fn initial(&self) -> StateId {
        self.initial_states[0]
    }
    /// The state called `name`; failing an exact match, the one whose name equals it
    /// once white space is removed from both (so `( 5 , 5 )` finds `(5,5)`), if unique.
    pub fn state_by_name(&self, name: &str) -> Option<StateId> {
        if let Some(i) = self.states.iter().position(|s| s == name) {
            return Some(StateId(i as u32));
        }
        let squeeze = |t: &str| t.chars().filter(|c| !c.is_whitespace()).collect::<String>();
        let want = squeeze(name);
        let names: Vec<String> = self.states.iter().map(|s| squeeze(s)).collect();
        if let Some(s) = only(names.iter().map(|s| *s == want)) {
            return Some(s);
        }
        // A valuation `x=1,y=2` (PRISM, DRN, explicit names) in any order of its
        // variables, also written `x=1 & y=2`.
        let want = valuation_parts(&want)?;
        only(
            names
                .iter()
                .map(|s| valuation_parts(s).as_ref() == Some(&want)),
        )
    }
    /// The action called `name`.
    pub fn action_by_name(&self, name: &str) -> Option<ActionId> {
        self.actions
            .iter()
            .position(|a| a == name)
            .map(|i| ActionId(i as u32))
    }
    /// Checks the invariants the model file reader guarantees, for models built in
    /// code: index ranges, non-empty choices sorted by action, outcomes sorted by
    /// distinct target with probabilities > 0 summing to 1 (± [`SUM_TOLERANCE`]), valid dwell laws,
    /// sorted labels. The error names the state (and action) at fault.
    pub fn check(&self) -> Result<(), String> {
        let n = self.states.len();
        if n == 0 || self.labels.len() != n || self.choices.len() != n {
            return Err(format!(
                "{} states, {} label sets, {} choice lists",
                n,
                self.labels.len(),
                self.choices.len()
            ));
        }
        if self.initial_states.is_empty() {
            return Err("the model has no initial state".into());
        }
        if let Some(s) = self.initial_states.iter().find(|s| s.0 as usize >= n) {
            return Err(format!("initial state index {} out of range", s.0));
        }
        let mut distinct = self.initial_states.clone();
        distinct.sort();
        distinct.dedup();
        if distinct.len() != self.initial_states.len() {
            return Err("an initial state is listed twice".into());
        }
        for (s, cs) in self.choices.iter().enumerate() {
            let name = &self.states[s];
            if cs.is_empty() {
                return Err(format!("state {name} has no enabled action"));
            }
            if !cs.windows(2).all(|w| w[0].action < w[1].action) {
                return Err(format!("choices of state {name} are not sorted by action"));
            }
            if !self.labels[s].windows(2).all(|w| w[0] < w[1]) {
                return Err(format!(
                    "labels of state {name} are not sorted and distinct"
                ));
            }
            for c in cs {
                let Some(a) = self.actions.get(c.action.0 as usize) else {
                    return Err(format!(
                        "state {name}: action index {} out of range",
                        c.action.0
                    ));
                };
                if c.outcomes.is_empty()
                    || !c.outcomes.windows(2).all(|w| w[0].target < w[1].target)
                {
                    return Err(format!(
                        "state {name}, action {a}: outcomes empty or not sorted by distinct target"
                    ));
                }
                let mut sum = 0.0;
                for o in &c.outcomes {
                    if o.target.0 as usize >= n || !(o.prob > 0.0 && o.prob <= 1.0) {
                        return Err(format!(
                            "state {name}, action {a}: bad outcome (target {}, prob {})",
                            o.target.0, o.prob
                        ));
                    }
                    o.dwell
                        .validate()
                        .map_err(|e| format!("state {name}, action {a}: {e}"))?;
                    sum += o.prob;
                }
                if (sum - 1.0).abs() > SUM_TOLERANCE {
                    return Err(format!(
                        "state {name}, action {a}: probabilities sum to {sum}"
                    ));
                }
            }
        }
        Ok(())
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
    /// The label names a specification may use: [`Smdp::propositions`] and the
    /// declared labels that hold in no state, sorted.
    pub fn label_names(&self) -> Vec<String> {
        let mut all = self.propositions();
        all.extend(self.empty_labels.iter().cloned());
        all.sort();
        all.dedup();
        all
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn state_names_match_exactly_then_without_white_space() {
        let mut m = super::grid::robot(3);
        assert_eq!(m.state_by_name("(2,3)"), m.state_by_name(" ( 2 , 3 ) "));
        assert!(m.state_by_name("(2,3)").is_some());
        assert_eq!(m.state_by_name("(4,4)"), None);
        // Ambiguous once squeezed: no guess.
        m.states[0] = "a b".into();
        m.states[1] = "ab ".into();
        assert_eq!(m.state_by_name("ab"), None);
        assert_eq!(m.state_by_name("a b").map(|s| s.0), Some(0));
    }
}
