//! The exports of a model, a product, or the Markov chain a policy induces on a product,
//! built as the one MDP exchange type [`ExplicitModel`] (an MDP or DTMC with integer
//! state variables, PRISM-safe action names as choice labels, labels and per-choice
//! rewards as action rewards) that every writer consumes. Names that are not PRISM
//! identifiers are mapped to safe ones by `smdp::names`.

use crate::product::{ProdChoice, ProdState, Product};
use crate::smdp::explicit::{ExplicitModel, ModelType, RewardModel, Valuations, Value};
use crate::smdp::names::{Variable, action_names, label_name, model_variables};
use crate::smdp::{Outcome, Smdp};
use fixedbitset::FixedBitSet;

/// A reward structure: one value per choice.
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

/// Declares an empty label for each proposition of `props` that `m` has no label for
/// (e.g. a formula's proposition that no state carries: it is false everywhere).
pub fn ensure_props<S: AsRef<str>>(m: &mut ExplicitModel, props: &[S]) {
    for p in props {
        let name = label_name(p.as_ref());
        if !m.labels.iter().any(|(l, _)| *l == name) {
            m.labels.push((name, Vec::new()));
        }
    }
}

/// Per-choice rewards as the action rewards of an exchange model.
fn action_rewards(rewards: Vec<Reward>) -> Vec<RewardModel> {
    rewards
        .into_iter()
        .map(|r| RewardModel {
            name: r.name,
            state: None,
            action: Some(r.per_choice),
        })
        .collect()
}

/// The valuations of an export: the variables with their declared ranges, each state's
/// values.
fn valuations(variables: &[Variable], values: &[i64]) -> Option<Valuations> {
    let nv = variables.len();
    (nv > 0).then(|| Valuations {
        variables: variables.iter().map(|v| v.name.clone()).collect(),
        values: values
            .chunks(nv)
            .map(|row| row.iter().map(|x| Value::Int(*x)).collect())
            .collect(),
        ranges: variables.iter().map(|v| (v.low, v.high)).collect(),
    })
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
pub fn expected_product_rewards<R: crate::product::PerEntry + ?Sized>(
    p: &Product,
    name: &str,
    per_succ: &R,
) -> Reward {
    Reward {
        name: name.to_string(),
        per_choice: (0..p.num_choices() as u32)
            .map(|c| {
                p.succs(ProdChoice(c))
                    .map(|e| p.succ_prob[e] * per_succ.at(e))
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

fn prop_labels(
    smdp: &Smdp,
    model_state_of: impl Fn(usize) -> usize,
    n: usize,
) -> Vec<(String, Vec<u32>)> {
    // Every label name, those that hold in no state included (declared, empty).
    let props = smdp.label_names();
    let mut labels: Vec<(String, Vec<u32>)> =
        props.iter().map(|p| (label_name(p), Vec::new())).collect();
    for i in 0..n {
        for l in &smdp.labels[model_state_of(i)] {
            let k = props
                .binary_search(l)
                .expect("label_names() lists every label");
            labels[k].1.push(i as u32);
        }
    }
    labels
}

/// The time-abstract MDP of `smdp`: same states, actions and probabilities; dwell
/// times survive only through `rewards` (per model choice). Its name is the first
/// header line.
pub fn from_smdp(smdp: &Smdp, rewards: &[ChoiceRewards]) -> ExplicitModel {
    let (variables, values) = model_variables(smdp);
    let actions = action_names(&smdp.actions);
    let n = smdp.num_states();
    let mut choice_start = Vec::with_capacity(n + 1);
    let mut choice_label = Vec::new();
    let mut entry_start = vec![0u32];
    let mut entry_target = Vec::new();
    let mut entry_value = Vec::new();
    choice_start.push(0);
    for cs in &smdp.choices {
        for c in cs {
            choice_label.push(Some(actions[c.action.0 as usize].clone()));
            for o in &c.outcomes {
                entry_target.push(o.target.0);
                entry_value.push(o.prob);
            }
            entry_start.push(entry_target.len() as u32);
        }
        choice_start.push(choice_label.len() as u32);
    }
    let rewards = rewards
        .iter()
        .map(|r| Reward {
            name: r.name.clone(),
            per_choice: r.per_choice.clone(),
        })
        .collect();
    let header = vec![
        format!("time-abstract MDP of the SMDP '{}'", smdp.name),
        format!(
            "{} states, {} actions; dwell times are kept only as rewards",
            n,
            smdp.actions.len()
        ),
    ];
    ExplicitModel {
        model_type: ModelType::Mdp,
        name: header[0].clone(),
        num_states: n as u32,
        initial: {
            let mut v: Vec<u32> = smdp.initial_states.iter().map(|s| s.0).collect();
            v.sort_unstable();
            v
        },
        choice_start,
        choice_label,
        entry_start,
        entry_target,
        entry_value,
        markovian: Vec::new(),
        labels: prop_labels(smdp, |i| i, n),
        rewards: action_rewards(rewards),
        valuations: valuations(&variables, &values),
        state_names: smdp.states.clone(),
        header,
        value_notes: Vec::new(),
    }
}

/// The SMDP as an exchange model under its own name: its time-abstract MDP, with the
/// reward structure `dwell` = the expected mean dwell time of each choice,
/// Σ T(s'|s,a)·E[D(s,a,s')]. The dwell *laws* are lost (no exchange format has
/// semi-Markov dwell times): [`ExplicitModel::to_smdp`] with `dwell_reward = "dwell"`
/// gives back deterministic (or, with `exponential`, exponential) dwells of those means.
pub fn smdp_to_explicit(smdp: &Smdp) -> ExplicitModel {
    let mut m = from_smdp(smdp, &model_rewards(smdp, None));
    m.name = smdp.name.clone();
    m
}

/// The initial product states of `p`, sorted (the explicit formats list them so).
pub(crate) fn initial_roots(p: &Product) -> Vec<ProdState> {
    let mut v: Vec<ProdState> = p.initial_states.clone();
    v.sort_unstable();
    v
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
) -> ExplicitModel {
    let keep: Vec<ProdState> = p.states().collect();
    let choose = |s: ProdState| p.choices(s).collect::<Vec<_>>();
    let header = vec![
        format!("product MDP of the SMDP '{}' with det(B,K)", smdp.name),
        format!(
            "{} product states (model state, automaton state), {} automaton states, sink q={}",
            p.num_states(),
            p.num_aut_states,
            p.aut_sink
        ),
    ];
    let initial = match start {
        Start::Initial => initial_roots(p).iter().map(|s| s.0).collect(),
        Start::All => keep.iter().map(|s| s.0).collect(),
    };
    let shape = Lifted {
        model_type: ModelType::Mdp,
        header,
        initial,
    };
    lift(smdp, p, aut_names, win, rewards, &keep, choose, shape)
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
) -> ExplicitModel {
    let n = p.num_states();
    let chain = crate::policy::chain(
        p,
        policy,
        crate::policy::UndefinedPolicy::FirstChoice,
        crate::policy::Rejecting::Follow,
    )
    .expect("the first-choice rule never fails");
    let roots: Vec<ProdState> = match start {
        Start::Initial => initial_roots(p),
        Start::All => p.states().collect(),
    };
    let keep: Vec<ProdState> = chain.reachable_from(&roots);
    let pick = |s: ProdState| ProdChoice(chain.policy.entries(s.index())[0].0);
    let index_of = |s: ProdState| keep.binary_search(&s).expect("kept") as u32;
    let header = vec![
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
    let shape = Lifted {
        model_type: ModelType::Dtmc,
        header,
        initial: roots.iter().map(|&r| index_of(r)).collect(),
    };
    lift(
        smdp,
        p,
        aut_names,
        win,
        rewards,
        &keep,
        |s| vec![pick(s)],
        shape,
    )
}

/// What distinguishes the exports [`lift`] builds: the type, the header, the initial
/// states (as export indices).
struct Lifted {
    model_type: ModelType,
    header: Vec<String>,
    initial: Vec<u32>,
}

/// The variables of a product export: the model variables and `q`, with the model
/// variables' values per model state.
pub(crate) fn product_variables(smdp: &Smdp, p: &Product) -> (Vec<Variable>, Vec<i64>) {
    let (mut variables, mvalues) = model_variables(smdp);
    variables.push(Variable {
        name: "q".into(),
        low: 0,
        high: p.num_aut_states.saturating_sub(1) as i64,
    });
    (variables, mvalues)
}

/// `q=Q : NAME` for every automaton state, marking the rejecting sink.
pub(crate) fn automaton_notes(p: &Product, aut_names: &[String]) -> Vec<String> {
    (0..p.num_aut_states as usize)
        .map(|q| {
            let name = aut_names.get(q).map(String::as_str).unwrap_or("?");
            let sink = if q as u32 == p.aut_sink && name != "sink" {
                " (rejecting sink)"
            } else {
                ""
            };
            format!("q={q} : {name}{sink}")
        })
        .collect()
}

/// The labels of the product states `keep` (sorted) as export labels: the
/// propositions, `acc` (rejecting states) and, if given, `win`.
pub(crate) fn product_labels(
    smdp: &Smdp,
    p: &Product,
    win: Option<&FixedBitSet>,
    keep: &[ProdState],
) -> Vec<(String, Vec<u32>)> {
    let n = keep.len();
    let mut labels = prop_labels(smdp, |i| p.model_state[keep[i]] as usize, n);
    let positions = |f: &dyn Fn(ProdState) -> bool| -> Vec<u32> {
        (0..n as u32).filter(|&i| f(keep[i as usize])).collect()
    };
    labels.push(("acc".into(), positions(&|s| p.is_rejecting(s))));
    if let Some(w) = win {
        labels.push(("win".into(), positions(&|s| w.contains(s.index()))));
    }
    labels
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
    shape: Lifted,
) -> ExplicitModel {
    let (variables, mvalues) = product_variables(smdp, p);
    let nv = variables.len() - 1;
    let actions = action_names(&smdp.actions);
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
    let mut choice_label = Vec::new();
    let mut entry_start = vec![0u32];
    let mut entry_target = Vec::new();
    let mut entry_value = Vec::new();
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
            choice_label.push(Some(actions[p.choice_action[c].0 as usize].clone()));
            for e in p.succs(c) {
                entry_target.push(index_of(p.succ_target[e]));
                entry_value.push(p.succ_prob[e]);
            }
            entry_start.push(entry_target.len() as u32);
            for (r, src) in rew.iter_mut().zip(rewards) {
                r.per_choice.push(src.per_choice[c.index()]);
            }
        }
        choice_start.push(choice_label.len() as u32);
    }
    ExplicitModel {
        model_type: shape.model_type,
        name: shape.header.first().cloned().unwrap_or_default(),
        num_states: n as u32,
        initial: shape.initial,
        choice_start,
        choice_label,
        entry_start,
        entry_target,
        entry_value,
        markovian: Vec::new(),
        labels: product_labels(smdp, p, win, keep),
        rewards: action_rewards(rew),
        valuations: valuations(&variables, &values),
        state_names: names,
        header: shape.header,
        value_notes: automaton_notes(p, aut_names),
    }
}
