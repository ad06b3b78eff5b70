//! PRISM's explicit files for an [`ExportModel`]: `.tra` (transitions), `.lab`
//! (labels), `.sta` (state valuations), and one reward file per reward structure
//! (`.trew` for an MDP: every successor of a choice carries the choice's reward, so the
//! expected transition reward is the choice reward; `.srew` for a DTMC).

use super::mdp::{ExportModel, Kind};
use super::prism::fmt_num;
use std::fmt::Write;

/// The text of every explicit file; `rewards[i] = (name, extension, text)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExplicitFiles {
    /// `.tra`: header `states choices transitions` (MDP, rows `src choice dst prob
    /// action`) or `states transitions` (DTMC, rows `src dst prob`).
    pub tra: String,
    /// `.lab`: header `0="init" 1="deadlock" 2="a" …`, rows `state: label indices`.
    pub lab: String,
    /// `.sta`: header `(x,y,q)`, rows `i:(5,5,3)`.
    pub sta: String,
    /// Reward files: structure name, extension (`trew` or `srew`), contents.
    pub rewards: Vec<(String, &'static str, String)>,
}

impl ExplicitFiles {
    /// Every file as (extension, contents), in the order they are written: `tra`,
    /// `lab`, `sta`, then `<name>.trew`/`<name>.srew` per reward structure.
    pub fn files(&self) -> Vec<(String, &str)> {
        let mut v = vec![
            ("tra".to_string(), self.tra.as_str()),
            ("lab".to_string(), self.lab.as_str()),
            ("sta".to_string(), self.sta.as_str()),
        ];
        for (name, ext, text) in &self.rewards {
            v.push((format!("{name}.{ext}"), text.as_str()));
        }
        v
    }
}

/// All explicit files of `m`.
pub fn to_explicit(m: &ExportModel) -> ExplicitFiles {
    ExplicitFiles {
        tra: tra(m),
        lab: lab(m),
        sta: sta(m),
        rewards: m
            .rewards
            .iter()
            .enumerate()
            .map(|(i, r)| match m.kind {
                Kind::Mdp => (r.name.clone(), "trew", trew(m, i)),
                Kind::Dtmc => (r.name.clone(), "srew", srew(m, i)),
            })
            .collect(),
    }
}

/// The `.tra` file.
pub fn tra(m: &ExportModel) -> String {
    let mut out = String::with_capacity(24 * m.num_transitions() + 32);
    match m.kind {
        Kind::Mdp => {
            let _ = writeln!(
                out,
                "{} {} {}",
                m.num_states(),
                m.num_choices(),
                m.num_transitions()
            );
            for s in 0..m.num_states() {
                for (local, c) in m.choices(s).enumerate() {
                    let a = &m.actions[m.choice_action[c] as usize];
                    for e in m.succs(c) {
                        let _ = writeln!(
                            out,
                            "{s} {local} {} {} {a}",
                            m.succ_target[e],
                            fmt_num(m.succ_prob[e])
                        );
                    }
                }
            }
        }
        Kind::Dtmc => {
            let _ = writeln!(out, "{} {}", m.num_states(), m.num_transitions());
            for s in 0..m.num_states() {
                for c in m.choices(s) {
                    for e in m.succs(c) {
                        let _ =
                            writeln!(out, "{s} {} {}", m.succ_target[e], fmt_num(m.succ_prob[e]));
                    }
                }
            }
        }
    }
    out
}

/// The `.lab` file: `init` and `deadlock` (never set: every state has a choice) first.
pub fn lab(m: &ExportModel) -> String {
    let mut out = String::new();
    let mut names = vec!["init", "deadlock"];
    names.extend(m.labels.iter().map(|l| l.name.as_str()));
    let header: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{i}=\"{n}\""))
        .collect();
    let _ = writeln!(out, "{}", header.join(" "));
    for s in 0..m.num_states() {
        let mut ids: Vec<usize> = Vec::new();
        if m.initial.binary_search(&(s as u32)).is_ok() {
            ids.push(0);
        }
        for (k, l) in m.labels.iter().enumerate() {
            if l.states.contains(s) {
                ids.push(k + 2);
            }
        }
        if !ids.is_empty() {
            let ids: Vec<String> = ids.iter().map(|i| i.to_string()).collect();
            let _ = writeln!(out, "{s}: {}", ids.join(" "));
        }
    }
    out
}

/// The `.sta` file.
pub fn sta(m: &ExportModel) -> String {
    let mut out = String::new();
    let names: Vec<&str> = m.variables.iter().map(|v| v.name.as_str()).collect();
    let _ = writeln!(out, "({})", names.join(","));
    for s in 0..m.num_states() {
        let vals: Vec<String> = m.valuation(s).iter().map(|x| x.to_string()).collect();
        let _ = writeln!(out, "{s}:({})", vals.join(","));
    }
    out
}

/// Transition rewards of reward structure `k` (MDP): header `states choices entries`,
/// rows `src choice dst reward`, zero rewards omitted.
pub fn trew(m: &ExportModel, k: usize) -> String {
    let r = &m.rewards[k];
    let mut rows = String::new();
    let mut count = 0usize;
    for s in 0..m.num_states() {
        for (local, c) in m.choices(s).enumerate() {
            let v = r.per_choice[c];
            if v == 0.0 {
                continue;
            }
            for e in m.succs(c) {
                let _ = writeln!(rows, "{s} {local} {} {}", m.succ_target[e], fmt_num(v));
                count += 1;
            }
        }
    }
    format!("{} {} {}\n{rows}", m.num_states(), m.num_choices(), count)
}

/// State rewards of reward structure `k` (DTMC: the reward of the state's one choice):
/// header `states entries`, rows `state reward`, zero rewards omitted.
pub fn srew(m: &ExportModel, k: usize) -> String {
    let r = &m.rewards[k];
    let mut rows = String::new();
    let mut count = 0usize;
    for s in 0..m.num_states() {
        let v: f64 = m.choices(s).map(|c| r.per_choice[c]).sum();
        if v != 0.0 {
            let _ = writeln!(rows, "{s} {}", fmt_num(v));
            count += 1;
        }
    }
    format!("{} {}\n{rows}", m.num_states(), count)
}
