//! A model from compressed sparse rows, for models built in memory (the Python
//! bindings' `Problem.from_arrays`): validated like a model file, with errors that name
//! the state and choice at fault.

use super::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};

/// A model as CSR arrays: the choices of state `s` are `state_start[s]..state_start[s+1]`,
/// choice `c` takes action `choice_action[c]` and has the outcomes
/// `choice_start[c]..choice_start[c+1]`, outcome `e` going to `target[e]` with
/// probability `prob[e]` and dwell time `dwell[e]` (default 1; the mean of an
/// exponential law when `dwell_exponential`).
#[derive(Clone, Debug)]
pub struct Csr<'a> {
    /// Model name.
    pub name: String,
    /// Per state, start of its choices (length states + 1, starting at 0).
    pub state_start: &'a [u64],
    /// Per choice, start of its outcomes (length choices + 1, starting at 0).
    pub choice_start: &'a [u64],
    /// Action index of each choice.
    pub choice_action: &'a [u32],
    /// Successor of each outcome.
    pub target: &'a [u32],
    /// Probability of each outcome.
    pub prob: &'a [f64],
    /// Dwell time (or its mean) of each outcome; `None`: 1 everywhere.
    pub dwell: Option<&'a [f64]>,
    /// Read `dwell` as the mean of an exponential law.
    pub dwell_exponential: bool,
    /// Action names.
    pub actions: Vec<String>,
    /// State names (`None`: the indices as decimal numbers).
    pub state_names: Option<Vec<String>>,
    /// Per proposition, whether it holds in each state.
    pub labels: Vec<(String, &'a [bool])>,
    /// The initial state.
    pub initial: u32,
}

/// The model of `c`; choices are sorted by action and outcomes by target. Errors name
/// the array, the state and the choice.
pub fn from_csr(c: &Csr<'_>) -> Result<Smdp, String> {
    let ss = c.state_start;
    if ss.is_empty() || ss[0] != 0 {
        return Err("state_start must start with 0 and have one entry per state plus one".into());
    }
    let n = ss.len() - 1;
    let nc = c.choice_action.len();
    if ss[n] as usize != nc || c.choice_start.len() != nc + 1 || c.choice_start[0] != 0 {
        return Err(format!(
            "state_start ends at {} and choice_start has {} entries for {nc} choices (choice_action): expected {nc} and {}",
            ss[n],
            c.choice_start.len(),
            nc + 1
        ));
    }
    let ne = c.target.len();
    if c.choice_start[nc] as usize != ne
        || c.prob.len() != ne
        || c.dwell.is_some_and(|d| d.len() != ne)
    {
        return Err(format!(
            "choice_start ends at {}; target has {ne}, prob {} and dwell {} entries: all must agree",
            c.choice_start[nc],
            c.prob.len(),
            c.dwell.map_or(ne, <[f64]>::len)
        ));
    }
    let states = match &c.state_names {
        Some(v) if v.len() != n => {
            return Err(format!("{} state names for {n} states", v.len()));
        }
        Some(v) => v.clone(),
        None => (0..n).map(|i| i.to_string()).collect(),
    };
    let mut labels: Vec<Vec<String>> = vec![Vec::new(); n];
    let mut props: Vec<&(String, &[bool])> = c.labels.iter().collect();
    props.sort_by(|a, b| a.0.cmp(&b.0));
    for w in props.windows(2) {
        if w[0].0 == w[1].0 {
            return Err(format!("label `{}` given twice", w[0].0));
        }
    }
    for (name, holds) in props {
        if holds.len() != n {
            return Err(format!(
                "label `{name}`: {} entries for {n} states",
                holds.len()
            ));
        }
        for (s, _) in holds.iter().enumerate().filter(|x| *x.1) {
            labels[s].push(name.clone());
        }
    }
    let mut choices = Vec::with_capacity(n);
    for s in 0..n {
        let (a, b) = (ss[s] as usize, ss[s + 1] as usize);
        if a > b || b > nc {
            return Err(format!("state_start is not non-decreasing at state {s}"));
        }
        if a == b {
            return Err(format!("state {s} has no choice"));
        }
        let mut cs: Vec<Choice> = Vec::with_capacity(b - a);
        for ch in a..b {
            let act = c.choice_action[ch];
            if act as usize >= c.actions.len() {
                return Err(format!(
                    "state {s}, choice {ch}: action index {act} out of range ({} action names)",
                    c.actions.len()
                ));
            }
            let (x, y) = (c.choice_start[ch] as usize, c.choice_start[ch + 1] as usize);
            if x > y || y > ne {
                return Err(format!("choice_start is not non-decreasing at choice {ch}"));
            }
            let mut outs: Vec<Outcome> = Vec::with_capacity(y - x);
            for e in x..y {
                let t = c.target[e];
                if t as usize >= n {
                    return Err(format!(
                        "state {s}, choice {ch}: target {t} out of range ({n} states)"
                    ));
                }
                let p = c.prob[e];
                if !(p > 0.0 && p <= 1.0) {
                    return Err(format!(
                        "state {s}, choice {ch}: probability {p} of target {t} is not in (0, 1]"
                    ));
                }
                let d = c.dwell.map_or(1.0, |d| d[e]);
                let dwell = if c.dwell_exponential {
                    Dwell::Exponential { mean: d }
                } else {
                    Dwell::Deterministic { value: d }
                };
                dwell
                    .validate()
                    .map_err(|m| format!("state {s}, choice {ch}: dwell of target {t}: {m}"))?;
                outs.push(Outcome {
                    target: StateId(t),
                    prob: p,
                    dwell,
                });
            }
            outs.sort_by_key(|o| o.target);
            if let Some(w) = outs.windows(2).find(|w| w[0].target == w[1].target) {
                return Err(format!(
                    "state {s}, choice {ch}: target {} given twice",
                    w[0].target.0
                ));
            }
            let sum: f64 = outs.iter().map(|o| o.prob).sum();
            if outs.is_empty() || (sum - 1.0).abs() > super::SUM_TOLERANCE {
                return Err(format!(
                    "state {s}, choice {ch}: probabilities sum to {sum}, not 1"
                ));
            }
            cs.push(Choice {
                action: ActionId(act),
                outcomes: outs,
            });
        }
        cs.sort_by_key(|ch| ch.action);
        if let Some(w) = cs.windows(2).find(|w| w[0].action == w[1].action) {
            return Err(format!(
                "state {s}: action `{}` has two choices",
                c.actions[w[0].action.0 as usize]
            ));
        }
        choices.push(cs);
    }
    if c.initial as usize >= n {
        return Err(format!(
            "initial state {} out of range ({n} states)",
            c.initial
        ));
    }
    let m = Smdp {
        name: c.name.clone(),
        states,
        actions: c.actions.clone(),
        labels,
        choices,
        initial_states: vec![StateId(c.initial)],
        empty_labels: Vec::new(),
        spec: None,
        grid: None,
    };
    m.check()?;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// robot5 written as CSR and read back is robot5 (up to names and the spec).
    #[test]
    fn csr_round_trips_a_model_without_dwell_laws_beyond_deterministic() {
        let m = crate::smdp::grid::robot(5);
        let (mut ss, mut cs, mut ca, mut t, mut p, mut d) =
            (vec![0u64], vec![0u64], vec![], vec![], vec![], vec![]);
        let mut all_det = true;
        for s in 0..m.num_states() {
            for c in &m.choices[s] {
                ca.push(c.action.0);
                for o in &c.outcomes {
                    t.push(o.target.0);
                    p.push(o.prob);
                    match o.dwell {
                        Dwell::Deterministic { value } => d.push(value),
                        _ => {
                            all_det = false;
                            d.push(o.dwell.mean());
                        }
                    }
                }
                cs.push(t.len() as u64);
            }
            ss.push(ca.len() as u64);
        }
        let props = m.propositions();
        let holds: Vec<Vec<bool>> = props
            .iter()
            .map(|a| {
                (0..m.num_states())
                    .map(|s| m.labels[s].contains(a))
                    .collect()
            })
            .collect();
        let c = Csr {
            name: m.name.clone(),
            state_start: &ss,
            choice_start: &cs,
            choice_action: &ca,
            target: &t,
            prob: &p,
            dwell: Some(&d),
            dwell_exponential: false,
            actions: m.actions.clone(),
            state_names: Some(m.states.clone()),
            labels: props
                .iter()
                .cloned()
                .zip(holds.iter().map(Vec::as_slice))
                .collect(),
            initial: m.initial().0,
        };
        let back = from_csr(&c).unwrap();
        assert_eq!(back.labels, m.labels);
        assert_eq!(back.states, m.states);
        for s in 0..m.num_states() {
            assert_eq!(back.choices[s].len(), m.choices[s].len());
            for (x, y) in back.choices[s].iter().zip(&m.choices[s]) {
                assert_eq!(x.action, y.action);
                let tx: Vec<_> = x.outcomes.iter().map(|o| (o.target, o.prob)).collect();
                let ty: Vec<_> = y.outcomes.iter().map(|o| (o.target, o.prob)).collect();
                assert_eq!(tx, ty);
                if all_det {
                    assert_eq!(x.outcomes, y.outcomes);
                }
            }
        }
    }

    #[test]
    fn csr_errors_name_the_state_and_choice() {
        let ss = [0u64, 1, 2];
        let cs = [0u64, 2, 3];
        let ca = [0u32, 0];
        let names = vec!["go".to_string()];
        let mk = |t: &'static [u32], p: &'static [f64]| Csr {
            name: "m".into(),
            state_start: &ss,
            choice_start: &cs,
            choice_action: &ca,
            target: t,
            prob: p,
            dwell: None,
            dwell_exponential: false,
            actions: names.clone(),
            state_names: None,
            labels: vec![],
            initial: 0,
        };
        assert!(from_csr(&mk(&[0, 1, 1], &[0.5, 0.5, 1.0])).is_ok());
        let e = from_csr(&mk(&[0, 1, 1], &[0.5, 0.6, 1.0])).unwrap_err();
        assert!(e.contains("state 0, choice 0") && e.contains("sum"), "{e}");
        let e = from_csr(&mk(&[0, 1, 7], &[0.5, 0.5, 1.0])).unwrap_err();
        assert!(
            e.contains("state 1, choice 1: target 7 out of range"),
            "{e}"
        );
        let e = from_csr(&mk(&[0, 1, 1], &[0.5, 0.5, f64::NAN])).unwrap_err();
        assert!(e.contains("state 1, choice 1: probability NaN"), "{e}");
        let e = from_csr(&mk(&[1, 1, 1], &[0.5, 0.5, 1.0])).unwrap_err();
        assert!(e.contains("target 1 given twice"), "{e}");
    }
}
