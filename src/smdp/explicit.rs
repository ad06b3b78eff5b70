//! The one MDP exchange type: the explicit model every reader produces and every
//! writer consumes (PRISM language, PRISM explicit, DRN, UMB, DOT), and that the
//! exports of a model, a product and an induced chain are built as (`export::mdp`):
//! states, choices and transitions in CSR form as Storm's sparse models keep them, with
//! labels, reward structures, state valuations and, for kobuchi's own exports, readable
//! state names and comment lines. [`ExplicitModel::to_smdp`] gives the SMDP reading
//! of it (docs/models.md, "From a PRISM model to an SMDP").

use super::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};

/// The model types of PRISM and Storm that kobuchi reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ModelType {
    /// Discrete-time Markov chain (`dtmc`, `probabilistic`): one choice per state.
    Dtmc,
    /// Continuous-time Markov chain (`ctmc`, `stochastic`): one choice of rates per state.
    Ctmc,
    /// Markov decision process (`mdp`, `nondeterministic`).
    Mdp,
    /// Markov automaton (`ma`, `markov_automaton`): Markovian states (one choice of rates)
    /// and probabilistic states (choices of probabilities).
    Ma,
}

impl ModelType {
    /// The keyword Storm prints for the type (`DTMC`, `CTMC`, `MDP`, `MA`).
    pub fn storm_name(self) -> &'static str {
        match self {
            ModelType::Dtmc => "DTMC",
            ModelType::Ctmc => "CTMC",
            ModelType::Mdp => "MDP",
            ModelType::Ma => "MA",
        }
    }
}

/// The value of one state variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Value {
    /// A bounded integer variable.
    Int(i64),
    /// A Boolean variable.
    Bool(bool),
}

impl Value {
    /// The value as an integer (a Boolean as 0 or 1).
    pub fn as_int(self) -> i64 {
        match self {
            Value::Int(i) => i,
            Value::Bool(b) => i64::from(b),
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Int(i) => write!(f, "{i}"),
            Value::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// State valuations: variable names (in module order) and each state's values.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Valuations {
    /// Variable names.
    pub variables: Vec<String>,
    /// `values[s][i]`: the value of `variables[i]` in state `s`.
    pub values: Vec<Vec<Value>>,
    /// The declared range `low..=high` of each integer variable, when the source
    /// declares them (kobuchi's own exports: the PRISM-language writer declares them);
    /// empty: not declared (see [`Valuations::range`]).
    pub ranges: Vec<(i64, i64)>,
}

impl Valuations {
    /// The range of variable `i`: as declared, else the smallest and largest integer
    /// value it takes (Booleans as 0 and 1).
    pub fn range(&self, i: usize) -> (i64, i64) {
        if let Some(r) = self.ranges.get(i) {
            return *r;
        }
        let ints = self.values.iter().map(|v| v[i].as_int());
        (ints.clone().min().unwrap_or(0), ints.max().unwrap_or(0))
    }

    /// The PRISM name of state `s`: `x=1,y=2` in variable order.
    pub fn name(&self, s: usize) -> String {
        let mut out = String::new();
        for (i, (v, x)) in self.variables.iter().zip(&self.values[s]).enumerate() {
            if i > 0 {
                out.push(',');
            }
            out.push_str(v);
            out.push('=');
            out.push_str(&x.to_string());
        }
        out
    }
}

/// One reward structure: state rewards and state-action rewards (per choice).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RewardModel {
    /// Its name (`""` for an unnamed PRISM structure).
    pub name: String,
    /// Reward per state, if the structure has state rewards.
    pub state: Option<Vec<f64>>,
    /// Reward per choice (index into the CSR choices), if it has action rewards.
    pub action: Option<Vec<f64>>,
}

/// An explicit model in CSR form.
///
/// State `s` owns choices `choice_start[s]..choice_start[s+1]`; choice `c` has the
/// action label `choice_label[c]` (`None`: unlabelled) and the entries
/// `entry_start[c]..entry_start[c+1]`, entry `e` going to `entry_target[e]` with
/// `entry_value[e]`: a probability, or a rate for the choices of Markovian states
/// (every state of a CTMC; the states with `markovian[s]` of an MA).
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitModel {
    /// What kind of model.
    pub model_type: ModelType,
    /// The model's name (file stem, or as the file says).
    pub name: String,
    /// Number of states.
    pub num_states: u32,
    /// The initial states, sorted.
    pub initial: Vec<u32>,
    /// Per state, the first of its choices (length = states + 1).
    pub choice_start: Vec<u32>,
    /// Per choice, its action label.
    pub choice_label: Vec<Option<String>>,
    /// Per choice, the first of its entries (length = choices + 1).
    pub entry_start: Vec<u32>,
    /// Per entry, the successor state.
    pub entry_target: Vec<u32>,
    /// Per entry, the probability or rate.
    pub entry_value: Vec<f64>,
    /// Per state, whether its choice holds rates (CTMC: all; MA: Markovian states,
    /// whose first choice holds the rates and any further choices probabilities;
    /// DTMC, MDP: none). Empty means "none".
    pub markovian: Vec<bool>,
    /// Labels as (name, states carrying it, sorted); Storm's `init` and `deadlock`
    /// included when the source has them.
    pub labels: Vec<(String, Vec<u32>)>,
    /// Reward structures.
    pub rewards: Vec<RewardModel>,
    /// State valuations, when the source has them.
    pub valuations: Option<Valuations>,
    /// A readable name per state (an export's `STATE q=Q`); empty: none (see
    /// [`ExplicitModel::state_name`]).
    pub state_names: Vec<String>,
    /// Comment lines describing the model, written by the formats that have comments
    /// (PRISM language); empty for a model read from a file.
    pub header: Vec<String>,
    /// Comment lines explaining variable values (what each automaton state `q` is).
    pub value_notes: Vec<String>,
}

/// How an explicit model is read as an SMDP: where the dwell times come from.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SmdpReading {
    /// The reward structure read as the dwell time of each choice (state reward plus
    /// action reward); `None`: deterministic 1 (DTMC, MDP).
    pub dwell_reward: Option<String>,
    /// Read that reward as the mean of an exponential law instead of a point mass.
    pub exponential: bool,
}

/// Action name of unlabelled choices in the SMDP reading.
pub const UNLABELLED: &str = "tau";

/// A dwell reward structure's state values and action values (if any).
type DwellReward<'a> = (Vec<f64>, Option<&'a Vec<f64>>);

impl ExplicitModel {
    /// A model of `model_type` with `num_states` states and nothing else yet: what a
    /// reader fills in.
    pub fn empty(model_type: ModelType, num_states: u32) -> ExplicitModel {
        ExplicitModel {
            model_type,
            name: String::new(),
            num_states,
            initial: Vec::new(),
            choice_start: Vec::new(),
            choice_label: Vec::new(),
            entry_start: Vec::new(),
            entry_target: Vec::new(),
            entry_value: Vec::new(),
            markovian: Vec::new(),
            labels: Vec::new(),
            rewards: Vec::new(),
            valuations: None,
            state_names: Vec::new(),
            header: Vec::new(),
            value_notes: Vec::new(),
        }
    }
    /// Number of choices.
    pub fn num_choices(&self) -> usize {
        self.choice_label.len()
    }
    /// Number of entries (transitions).
    pub fn num_transitions(&self) -> usize {
        self.entry_target.len()
    }
    /// The choices of `s`.
    pub fn choices(&self, s: u32) -> std::ops::Range<usize> {
        self.choice_start[s as usize] as usize..self.choice_start[s as usize + 1] as usize
    }
    /// The entries of choice `c`.
    pub fn entries(&self, c: usize) -> std::ops::Range<usize> {
        self.entry_start[c] as usize..self.entry_start[c + 1] as usize
    }
    /// Whether `s` holds rates.
    pub fn is_markovian(&self, s: u32) -> bool {
        self.markovian.get(s as usize).copied().unwrap_or(false)
    }
    /// The valuation of state `s` (empty without valuations).
    pub fn valuation(&self, s: u32) -> &[Value] {
        match &self.valuations {
            Some(v) => &v.values[s as usize],
            None => &[],
        }
    }
    /// The readable name of state `s`: its given name, else [`Self::state_name`].
    pub fn display_name(&self, s: u32) -> String {
        match self.state_names.get(s as usize) {
            Some(n) => n.clone(),
            None => self.state_name(s),
        }
    }
    /// Whether label `name` holds in state `s`.
    pub fn has_label(&self, name: &str, s: u32) -> bool {
        self.labels
            .iter()
            .any(|(n, states)| n == name && states.binary_search(&s).is_ok())
    }
    /// The name of state `s`: its valuation when known, else its index.
    pub fn state_name(&self, s: u32) -> String {
        match &self.valuations {
            Some(v) if !v.variables.is_empty() => v.name(s as usize),
            _ => s.to_string(),
        }
    }
    /// The labels that hold in no state, sorted (Storm's `init` and `deadlock` left out).
    pub fn empty_labels(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .labels
            .iter()
            .filter(|(n, states)| states.is_empty() && n != "init" && n != "deadlock")
            .map(|(n, _)| n.clone())
            .collect();
        out.sort();
        out.dedup();
        out
    }
    /// The label names of the SMDP reading ([`Smdp::label_names`]): those holding in some
    /// state and [`Self::empty_labels`], sorted.
    pub fn label_names(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .labels
            .iter()
            .filter(|(_, states)| !states.is_empty())
            .map(|(n, _)| n.clone())
            .chain(self.empty_labels())
            .collect();
        out.sort();
        out.dedup();
        out
    }
    /// The labels of every state, sorted.
    pub fn state_labels(&self) -> Vec<Vec<String>> {
        let mut out = vec![Vec::new(); self.num_states as usize];
        for (name, states) in &self.labels {
            for &s in states {
                out[s as usize].push(name.clone());
            }
        }
        for l in &mut out {
            l.sort();
            l.dedup();
        }
        out
    }

    /// The SMDP reading (docs/models.md): DTMC/MDP choices keep their probabilities,
    /// with the dwell from `reading` (default deterministic 1); a Markovian state's
    /// rates become the jump chain R(s,s')/E(s) with an exponential dwell of rate E(s);
    /// a probabilistic state of an MA dwells 0. Action names are the choice labels
    /// ([`UNLABELLED`] for none), made unique within a state by a `#i` suffix (the
    /// i-th choice of the state, from 0) when labels repeat; choices keep the order of
    /// the model within equal names. Every initial state is kept, in index order; the
    /// first is s_I.
    pub fn to_smdp(&self, reading: &SmdpReading) -> Result<Smdp, String> {
        let n = self.num_states as usize;
        if n == 0 {
            return Err("the model has no states".into());
        }
        let dwell_of = self.dwell_reward(reading, n)?;
        let mut actions: Vec<String> = Vec::new();
        let mut action_index = std::collections::HashMap::<String, u32>::new();
        let mut intern = |name: String| -> ActionId {
            let next = action_index.len() as u32;
            let id = *action_index.entry(name.clone()).or_insert(next);
            if id == next {
                actions.push(name);
            }
            ActionId(id)
        };
        let mut choices = Vec::with_capacity(n);
        for s in 0..self.num_states {
            let range = self.choices(s);
            if range.is_empty() {
                return Err(format!("state {} has no choice", self.state_name(s)));
            }
            let labels: Vec<&str> = range
                .clone()
                .map(|c| self.choice_label[c].as_deref().unwrap_or(UNLABELLED))
                .collect();
            let mut cs = Vec::with_capacity(range.len());
            for (i, c) in range.enumerate() {
                let label = labels[i];
                let name = if labels.iter().filter(|l| **l == label).count() > 1 {
                    format!("{label}#{i}")
                } else {
                    label.to_string()
                };
                // In an MA only the first choice of a Markovian state holds rates; the
                // others of a "hybrid" state are immediate (Storm lists its Markovian
                // choice first).
                let markovian =
                    self.is_markovian(s) && (self.model_type != ModelType::Ma || i == 0);
                let entries = self.entries(c);
                let total: f64 = entries.clone().map(|e| self.entry_value[e]).sum();
                if !(total > 0.0 && total.is_finite()) {
                    return Err(format!(
                        "state {}: choice {i} has total {} {total}",
                        self.state_name(s),
                        if markovian { "rate" } else { "probability" }
                    ));
                }
                let dwell = if markovian {
                    Dwell::Exponential { mean: 1.0 / total }
                } else if self.model_type == ModelType::Ma {
                    Dwell::Deterministic { value: 0.0 }
                } else {
                    self.read_dwell(s, c, dwell_of.as_ref(), reading.exponential)?
                };
                let outcomes = self.outcomes(c, markovian.then_some(total), &dwell);
                cs.push(Choice {
                    action: intern(name),
                    outcomes,
                });
            }
            cs.sort_by_key(|c: &Choice| c.action);
            choices.push(cs);
        }
        let states = (0..self.num_states).map(|s| self.state_name(s)).collect();
        if self.initial.is_empty() {
            return Err("the model has no initial state".into());
        }
        let mut initial_states: Vec<StateId> = self.initial.iter().map(|&s| StateId(s)).collect();
        initial_states.sort();
        initial_states.dedup();
        let smdp = Smdp {
            name: self.name.clone(),
            states,
            actions,
            labels: self.state_labels(),
            choices,
            initial_states,
            empty_labels: self.empty_labels(),
            spec: None,
            grid: None,
        };
        smdp.check()?;
        Ok(smdp)
    }

    /// The state and action values of the reward structure `reading.dwell_reward`
    /// names, if any (state values 0 on the `n` states when it has none).
    fn dwell_reward(
        &self,
        reading: &SmdpReading,
        n: usize,
    ) -> Result<Option<DwellReward<'_>>, String> {
        let Some(name) = &reading.dwell_reward else {
            return Ok(None);
        };
        let r = self
            .rewards
            .iter()
            .find(|r| &r.name == name)
            .ok_or_else(|| {
                let known: Vec<String> = self
                    .rewards
                    .iter()
                    .map(|r| format!("\"{}\"", r.name))
                    .collect();
                format!(
                    "no reward structure \"{name}\" (the model has {})",
                    if known.is_empty() {
                        "none".into()
                    } else {
                        known.join(", ")
                    }
                )
            })?;
        let state = r.state.clone().unwrap_or_else(|| vec![0.0; n]);
        Ok(Some((state, r.action.as_ref())))
    }

    /// The dwell of choice `c` of state `s` read from the dwell reward (deterministic 1
    /// without one): its value, or with `exponential` the mean of an exponential.
    fn read_dwell(
        &self,
        s: u32,
        c: usize,
        dwell_of: Option<&DwellReward<'_>>,
        exponential: bool,
    ) -> Result<Dwell, String> {
        let Some((state, action)) = dwell_of else {
            return Ok(Dwell::Deterministic { value: 1.0 });
        };
        let t = state[s as usize] + action.map_or(0.0, |a| a[c]);
        if !(t.is_finite() && t >= 0.0) {
            return Err(format!(
                "state {}: dwell reward {t} is not a finite non-negative time",
                self.state_name(s)
            ));
        }
        if !exponential {
            return Ok(Dwell::Deterministic { value: t });
        }
        if t <= 0.0 {
            return Err(format!(
                "state {}: an exponential dwell needs a positive mean, the reward is {t}",
                self.state_name(s)
            ));
        }
        Ok(Dwell::Exponential { mean: t })
    }

    /// The outcomes of choice `c`, each with `dwell`: rates divided by `exit_rate` when
    /// given (the jump chain), zero entries dropped, entries onto one target merged.
    fn outcomes(&self, c: usize, exit_rate: Option<f64>, dwell: &Dwell) -> Vec<Outcome> {
        let entries = self.entries(c);
        let mut outcomes: Vec<Outcome> = Vec::with_capacity(entries.len());
        for e in entries {
            let p = self.entry_value[e] / exit_rate.unwrap_or(1.0);
            if p <= 0.0 {
                continue;
            }
            outcomes.push(Outcome {
                target: StateId(self.entry_target[e]),
                prob: p,
                dwell: dwell.clone(),
            });
        }
        outcomes.sort_by_key(|o| o.target);
        outcomes.dedup_by(|b, a| {
            if a.target == b.target {
                a.prob += b.prob;
                true
            } else {
                false
            }
        });
        // Outcomes merged onto one target may sum to 1 + rounding (Storm sums them the
        // same way); within the readers' one tolerance that is 1.
        for o in &mut outcomes {
            if o.prob > 1.0 && o.prob <= 1.0 + super::SUM_TOLERANCE {
                o.prob = 1.0;
            }
        }
        outcomes
    }
}
