//! Printing formulas in Spot's syntax, fully parenthesised where precedence could be
//! misread (only chains of one operator in its own associativity go without), so that
//! `parse(print(f)) == f` for every tree within the parser's nesting limits.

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
pub(crate) fn needs_quotes(name: &str) -> bool {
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
    match (f, f.children().as_slice()) {
        (True, _) => out.push_str("true"),
        (False, _) => out.push_str("false"),
        (Ap(i), _) => match aps.get(*i as usize) {
            Some(name) => write_ap(out, name),
            None => out.push_str(&format!("\"ap{i}\"")),
        },
        (_, [a]) => {
            out.push_str(operator(f));
            write_operand(out, a, aps);
        }
        (_, [a, b]) => {
            // Chains of one operator in its own associativity need no parentheses
            // (`a & b & c`, `a U b U c`), which keeps long chains flat and re-parsable.
            let same = |g: &Ltl| std::mem::discriminant(g) == std::mem::discriminant(f);
            let left_assoc = matches!(f, And(..) | Or(..) | Xor(..));
            if left_assoc && same(a) {
                write_ltl(out, a, aps);
            } else {
                write_operand(out, a, aps);
            }
            out.push_str(operator(f));
            if !left_assoc && same(b) {
                write_ltl(out, b, aps);
            } else {
                write_operand(out, b, aps);
            }
        }
        _ => unreachable!("an LTL node has at most two operands"),
    }
}

/// The Spot symbol of `f`'s operator with its spacing (empty for an atom).
fn operator(f: &Ltl) -> &'static str {
    use Ltl::*;
    match f {
        True | False | Ap(_) => "",
        Not(_) => "!",
        Next(_) => "X ",
        Finally(_) => "F ",
        Globally(_) => "G ",
        And(..) => " & ",
        Or(..) => " | ",
        Implies(..) => " -> ",
        Equiv(..) => " <-> ",
        Xor(..) => " xor ",
        Until(..) => " U ",
        Release(..) => " R ",
        WeakUntil(..) => " W ",
        StrongRelease(..) => " M ",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn show(ltl: Ltl) -> String {
        let aps = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
        Formula { aps, ltl }.to_spot()
    }

    #[test]
    fn parenthesises_all_but_same_operator_chains() {
        let (a, b, c) = (Ltl::Ap(0), Ltl::Ap(1), Ltl::Ap(2));
        let gf = |x: Ltl| Ltl::globally(Ltl::finally(x));
        let phi = Ltl::and(
            Ltl::and(gf(a.clone()), gf(b.clone())),
            Ltl::globally(Ltl::lnot(c.clone())),
        );
        assert_eq!(show(phi), "G F a & G F b & G !c");
        let and_right = Ltl::and(a.clone(), Ltl::and(b.clone(), c.clone()));
        assert_eq!(show(and_right), "a & (b & c)");
        let u = Ltl::until(a.clone(), Ltl::until(b.clone(), c.clone()));
        assert_eq!(show(u), "a U b U c");
        let u_left = Ltl::until(Ltl::until(a.clone(), b.clone()), c.clone());
        assert_eq!(show(u_left), "(a U b) U c");
        let mixed = Ltl::or(a.clone(), Ltl::and(b.clone(), Ltl::release(c, a.clone())));
        assert_eq!(show(mixed), "a | (b & (c R a))");
        let imp = Ltl::implies(a.clone(), Ltl::implies(b.clone(), Ltl::lnot(a)));
        assert_eq!(show(imp), "a -> b -> !a");
        assert_eq!(show(Ltl::next(Ltl::or(b, Ltl::True))), "X (b | true)");
        let quoted = Formula {
            aps: vec!["U".into(), "true".into(), "a\"b".into()],
            ltl: Ltl::and(Ltl::Ap(0), Ltl::or(Ltl::Ap(1), Ltl::Ap(2))),
        };
        assert_eq!(quoted.to_spot(), r#""U" & ("true" | "a\"b")"#);
    }
}
