//! Writes an [`Smdp`] as an explicit model file that [`parse_model`](super::parse::parse_model)
//! reads back to the same model (grid models come back explicit, without `grid`).
//! Used to store random or generated models and to test the reader.

use std::fmt::Write;

use super::Smdp;

/// A TOML basic string for `s` (quotes, backslashes and control characters escaped).
pub fn toml_string(s: &str) -> String {
    escaped(s, |out, c| match c {
        '\n' => out.push_str("\\n"),
        '\t' => out.push_str("\\t"),
        '\r' => out.push_str("\\r"),
        c if c.is_control() => {
            let _ = write!(out, "\\u{:04X}", c as u32);
        }
        c => out.push(c),
    })
}

/// `s` in double quotes with `"` and `\` backslash-escaped and every other character
/// written by `other`.
pub(crate) fn escaped(s: &str, other: impl Fn(&mut String, char)) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c => other(&mut out, c),
        }
    }
    out.push('"');
    out
}

/// The model as an explicit TOML model file (shortest round-trip number formatting);
/// a TOML model has one initial state: the first of `initial_states`.
pub fn to_toml(m: &Smdp) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "name = {}", toml_string(&m.name));
    let _ = writeln!(
        out,
        "initial = {}",
        toml_string(&m.states[m.initial().0 as usize])
    );
    let actions: Vec<String> = m.actions.iter().map(|a| toml_string(a)).collect();
    let _ = writeln!(out, "actions = [{}]", actions.join(", "));
    for (name, labels) in m.states.iter().zip(&m.labels) {
        let ls: Vec<String> = labels.iter().map(|l| toml_string(l)).collect();
        let _ = write!(out, "\n[[states]]\nname = {}\n", toml_string(name));
        if !ls.is_empty() {
            let _ = writeln!(out, "labels = [{}]", ls.join(", "));
        }
    }
    for (s, cs) in m.choices.iter().enumerate() {
        for c in cs {
            for o in &c.outcomes {
                let _ = write!(
                    out,
                    "\n[[transitions]]\nfrom = {}\naction = {}\nto = {}\nprob = {:?}\ndwell = {}\n",
                    toml_string(&m.states[s]),
                    toml_string(&m.actions[c.action.0 as usize]),
                    toml_string(&m.states[o.target.0 as usize]),
                    o.prob,
                    o.dwell
                );
            }
        }
    }
    if let Some(spec) = &m.spec {
        let _ = write!(
            out,
            "\n[spec]\nformula = {}\nk = {}\nrisk = {}\ngamma_r = {:?}\n",
            toml_string(&spec.formula),
            spec.k,
            spec.risk,
            spec.gamma_r
        );
    }
    out
}
