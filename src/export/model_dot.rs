//! Graphviz DOT for an [`ExplicitModel`] (model, product or induced chain), in a stable
//! order: states by index, then choices, then successors. In an MDP each choice is a
//! small black point so that its outcomes can be read as one distribution.

use super::prism::fmt_num;
use crate::smdp::explicit::{ExplicitModel, ModelType};
use std::fmt::Write;

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// The model as a DOT digraph. Nodes are `s<i>` (label: name and labels), an arrow
/// from an invisible node marks initial states; states labelled `win` are filled
/// green, `acc` red.
pub fn to_dot(m: &ExplicitModel, title: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "digraph \"{}\" {{", escape(title));
    out.push_str("  rankdir=LR;\n  node [shape=ellipse, fontname=\"Helvetica\"];\n");
    out.push_str("  edge [fontname=\"Helvetica\", fontsize=10];\n");
    let mut props: Vec<Vec<&str>> = vec![Vec::new(); m.num_states as usize];
    for (name, states) in &m.labels {
        if name != "win" && name != "acc" {
            for &s in states {
                props[s as usize].push(name);
            }
        }
    }
    for (k, &i) in m.initial.iter().enumerate() {
        let _ = writeln!(
            out,
            "  init{k} [shape=point, style=invis];\n  init{k} -> s{i};"
        );
    }
    for s in 0..m.num_states {
        let props = &props[s as usize];
        let mut label = escape(&m.display_name(s));
        if !props.is_empty() {
            let _ = write!(label, "\\n{{{}}}", props.join(","));
        }
        let style = if m.has_label("acc", s) {
            ", style=filled, fillcolor=\"#f4b6b6\""
        } else if m.has_label("win", s) {
            ", style=filled, fillcolor=\"#c6ecc6\""
        } else {
            ""
        };
        let _ = writeln!(out, "  s{s} [label=\"{label}\"{style}];");
    }
    for s in 0..m.num_states {
        for c in m.choices(s) {
            let a = m.choice_label[c].as_deref().unwrap_or("");
            match m.model_type {
                ModelType::Dtmc | ModelType::Ctmc => {
                    for e in m.entries(c) {
                        let _ = writeln!(
                            out,
                            "  s{s} -> s{} [label=\"{a} {}\"];",
                            m.entry_target[e],
                            fmt_num(m.entry_value[e])
                        );
                    }
                }
                ModelType::Mdp | ModelType::Ma => {
                    let _ = writeln!(
                        out,
                        "  c{c} [shape=point, width=0.08];\n  s{s} -> c{c} [label=\"{a}\", arrowhead=none];"
                    );
                    for e in m.entries(c) {
                        let _ = writeln!(
                            out,
                            "  c{c} -> s{} [label=\"{}\"];",
                            m.entry_target[e],
                            fmt_num(m.entry_value[e])
                        );
                    }
                }
            }
        }
    }
    out.push_str("}\n");
    out
}
