//! Names of states and actions in the exchange formats, in one place: PRISM-safe label
//! and action names (names that are not PRISM identifiers are mapped to safe ones here,
//! once), a model's states as integer variables, and the valuation key `x=5,y=5,q=3`
//! that exports write and that Storm schedulers and PRISM strategies are read back by.

use super::Smdp;

/// An integer state variable with the range `low..=high`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Variable {
    /// PRISM identifier (`x`, `y`, `s`, `q`).
    pub name: String,
    /// Smallest value.
    pub low: i64,
    /// Largest value.
    pub high: i64,
}

/// Words PRISM or Storm reserve; never used as identifiers in an export.
const RESERVED: &[&str] = &[
    "A",
    "C",
    "E",
    "F",
    "G",
    "I",
    "P",
    "Pmax",
    "Pmin",
    "R",
    "Rmax",
    "Rmin",
    "S",
    "T",
    "U",
    "W",
    "X",
    "bool",
    "clock",
    "const",
    "ctmc",
    "ctmdp",
    "deadlock",
    "double",
    "dtmc",
    "endinit",
    "endinvariant",
    "endmodule",
    "endobservables",
    "endplayer",
    "endrewards",
    "endsystem",
    "false",
    "filter",
    "formula",
    "func",
    "global",
    "init",
    "int",
    "invariant",
    "label",
    "ma",
    "max",
    "mdp",
    "min",
    "module",
    "nondeterministic",
    "observable",
    "observables",
    "player",
    "pomdp",
    "prob",
    "probabilistic",
    "pta",
    "rate",
    "rewards",
    "smg",
    "stochastic",
    "system",
    "true",
];

/// Names the exporter itself uses for labels and variables.
const OWN_NAMES: &[&str] = &["acc", "win", "x", "y", "s", "q"];

/// Whether `name` is a PRISM identifier (letter or `_`, then letters, digits, `_`).
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn sanitize(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if s.is_empty() { "_".into() } else { s }
}

/// The PRISM label for proposition `prop`: the name itself when it is an identifier
/// that PRISM/Storm and the exporter do not reserve, else `ap_` + the name with every
/// other character replaced by `_`.
pub fn label_name(prop: &str) -> String {
    if is_identifier(prop) && !RESERVED.contains(&prop) && !OWN_NAMES.contains(&prop) {
        prop.to_string()
    } else {
        format!("ap_{}", sanitize(prop))
    }
}

/// PRISM action names for `actions`: a name that is an identifier and not reserved
/// stays, others become `act_` + sanitised name; clashes get `_<index>` appended.
pub fn action_names(actions: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(actions.len());
    for (i, a) in actions.iter().enumerate() {
        let mut n = if is_identifier(a) && !RESERVED.contains(&a.as_str()) {
            a.clone()
        } else {
            format!("act_{}", sanitize(a))
        };
        if out.contains(&n) || (n != *a && actions.contains(&n)) {
            n = format!("{n}_{i}");
        }
        out.push(n);
    }
    out
}

/// The state variables of a model and each state's values: `x`, `y` for a grid model
/// whose states are named `(x,y)` at the documented positions (so the valuation *is*
/// the name), else one variable `s` = state index.
pub fn model_variables(smdp: &Smdp) -> (Vec<Variable>, Vec<i64>) {
    if let Some(g) = &smdp.grid {
        let ok = smdp.num_states() == (g.width * g.height) as usize
            && smdp
                .states
                .iter()
                .enumerate()
                .all(|(i, name)| *name == grid_name(i, g.width));
        if ok {
            let vars = vec![
                Variable {
                    name: "x".into(),
                    low: 1,
                    high: g.width as i64,
                },
                Variable {
                    name: "y".into(),
                    low: 1,
                    high: g.height as i64,
                },
            ];
            let mut values = Vec::with_capacity(2 * smdp.num_states());
            for i in 0..smdp.num_states() as u32 {
                values.push((i % g.width + 1) as i64);
                values.push((i / g.width + 1) as i64);
            }
            return (vars, values);
        }
    }
    let vars = vec![Variable {
        name: "s".into(),
        low: 0,
        high: smdp.num_states().saturating_sub(1) as i64,
    }];
    (vars, (0..smdp.num_states() as i64).collect())
}

fn grid_name(i: usize, width: u32) -> String {
    let w = width as usize;
    format!("({},{})", i % w + 1, i / w + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_made_safe() {
        assert_eq!(label_name("a"), "a");
        assert_eq!(label_name("init"), "ap_init");
        assert_eq!(label_name("acc"), "ap_acc");
        assert_eq!(label_name("low battery"), "ap_low_battery");
        let acts: Vec<String> = ["UL", "go-left", "act_go_left", "max"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let n = action_names(&acts);
        assert_eq!(n[0], "UL");
        assert_eq!(n[1], "act_go_left_1");
        assert_eq!(n[2], "act_go_left");
        assert_eq!(n[3], "act_max");
        for x in &n {
            assert!(is_identifier(x));
        }
    }
}
