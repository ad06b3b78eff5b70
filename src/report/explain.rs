//! The `explanation` object of `check` (and its text): why W is empty or the initial
//! state is outside W, in the model's state, label and action names. Keys are stable
//! and documented in docs/exact.md ("Explanations").

use crate::exact::explain::{Explanation, Scope, Witness};
use crate::problem::Problem;
use crate::product::Product;
use serde::Serialize;
use std::fmt::Write as _;

/// Why the result is empty or below 1; JSON keys are the stable interface.
#[derive(Clone, Debug, Serialize)]
pub struct ExplanationView {
    /// W is empty.
    pub empty_winning: bool,
    /// The initial product state is outside W.
    pub initial_outside_winning: bool,
    /// Pr_max at the initial product state is 0.
    pub zero_probability: bool,
    /// When W is empty: the least K up to a bound with W ≠ ∅.
    pub least_k: Option<LeastKView>,
    /// When the initial state is outside W: a path into the rejecting sink.
    pub witness: Option<WitnessView>,
}

/// The least K with W ≠ ∅ searched in `from..=bound`.
#[derive(Clone, Debug, Serialize)]
pub struct LeastKView {
    /// The smallest K searched.
    pub from: u32,
    /// The largest K searched.
    pub bound: u32,
    /// The least K found (null: none in `from..=bound`).
    pub k: Option<u32>,
    /// Why the search did not run to its end (null: it did).
    pub stopped: Option<String>,
}

/// A positive-probability path from the initial product state into the sink, along
/// which det(B,K)'s counters overflow.
#[derive(Clone, Debug, Serialize)]
pub struct WitnessView {
    /// `every_policy` (each step is a successor of every action) or `optimal_policy`.
    pub scope: &'static str,
    /// The product of the step probabilities (under every policy: a lower bound).
    pub probability: f64,
    /// The path; each entry but the last names the step to the next one.
    pub path: Vec<PathEntry>,
    /// The model-state cycle the path ends with: `path[start..start + length]`
    /// traversed `repeats` times.
    pub cycle: Option<CycleView>,
}

/// One state of a witness and the step leaving it.
#[derive(Clone, Debug, Serialize)]
pub struct PathEntry {
    /// Model state name.
    pub state: String,
    /// Its label (the letter det(B,K) reads on entering it).
    pub letter: Vec<String>,
    /// Automaton state (`sink` at the end).
    pub memory: String,
    /// The action of the step to the next entry (null: any action; absent at the end).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub action: Option<Option<String>>,
    /// The step's probability (under every policy: its least over the actions).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probability: Option<f64>,
}

/// The repeated cycle of a witness.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct CycleView {
    /// Index in `path` of its first state.
    pub start: usize,
    /// Steps per traversal.
    pub length: usize,
    /// Traversals.
    pub repeats: usize,
}

/// The view of `e` for `problem` on `product`.
pub fn view(problem: &Problem, product: &Product, e: &Explanation) -> ExplanationView {
    ExplanationView {
        empty_winning: e.reasons.empty_winning,
        initial_outside_winning: e.reasons.initial_outside_winning,
        zero_probability: e.reasons.zero_probability,
        least_k: e.least_k.as_ref().map(|l| LeastKView {
            from: l.from,
            bound: l.bound,
            k: l.k,
            stopped: l.stopped.clone(),
        }),
        witness: e
            .witness
            .as_ref()
            .map(|w| witness_view(problem, product, w)),
    }
}

fn witness_view(problem: &Problem, p: &Product, w: &Witness) -> WitnessView {
    let (m, d) = (&problem.smdp, problem.dkcba());
    let path = w
        .path
        .iter()
        .enumerate()
        .map(|(i, &s)| {
            let ms = p.model_state[s] as usize;
            let step = w.steps.get(i);
            PathEntry {
                state: m.states[ms].clone(),
                letter: m.labels[ms].clone(),
                memory: d.names[p.aut_state[s] as usize].clone(),
                action: step.map(|st| {
                    st.choice
                        .map(|c| m.actions[p.choice_action[c].0 as usize].clone())
                }),
                probability: step.map(|st| st.prob),
            }
        })
        .collect();
    WitnessView {
        scope: match w.scope {
            Scope::EveryPolicy => "every_policy",
            Scope::OptimalPolicy => "optimal_policy",
        },
        probability: w.probability,
        path,
        cycle: w.cycle.map(|c| CycleView {
            start: c.start,
            length: c.len,
            repeats: c.repeats,
        }),
    }
}

/// `{a, b}` (`{}` for an empty label).
fn letter(l: &[String]) -> String {
    format!("{{{}}}", l.join(", "))
}

/// `l=0 {start} [{q0:0,q2:1}]`: a path entry's state, letter and memory.
fn entry_text(e: &PathEntry) -> String {
    format!("{} {} [{}]", e.state, letter(&e.letter), e.memory)
}

/// `-(any action, ≥ 0.2)->` or `-(UL, 0.5)->`: the step leaving `e`.
fn step_text(e: &PathEntry, every: bool) -> String {
    let p = super::round::small_text(e.probability.unwrap_or(0.0));
    match e.action.clone().flatten() {
        Some(a) => format!("-({a}, {p})->"),
        None if every => format!("-(any action, ≥ {p})->"),
        None => format!("-({p})->"),
    }
}

/// `s` for a count other than 1.
fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// The least-K sentence of an explanation.
fn least_k_text(l: &LeastKView) -> String {
    match (&l.stopped, l.k) {
        (Some(why), _) => format!("the search for a larger K with W ≠ ∅ stopped: {why}"),
        (None, Some(k)) => format!("the least K ≤ {} with W ≠ ∅ is {k}", l.bound),
        (None, None) if l.from > l.bound => format!("no larger K searched (bound {})", l.bound),
        (None, None) => format!("no K in {}..={} has W ≠ ∅", l.from, l.bound),
    }
}

/// The explanation as text lines under the `explain` heading, for a report at `k`.
pub fn text(e: &ExplanationView, k: u32) -> String {
    let mut s = String::new();
    let pad = "           ";
    let mut head = "explain    ";
    if let Some(l) = &e.least_k {
        let _ = writeln!(s, "{head}W is empty at K = {k}; {}", least_k_text(l));
        head = pad;
    }
    let Some(w) = &e.witness else {
        return s;
    };
    let every = w.scope == "every_policy";
    let who = if every {
        "under every policy, with probability ≥"
    } else {
        "under π* (no path is forced under every policy), with probability"
    };
    let _ = writeln!(
        s,
        "{head}the initial state is outside W: {who} {}, det(B,{k}) reaches its rejecting sink along",
        super::round::small_text(w.probability)
    );
    let last = w.path.len() - 1;
    // Entries to print: all, except the cycle's repeats after its first traversal.
    let (skip_from, skip_to, note) = match w.cycle {
        Some(c) if c.repeats > 1 => (
            c.start + c.length + 1,
            c.start + c.length * c.repeats,
            Some(c),
        ),
        _ => (usize::MAX, usize::MAX, None),
    };
    let _ = writeln!(s, "{pad}  {}", entry_text(&w.path[0]));
    for i in 1..=last {
        if (skip_from..skip_to).contains(&i) {
            continue;
        }
        if let Some(c) = note.filter(|_| i == skip_to) {
            let more = c.repeats - 1;
            let _ = writeln!(
                s,
                "{pad}  … the same cycle {more} more time{} …",
                plural(more)
            );
        }
        let _ = writeln!(
            s,
            "{pad}  {} {}",
            step_text(&w.path[i - 1], every),
            entry_text(&w.path[i])
        );
    }
    if let Some(c) = w.cycle {
        let states: Vec<&str> = w.path[c.start..=c.start + c.length]
            .iter()
            .map(|e| e.state.as_str())
            .collect();
        let at_end = c.start + c.length * c.repeats == last;
        let _ = writeln!(
            s,
            "{pad}  {} the cycle {} ({} time{}){}",
            if at_end { "repeating" } else { "on the way:" },
            states.join(" → "),
            c.repeats,
            plural(c.repeats),
            if at_end {
                " alone drives det(B,K) into its sink: its letters keep a counter growing past K"
            } else {
                ""
            }
        );
    }
    s
}
