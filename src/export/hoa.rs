//! HOA v1 output (<https://adl.github.io/hoaf/>) for the state-based Büchi automaton B
//! and for det(B,K). Labels are printed from the guards' cubes over AP indices, so no
//! letter is enumerated; the `properties:` line claims only what was checked.

use std::fmt::Write;

use crate::automata::dkcba::Dkcba;
use crate::automata::ltl2nba::guards::cube_implies_cubes;
use crate::automata::nba::Nba;
use crate::automata::{Cube, Guard};

/// A HOA double-quoted string.
fn quoted(s: &str) -> String {
    crate::smdp::write::escaped(s, |out, c| out.push(if c == '\n' { ' ' } else { c }))
}

fn cube_label(c: Cube) -> String {
    if c == Cube::TRUE {
        return "t".into();
    }
    let mut lits = Vec::new();
    for i in 0..64 {
        let bit = 1u64 << i;
        if c.pos & bit != 0 {
            lits.push(format!("{i}"));
        } else if c.neg & bit != 0 {
            lits.push(format!("!{i}"));
        }
    }
    lits.join("&")
}

/// A guard as a HOA label expression (`0&!1 | 2`, `t`, `f`).
pub(crate) fn guard_label(g: &Guard) -> String {
    if g.is_false() {
        return "f".into();
    }
    if g.is_true() {
        return "t".into();
    }
    g.cubes
        .iter()
        .map(|&c| cube_label(c))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// No two edges of a state share a letter.
pub fn is_deterministic<T>(edges: &[Vec<(Guard, T)>]) -> bool {
    edges.iter().all(|es| {
        es.iter().enumerate().all(|(i, (g, _))| {
            es[i + 1..].iter().all(|(h, _)| {
                g.cubes
                    .iter()
                    .all(|&a| h.cubes.iter().all(|&b| a.and(b).is_none()))
            })
        })
    })
}

/// Every state has an edge for every letter.
pub(crate) fn is_complete<T>(edges: &[Vec<(Guard, T)>]) -> bool {
    edges.iter().all(|es| {
        let all: Vec<Cube> = es
            .iter()
            .flat_map(|(g, _)| g.cubes.iter().copied())
            .collect();
        cube_implies_cubes(Cube::TRUE, &all)
    })
}

/// What the HOA writer prints of an automaton whose states are `T`s.
struct Header<'a, T> {
    name: &'a str,
    aps: &'a [String],
    initial: T,
    acc_name: &'a str,
    acceptance: &'a str,
    edges: &'a [Vec<(Guard, T)>],
}

fn write_automaton<T: std::fmt::Display>(
    h: &Header<'_, T>,
    marked: impl Fn(usize) -> bool,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "HOA: v1");
    let _ = writeln!(s, "tool: \"kobuchi\" {}", quoted(env!("CARGO_PKG_VERSION")));
    let _ = writeln!(s, "name: {}", quoted(h.name));
    let _ = writeln!(s, "States: {}", h.edges.len());
    let _ = writeln!(s, "Start: {}", h.initial);
    let _ = write!(s, "AP: {}", h.aps.len());
    for ap in h.aps {
        let _ = write!(s, " {}", quoted(ap));
    }
    s.push('\n');
    let _ = writeln!(s, "acc-name: {}", h.acc_name);
    let _ = writeln!(s, "Acceptance: {}", h.acceptance);
    let mut props = vec!["trans-labels", "explicit-labels", "state-acc"];
    if is_deterministic(h.edges) {
        props.push("deterministic");
    }
    if is_complete(h.edges) {
        props.push("complete");
    }
    let _ = writeln!(s, "properties: {}", props.join(" "));
    let _ = writeln!(s, "--BODY--");
    for (q, es) in h.edges.iter().enumerate() {
        if marked(q) {
            let _ = writeln!(s, "State: {q} {{0}}");
        } else {
            let _ = writeln!(s, "State: {q}");
        }
        for (g, t) in es {
            let _ = writeln!(s, "[{}] {t}", guard_label(g));
        }
    }
    let _ = writeln!(s, "--END--");
    s
}

/// The Büchi automaton in HOA v1 (`acc-name: Buchi`, `Acceptance: 1 Inf(0)`).
pub fn nba_to_hoa(nba: &Nba, name: &str) -> String {
    write_automaton(
        &Header {
            name,
            aps: &nba.aps,
            initial: nba.initial,
            acc_name: "Buchi",
            acceptance: "1 Inf(0)",
            edges: &nba.edges,
        },
        |q| nba.accepting[q],
    )
}

/// det(B,K) in HOA v1 as a state-based co-Büchi automaton whose only marked state is
/// the sink (`Acceptance: 1 Fin(0)`): a run is accepted iff it never reaches the sink.
pub fn dkcba_to_hoa(d: &Dkcba, name: &str) -> String {
    write_automaton(
        &Header {
            name,
            aps: &d.aps,
            initial: d.initial,
            acc_name: "co-Buchi",
            acceptance: "1 Fin(0)",
            edges: &d.edges,
        },
        |q| q == d.sink.index(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nba() -> Nba {
        // G F p0: 0 -p0-> 1 (accepting), every state loops back.
        Nba {
            aps: vec!["p0".into(), "a\"b".into()],
            initial: 0,
            accepting: vec![false, true],
            edges: vec![
                vec![
                    (Guard::cube(Cube { pos: 0, neg: 1 }), 0),
                    (Guard::cube(Cube { pos: 1, neg: 0 }), 1),
                ],
                vec![(Guard::tt(), 0)],
            ],
        }
    }

    #[test]
    fn header_and_body() {
        let h = nba_to_hoa(&nba(), "GFp0");
        let want = format!(
            "HOA: v1\ntool: \"kobuchi\" \"{}\"\nname: \"GFp0\"\nStates: 2\nStart: 0\n\
             AP: 2 \"p0\" \"a\\\"b\"\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n\
             properties: trans-labels explicit-labels state-acc deterministic complete\n\
             --BODY--\nState: 0\n[!0] 0\n[0] 1\nState: 1 {{0}}\n[t] 0\n--END--\n",
            env!("CARGO_PKG_VERSION")
        );
        assert_eq!(h, want);
    }

    #[test]
    fn properties_only_when_true() {
        let mut a = nba();
        // Overlapping guards: not deterministic; a state without edges: not complete.
        a.edges[0].push((Guard::tt(), 1));
        a.edges[1].clear();
        let h = nba_to_hoa(&a, "x");
        assert!(h.contains("properties: trans-labels explicit-labels state-acc\n"));
    }

    #[test]
    fn labels() {
        let g = Guard {
            cubes: vec![Cube { pos: 1, neg: 2 }, Cube { pos: 4, neg: 0 }],
        };
        assert_eq!(guard_label(&g), "0&!1 | 2");
        assert_eq!(guard_label(&Guard::ff()), "f");
    }
}
