//! The `learn` report: what one learning run found — phase-1 effort, the learned W and
//! W_p sizes, and π̃* on the product states it reaches in the learned model — as serde
//! data with a text rendering.

use crate::compare::optimality::Optimality;
use crate::learn::pac::Certificate;
use crate::learn::{LearnResult, LearnerKind};
use crate::problem::Problem;
use crate::product::ProductKind;
use serde::Serialize;
use std::fmt::Write as _;

/// One row of the learned policy.
#[derive(Clone, Debug, Serialize)]
pub struct PolicyRow {
    /// Model state name.
    pub state: String,
    /// Automaton state index (the policy's memory).
    pub aut: u32,
    /// The action π̃* takes.
    pub action: String,
    /// Whether the product state is in the learned W.
    pub in_w: bool,
}

/// The `learn` report; field names and order are the stable JSON interface.
#[derive(Clone, Debug, Serialize)]
pub struct LearnReport {
    /// Model name.
    pub model: String,
    /// Which learner ran phase 1.
    pub learner: LearnerKind,
    /// Which product it worked on.
    pub product: ProductKind,
    /// The seed given.
    pub seed: u64,
    /// The HOA file B was read from, with its hash (absent: kobuchi's translation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub automaton_source: Option<String>,
    /// Phase-1 episodes run.
    pub episodes: u32,
    /// Phase-1 simulated steps.
    pub transitions: u64,
    /// π_tr's simulated steps.
    pub tr_transitions: u64,
    /// |W^k| over the usable states.
    pub w_size: u32,
    /// |W_p^k|.
    pub wp_size: u32,
    /// Whether the initial product state is in the learned W.
    pub initial_in_w: bool,
    /// The model's initial states; every episode starts in the first
    /// (docs/learning.md, "Several initial states").
    pub initial_states: usize,
    /// π̃* on the product states reachable under it in the learned model.
    pub policy: Vec<PolicyRow>,
    /// How π_tr's evidence-driven sampling ended (shared learner, initial state outside
    /// W^∞; absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settlement: Option<crate::learn::settle::Settlement>,
    /// The PAC certificate (`--confidence`; absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub guarantee: Option<crate::learn::pac::Certificate>,
    /// What the certificate says of the learned policy's optimality (with it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimality: Option<Optimality>,
    /// Names for the text rendering (not serialised).
    #[serde(skip)]
    names: Names,
}

#[derive(Clone, Debug, Default)]
struct Names {
    states: Vec<String>,
    initial_state: String,
    initial_memory: String,
    memory: Vec<String>,
}

/// The report of the learning run `r` on `problem`.
pub fn report(problem: &Problem, learner: LearnerKind, seed: u64, r: &LearnResult) -> LearnReport {
    let smdp = &problem.smdp;
    let (s0, q0) = r.space.split(r.space.initial);
    LearnReport {
        model: smdp.name.clone(),
        learner,
        product: problem.product,
        seed,
        automaton_source: match &problem.automaton {
            crate::automata::source::AutomatonSource::Translated => None,
            src => Some(src.display_name()),
        },
        episodes: r.phase1.episodes,
        transitions: r.phase1.transitions,
        tr_transitions: r.tr_transitions,
        w_size: r
            .space
            .allowed
            .iter()
            .filter(|&ps| r.phase1.region.alive_state(ps))
            .count() as u32,
        wp_size: r.wp_size(),
        initial_in_w: r.in_w(s0.0, q0),
        initial_states: smdp.initial_states.len(),
        policy: reachable_policy(problem, r),
        settlement: r.tr.settlement.clone(),
        guarantee: None,
        optimality: None,
        names: Names {
            states: smdp.states.clone(),
            initial_state: smdp.states[s0.0 as usize].clone(),
            initial_memory: problem.dkcba().names[q0 as usize].clone(),
            memory: problem.dkcba().names.clone(),
        },
    }
}

impl LearnReport {
    /// The report with the certificate `cert` of `--confidence` and what it says of the
    /// learned policy's optimality for the ε asked (`epsilon`).
    pub fn with_guarantee(mut self, cert: Option<Certificate>, epsilon: Option<f64>) -> Self {
        self.optimality = cert.as_ref().map(|c| Optimality::of(c, epsilon));
        self.guarantee = cert;
        self
    }
}

/// The lines on π_tr's sampling: settled or not, with the states left open.
fn settlement_text(st: &crate::learn::settle::Settlement, names: &Names) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "  pi_tr {} after {} round{} (delta {}, cap {} samples per pair, p_min estimate {:.3e}); Pr_max in [{:.6}, {:.6}]",
        if st.settled { "settled" } else { "not settled" },
        st.rounds,
        if st.rounds == 1 { "" } else { "s" },
        st.delta,
        st.pair_cap,
        st.pmin_estimate,
        st.initial_lo,
        st.initial_hi
    );
    for u in &st.unsettled {
        let _ = writeln!(
            s,
            "    open choice at {} [{}]: {} actions possibly optimal, value in [{:.6}, {:.6}]",
            names
                .states
                .get(u.state as usize)
                .map_or("?", String::as_str),
            names.memory.get(u.aut as usize).map_or("?", String::as_str),
            u.actions.len(),
            u.lo,
            u.hi
        );
    }
    s
}

/// π̃* on the product states it reaches through the seen successors, from the initial
/// one, sorted by the learner's product index.
fn reachable_policy(problem: &Problem, r: &LearnResult) -> Vec<PolicyRow> {
    let smdp = &problem.smdp;
    let sp = &r.space;
    let mut seen = crate::ids::IdSet::with_capacity(sp.num_states());
    let mut stack = vec![sp.initial];
    seen.insert(sp.initial);
    let mut rows = Vec::new();
    while let Some(ps) = stack.pop() {
        let (s, q) = sp.split(ps);
        let Some(a) = r.action(s.0, q) else { continue };
        rows.push((ps, a));
        for (s2, _) in r.t_tilde(s.0, q, a) {
            let n = sp.succ(q, crate::smdp::StateId(s2));
            if !seen.put(n) {
                stack.push(n);
            }
        }
    }
    rows.sort_by_key(|&(ps, _)| ps);
    rows.into_iter()
        .map(|(ps, a)| {
            let (s, q) = sp.split(ps);
            PolicyRow {
                state: smdp.states[s.0 as usize].clone(),
                aut: q,
                action: smdp.actions[a.0 as usize].clone(),
                in_w: r.in_w(s.0, q),
            }
        })
        .collect()
}

impl super::Render for LearnReport {
    fn json(&self) -> String {
        super::json(self)
    }
    fn text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "learn {} (learner {}, product {}, seed {})",
            self.model,
            self.learner.name(),
            self.product.name(),
            self.seed
        );
        if let Some(src) = &self.automaton_source {
            let _ = writeln!(s, "B from {src}");
        }
        let _ = writeln!(
            s,
            "  phase 1: {} episodes, {} simulated steps; |W_p^k| = {}",
            self.episodes, self.transitions, self.wp_size
        );
        let _ = writeln!(s, "  pi_tr: {} simulated steps", self.tr_transitions);
        if let Some(st) = &self.settlement {
            s.push_str(&settlement_text(st, &self.names));
        }
        if self.initial_states > 1 {
            let _ = writeln!(
                s,
                "  the model has {} initial states: every episode starts in the first, {}",
                self.initial_states, self.names.initial_state
            );
        }
        let _ = writeln!(
            s,
            "  initial state {} [{}] in learned W: {}",
            self.names.initial_state, self.names.initial_memory, self.initial_in_w
        );
        if let Some(g) = &self.guarantee {
            let _ = writeln!(s, "  {}", g.statement());
            let _ = writeln!(
                s,
                "  Pr_max(phi) in [{:.6}, {:.6}]; {}: {} round{}, {} extra simulated steps",
                g.pr_max.lo,
                g.pr_max.hi,
                g.stop.describe(),
                g.rounds,
                if g.rounds == 1 { "" } else { "s" },
                g.steps
            );
            if let Some(o) = &self.optimality {
                let _ = writeln!(s, "  {}", o.statement());
            }
            if let Some(r) = &g.risk {
                let _ = writeln!(
                    s,
                    "  risk of the policy on W: mean bounds [{:.4}, {:.4}], largest relative width {:.4}",
                    r.lo_mean, r.hi_mean, r.rel_width_max
                );
            }
        }
        s += "  policy on the product states it reaches (state [automaton state]: action):\n";
        for row in &self.policy {
            let memory = &self.names.memory[row.aut as usize];
            let _ = writeln!(s, "    {} [{memory}]: {}", row.state, row.action);
        }
        s
    }
}
