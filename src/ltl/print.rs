//! Printing formulas in Spot's syntax, fully parenthesised where precedence could be
//! misread, so that `parse(print(f)) == f` for every tree.

use super::{Formula, Ltl};
use std::fmt;

impl Formula {
    /// The formula in Spot syntax, e.g. `G F a & G !c`.
    pub fn to_spot(&self) -> String {
        let mut out = String::new();
        write_ltl(&mut out, &self.ltl, &self.aps);
        out
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_spot())
    }
}

/// Whether a proposition name needs double quotes in Spot syntax.
pub fn needs_quotes(name: &str) -> bool {
    let mut chars = name.chars();
    let first_ok = matches!(chars.next(), Some(c) if c.is_ascii_lowercase() || c == '_');
    let rest_ok = chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    !(first_ok && rest_ok) || matches!(name, "true" | "false" | "xor")
}

/// Writes an AP name, quoting it when needed.
pub fn write_ap(out: &mut String, name: &str) {
    if needs_quotes(name) {
        out.push('"');
        out.push_str(&name.replace('\\', "\\\\").replace('"', "\\\""));
        out.push('"');
    } else {
        out.push_str(name);
    }
}

fn atomic(f: &Ltl) -> bool {
    matches!(f, Ltl::True | Ltl::False | Ltl::Ap(_))
}

fn write_operand(out: &mut String, f: &Ltl, aps: &[String]) {
    if atomic(f)
        || matches!(
            f,
            Ltl::Not(_) | Ltl::Next(_) | Ltl::Finally(_) | Ltl::Globally(_)
        )
    {
        write_ltl(out, f, aps);
    } else {
        out.push('(');
        write_ltl(out, f, aps);
        out.push(')');
    }
}

fn write_ltl(out: &mut String, f: &Ltl, aps: &[String]) {
    use Ltl::*;
    match f {
        True => out.push_str("true"),
        False => out.push_str("false"),
        Ap(i) => match aps.get(*i as usize) {
            Some(name) => write_ap(out, name),
            None => out.push_str(&format!("\"ap{i}\"")),
        },
        Not(a) => {
            out.push('!');
            write_operand(out, a, aps);
        }
        Next(a) | Finally(a) | Globally(a) => {
            out.push_str(match f {
                Next(_) => "X ",
                Finally(_) => "F ",
                _ => "G ",
            });
            write_operand(out, a, aps);
        }
        And(a, b)
        | Or(a, b)
        | Implies(a, b)
        | Equiv(a, b)
        | Xor(a, b)
        | Until(a, b)
        | Release(a, b)
        | WeakUntil(a, b)
        | StrongRelease(a, b) => {
            let op = match f {
                And(..) => " & ",
                Or(..) => " | ",
                Implies(..) => " -> ",
                Equiv(..) => " <-> ",
                Xor(..) => " xor ",
                Until(..) => " U ",
                Release(..) => " R ",
                WeakUntil(..) => " W ",
                _ => " M ",
            };
            write_operand(out, a, aps);
            out.push_str(op);
            write_operand(out, b, aps);
        }
    }
}
