//! Policies against a kobuchi export of a product ([`ExportModel::from_product`]): Storm's
//! scheduler JSON written (the readers are `policy::storm` and `policy::prism`), and the
//! Markov chain a randomised policy induces, for Storm to confirm an evaluation.

use super::mdp::{ExportModel, Kind, Reward, Start};
use crate::policy::{ProductPolicy, Rejecting, UndefinedPolicy};
use crate::product::{ProdChoice, ProdState, Product};
use crate::smdp::Smdp;
use fixedbitset::FixedBitSet;

/// The policy as Storm's scheduler JSON over the export `e` (= `from_product` of `p`):
/// one entry per state, `s` the valuation, `c` the choices with `labels` and `prob`, or
/// `"undefined"`.
pub fn write_storm(pol: &ProductPolicy, e: &ExportModel, p: &Product) -> String {
    let entries: Vec<serde_json::Value> = (0..p.num_states())
        .map(|s| {
            let val: serde_json::Map<String, serde_json::Value> = e
                .variables
                .iter()
                .zip(e.valuation(s))
                .map(|(v, &x)| (v.name.clone(), serde_json::Value::from(x)))
                .collect();
            let c = match pol.get(s) {
                None => serde_json::Value::from("undefined"),
                Some(d) => d
                    .iter()
                    .map(|&(c, pr)| {
                        serde_json::json!({
                            "labels": [e.actions[p.choice_action[ProdChoice(c)].0 as usize]],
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
pub fn induced_randomised(
    smdp: &Smdp,
    p: &Product,
    aut_names: &[String],
    win: Option<&FixedBitSet>,
    pol: &ProductPolicy,
    rewards: &[Reward],
    start: Start,
) -> ExportModel {
    let n = p.num_states();
    let chain = crate::policy::chain(p, pol, UndefinedPolicy::Absorbing, Rejecting::Stop)
        .expect("the absorbing rule never fails");
    let roots: Vec<u32> = match start {
        Start::Initial => vec![p.initial.0],
        Start::All => (0..n as u32).collect(),
    };
    let keep = chain.reachable_from(&roots);
    // The full product export restricted to `keep` gives variables, labels and names;
    // the choices are rebuilt below.
    let base = ExportModel::from_product(smdp, p, aut_names, win, &[], Start::Initial);
    let index_of = |s: u32| keep.binary_search(&s).expect("kept") as u32;
    let nv = base.variables.len();
    let mut m = ExportModel {
        kind: Kind::Dtmc,
        header: vec![
            format!(
                "Markov chain induced by a randomised policy on the product of the SMDP '{}' with det(B,K)",
                smdp.name
            ),
            format!(
                "{} of {} product states; states where the policy is undefined are absorbing",
                keep.len(),
                n
            ),
        ],
        variables: base.variables.clone(),
        values: Vec::with_capacity(keep.len() * nv),
        names: Vec::with_capacity(keep.len()),
        initial: roots.iter().map(|&r| index_of(r)).collect(),
        actions: base.actions.clone(),
        labels: Vec::new(),
        choice_start: vec![0],
        choice_action: Vec::new(),
        succ_start: vec![0],
        succ_target: Vec::new(),
        succ_prob: Vec::new(),
        rewards: rewards
            .iter()
            .map(|r| Reward {
                name: r.name.clone(),
                per_choice: Vec::new(),
            })
            .collect(),
        value_notes: base.value_notes.clone(),
    };
    for &s in &keep {
        m.values.extend_from_slice(base.valuation(s as usize));
        m.names.push(base.names[s as usize].clone());
        let first_action = p.choice_action[p.choices(ProdState(s)).first()].0;
        if chain.stopped.contains(s as usize) {
            m.succ_target.push(index_of(s));
            m.succ_prob.push(1.0);
            for r in &mut m.rewards {
                r.per_choice.push(0.0);
            }
        } else {
            let d = chain.policy.entries(s as usize);
            for e in chain.succ(s as usize) {
                m.succ_target.push(index_of(chain.target[e]));
                m.succ_prob.push(chain.prob[e]);
            }
            for (r, src) in m.rewards.iter_mut().zip(rewards) {
                r.per_choice.push(
                    d.iter()
                        .map(|&(c, pc)| pc * src.per_choice[c as usize])
                        .sum(),
                );
            }
        }
        m.choice_action.push(first_action);
        m.succ_start.push(m.succ_target.len() as u32);
        m.choice_start.push(m.choice_action.len() as u32);
    }
    for l in &base.labels {
        let mut st = FixedBitSet::with_capacity(keep.len());
        for (i, &s) in keep.iter().enumerate() {
            if l.states.contains(s as usize) {
                st.insert(i);
            }
        }
        m.labels.push(super::mdp::Label {
            name: l.name.clone(),
            states: st,
        });
    }
    m
}
