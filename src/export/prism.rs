//! PRISM-language writer for an [`ExportModel`] (`mdp` or `dtmc`, one module, one
//! command per choice, labels as state-set expressions, rewards per choice), and the
//! translation of an LTL formula into Storm/PRISM property syntax over those labels.
//! PRISM has no SMDP type: dwell times appear only as the reward structures.

use super::mdp::{ExportModel, Kind, label_name};
use crate::ltl::{Formula, Ltl};
use fixedbitset::FixedBitSet;
use std::fmt::Write;

/// A probability or reward as text that parses back to the same `f64`
/// (shortest round-trip digits; exponent notation for very small or large values).
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 || (1e-5..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The model in the PRISM language.
pub fn to_prism(m: &ExportModel) -> String {
    let mut out = String::new();
    write_header(&mut out, m);
    out.push_str(match m.kind {
        Kind::Mdp => "mdp\n\n",
        Kind::Dtmc => "dtmc\n\n",
    });
    out.push_str("module kobuchi\n");
    let single_init = m.initial.len() == 1;
    for (k, v) in m.variables.iter().enumerate() {
        let _ = write!(out, "  {} : [{}..{}]", v.name, v.low, v.high);
        if single_init {
            let _ = write!(out, " init {}", m.valuation(m.initial[0] as usize)[k]);
        }
        out.push_str(";\n");
    }
    out.push('\n');
    for s in 0..m.num_states() {
        let guard = guard_of(m, s);
        for c in m.choices(s) {
            let _ = write!(
                out,
                "  [{}] {} -> ",
                m.actions[m.choice_action[c] as usize], guard
            );
            for (i, e) in m.succs(c).enumerate() {
                if i > 0 {
                    out.push_str(" + ");
                }
                let t = m.succ_target[e] as usize;
                let _ = write!(out, "{}:", fmt_num(m.succ_prob[e]));
                for (k, (v, x)) in m.variables.iter().zip(m.valuation(t)).enumerate() {
                    if k > 0 {
                        out.push('&');
                    }
                    let _ = write!(out, "({}'={})", v.name, x);
                }
            }
            out.push_str(";\n");
        }
    }
    out.push_str("endmodule\n\n");
    if !single_init {
        let mut set = FixedBitSet::with_capacity(m.num_states());
        for &i in &m.initial {
            set.insert(i as usize);
        }
        let _ = writeln!(out, "init\n  {}\nendinit\n", set_expr(m, &set));
    }
    for l in &m.labels {
        let _ = writeln!(out, "label \"{}\" =\n  {};", l.name, set_expr(m, &l.states));
    }
    for r in &m.rewards {
        let _ = writeln!(out, "\nrewards \"{}\"", r.name);
        for s in 0..m.num_states() {
            for c in m.choices(s) {
                let v = r.per_choice[c];
                if v == 0.0 {
                    continue;
                }
                match m.kind {
                    Kind::Mdp => {
                        let a = &m.actions[m.choice_action[c] as usize];
                        let _ = writeln!(out, "  [{a}] {} : {};", guard_of(m, s), fmt_num(v));
                    }
                    Kind::Dtmc => {
                        let _ = writeln!(out, "  {} : {};", guard_of(m, s), fmt_num(v));
                    }
                }
            }
        }
        out.push_str("endrewards\n");
    }
    out
}

fn write_header(out: &mut String, m: &ExportModel) {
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
            match m.kind {
                Kind::Mdp => "choice",
                Kind::Dtmc => "state",
            },
            names.join(", ")
        );
    }
    for n in &m.value_notes {
        let _ = writeln!(out, "// {n}");
    }
    // The name of each state, unless the valuation already spells it (grid cells `(x,y)`).
    let spelled = m.variables.first().is_some_and(|v| v.name == "x");
    if !spelled {
        out.push_str("// States (valuation : name):\n");
        for s in 0..m.num_states() {
            let _ = writeln!(out, "//   {} : {}", m.valuation_key(s), m.names[s]);
        }
    }
    out.push('\n');
}

/// `x=5 & y=5 & q=3`: the guard selecting state `s`.
fn guard_of(m: &ExportModel, s: usize) -> String {
    m.variables
        .iter()
        .zip(m.valuation(s))
        .map(|(v, x)| format!("{}={}", v.name, x))
        .collect::<Vec<_>>()
        .join(" & ")
}

/// A PRISM expression true exactly on the valuations of `set` (among the exported
/// states): states grouped by all variables but the last, the last compressed into
/// ranges. `false` for the empty set.
pub fn set_expr(m: &ExportModel, set: &FixedBitSet) -> String {
    let nv = m.variables.len();
    let mut vals: Vec<&[i64]> = set.ones().map(|s| m.valuation(s)).collect();
    if vals.is_empty() {
        return "false".into();
    }
    vals.sort();
    vals.dedup();
    let last = &m.variables[nv - 1].name;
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
            let lo = vals[k][nv - 1];
            let mut hi = lo;
            while k + 1 < j && vals[k + 1][nv - 1] == hi + 1 {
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
        let mut parts: Vec<String> = m.variables[..nv - 1]
            .iter()
            .zip(prefix)
            .map(|(v, x)| format!("{}={}", v.name, x))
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
