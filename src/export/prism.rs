//! PRISM-language writer for an [`ExplicitModel`] (`mdp` or `dtmc`, one module, one
//! command per choice, labels as state-set expressions, rewards per choice), and the
//! translation of an LTL formula into Storm/PRISM property syntax over those labels.
//! PRISM has no SMDP type: dwell times appear only as the reward structures.

use crate::automata::AutState;
use crate::ltl::{Formula, Ltl};
use crate::smdp::explicit::{ExplicitModel, ModelType, Value};
use crate::smdp::names::label_name;
use std::fmt::Write;

/// A probability or reward as text that parses back to the same `f64`
/// (shortest round-trip digits; exponent notation for very small or large values).
pub(crate) fn fmt_num(x: f64) -> String {
    if x == 0.0 || (1e-5..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The variable names of `m` (none without valuations).
fn variables(m: &ExplicitModel) -> &[String] {
    m.valuations.as_ref().map_or(&[], |v| &v.variables)
}

/// The action of choice `c` as a PRISM command label (`""`: unlabelled).
fn action(m: &ExplicitModel, c: usize) -> &str {
    m.choice_label[c].as_deref().unwrap_or("")
}

/// The model in the PRISM language: `mdp` or `dtmc`, one module, one command per
/// choice, labels as state-set expressions, rewards per choice (and per state).
pub fn to_prism(m: &ExplicitModel) -> String {
    let chain = m.model_type == ModelType::Dtmc;
    let mut out = String::new();
    write_header(&mut out, m);
    out.push_str(if chain { "dtmc\n\n" } else { "mdp\n\n" });
    out.push_str("module kobuchi\n");
    let single_init = m.initial.len() == 1;
    write_variables(&mut out, m, single_init);
    write_commands(&mut out, m, None);
    out.push_str("endmodule\n\n");
    if !single_init {
        let _ = writeln!(out, "init\n  {}\nendinit\n", set_expr(m, &m.initial));
    }
    for (name, states) in &m.labels {
        let _ = writeln!(out, "label \"{}\" =\n  {};", name, set_expr(m, states));
    }
    for r in &m.rewards {
        let _ = writeln!(out, "\nrewards \"{}\"", r.name);
        for s in 0..m.num_states {
            if let Some(v) = r.state.as_ref().map(|v| v[s as usize])
                && v != 0.0
            {
                let _ = writeln!(out, "  {} : {};", guard_of(m, s), fmt_num(v));
            }
            let Some(per_choice) = &r.action else {
                continue;
            };
            for c in m.choices(s) {
                let v = per_choice[c];
                if v == 0.0 {
                    continue;
                }
                if chain {
                    let _ = writeln!(out, "  {} : {};", guard_of(m, s), fmt_num(v));
                } else {
                    let a = action(m, c);
                    let _ = writeln!(out, "  [{a}] {} : {};", guard_of(m, s), fmt_num(v));
                }
            }
        }
        out.push_str("endrewards\n");
    }
    out
}

fn write_header(out: &mut String, m: &ExplicitModel) {
    out.push_str("// Exported by kobuchi.\n");
    for h in &m.header {
        let _ = writeln!(out, "// {h}");
    }
    out.push_str("// PRISM has no semi-Markov type: this is the time-abstract (embedded) model;\n");
    out.push_str("// dwell times survive only as the reward structures below.\n");
    if !m.rewards.is_empty() {
        let names: Vec<&str> = m.rewards.iter().map(|r| r.name.as_str()).collect();
        let _ = writeln!(
            out,
            "// Rewards (expected value per {}): {}",
            if m.model_type == ModelType::Dtmc {
                "state"
            } else {
                "choice"
            },
            names.join(", ")
        );
    }
    for n in &m.value_notes {
        let _ = writeln!(out, "// {n}");
    }
    // The name of each state, unless the valuation already spells it (grid cells `(x,y)`).
    let spelled = variables(m).first().is_some_and(|v| v == "x");
    if !spelled {
        out.push_str("// States (valuation : name):\n");
        for s in 0..m.num_states {
            let _ = writeln!(out, "//   {} : {}", m.state_name(s), m.display_name(s));
        }
    }
    out.push('\n');
}

/// The variable declarations of the module, with `init` values when there is a single
/// initial state, and a blank line.
fn write_variables(out: &mut String, m: &ExplicitModel, single_init: bool) {
    if let Some(v) = &m.valuations {
        for (k, name) in v.variables.iter().enumerate() {
            let (low, high) = v.range(k);
            let _ = write!(out, "  {name} : [{low}..{high}]");
            if single_init {
                let _ = write!(out, " init {}", m.valuation(m.initial[0])[k]);
            }
            out.push_str(";\n");
        }
    }
    out.push('\n');
}

/// One guarded command per choice: `[a] guard -> p:(x'=..)&(y'=..) + …;`, with `extra`
/// (given the target state) appended to every update.
fn write_commands(out: &mut String, m: &ExplicitModel, extra: Option<&dyn Fn(usize) -> String>) {
    let vars = variables(m);
    for s in 0..m.num_states {
        let guard = guard_of(m, s);
        for c in m.choices(s) {
            let _ = write!(out, "  [{}] {} -> ", action(m, c), guard);
            for (i, e) in m.entries(c).enumerate() {
                if i > 0 {
                    out.push_str(" + ");
                }
                let t = m.entry_target[e];
                let _ = write!(out, "{}:", fmt_num(m.entry_value[e]));
                for (k, (v, x)) in vars.iter().zip(m.valuation(t)).enumerate() {
                    if k > 0 {
                        out.push('&');
                    }
                    let _ = write!(out, "({v}'={x})");
                }
                if let Some(extra) = extra {
                    out.push('&');
                    out.push_str(&extra(t as usize));
                }
            }
            out.push_str(";\n");
        }
    }
}

/// `x=5 & y=5 & q=3`: the guard selecting state `s`.
fn guard_of(m: &ExplicitModel, s: u32) -> String {
    variables(m)
        .iter()
        .zip(m.valuation(s))
        .map(|(v, x)| format!("{v}={x}"))
        .collect::<Vec<_>>()
        .join(" & ")
}

/// A PRISM expression true exactly on the valuations of `set` (among the exported
/// states): states grouped by all variables but the last, the last compressed into
/// ranges. `false` for the empty set.
pub(crate) fn set_expr(m: &ExplicitModel, set: &[u32]) -> String {
    let vars = variables(m);
    let nv = vars.len();
    let mut vals: Vec<&[Value]> = set.iter().map(|&s| m.valuation(s)).collect();
    if vals.is_empty() {
        return "false".into();
    }
    vals.sort();
    vals.dedup();
    let last = &vars[nv - 1];
    let mut groups: Vec<String> = Vec::new();
    let mut i = 0;
    while i < vals.len() {
        let prefix = &vals[i][..nv - 1];
        let mut j = i;
        while j < vals.len() && &vals[j][..nv - 1] == prefix {
            j += 1;
        }
        // Ranges of the last variable.
        let mut ranges: Vec<String> = Vec::new();
        let mut k = i;
        while k < j {
            let lo = vals[k][nv - 1].as_int();
            let mut hi = lo;
            while k + 1 < j && vals[k + 1][nv - 1].as_int() == hi + 1 {
                k += 1;
                hi += 1;
            }
            ranges.push(if lo == hi {
                format!("{last}={lo}")
            } else {
                format!("({last}>={lo} & {last}<={hi})")
            });
            k += 1;
        }
        let mut parts: Vec<String> = vars[..nv - 1]
            .iter()
            .zip(prefix)
            .map(|(v, x)| format!("{v}={x}"))
            .collect();
        if ranges.len() == 1 {
            parts.push(ranges.pop().expect("one range"));
        } else {
            parts.push(format!("({})", ranges.join(" | ")));
        }
        groups.push(if parts.len() == 1 {
            parts.pop().expect("one part")
        } else {
            format!("({})", parts.join(" & "))
        });
        i = j;
    }
    groups.join("\n  | ")
}

/// φ in PRISM/Storm property syntax over the exported labels (see
/// [`label_name`]), fully parenthesised (Storm parses `G F a & G b` as
/// `G F (a & G b)`); `->`, `<->`, `xor`, `W`, `R`, `M` are rewritten with `U`, `G`,
/// `!`, `&`, `|` (Storm 2.0 rejects `=>` in path formulas; the others are rewritten
/// to rely on the smallest grammar).
pub fn ltl_to_prism(f: &Formula) -> String {
    let mut out = String::new();
    write_ltl(&mut out, &f.ltl, &f.aps);
    out
}

fn write_ltl(out: &mut String, f: &Ltl, aps: &[String]) {
    let bin = |out: &mut String, a: &Ltl, op: &str, b: &Ltl| {
        out.push('(');
        write_ltl(out, a, aps);
        let _ = write!(out, " {op} ");
        write_ltl(out, b, aps);
        out.push(')');
    };
    let un = |out: &mut String, op: &str, a: &Ltl| {
        let _ = write!(out, "({op} ");
        write_ltl(out, a, aps);
        out.push(')');
    };
    match f {
        Ltl::True => out.push_str("true"),
        Ltl::False => out.push_str("false"),
        Ltl::Ap(i) => {
            let _ = write!(out, "\"{}\"", label_name(&aps[*i as usize]));
        }
        Ltl::Not(a) => {
            out.push('!');
            write_ltl(out, a, aps);
        }
        Ltl::And(a, b) => bin(out, a, "&", b),
        Ltl::Or(a, b) => bin(out, a, "|", b),
        // Storm's path-formula grammar has no `=>`/`<=>`: spell them with `!`, `&`, `|`.
        Ltl::Implies(a, b) => {
            let e = Ltl::or(Ltl::lnot((**a).clone()), (**b).clone());
            write_ltl(out, &e, aps);
        }
        Ltl::Equiv(a, b) => {
            let (a, b) = ((**a).clone(), (**b).clone());
            let e = Ltl::or(
                Ltl::and(a.clone(), b.clone()),
                Ltl::and(Ltl::lnot(a), Ltl::lnot(b)),
            );
            write_ltl(out, &e, aps);
        }
        Ltl::Xor(a, b) => {
            let e = Ltl::lnot(Ltl::equiv((**a).clone(), (**b).clone()));
            write_ltl(out, &e, aps);
        }
        Ltl::Next(a) => un(out, "X", a),
        Ltl::Finally(a) => un(out, "F", a),
        Ltl::Globally(a) => un(out, "G", a),
        Ltl::Until(a, b) => bin(out, a, "U", b),
        Ltl::WeakUntil(a, b) => {
            // a W b = (a U b) | G a
            let e = Ltl::or(
                Ltl::until((**a).clone(), (**b).clone()),
                Ltl::globally((**a).clone()),
            );
            write_ltl(out, &e, aps);
        }
        Ltl::Release(a, b) => {
            // a R b = !(!a U !b)
            let e = Ltl::lnot(Ltl::until(
                Ltl::lnot((**a).clone()),
                Ltl::lnot((**b).clone()),
            ));
            write_ltl(out, &e, aps);
        }
        Ltl::StrongRelease(a, b) => {
            // a M b = b U (a & b)
            let e = Ltl::until((**b).clone(), Ltl::and((**a).clone(), (**b).clone()));
            write_ltl(out, &e, aps);
        }
    }
}

/// The product of `smdp` with `d` in the PRISM language *without listing it*: one
/// command per model choice, the automaton state `q` updated by a formula
/// `delta_<letter>` (an if-then-else chain over `q`: δ(q, letter)) applied to the
/// label of the state entered, so Storm/PRISM build the product themselves. Same
/// states, labels (`acc`, `win` from `p`/`win`) and rewards (per model choice) as the
/// listed export of [`super::mdp::from_product`], but the file has |S|·|A| commands
/// instead of |S×F|·|A|, which model checkers build far faster. Initial states: those
/// of `listed` (the listed export of the same product, for its labels and init).
pub fn product_compact(
    smdp: &crate::smdp::Smdp,
    d: &crate::automata::dkcba::Dkcba,
    listed: &ExplicitModel,
    rewards: &[super::mdp::ChoiceRewards],
) -> String {
    use crate::product::build::letter_of;
    use crate::smdp::StateId;
    let base = super::mdp::from_smdp(smdp, &[]);
    let mut out = String::new();
    let mut header = listed.clone();
    header.rewards = rewards
        .iter()
        .map(|r| crate::smdp::explicit::RewardModel {
            name: r.name.clone(),
            state: None,
            action: None,
        })
        .collect();
    write_header(&mut out, &header);
    out.push_str(
        "// Compact form: one command per model choice; q is updated by delta_<letter>,\n",
    );
    out.push_str("// the automaton's transition on the label of the state entered.\n\n");
    out.push_str("mdp\n\n");
    // One formula per letter that some state carries.
    let letters: Vec<u64> = (0..smdp.num_states())
        .map(|s| letter_of(smdp, &d.aps, StateId(s as u32)))
        .collect();
    let mut used = letters.clone();
    used.sort_unstable();
    used.dedup();
    let nq = d.num_states();
    for &l in &used {
        // The most common successor is the default; only the others are tested.
        let succ: Vec<AutState> = d.edges.indices().map(|q| d.step(q, l)).collect();
        let mut counts = std::collections::BTreeMap::new();
        for &t in &succ {
            *counts.entry(t).or_insert(0usize) += 1;
        }
        let default = counts
            .iter()
            .max_by_key(|&(t, n)| (*n, std::cmp::Reverse(*t)))
            .map(|(&t, _)| t)
            .unwrap_or_default();
        let _ = write!(out, "formula delta_{l} = ");
        let mut open = 0;
        for (q, &t) in succ.iter().enumerate() {
            if t != default {
                let _ = write!(out, "(q={q} ? {t} : ");
                open += 1;
            }
        }
        let _ = write!(out, "{default}");
        out.push_str(&")".repeat(open));
        out.push_str(";\n");
    }
    out.push_str("\nmodule kobuchi\n");
    let single_init = listed.initial.len() == 1;
    write_variables(&mut out, listed, single_init);
    let q_update = |t: usize| format!("(q'=delta_{})", letters[t]);
    write_commands(&mut out, &base, Some(&q_update));
    out.push_str("endmodule\n\n");
    if !single_init {
        let all = listed.initial.len() == listed.num_states as usize
            && listed.num_states as usize == base.num_states as usize * nq;
        let expr = if all {
            "true".into()
        } else {
            set_expr(listed, &listed.initial)
        };
        let _ = writeln!(out, "init\n  {expr}\nendinit\n");
    }
    for (name, states) in &base.labels {
        let _ = writeln!(out, "label \"{}\" =\n  {};", name, set_expr(&base, states));
    }
    for (name, states) in &listed.labels {
        if base.labels.iter().any(|(b, _)| b == name) {
            continue;
        }
        let expr = if name == "acc" {
            format!("q={}", d.sink)
        } else {
            set_expr(listed, states)
        };
        let _ = writeln!(out, "label \"{}\" =\n  {};", name, expr);
    }
    let offsets = super::mdp::model_choice_offsets(smdp);
    for r in rewards {
        let _ = writeln!(out, "\nrewards \"{}\"", r.name);
        for (s, &off) in offsets[..base.num_states as usize].iter().enumerate() {
            let s = s as u32;
            for (k, c) in base.choices(s).enumerate() {
                let v = r.per_choice[off as usize + k];
                if v != 0.0 {
                    let a = action(&base, c);
                    let _ = writeln!(out, "  [{a}] {} : {};", guard_of(&base, s), fmt_num(v));
                }
            }
        }
        out.push_str("endrewards\n");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for &x in &[
            0.0,
            1.0,
            0.5,
            0.1,
            1.0 / 3.0,
            1e-7,
            2.5e-300,
            12345.678,
            1e20,
        ] {
            let s = fmt_num(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
    }

    #[test]
    fn ltl_is_parenthesised() {
        let f = Formula {
            aps: vec!["a".into(), "init".into()],
            ltl: Ltl::and(
                Ltl::globally(Ltl::finally(Ltl::Ap(0))),
                Ltl::weak_until(Ltl::Ap(1), Ltl::lnot(Ltl::Ap(0))),
            ),
        };
        assert_eq!(
            ltl_to_prism(&f),
            "((G (F \"a\")) & ((\"ap_init\" U !\"a\") | (G \"ap_init\")))"
        );
    }
}
