//! The exchange model of an export: [`ExportModel`] (a model, a product or an induced
//! chain) as the [`ExplicitModel`] that the DRN, UMB and PRISM explicit writers of
//! `formats` consume, and the SMDP itself as one (its time-abstract MDP with the mean
//! dwell time of each choice as the reward structure `dwell`).

use super::mdp::{ExportModel, Kind, model_rewards};
use crate::smdp::Smdp;
use crate::smdp::explicit::{ExplicitModel, ModelType, RewardModel, Valuations, Value};

/// `m` as an exchange model: an MDP (model, product) or a DTMC (induced chain), actions
/// as choice labels, labels, per-choice rewards as action rewards, the state
/// variables as valuations. The name is the first header line.
pub fn to_explicit_model(m: &ExportModel) -> ExplicitModel {
    let n = m.num_states();
    let nv = m.variables.len();
    ExplicitModel {
        model_type: match m.kind {
            Kind::Mdp => ModelType::Mdp,
            Kind::Dtmc => ModelType::Dtmc,
        },
        name: m.header.first().cloned().unwrap_or_default(),
        num_states: n as u32,
        initial: m.initial.clone(),
        choice_start: m.choice_start.clone(),
        choice_label: m
            .choice_action
            .iter()
            .map(|a| Some(m.actions[*a as usize].clone()))
            .collect(),
        entry_start: m.succ_start.clone(),
        entry_target: m.succ_target.clone(),
        entry_value: m.succ_prob.clone(),
        markovian: Vec::new(),
        labels: m
            .labels
            .iter()
            .map(|l| (l.name.clone(), l.states.ones().map(|s| s as u32).collect()))
            .collect(),
        rewards: m
            .rewards
            .iter()
            .map(|r| RewardModel {
                name: r.name.clone(),
                state: None,
                action: Some(r.per_choice.clone()),
            })
            .collect(),
        valuations: (nv > 0).then(|| Valuations {
            variables: m.variables.iter().map(|v| v.name.clone()).collect(),
            values: (0..n)
                .map(|s| m.valuation(s).iter().map(|x| Value::Int(*x)).collect())
                .collect(),
        }),
    }
}

/// The SMDP as an exchange model: its time-abstract MDP, with the reward structure
/// `dwell` = the expected mean dwell time of each choice, Σ T(s'|s,a)·E[D(s,a,s')].
/// The dwell *laws* are lost (no exchange format has semi-Markov dwell times):
/// [`ExplicitModel::to_smdp`] with `dwell_reward = "dwell"` gives back deterministic
/// (or, with `exponential`, exponential) dwells of those means.
pub fn smdp_to_explicit(smdp: &Smdp) -> ExplicitModel {
    let rewards = model_rewards(smdp, None);
    let mut m = to_explicit_model(&ExportModel::from_smdp(smdp, &rewards));
    m.name = smdp.name.clone();
    m
}

/// `m` in Storm's DRN (the writer of `formats::drn`).
pub fn to_drn(m: &ExportModel) -> crate::Result<String> {
    crate::formats::drn::to_drn(&to_explicit_model(m))
}

/// `m` as a UMB archive (the writer of `formats::umb`).
pub fn to_umb(m: &ExportModel) -> crate::Result<Vec<u8>> {
    crate::formats::umb::to_umb(&to_explicit_model(m))
}

/// `m` as PRISM's explicit files (the writer of `formats::explicit`), as (extension,
/// contents). A DTMC (induced chain) has one choice per state: its choice rewards are
/// written as state rewards (`.srew`) and its `.tra` has no action column; an MDP's
/// choice rewards are transition rewards (`.trew`: every successor of a choice carries
/// the choice's reward, so the expected transition reward is the choice reward).
pub fn to_explicit(m: &ExportModel) -> crate::Result<Vec<(String, String)>> {
    let mut x = to_explicit_model(m);
    if x.model_type == ModelType::Dtmc {
        x.choice_label.iter_mut().for_each(|l| *l = None);
        let choice_start = x.choice_start.clone();
        for r in &mut x.rewards {
            if let Some(per_choice) = r.action.take() {
                let per_state = choice_start
                    .windows(2)
                    .map(|w| per_choice[w[0] as usize..w[1] as usize].iter().sum())
                    .collect();
                r.state = Some(per_state);
            }
        }
    }
    crate::formats::explicit::to_explicit(&x)
}
