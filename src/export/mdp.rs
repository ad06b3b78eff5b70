//! The one intermediate form every model writer reads ([`ExportModel`]): a finite MDP or
//! DTMC with integer state variables, named actions, labels and per-choice rewards,
//! built from a model, a product, or the Markov chain a policy induces on a product.
//! Names that are not PRISM identifiers are mapped to safe ones by `smdp::names`.

use crate::product::{ProdChoice, ProdState, Product};
use crate::smdp::names::{Variable, action_names, label_name, model_variables, valuation_key};
use crate::smdp::{Outcome, Smdp};
use fixedbitset::FixedBitSet;

/// Whether the exported model has choices (MDP) or one distribution per state (DTMC).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A Markov decision process (the time-abstract SMDP or its product).
    Mdp,
    /// A discrete-time Markov chain (the chain a policy induces).
    Dtmc,
}

/// A set of states under a name (a proposition, `acc`, `win`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    /// PRISM-safe label name (see [`crate::smdp::names::label_name`]).
    pub name: String,
    /// The states carrying the label.
    pub states: FixedBitSet,
}

/// A reward structure: one value per choice (for a DTMC: per state).
#[derive(Clone, Debug, PartialEq)]
pub struct Reward {
    /// Reward structure name (`dwell`, `risk`).
    pub name: String,
    /// The expected reward of each choice, indexed like the choices.
    pub per_choice: Vec<f64>,
}

/// Rewards of the *model's* choices, flattened state by state in choice order
/// (see [`model_choice_offsets`]); products and induced chains lift them.
#[derive(Clone, Debug, PartialEq)]
pub struct ChoiceRewards {
    /// Reward structure name.
    pub name: String,
    /// One value per flat model choice.
    pub per_choice: Vec<f64>,
}

/// A finite MDP/DTMC ready to be written in any format, states and choices in CSR form.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportModel {
    /// MDP or DTMC.
    pub kind: Kind,
    /// Free-text lines describing the model (written as comments).
    pub header: Vec<String>,
    /// The state variables; a state is a tuple of their values.
    pub variables: Vec<Variable>,
    /// Valuations, `variables.len()` values per state.
    pub values: Vec<i64>,
    /// A readable name per state (model state name, automaton state).
    pub names: Vec<String>,
    /// Initial states, sorted.
    pub initial: Vec<u32>,
    /// PRISM-safe action names (see [`crate::smdp::names::action_names`]).
    pub actions: Vec<String>,
    /// Labels, in output order.
    pub labels: Vec<Label>,
    /// Per state, start of its choices (length = states + 1).
    pub choice_start: Vec<u32>,
    /// Action of each choice (index into `actions`).
    pub choice_action: Vec<u32>,
    /// Per choice, start of its successors (length = choices + 1).
    pub succ_start: Vec<u32>,
    /// Successor state of each entry.
    pub succ_target: Vec<u32>,
    /// Probability of each entry.
    pub succ_prob: Vec<f64>,
    /// Reward structures.
    pub rewards: Vec<Reward>,
    /// Extra comment lines explaining variable values (e.g. what each `q` is).
    pub value_notes: Vec<String>,
}

impl ExportModel {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.names.len()
    }
    /// Number of choices.
    pub fn num_choices(&self) -> usize {
        self.choice_action.len()
    }
    /// Number of transitions (successor entries).
    pub fn num_transitions(&self) -> usize {
        self.succ_target.len()
    }
    /// The choices of state `s`.
    pub fn choices(&self, s: usize) -> std::ops::Range<usize> {
        self.choice_start[s] as usize..self.choice_start[s + 1] as usize
    }
    /// The successor entries of choice `c`.
    pub fn succs(&self, c: usize) -> std::ops::Range<usize> {
        self.succ_start[c] as usize..self.succ_start[c + 1] as usize
    }
    /// The valuation of state `s`.
    pub fn valuation(&self, s: usize) -> &[i64] {
        let n = self.variables.len();
        &self.values[s * n..(s + 1) * n]
    }
    /// Declares an empty label for each proposition of `props` the model has no label
    /// for (e.g. a formula's proposition that no state carries: it is false everywhere).
    pub fn ensure_props<S: AsRef<str>>(&mut self, props: &[S]) {
        for p in props {
            let name = label_name(p.as_ref());
            if !self.labels.iter().any(|l| l.name == name) {
                self.labels.push(Label {
                    name,
                    states: FixedBitSet::with_capacity(self.num_states()),
                });
            }
        }
    }
    /// The valuation as `x=5,y=5,q=3` (the key the Storm harness matches states by).
    pub fn valuation_key(&self, s: usize) -> String {
        valuation_key(&self.variables, self.valuation(s))
    }
}

/// Which product states are initial in an export of a product or an induced chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// Only the product's initial state (PRISM-faithful: the model as it runs).
    Initial,
    /// Every exported state, so a checker reports a value for each of them.
    All,
}

/// Start of each state's choices in the flat list of model choices (length = states + 1).
pub(crate) fn model_choice_offsets(smdp: &Smdp) -> Vec<u32> {
    let mut off = Vec::with_capacity(smdp.num_states() + 1);
    let mut n = 0u32;
    off.push(0);
    for cs in &smdp.choices {
        n += cs.len() as u32;
        off.push(n);
    }
    off
}

/// Σ_{s'} T(s'|s,a)·f(outcome) for every model choice, flattened (see
/// [`model_choice_offsets`]): the expected reward of a choice when `f` gives the
/// reward of one outcome (its mean dwell time, its risk).
pub fn expected_choice_rewards(
    smdp: &Smdp,
    name: &str,
    f: impl Fn(&Outcome) -> f64,
) -> ChoiceRewards {
    let per_choice = smdp
        .choices
        .iter()
        .flatten()
        .map(|c| c.outcomes.iter().map(|o| o.prob * f(o)).sum())
        .collect();
    ChoiceRewards {
        name: name.to_string(),
        per_choice,
    }
}

/// Model choice rewards as rewards of the product choices (each product choice is a
/// model choice: `choice_model`).
pub fn lift_rewards(smdp: &Smdp, p: &Product, r: &ChoiceRewards) -> Reward {
    let offsets = model_choice_offsets(smdp);
    let mut per_choice = Vec::with_capacity(p.num_choices());
    for s in p.states() {
        let ms = p.model_state[s] as usize;
        for c in p.choices(s) {
            per_choice.push(r.per_choice[(offsets[ms] + p.choice_model[c]) as usize]);
        }
    }
    Reward {
        name: r.name.clone(),
        per_choice,
    }
}

/// Product choice rewards back on the model choices (they do not depend on the
/// automaton state); model choices that no product state uses get 0.
pub fn unlift_rewards(smdp: &Smdp, p: &Product, r: &Reward) -> ChoiceRewards {
    let offsets = model_choice_offsets(smdp);
    let mut per_choice = vec![0.0; offsets[smdp.num_states()] as usize];
    for s in p.states() {
        let ms = p.model_state[s] as usize;
        for c in p.choices(s) {
            per_choice[(offsets[ms] + p.choice_model[c]) as usize] = r.per_choice[c.index()];
        }
    }
    ChoiceRewards {
        name: r.name.clone(),
        per_choice,
    }
}

/// Σ_e succ_prob[e]·per_succ[e] for every product choice: the expected reward of a
/// choice from a reward per successor entry (e.g. `exact::risk::succ_risk`).
pub fn expected_product_rewards(p: &Product, name: &str, per_succ: &[f64]) -> Reward {
    Reward {
        name: name.to_string(),
        per_choice: (0..p.num_choices() as u32)
            .map(|c| {
                p.succs(ProdChoice(c))
                    .map(|e| p.succ_prob[e] * per_succ[e])
                    .sum()
            })
            .collect(),
    }
}

/// The base model's reward structures: `dwell` (expected mean dwell time per choice)
/// and, when a risk measure is given, `risk` (expected f(D) per choice).
pub fn model_rewards(smdp: &Smdp, risk: Option<crate::smdp::RiskMeasure>) -> Vec<ChoiceRewards> {
    let mut v = vec![expected_choice_rewards(smdp, "dwell", |o| o.dwell.mean())];
    if let Some(m) = risk {
        v.push(expected_choice_rewards(smdp, "risk", |o| m.apply(&o.dwell)));
    }
    v
}

fn prop_labels(smdp: &Smdp, model_state_of: impl Fn(usize) -> usize, n: usize) -> Vec<Label> {
    let props = smdp.propositions();
    let mut labels: Vec<Label> = props
        .iter()
        .map(|p| Label {
            name: label_name(p),
            states: FixedBitSet::with_capacity(n),
        })
        .collect();
    for i in 0..n {
        for l in &smdp.labels[model_state_of(i)] {
            let k = props
                .binary_search(l)
                .expect("propositions() lists every label");
            labels[k].states.insert(i);
        }
    }
    labels
}

// ---------------------------------------------------------------------------------
// Builders

impl ExportModel {
    /// The time-abstract MDP of `smdp`: same states, actions and probabilities; dwell
    /// times survive only through `rewards` (per model choice).
    pub fn from_smdp(smdp: &Smdp, rewards: &[ChoiceRewards]) -> ExportModel {
        let (variables, values) = model_variables(smdp);
        let n = smdp.num_states();
        let mut choice_start = Vec::with_capacity(n + 1);
        let mut choice_action = Vec::new();
        let mut succ_start = vec![0u32];
        let mut succ_target = Vec::new();
        let mut succ_prob = Vec::new();
        choice_start.push(0);
        for cs in &smdp.choices {
            for c in cs {
                choice_action.push(c.action.0);
                for o in &c.outcomes {
                    succ_target.push(o.target.0);
                    succ_prob.push(o.prob);
                }
                succ_start.push(succ_target.len() as u32);
            }
            choice_start.push(choice_action.len() as u32);
        }
        let rewards = rewards
            .iter()
            .map(|r| Reward {
                name: r.name.clone(),
                per_choice: r.per_choice.clone(),
            })
            .collect();
        ExportModel {
            kind: Kind::Mdp,
            header: vec![
                format!("time-abstract MDP of the SMDP '{}'", smdp.name),
                format!(
                    "{} states, {} actions; dwell times are kept only as rewards",
                    n,
                    smdp.actions.len()
                ),
            ],
            variables,
            values,
            names: smdp.states.clone(),
            initial: vec![smdp.initial.0],
            actions: action_names(&smdp.actions),
            labels: prop_labels(smdp, |i| i, n),
            choice_start,
            choice_action,
            succ_start,
            succ_target,
            succ_prob,
            rewards,
            value_notes: Vec::new(),
        }
    }

    /// The product MDP `p` of `smdp` with an automaton whose states are named
    /// `aut_names`: variables (model variables, `q`), labels for the propositions,
    /// `acc` (automaton sink) and, if `win` is given, `win` (W). `rewards` are per
    /// product choice (see [`lift_rewards`], [`expected_product_rewards`]).
    pub fn from_product(
        smdp: &Smdp,
        p: &Product,
        aut_names: &[String],
        win: Option<&FixedBitSet>,
        rewards: &[Reward],
        start: Start,
    ) -> ExportModel {
        let keep: Vec<ProdState> = p.states().collect();
        let choose = |s: ProdState| p.choices(s).collect::<Vec<_>>();
        let mut m = lift(smdp, p, aut_names, win, rewards, &keep, choose, Kind::Mdp);
        m.initial = match start {
            Start::Initial => vec![p.initial.0],
            Start::All => keep.iter().map(|s| s.0).collect(),
        };
        m.header = vec![
            format!("product MDP of the SMDP '{}' with det(B,K)", smdp.name),
            format!(
                "{} product states (model state, automaton state), {} automaton states, sink q={}",
                p.num_states(),
                p.num_aut_states,
                p.aut_sink
            ),
        ];
        m
    }

    /// The Markov chain `policy` induces on the product (`policy[s]` = a product choice
    /// of `s`): the states reachable from the initial product state (`Start::Initial`)
    /// or from every product state (`Start::All`), built by [`crate::policy::chain`] with
    /// the rule [`crate::policy::UndefinedPolicy::FirstChoice`] (a state without a policy
    /// choice, rejecting ones included, takes its first choice).
    pub fn induced(
        smdp: &Smdp,
        p: &Product,
        aut_names: &[String],
        win: Option<&FixedBitSet>,
        policy: &crate::policy::ProductPolicy,
        rewards: &[Reward],
        start: Start,
    ) -> ExportModel {
        let n = p.num_states();
        let chain = crate::policy::chain(
            p,
            policy,
            crate::policy::UndefinedPolicy::FirstChoice,
            crate::policy::Rejecting::Follow,
        )
        .expect("the first-choice rule never fails");
        let roots: Vec<u32> = match start {
            Start::Initial => vec![p.initial.0],
            Start::All => (0..n as u32).collect(),
        };
        let keep: Vec<ProdState> = chain
            .reachable_from(&roots)
            .into_iter()
            .map(ProdState)
            .collect();
        let pick = |s: ProdState| ProdChoice(chain.policy.entries(s.index())[0].0);
        let mut m = lift(
            smdp,
            p,
            aut_names,
            win,
            rewards,
            &keep,
            |s| vec![pick(s)],
            Kind::Dtmc,
        );
        let index_of = |s: u32| keep.binary_search(&ProdState(s)).expect("kept") as u32;
        m.initial = roots.iter().map(|&r| index_of(r)).collect();
        m.header = vec![
            format!(
                "Markov chain induced by the policy on the product of the SMDP '{}' with det(B,K)",
                smdp.name
            ),
            format!(
                "{} of {} product states ({}); one choice per state",
                keep.len(),
                n,
                match start {
                    Start::Initial => "reachable from the initial state",
                    Start::All => "all",
                }
            ),
        ];
        m
    }
}

/// Builds the export of the product states `keep` (sorted), each with the product
/// choices `choose(s)`, renumbering states to positions in `keep`.
#[allow(clippy::too_many_arguments)]
fn lift(
    smdp: &Smdp,
    p: &Product,
    aut_names: &[String],
    win: Option<&FixedBitSet>,
    rewards: &[Reward],
    keep: &[ProdState],
    choose: impl Fn(ProdState) -> Vec<ProdChoice>,
    kind: Kind,
) -> ExportModel {
    let (mvars, mvalues) = model_variables(smdp);
    let nv = mvars.len();
    let mut variables = mvars;
    variables.push(Variable {
        name: "q".into(),
        low: 0,
        high: p.num_aut_states.saturating_sub(1) as i64,
    });
    let index_of = |s: ProdState| -> u32 {
        if keep.len() == p.num_states() {
            s.0
        } else {
            keep.binary_search(&s).expect("successor kept") as u32
        }
    };
    let n = keep.len();
    let mut values = Vec::with_capacity(n * (nv + 1));
    let mut names = Vec::with_capacity(n);
    let mut choice_start = vec![0u32];
    let mut choice_action = Vec::new();
    let mut succ_start = vec![0u32];
    let mut succ_target = Vec::new();
    let mut succ_prob = Vec::new();
    let mut rew: Vec<Reward> = rewards
        .iter()
        .map(|r| Reward {
            name: r.name.clone(),
            per_choice: Vec::new(),
        })
        .collect();
    for &s in keep {
        let ms = p.model_state[s] as usize;
        let q = p.aut_state[s];
        values.extend_from_slice(&mvalues[ms * nv..(ms + 1) * nv]);
        values.push(q as i64);
        names.push(format!("{} q={}", smdp.states[ms], q));
        for c in choose(s) {
            choice_action.push(p.choice_action[c].0);
            for e in p.succs(c) {
                succ_target.push(index_of(p.succ_target[e]));
                succ_prob.push(p.succ_prob[e]);
            }
            succ_start.push(succ_target.len() as u32);
            for (r, src) in rew.iter_mut().zip(rewards) {
                r.per_choice.push(src.per_choice[c.index()]);
            }
        }
        choice_start.push(choice_action.len() as u32);
    }
    let mut labels = prop_labels(smdp, |i| p.model_state[keep[i]] as usize, n);
    let mut acc = FixedBitSet::with_capacity(n);
    for (i, &s) in keep.iter().enumerate() {
        if p.is_rejecting(s) {
            acc.insert(i);
        }
    }
    labels.push(Label {
        name: "acc".into(),
        states: acc,
    });
    if let Some(w) = win {
        let mut ws = FixedBitSet::with_capacity(n);
        for (i, &s) in keep.iter().enumerate() {
            if w.contains(s.index()) {
                ws.insert(i);
            }
        }
        labels.push(Label {
            name: "win".into(),
            states: ws,
        });
    }
    let value_notes = (0..p.num_aut_states as usize)
        .map(|q| {
            let name = aut_names.get(q).map(String::as_str).unwrap_or("?");
            let sink = if q as u32 == p.aut_sink && name != "sink" {
                " (rejecting sink)"
            } else {
                ""
            };
            format!("q={q} : {name}{sink}")
        })
        .collect();
    ExportModel {
        kind,
        header: Vec::new(),
        variables,
        values,
        names,
        initial: Vec::new(),
        actions: action_names(&smdp.actions),
        labels,
        choice_start,
        choice_action,
        succ_start,
        succ_target,
        succ_prob,
        rewards: rew,
        value_notes,
    }
}
