//! FORMATS stage: the explicit exchange formats of probabilistic model checkers, read
//! into and written from [`ExplicitModel`]: Storm's DRN (`drn`, also gzipped), the
//! unified Markov binary UMB (`umb`), and PRISM's explicit files (`explicit`); `detect`
//! finds a file's format and loads it. See docs/export.md for what each preserves.

pub mod detect;
pub mod drn;
pub mod explicit;
pub mod umb;

use crate::smdp::explicit::{ExplicitModel, ModelType};

/// The form of `m` that every exchange format preserves, for comparing a model with
/// what a format gives back: labels sorted by name, labels that hold nowhere dropped
/// (DRN and `.lab` cannot list them), `init` set to the initial states, the Markovian
/// flags spelled out for every state, reward structures sorted by name (UMB's index
/// is a JSON object) and reward parts that are zero everywhere removed (DRN writes a
/// zero where a part is absent).
pub fn canonical(m: &ExplicitModel) -> ExplicitModel {
    let mut c = m.clone();
    c.labels
        .retain(|(name, states)| name != "init" && !states.is_empty());
    if !c.initial.is_empty() {
        c.labels.push(("init".to_string(), c.initial.clone()));
    }
    c.labels.sort_by(|a, b| a.0.cmp(&b.0));
    c.markovian = (0..m.num_states)
        .map(|s| match m.model_type {
            ModelType::Ctmc => true,
            ModelType::Dtmc | ModelType::Mdp => false,
            ModelType::Ma => m.is_markovian(s),
        })
        .collect();
    if matches!(m.model_type, ModelType::Dtmc | ModelType::Mdp) {
        c.markovian.clear();
    }
    for r in &mut c.rewards {
        let zero = |v: &Option<Vec<f64>>| v.as_ref().is_none_or(|v| v.iter().all(|x| *x == 0.0));
        if zero(&r.state) {
            r.state = None;
        }
        if zero(&r.action) {
            r.action = None;
        }
    }
    c.rewards.sort_by(|a, b| a.name.cmp(&b.name));
    c
}

/// Whether the choice `c` of state `s` holds rates: every choice of a CTMC; in an MA
/// the first choice of a Markovian state (Storm lists the Markovian choice first in a
/// "hybrid" state that also has immediate choices).
pub(crate) fn is_rate_choice(m: &ExplicitModel, s: u32, c: usize) -> bool {
    match m.model_type {
        ModelType::Ctmc => true,
        ModelType::Ma => m.is_markovian(s) && c == m.choice_start[s as usize] as usize,
        ModelType::Dtmc | ModelType::Mdp => false,
    }
}

/// The exit rate of state `s` (sum of the rates of its rate choice), 0 if it has none.
pub fn exit_rate(m: &ExplicitModel, s: u32) -> f64 {
    let first = m.choice_start[s as usize] as usize;
    if m.choices(s).is_empty() || !is_rate_choice(m, s, first) {
        return 0.0;
    }
    m.entries(first).map(|e| m.entry_value[e]).sum()
}

/// Structural checks every writer relies on (CSR bounds and lengths), as an input error.
pub(crate) fn check_shape(m: &ExplicitModel) -> crate::Result<()> {
    let n = m.num_states as usize;
    let fail = |what: String| Err(crate::Error::Input(format!("malformed model: {what}")));
    if m.choice_start.len() != n + 1 || m.choice_start.first() != Some(&0) {
        return fail(format!(
            "choice_start has {} entries for {n} states",
            m.choice_start.len()
        ));
    }
    if m.choice_start.windows(2).any(|w| w[0] > w[1])
        || *m.choice_start.last().unwrap_or(&0) as usize != m.choice_label.len()
    {
        return fail("choice_start is not a partition of the choices".into());
    }
    let k = m.choice_label.len();
    if m.entry_start.len() != k + 1
        || m.entry_start.first() != Some(&0)
        || m.entry_start.windows(2).any(|w| w[0] > w[1])
        || *m.entry_start.last().unwrap_or(&0) as usize != m.entry_target.len()
        || m.entry_target.len() != m.entry_value.len()
    {
        return fail("entry_start is not a partition of the entries".into());
    }
    if let Some(t) = m.entry_target.iter().find(|t| **t as usize >= n) {
        return fail(format!("a transition goes to state {t} of {n}"));
    }
    if m.initial.iter().any(|s| *s as usize >= n) {
        return fail("an initial state is out of range".into());
    }
    for (name, states) in &m.labels {
        if states.iter().any(|s| *s as usize >= n) {
            return fail(format!("label {name} names a state out of range"));
        }
    }
    for r in &m.rewards {
        if r.state.as_ref().is_some_and(|v| v.len() != n)
            || r.action.as_ref().is_some_and(|v| v.len() != k)
        {
            return fail(format!(
                "reward structure \"{}\" has the wrong length",
                r.name
            ));
        }
    }
    if let Some(v) = &m.valuations
        && (v.values.len() != n || v.values.iter().any(|x| x.len() != v.variables.len()))
    {
        return fail("valuations do not cover every state and variable".into());
    }
    if !m.markovian.is_empty() && m.markovian.len() != n {
        return fail("markovian flags do not cover every state".into());
    }
    Ok(())
}

/// A number as the text formats write it: shortest decimal that reads back to the same
/// `f64`, in exponent form outside [1e-5, 1e15).
pub(crate) fn fmt_f64(x: f64) -> String {
    if x == 0.0 || (1e-5..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
