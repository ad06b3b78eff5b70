//! Graphviz DOT for an [`ExportModel`] (model, product or induced chain), in a stable
//! order: states by index, then choices, then successors. In an MDP each choice is a
//! small black point so that its outcomes can be read as one distribution.

use super::mdp::{ExportModel, Kind};
use super::prism::fmt_num;
use std::fmt::Write;

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// The model as a DOT digraph. Nodes are `s<i>` (label: name and labels), an arrow
/// from an invisible node marks initial states; states labelled `win` are filled
/// green, `acc` red.
pub fn to_dot(m: &ExportModel, title: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph \"{}\" {{", escape(title));
    out.push_str("  rankdir=LR;\n  node [shape=ellipse, fontname=\"Helvetica\"];\n");
    out.push_str("  edge [fontname=\"Helvetica\", fontsize=10];\n");
    let label_index = |name: &str| m.labels.iter().position(|l| l.name == name);
    let (win, acc) = (label_index("win"), label_index("acc"));
    for (k, &i) in m.initial.iter().enumerate() {
        let _ = writeln!(
            out,
            "  init{k} [shape=point, style=invis];\n  init{k} -> s{i};"
        );
    }
    for s in 0..m.num_states() {
        let props: Vec<&str> = m
            .labels
            .iter()
            .filter(|l| l.states.contains(s) && l.name != "win" && l.name != "acc")
            .map(|l| l.name.as_str())
            .collect();
        let mut label = escape(&m.names[s]);
        if !props.is_empty() {
            let _ = write!(label, "\\n{{{}}}", props.join(","));
        }
        let style = if acc.is_some_and(|a| m.labels[a].states.contains(s)) {
            ", style=filled, fillcolor=\"#f4b6b6\""
        } else if win.is_some_and(|w| m.labels[w].states.contains(s)) {
            ", style=filled, fillcolor=\"#c6ecc6\""
        } else {
            ""
        };
        let _ = writeln!(out, "  s{s} [label=\"{label}\"{style}];");
    }
    for s in 0..m.num_states() {
        for c in m.choices(s) {
            let a = &m.actions[m.choice_action[c] as usize];
            match m.kind {
                Kind::Mdp => {
                    let _ = writeln!(
                        out,
                        "  c{c} [shape=point, width=0.08];\n  s{s} -> c{c} [label=\"{a}\", arrowhead=none];"
                    );
                    for e in m.succs(c) {
                        let _ = writeln!(
                            out,
                            "  c{c} -> s{} [label=\"{}\"];",
                            m.succ_target[e],
                            fmt_num(m.succ_prob[e])
                        );
                    }
                }
                Kind::Dtmc => {
                    for e in m.succs(c) {
                        let _ = writeln!(
                            out,
                            "  s{s} -> s{} [label=\"{a} {}\"];",
                            m.succ_target[e],
                            fmt_num(m.succ_prob[e])
                        );
                    }
                }
            }
        }
    }
    out.push_str("}\n");
    out
}
