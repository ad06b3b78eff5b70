//! The explicit form of a model file: `[[state]]` tables with their actions and
//! transitions.

use super::*;
use crate::smdp::SUM_TOLERANCE;

/// (from, action) → outcomes with the span of their `prob` and `to`.
type Group = Vec<(Outcome, Range<usize>)>;

/// The declared states: names, sorted labels, the index by name, the name spans.
struct States {
    names: Vec<String>,
    labels: Vec<Vec<String>>,
    index: HashMap<String, StateId>,
    spans: Vec<Range<usize>>,
}

/// The actions so far: names, the span that introduced each, whether a transition uses it.
struct Actions {
    names: Vec<String>,
    spans: Vec<Range<usize>>,
    used: Vec<bool>,
    /// Whether the model declares `actions` (then no other action may appear).
    declared: bool,
}

impl Checker<'_> {
    pub(super) fn explicit(
        &self,
        name: &str,
        initial: Option<Spanned<String>>,
        actions: Option<Vec<Spanned<String>>>,
        states: Option<Spanned<Vec<Spanned<RawState>>>>,
        transitions: Option<Spanned<Vec<Spanned<RawTransition>>>>,
        default_dwell: Option<Spanned<RawDwell>>,
    ) -> Result<Smdp, Diagnostic> {
        let end = self.text.len()..self.text.len();
        let Some(states) = states.filter(|s| !s.get_ref().is_empty()) else {
            return Err(self
                .diag(end, "the model declares no states")
                .expected(["a `[[states]]` table with `name` (or a `[grid]` table)"]));
        };
        let st = self.explicit_states(states.get_ref())?;
        let mut acts = self.declared_actions(actions)?;
        // Initial state.
        let Some(initial) = initial else {
            return Err(self
                .diag(end, "the model has no initial state")
                .expected(["a top-level key `initial = \"<state name>\"`"]));
        };
        let initial_id = self.state_ref(&initial, &st.index, "initial")?;
        // Transitions.
        let trans = transitions.map(|t| t.into_inner()).unwrap_or_default();
        let default = match &default_dwell {
            Some(d) => Some(self.fixed_dwell(d)?),
            None => None,
        };
        let groups = self.transition_groups(&trans, &st, &mut acts, default.as_ref())?;
        if let Some(i) = acts.used.iter().position(|u| !u) {
            return Err(self
                .diag(acts.spans[i].clone(), "action with no transitions")
                .found(quote(&acts.names[i]))
                .hint("remove it from `actions` or give it transitions"));
        }
        let choices = self.explicit_choices(groups, &st, &acts.names)?;
        Ok(Smdp {
            name: name.to_string(),
            states: st.names,
            actions: acts.names,
            labels: st.labels,
            choices,
            initial_states: vec![initial_id],
            empty_labels: Vec::new(),
            spec: None,
            grid: None,
        })
    }

    /// States and labels.
    fn explicit_states(&self, states: &[Spanned<RawState>]) -> Result<States, Diagnostic> {
        let mut out = States {
            names: Vec::new(),
            labels: Vec::new(),
            index: HashMap::new(),
            spans: Vec::new(),
        };
        for st in states {
            let st = st.get_ref();
            let n = st.name.get_ref();
            if n.trim().is_empty() {
                return Err(self
                    .diag(st.name.span(), "empty state name")
                    .expected(["a non-empty string"]));
            }
            if let Some(&prev) = out.index.get(n) {
                let prev_line = self.line(&out.spans[prev.0 as usize]);
                return Err(self
                    .diag(st.name.span(), "duplicate state name")
                    .found(quote(n))
                    .hint(format!("first declared on line {prev_line}")));
            }
            let id = StateId(out.names.len() as u32);
            out.index.insert(n.clone(), id);
            out.names.push(n.clone());
            out.spans.push(st.name.span());
            let mut ls: Vec<String> = Vec::new();
            for l in &st.labels {
                let p = self.proposition(l)?;
                if ls.contains(&p) {
                    return Err(self
                        .diag(l.span(), "duplicate label in a state")
                        .found(quote(&p)));
                }
                ls.push(p);
            }
            ls.sort();
            out.labels.push(ls);
        }
        Ok(out)
    }

    /// Actions: declared (in that order) or implied by the transitions.
    fn declared_actions(
        &self,
        actions: Option<Vec<Spanned<String>>>,
    ) -> Result<Actions, Diagnostic> {
        let mut out = Actions {
            names: Vec::new(),
            spans: Vec::new(),
            used: Vec::new(),
            declared: actions.is_some(),
        };
        for a in actions.iter().flatten() {
            let n = a.get_ref();
            if n.trim().is_empty() {
                return Err(self
                    .diag(a.span(), "empty action name")
                    .expected(["a non-empty string"]));
            }
            if let Some(i) = out.names.iter().position(|x| x == n) {
                return Err(self
                    .diag(a.span(), "duplicate action name")
                    .found(quote(n))
                    .hint(format!(
                        "first declared on line {}",
                        self.line(&out.spans[i])
                    )));
            }
            out.names.push(n.clone());
            out.spans.push(a.span());
        }
        out.used = vec![false; out.names.len()];
        Ok(out)
    }

    /// The transitions grouped by (source, action), each checked.
    fn transition_groups(
        &self,
        trans: &[Spanned<RawTransition>],
        st: &States,
        acts: &mut Actions,
        default: Option<&Dwell>,
    ) -> Result<BTreeMap<(StateId, ActionId), Group>, Diagnostic> {
        let mut groups: BTreeMap<(StateId, ActionId), Group> = BTreeMap::new();
        for t in trans {
            let tr = t.get_ref();
            let from = self.state_ref(&tr.from, &st.index, "source")?;
            let to = self.state_ref(&tr.to, &st.index, "target")?;
            let an = tr.action.get_ref();
            let action = self.transition_action(tr, acts)?;
            acts.used[action] = true;
            let p = *tr.prob.get_ref();
            if !(p.is_finite() && p > 0.0 && p <= 1.0) {
                return Err(self
                    .diag(tr.prob.span(), "transition probability out of range")
                    .expected(["a number in (0, 1]"])
                    .found(format!("{p}")));
            }
            let dwell = match (&tr.dwell, default) {
                (Some(d), _) => self.fixed_dwell(d)?,
                (None, Some(d)) => d.clone(),
                _ => {
                    return Err(self
                        .diag(t.span(), "transition without a dwell distribution")
                        .expected(["`dwell = { dist = \"…\", … }` in the transition, or a top-level `dwell` default"]));
                }
            };
            let group = groups.entry((from, ActionId(action as u32))).or_default();
            if let Some((_, prev)) = group.iter().find(|(o, _)| o.target == to) {
                return Err(self
                    .diag(tr.to.span(), "duplicate transition")
                    .found(format!(
                        "a second ({}, {}, {}) transition",
                        quote(tr.from.get_ref()),
                        quote(an),
                        quote(tr.to.get_ref())
                    ))
                    .hint(format!(
                        "the first is on line {}; merge them into one with the summed probability",
                        self.line(prev)
                    )));
            }
            group.push((
                Outcome {
                    target: to,
                    prob: p,
                    dwell,
                },
                tr.prob.span(),
            ));
        }
        Ok(groups)
    }

    /// The index of a transition's action; a new one when actions are not declared.
    fn transition_action(
        &self,
        tr: &RawTransition,
        acts: &mut Actions,
    ) -> Result<usize, Diagnostic> {
        let an = tr.action.get_ref();
        Ok(match acts.names.iter().position(|x| x == an) {
            Some(i) => i,
            None if acts.declared => {
                return Err(self
                    .diag(tr.action.span(), "unknown action")
                    .expected([format!(
                        "a declared action ({})",
                        acts.names
                            .iter()
                            .map(|a| quote(a))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )])
                    .found(quote(an)));
            }
            None => {
                if an.trim().is_empty() {
                    return Err(self
                        .diag(tr.action.span(), "empty action name")
                        .expected(["a non-empty string"]));
                }
                acts.names.push(an.clone());
                acts.spans.push(tr.action.span());
                acts.used.push(false);
                acts.names.len() - 1
            }
        })
    }

    /// The choices of each state from the groups: distributions checked, outcomes and
    /// choices sorted, every state with a choice.
    fn explicit_choices(
        &self,
        groups: BTreeMap<(StateId, ActionId), Group>,
        st: &States,
        action_names: &[String],
    ) -> Result<Vec<Vec<Choice>>, Diagnostic> {
        let names = &st.names;
        let mut choices: Vec<Vec<Choice>> = vec![Vec::new(); names.len()];
        for ((s, a), group) in groups {
            let sum: f64 = group.iter().map(|(o, _)| o.prob).sum();
            if (sum - 1.0).abs() > SUM_TOLERANCE {
                let lines: Vec<String> = group
                    .iter()
                    .map(|(_, sp)| self.line(sp).to_string())
                    .collect();
                let last = group.last().map(|(_, sp)| sp.clone()).unwrap_or(0..0);
                return Err(self
                    .diag(
                        last,
                        format!(
                            "probabilities of action {} in state {} sum to {sum}",
                            quote(&action_names[a.0 as usize]),
                            quote(&names[s.0 as usize])
                        ),
                    )
                    .expected([format!("a sum of 1 (tolerance {SUM_TOLERANCE:e})")])
                    .found(format!("{sum}"))
                    .hint(format!("the transitions are on lines {}", lines.join(", "))));
            }
            let mut outcomes: Vec<Outcome> = group.into_iter().map(|(o, _)| o).collect();
            outcomes.sort_by_key(|o| o.target);
            choices[s.0 as usize].push(Choice {
                action: a,
                outcomes,
            });
        }
        for (s, cs) in choices.iter_mut().enumerate() {
            if cs.is_empty() {
                return Err(self
                    .diag(st.spans[s].clone(), "state with no enabled action")
                    .found(quote(&names[s]))
                    .hint("every state needs at least one outgoing transition (add a self-loop to make it absorbing)"));
            }
            cs.sort_by_key(|c| c.action);
        }
        Ok(choices)
    }
}
