//! Policies against a kobuchi export of a product ([`super::mdp::from_product`]): Storm's
//! scheduler JSON written (the readers are `policy::storm` and `policy::prism`), and the
//! Markov chain a randomised policy induces, for Storm to confirm an evaluation.

use super::mdp::{Reward, Start, automaton_notes, product_labels, product_variables};
use crate::policy::{ProductPolicy, Rejecting, UndefinedPolicy};
use crate::product::{ProdState, Product};
use crate::smdp::Smdp;
use crate::smdp::explicit::{ExplicitModel, ModelType, RewardModel, Valuations, Value};
use crate::smdp::names::action_names;
use fixedbitset::FixedBitSet;

/// The policy as Storm's scheduler JSON over the export `e` (= `from_product` of `p`,
/// whose states and choices are the product's in order): one entry per state, `s` the
/// valuation, `c` the choices with `labels` and `prob`, or `"undefined"`.
pub fn write_storm(pol: &ProductPolicy, e: &ExplicitModel, p: &Product) -> String {
    let variables = e.valuations.as_ref().map_or(&[][..], |v| &v.variables);
    let entries: Vec<serde_json::Value> = (0..p.num_states())
        .map(|s| {
            let val: serde_json::Map<String, serde_json::Value> = variables
                .iter()
                .zip(e.valuation(s as u32))
                .map(|(v, x)| (v.clone(), serde_json::Value::from(x.as_int())))
                .collect();
            let c = match pol.get(s) {
                None => serde_json::Value::from("undefined"),
                Some(d) => d
                    .iter()
                    .map(|&(c, pr)| {
                        serde_json::json!({
                            "labels": [e.choice_label[c as usize].as_deref().unwrap_or("")],
                            "prob": pr,
                        })
                    })
                    .collect(),
            };
            serde_json::json!({"s": val, "c": c})
        })
        .collect();
    let mut s = serde_json::to_string_pretty(&entries).expect("serialises");
    s.push('\n');
    s
}

/// The Markov chain the randomised `pol` induces on the product: the states reachable
/// from the initial one (or from all), one merged distribution Σ_c π(c|s)·T(·|c) per
/// state; rewards are per state (Σ_c π(c|s)·reward(c)). Built by [`crate::policy::chain`]
/// with the rules `UndefinedPolicy::Absorbing` and `Rejecting::Stop`: a state where
/// `pol` is undefined (or rejecting) is stopped, written as a self-loop with reward 0.
/// Each state's one choice carries the action of the state's first product choice.
pub fn induced_randomised(
    smdp: &Smdp,
    p: &Product,
    aut_names: &[String],
    win: Option<&FixedBitSet>,
    pol: &ProductPolicy,
    rewards: &[Reward],
    start: Start,
) -> ExplicitModel {
    let n = p.num_states();
    let chain = crate::policy::chain(p, pol, UndefinedPolicy::Absorbing, Rejecting::Stop)
        .expect("the absorbing rule never fails");
    let roots: Vec<ProdState> = match start {
        Start::Initial => super::mdp::initial_roots(p),
        Start::All => p.states().collect(),
    };
    let keep = chain.reachable_from(&roots);
    let index_of = |s: ProdState| keep.binary_search(&s).expect("kept") as u32;
    let (variables, mvalues) = product_variables(smdp, p);
    let nv = variables.len() - 1;
    let actions = action_names(&smdp.actions);
    let header = vec![
        format!(
            "Markov chain induced by a randomised policy on the product of the SMDP '{}' with det(B,K)",
            smdp.name
        ),
        format!(
            "{} of {} product states; states where the policy is undefined are absorbing",
            keep.len(),
            n
        ),
    ];
    let mut m = ExplicitModel {
        name: header[0].clone(),
        initial: roots.iter().map(|&r| index_of(r)).collect(),
        choice_start: vec![0],
        entry_start: vec![0],
        labels: product_labels(smdp, p, win, &keep),
        valuations: Some(Valuations {
            variables: variables.iter().map(|v| v.name.clone()).collect(),
            values: Vec::with_capacity(keep.len()),
            ranges: variables.iter().map(|v| (v.low, v.high)).collect(),
        }),
        state_names: Vec::with_capacity(keep.len()),
        header,
        value_notes: automaton_notes(p, aut_names),
        ..ExplicitModel::empty(ModelType::Dtmc, keep.len() as u32)
    };
    let mut per_choice: Vec<Vec<f64>> = vec![Vec::with_capacity(keep.len()); rewards.len()];
    let mut values = Vec::with_capacity(keep.len());
    for &s in &keep {
        let ms = p.model_state[s] as usize;
        let q = p.aut_state[s];
        let mut row: Vec<Value> = mvalues[ms * nv..(ms + 1) * nv]
            .iter()
            .map(|x| Value::Int(*x))
            .collect();
        row.push(Value::Int(q as i64));
        values.push(row);
        m.state_names.push(format!("{} q={}", smdp.states[ms], q));
        let first_action = p.choice_action[p.choices(s).first()].0;
        if chain.stopped.contains(s) {
            m.entry_target.push(index_of(s));
            m.entry_value.push(1.0);
            for r in &mut per_choice {
                r.push(0.0);
            }
        } else {
            let d = chain.policy.entries(s.index());
            for e in chain.succ(s) {
                m.entry_target.push(index_of(chain.target[e]));
                m.entry_value.push(chain.prob[e]);
            }
            for (r, src) in per_choice.iter_mut().zip(rewards) {
                r.push(
                    d.iter()
                        .map(|&(c, pc)| pc * src.per_choice[c as usize])
                        .sum(),
                );
            }
        }
        m.choice_label
            .push(Some(actions[first_action as usize].clone()));
        m.entry_start.push(m.entry_target.len() as u32);
        m.choice_start.push(m.choice_label.len() as u32);
    }
    if let Some(v) = &mut m.valuations {
        v.values = values;
    }
    m.rewards = rewards
        .iter()
        .zip(per_choice)
        .map(|(r, v)| RewardModel {
            name: r.name.clone(),
            state: None,
            action: Some(v),
        })
        .collect();
    m
}
