//! The kobuchi policy JSON writer: one rule per line (model state, memory = automaton
//! state name, action or distribution), readable back by [`super::read::kobuchi_json`].

use super::ProductPolicy;
use super::read::FORMAT_TAG;
use crate::automata::dkcba::Dkcba;
use crate::product::{ProdChoice, ProdState, Product};
use crate::smdp::Smdp;
use std::fmt::Write as _;

/// What produced the policy, written as informational keys.
#[derive(Clone, Debug, Default)]
pub struct Header {
    /// Model name.
    pub model: String,
    /// φ.
    pub formula: String,
    /// K.
    pub k: u32,
    /// Free text (e.g. `π* of kobuchi check`).
    pub comment: String,
}

fn quote(s: &str) -> String {
    serde_json::to_string(s).expect("a string serialises")
}

/// One rule by names: (model state, memory, [(action, probability)]).
pub(crate) type NamedRule = (String, String, Vec<(String, f64)>);

/// Rules by names as kobuchi JSON (one rule per line; a single action is written as
/// `"action"`, several as `"actions"` with their probabilities).
pub(crate) fn rules_json(rules: &[NamedRule], header: &Header) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{{\n  \"format\": \"{FORMAT_TAG}\",\n  \"version\": 1,");
    let _ = writeln!(s, "  \"model\": {},", quote(&header.model));
    let _ = writeln!(s, "  \"formula\": {},", quote(&header.formula));
    let _ = writeln!(s, "  \"k\": {},", header.k);
    let _ = writeln!(s, "  \"comment\": {},", quote(&header.comment));
    s.push_str("  \"policy\": [");
    for (i, (state, memory, dist)) in rules.iter().enumerate() {
        let what = match dist.as_slice() {
            [(a, _)] => format!("\"action\": {}", quote(a)),
            _ => {
                let parts: Vec<String> = dist
                    .iter()
                    .map(|(a, pr)| {
                        format!(
                            "{}: {}",
                            quote(a),
                            serde_json::to_string(pr).expect("finite")
                        )
                    })
                    .collect();
                format!("\"actions\": {{{}}}", parts.join(", "))
            }
        };
        let _ = write!(
            s,
            "{}\n    {{\"state\": {}, \"memory\": {}, {what}}}",
            if i == 0 { "" } else { "," },
            quote(state),
            quote(memory)
        );
    }
    s.push_str(if rules.is_empty() {
        "]\n}\n"
    } else {
        "\n  ]\n}\n"
    });
    s
}

/// The policy as kobuchi JSON, listing the product states `states` (in that order)
/// where it is defined; probabilities in shortest round-trip form.
pub fn kobuchi_json(
    policy: &ProductPolicy,
    p: &Product,
    smdp: &Smdp,
    d: &Dkcba,
    states: &[ProdState],
    header: &Header,
) -> String {
    let action = |c: u32| smdp.actions[p.choice_action[ProdChoice(c)].0 as usize].clone();
    let rules: Vec<NamedRule> = states
        .iter()
        .filter_map(|&st| {
            let dist = policy.get(st.index())?;
            Some((
                smdp.states[p.model_state[st] as usize].clone(),
                d.names[p.aut_state[st] as usize].clone(),
                dist.iter().map(|&(c, pr)| (action(c), pr)).collect(),
            ))
        })
        .collect();
    rules_json(&rules, header)
}
