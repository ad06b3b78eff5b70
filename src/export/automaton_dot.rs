//! Graphviz DOT for the automata of `kobuchi translate`: the NBA B (accepting states
//! double circled) and det(B,K) (the rejecting sink filled grey). Guards are printed
//! with proposition names, e.g. `a & !b | c`.

use crate::automata::dkcba::Dkcba;
use crate::automata::nba::Nba;
use crate::automata::{Cube, Guard};
use std::fmt::Write;

/// A proposition name as written in formulas: bare when it is an identifier that is not
/// an operator letter or constant, else double-quoted.
pub(crate) fn ap_text(name: &str) -> String {
    let mut chars = name.chars();
    let ident = matches!(chars.next(), Some(c) if c.is_ascii_lowercase() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !matches!(name, "true" | "false" | "xor");
    if ident {
        name.to_string()
    } else {
        format!("\"{}\"", name.replace('\\', "\\\\").replace('"', "\\\""))
    }
}

fn cube_text(c: Cube, aps: &[String]) -> String {
    let lits: Vec<String> = (0..64u32)
        .filter(|i| (c.pos | c.neg) >> i & 1 == 1)
        .map(|i| {
            let name = aps
                .get(i as usize)
                .map_or_else(|| format!("p{i}"), |n| ap_text(n));
            if c.neg >> i & 1 == 1 {
                format!("!{name}")
            } else {
                name
            }
        })
        .collect();
    if lits.is_empty() {
        "true".to_string()
    } else {
        lits.join(" & ")
    }
}

/// A guard as a formula over proposition names: `true`, `false`, or cubes joined by `|`.
pub(crate) fn guard_text(g: &Guard, aps: &[String]) -> String {
    if g.is_true() {
        return "true".to_string();
    }
    if g.is_false() {
        return "false".to_string();
    }
    let cubes: Vec<String> = g.cubes.iter().map(|&c| cube_text(c, aps)).collect();
    cubes.join(" | ")
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

fn header(out: &mut String, name: &str) {
    let _ = writeln!(out, "digraph \"{}\" {{", escape(name));
    let _ = writeln!(out, "  rankdir=LR;");
    let _ = writeln!(out, "  label=\"{}\";", escape(name));
    let _ = writeln!(out, "  labelloc=\"t\";");
    let _ = writeln!(out, "  node [shape=circle];");
    let _ = writeln!(out, "  I [label=\"\", style=invis, width=0];");
}

/// The NBA `nba` as a DOT digraph named `name`.
pub(crate) fn nba_to_dot(nba: &Nba, name: &str) -> String {
    let mut out = String::new();
    header(&mut out, name);
    for q in 0..nba.num_states() {
        let shape = if nba.accepting[q] {
            ", shape=doublecircle"
        } else {
            ""
        };
        let _ = writeln!(out, "  {q} [label=\"q{q}\"{shape}];");
    }
    let _ = writeln!(out, "  I -> {};", nba.initial);
    for (q, es) in nba.edges.iter().enumerate() {
        for (g, t) in es {
            let _ = writeln!(
                out,
                "  {q} -> {t} [label=\"{}\"];",
                escape(&guard_text(g, &nba.aps))
            );
        }
    }
    out.push_str("}\n");
    out
}

/// det(B,K) `d` as a DOT digraph named `name`; states are labelled by their counting
/// functions.
pub(crate) fn dkcba_to_dot(d: &Dkcba, name: &str) -> String {
    let mut out = String::new();
    header(&mut out, name);
    let _ = writeln!(out, "  node [shape=box, style=rounded];");
    for q in 0..d.num_states() {
        let style = if q == d.sink.index() {
            ", style=\"rounded,filled\", fillcolor=lightgrey"
        } else {
            ""
        };
        let _ = writeln!(out, "  {q} [label=\"{}\"{style}];", escape(&d.names[q]));
    }
    let _ = writeln!(out, "  I -> {};", d.initial);
    for (q, es) in d.edges.iter().enumerate() {
        for (g, t) in es {
            let _ = writeln!(
                out,
                "  {q} -> {t} [label=\"{}\"];",
                escape(&guard_text(g, &d.aps))
            );
        }
    }
    out.push_str("}\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guards_print_with_names() {
        let aps: Vec<String> = vec!["a".into(), "b".into(), "U".into()];
        let g = Guard {
            cubes: vec![Cube { pos: 1, neg: 2 }, Cube { pos: 4, neg: 0 }],
        };
        assert_eq!(guard_text(&g, &aps), "a & !b | \"U\"");
        assert_eq!(guard_text(&Guard::tt(), &aps), "true");
        assert_eq!(guard_text(&Guard::ff(), &aps), "false");
    }
}
