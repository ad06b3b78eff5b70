//! Storm's explicit DRN format, read and written (also gzipped, `.drn.gz`).
//!
//! Values are doubles or rationals `p/q`; parametric models and interval values are
//! refused with a located error. A CTMC's entries are rates; an MA's entries are
//! probabilities with the exit rate `!E` on the state line (`!0`: probabilistic state),
//! which the reader turns back into rates (the convention of [`ExplicitModel`]). State
//! valuations are read from Storm's `//[x=1 & !b]` comment lines when every state has
//! one with the same variables.

use super::{exit_rate, fmt_f64, is_rate_choice};
use crate::diag::{Diagnostic, Span};
use crate::smdp::explicit::{ExplicitModel, ModelType, RewardModel, Valuations, Value};
use std::fmt::Write as _;
use std::io::Read as _;
use std::path::Path;

/// Tolerance on the sum of a choice's probabilities (Storm's double exports keep 10
/// significant digits).
use crate::smdp::SUM_TOLERANCE;

/// One line of the input: its byte offset and its text without the line break.
#[derive(Clone, Copy)]
struct Line<'a> {
    start: usize,
    text: &'a str,
}

struct Reader<'a> {
    name: &'a str,
    src: &'a str,
    lines: Vec<Line<'a>>,
    at: usize,
}

impl<'a> Reader<'a> {
    fn new(name: &'a str, src: &'a str) -> Self {
        let mut lines = Vec::new();
        let mut start = 0;
        for piece in src.split_inclusive('\n') {
            let text = piece.strip_suffix('\n').unwrap_or(piece);
            let text = text.strip_suffix('\r').unwrap_or(text);
            lines.push(Line { start, text });
            start += piece.len();
        }
        Reader {
            name,
            src,
            lines,
            at: 0,
        }
    }
    fn err(&self, span: Span, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::new(self.name, self.src, span, msg)
    }
    fn eof(&self) -> Span {
        Span::point(self.src.len())
    }
    /// The next line that is not blank and not a `//` comment.
    fn next_content(&mut self) -> Option<Line<'a>> {
        while let Some(l) = self.lines.get(self.at).copied() {
            self.at += 1;
            let t = l.text.trim();
            if t.is_empty() || t.starts_with("//") {
                continue;
            }
            return Some(l);
        }
        None
    }
    /// The next line as is (the value line of a header section may be empty).
    fn next_raw(&mut self) -> Option<Line<'a>> {
        let l = self.lines.get(self.at).copied();
        if l.is_some() {
            self.at += 1;
        }
        l
    }
}

/// Whitespace-separated tokens of a line with their absolute byte spans.
fn tokens(line: Line<'_>) -> Vec<(&str, Span)> {
    let mut out = Vec::new();
    let bytes = line.text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let s = i;
        if bytes[i] == b'[' {
            // A bracketed group (rewards, interval) is one token.
            while i < bytes.len() && bytes[i] != b']' {
                i += 1;
            }
            i = (i + 1).min(bytes.len());
        } else if bytes[i] == b'"' {
            i += 1;
            while i < bytes.len() && bytes[i] != b'"' {
                i += 1;
            }
            i = (i + 1).min(bytes.len());
        } else {
            while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
                i += 1;
            }
        }
        out.push((&line.text[s..i], Span::new(line.start + s, line.start + i)));
    }
    out
}

/// A DRN number: a decimal or a rational `p/q`; intervals and parameters are refused.
fn number(r: &Reader<'_>, tok: &str, span: Span, what: &str) -> Result<f64, Diagnostic> {
    if tok.starts_with('[') {
        return Err(r
            .err(span, format!("interval values are not supported (a {what} {tok})"))
            .found(tok)
            .hint("kobuchi reads models with point values; an interval model (IMDP, IDTMC) has no single SMDP reading"));
    }
    let parse = |t: &str| t.parse::<f64>().ok().filter(|x| x.is_finite());
    let value = match tok.split_once('/') {
        Some((p, q)) => match (parse(p), parse(q)) {
            (Some(p), Some(q)) if q != 0.0 => Some(p / q),
            _ => None,
        },
        None => parse(tok),
    };
    value.ok_or_else(|| {
        // A parameter expression starts with a name or a parenthesis (`p`, `(-1)*p+1`).
        let parametric = tok.starts_with(|c: char| c.is_ascii_alphabetic() || c == '(');
        let d = r
            .err(span, format!("expected a {what}"))
            .expected(["a number such as 0.25 or 1/4"])
            .found(tok);
        if parametric {
            d.hint("parametric values are not supported")
        } else {
            d
        }
    })
}

fn index(r: &Reader<'_>, tok: &str, span: Span, what: &str) -> Result<u64, Diagnostic> {
    tok.parse::<u64>().map_err(|_| {
        r.err(span, format!("expected {what}"))
            .expected(["a non-negative integer"])
            .found(tok)
    })
}

/// The reward vector `[r1, r2, …]` of a state or an action.
fn reward_list(
    r: &Reader<'_>,
    tok: &str,
    span: Span,
    count: usize,
) -> Result<Vec<f64>, Diagnostic> {
    let Some(inner) = tok.strip_prefix('[').and_then(|t| t.strip_suffix(']')) else {
        return Err(r.err(span, "unclosed reward list").expected(["]"]));
    };
    let base = span.start + 1;
    let mut out = Vec::new();
    let mut off = 0;
    for part in inner.split(',') {
        let lead = part.len() - part.trim_start().len();
        let t = part.trim();
        let s = Span::new(base + off + lead, base + off + lead + t.len());
        out.push(number(r, t, s, "reward")?);
        off += part.len() + 1;
    }
    if out.len() != count {
        return Err(r
            .err(
                span,
                format!("{} reward values for {count} reward models", out.len()),
            )
            .expected([format!("{count} values, one per name under @reward_models")]));
    }
    Ok(out)
}

/// Parses a valuation comment `//[x=1 & !b & c]` into (variable, value) pairs; `None`
/// when it is not one (Storm leaves some Boolean names out, e.g. `//[\t& x=2]`).
fn valuation(text: &str) -> Option<Vec<(String, Value)>> {
    let inner = text.trim().strip_prefix("//[")?.strip_suffix(']')?;
    let mut out = Vec::new();
    for item in inner.split('&') {
        let item = item.trim();
        if item.is_empty() {
            return None;
        }
        let ident = |s: &str| {
            !s.is_empty()
                && s.chars().all(|c| c.is_alphanumeric() || c == '_')
                && !s.starts_with(|c: char| c.is_ascii_digit())
        };
        if let Some(name) = item.strip_prefix('!') {
            if !ident(name.trim()) {
                return None;
            }
            out.push((name.trim().to_string(), Value::Bool(false)));
        } else if let Some((name, v)) = item.split_once('=') {
            let (name, v) = (name.trim(), v.trim());
            if !ident(name) {
                return None;
            }
            let value = match v {
                "true" => Value::Bool(true),
                "false" => Value::Bool(false),
                _ => Value::Int(v.parse().ok()?),
            };
            out.push((name.to_string(), value));
        } else if ident(item) {
            out.push((item.to_string(), Value::Bool(true)));
        } else {
            return None;
        }
    }
    Some(out)
}

/// What the header sections before `@model` say.
struct Header {
    model_type: ModelType,
    reward_names: Vec<String>,
    n: u64,
    nr_choices: Option<(u64, Span)>,
}

/// Reads the header sections up to and including `@model`.
fn read_header(r: &mut Reader<'_>) -> Result<Header, Diagnostic> {
    let mut model_type = None;
    let mut reward_names: Vec<String> = Vec::new();
    let mut nr_states: Option<(u64, Span)> = None;
    let mut nr_choices: Option<(u64, Span)> = None;
    loop {
        let Some(l) = r.next_content() else {
            return Err(r
                .err(r.eof(), "the file ends before @model")
                .expected(["@model"]));
        };
        let t = l.text.trim();
        let lead = l.text.len() - l.text.trim_start().len();
        let span = Span::new(l.start + lead, l.start + lead + t.len());
        if let Some(ty) = t.strip_prefix("@type:") {
            model_type = Some(header_type(r, l, ty.trim())?);
        } else if let Some(vt) = t.strip_prefix("@value_type:") {
            let vt = vt.trim();
            if !matches!(vt, "double" | "rational") {
                let off = l.start + l.text.find(vt).unwrap_or(0);
                return Err(r
                    .err(
                        Span::new(off, off + vt.len()),
                        format!("value type {vt} is not supported"),
                    )
                    .expected(["double", "rational"]));
            }
        } else if t == "@parameters" {
            let Some(p) = r.next_raw() else {
                return Err(r.err(r.eof(), "the file ends inside @parameters"));
            };
            if let Some((tok, sp)) = tokens(p).first() {
                return Err(r
                    .err(*sp, "parametric models are not supported")
                    .found(*tok)
                    .hint(
                        "instantiate the parameters (e.g. with Storm) before reading the model",
                    ));
            }
        } else if t == "@reward_models" {
            let Some(p) = r.next_raw() else {
                return Err(r.err(r.eof(), "the file ends inside @reward_models"));
            };
            // Storm ends every name with a space: " " is one structure named "".
            let mut names: Vec<String> = p.text.split(' ').map(str::to_string).collect();
            if names.last().is_some_and(String::is_empty) {
                names.pop();
            }
            reward_names = names;
        } else if t == "@nr_states" || t == "@nr_choices" {
            let Some(p) = r.next_content() else {
                return Err(r.err(r.eof(), format!("the file ends after {t}")));
            };
            let toks = tokens(p);
            let (tok, sp) = toks[0];
            let v = index(r, tok, sp, "a count")?;
            if t == "@nr_states" {
                nr_states = Some((v, sp));
            } else {
                nr_choices = Some((v, sp));
            }
        } else if t == "@model" {
            break;
        } else if t.starts_with('@') {
            return Err(r.err(span, format!("unsupported section {t}")).expected([
                "@type",
                "@value_type",
                "@parameters",
                "@reward_models",
                "@nr_states",
                "@nr_choices",
                "@model",
            ]));
        } else {
            return Err(r
                .err(span, "expected a header section before @model")
                .found(t));
        }
    }
    let Some(model_type) = model_type else {
        return Err(r
            .err(Span::point(0), "the file has no @type")
            .expected(["@type: MDP (or DTMC, CTMC, MA)"]));
    };
    let Some((n, n_span)) = nr_states else {
        return Err(r.err(Span::point(0), "the file has no @nr_states"));
    };
    if n > u32::MAX as u64 {
        return Err(r.err(n_span, "too many states"));
    }
    Ok(Header {
        model_type,
        reward_names,
        n,
        nr_choices,
    })
}

/// The model type of `@type: ty` on line `l`.
fn header_type(r: &Reader<'_>, l: Line<'_>, ty: &str) -> Result<ModelType, Diagnostic> {
    let off = l.start + l.text.find(ty).unwrap_or(0);
    let sp = Span::new(off, off + ty.len());
    Ok(match ty {
        "DTMC" => ModelType::Dtmc,
        "CTMC" => ModelType::Ctmc,
        "MDP" => ModelType::Mdp,
        "MA" | "Markov Automaton" => ModelType::Ma,
        _ => {
            return Err(r
                .err(sp, format!("model type {ty} is not supported"))
                .expected(["DTMC", "CTMC", "MDP", "MA"]));
        }
    })
}

/// The state of the `@model` section being read: the model so far and what is still
/// open (the current state line and choice).
struct Body<'r, 'a> {
    r: &'r mut Reader<'a>,
    m: ExplicitModel,
    model_type: ModelType,
    n: u64,
    /// The number of reward models.
    k: usize,
    label_index: std::collections::HashMap<String, usize>,
    state_rew: Vec<Option<Vec<f64>>>,
    action_rew: Vec<Option<Vec<f64>>>,
    vals: Vec<Option<Vec<(String, Value)>>>,
    exit: Vec<f64>,
    state_line: Option<Span>,
    open_choice: Option<Span>,
    open_rates: bool,
}

impl Body<'_, '_> {
    /// Closes the current choice: checks that it has entries and sums to one.
    fn close_choice(&mut self) -> Result<(), Diagnostic> {
        let (r, m) = (&*self.r, &self.m);
        let Some(span) = self.open_choice.take() else {
            return Ok(());
        };
        let c = m.choice_label.len() - 1;
        let from = m.entry_start[c] as usize;
        if from == m.entry_target.len() {
            return Err(r
                .err(span, "this action has no transitions")
                .expected(["lines `target : value` after it"]));
        }
        if !self.open_rates {
            let sum: f64 = m.entry_value[from..].iter().sum();
            if (sum - 1.0).abs() > SUM_TOLERANCE {
                return Err(r
                    .err(
                        span,
                        format!("the probabilities of this action sum to {sum}, not 1"),
                    )
                    .hint(format!("the tolerance is {SUM_TOLERANCE:e}")));
            }
        }
        Ok(())
    }

    /// Refuses a state line (the last one) that no action followed.
    fn check_state_has_action(&self) -> Result<(), Diagnostic> {
        let m = &self.m;
        if let Some(sp) = self.state_line
            && m.choice_label.len() as u32 == *m.choice_start.last().unwrap_or(&0)
        {
            return Err(self
                .r
                .err(sp, "this state has no action")
                .expected(["an `action` line"]));
        }
        Ok(())
    }

    /// `state <id> [!rate] [rewards] labels…`, and the valuation comment below it.
    fn state(&mut self, toks: &[(&str, Span)]) -> Result<(), Diagnostic> {
        let (_, head_span) = toks[0];
        self.close_choice()?;
        self.check_state_has_action()?;
        let (r, n, model_type) = (&*self.r, self.n, self.model_type);
        let Some(&(id, id_span)) = toks.get(1) else {
            return Err(r
                .err(Span::point(head_span.end), "expected a state index")
                .expected(["state <index>"]));
        };
        let id = index(r, id, id_span, "a state index")?;
        let expected = self.exit.len() as u64;
        if id != expected {
            return Err(r
                .err(id_span, format!("state {id} out of order"))
                .expected([format!("state {expected}")]));
        }
        if id >= n {
            return Err(r
                .err(id_span, format!("state {id} beyond @nr_states {n}"))
                .hint("@nr_states and the states listed disagree"));
        }
        self.state_line = Some(head_span);
        self.m.choice_start.push(self.m.choice_label.len() as u32);
        let mut rest = &toks[2..];
        let mut rate = 0.0;
        if let Some((t, sp)) = rest.first()
            && let Some(v) = t.strip_prefix('!')
        {
            if model_type == ModelType::Dtmc || model_type == ModelType::Mdp {
                return Err(r.err(
                    *sp,
                    format!("an exit rate in a {}", model_type.storm_name()),
                ));
            }
            let vs = Span::new(sp.start + 1, sp.end);
            rate = number(r, v, vs, "rate")?;
            if rate < 0.0 {
                return Err(r.err(vs, "a negative exit rate"));
            }
            rest = &rest[1..];
        }
        self.exit.push(rate);
        let mut srew = None;
        if let Some((t, sp)) = rest.first()
            && t.starts_with('[')
        {
            srew = Some(reward_list(r, t, *sp, self.k)?);
            rest = &rest[1..];
        }
        self.state_rew.push(srew);
        self.state_labels(rest, id as u32)?;
        // A valuation comment directly below the state line.
        let r = &mut *self.r;
        let next = r.lines.get(r.at).copied();
        self.vals.push(next.and_then(|nl| {
            let v = valuation(nl.text);
            if v.is_some() {
                r.at += 1;
            }
            v
        }));
        Ok(())
    }

    /// The labels of state `id` at the end of its state line.
    fn state_labels(&mut self, rest: &[(&str, Span)], id: u32) -> Result<(), Diagnostic> {
        let m = &mut self.m;
        for (t, sp) in rest {
            if t.starts_with('{') {
                return Err(self
                    .r
                    .err(*sp, "observations are not supported")
                    .hint("kobuchi reads fully observable models"));
            }
            let name = t.trim_matches('"').to_string();
            if name.is_empty() {
                return Err(self.r.err(*sp, "an empty label"));
            }
            let i = *self.label_index.entry(name.clone()).or_insert_with(|| {
                m.labels.push((name, Vec::new()));
                m.labels.len() - 1
            });
            let list = &mut m.labels[i].1;
            if list.last() != Some(&id) {
                list.push(id);
            }
        }
        Ok(())
    }

    /// `action <name> [rewards]`: opens a choice of the current state.
    fn action(&mut self, toks: &[(&str, Span)]) -> Result<(), Diagnostic> {
        let (_, head_span) = toks[0];
        if self.state_line.is_none() {
            return Err(self
                .r
                .err(head_span, "an action before the first state")
                .expected(["state 0"]));
        }
        self.close_choice()?;
        let (r, model_type) = (&*self.r, self.model_type);
        let m = &mut self.m;
        let s = self.exit.len() - 1;
        let local = m.choice_label.len() - m.choice_start[s] as usize;
        let Some(&(name, name_span)) = toks.get(1) else {
            return Err(r.err(Span::point(head_span.end), "expected an action name"));
        };
        if name.starts_with('[') {
            return Err(r.err(name_span, "expected an action name").found(name));
        }
        // Storm writes `__NOLABEL__`, or the choice's index when the model has
        // no choice labels (a PRISM action name never starts with a digit).
        let label = if name == "__NOLABEL__" || name.parse::<u64>().is_ok() {
            None
        } else {
            Some(name.trim_matches('"').to_string())
        };
        m.choice_label.push(label);
        m.entry_start.push(m.entry_target.len() as u32);
        let mut arew = None;
        if let Some(&(t, sp)) = toks.get(2) {
            if t.starts_with('[') {
                arew = Some(reward_list(r, t, sp, self.k)?);
            } else {
                return Err(r
                    .err(sp, "unexpected text after the action name")
                    .found(t)
                    .expected(["[rewards]", "end of line"]));
            }
        }
        if let Some(&(t, sp)) = toks.get(3) {
            return Err(r
                .err(sp, "unexpected text after the action rewards")
                .found(t));
        }
        self.action_rew.push(arew);
        // A CTMC's entries are rates; an MA's are probabilities, even those
        // of the Markovian choice (its rate is the state's `!E`).
        self.open_rates = model_type == ModelType::Ctmc;
        if matches!(model_type, ModelType::Dtmc | ModelType::Ctmc) && local > 0 {
            return Err(r
                .err(
                    head_span,
                    format!("a second action in a {}", model_type.storm_name()),
                )
                .hint("a Markov chain has one choice per state"));
        }
        self.open_choice = Some(Span::new(
            head_span.start,
            toks.last().map_or(head_span.end, |t| t.1.end),
        ));
        Ok(())
    }

    /// `target : value`, an entry of the open choice.
    fn entry(&mut self, toks: &[(&str, Span)]) -> Result<(), Diagnostic> {
        let (head, head_span) = toks[0];
        let (r, n, open_rates) = (&*self.r, self.n, self.open_rates);
        if self.open_choice.is_none() {
            return Err(r.err(head_span, "expected `state` or `action`").found(head));
        }
        let (target, value) = match toks {
            [(t, ts), (":", _), (v, vs)] => ((*t, *ts), (*v, *vs)),
            [(t, ts), (v, vs)] if v.starts_with(':') && v.len() > 1 => {
                ((*t, *ts), (&v[1..], Span::new(vs.start + 1, vs.end)))
            }
            [(t, ts), rest @ ..] if t.ends_with(':') && rest.len() == 1 => (
                (&t[..t.len() - 1], Span::new(ts.start, ts.end - 1)),
                (rest[0].0, rest[0].1),
            ),
            _ => {
                // A bracketed interval swallows the colon-free rest: report it.
                if let Some((t, sp)) = toks.iter().find(|(t, _)| t.starts_with('[')) {
                    return Err(number(r, t, *sp, "probability").unwrap_err());
                }
                return Err(r
                    .err(
                        Span::new(
                            head_span.start,
                            toks.last().map_or(head_span.end, |t| t.1.end),
                        ),
                        "expected a transition",
                    )
                    .expected(["<target> : <value>"]));
            }
        };
        let t = index(r, target.0, target.1, "a target state")?;
        if t >= n {
            return Err(r.err(target.1, format!("target state {t} beyond @nr_states {n}")));
        }
        let v = number(
            r,
            value.0,
            value.1,
            if open_rates { "rate" } else { "probability" },
        )?;
        if v < 0.0 {
            return Err(r.err(value.1, "a negative value"));
        }
        if !open_rates && v > 1.0 + SUM_TOLERANCE {
            return Err(r.err(value.1, format!("probability {v} above 1")));
        }
        self.m.entry_target.push(t as u32);
        self.m.entry_value.push(v);
        Ok(())
    }

    /// Closes the last state, checks the counts and completes the model (MA rates,
    /// initial states, reward models, valuations).
    fn finish(
        mut self,
        reward_names: &[String],
        nr_choices: Option<(u64, Span)>,
    ) -> Result<ExplicitModel, Diagnostic> {
        self.close_choice()?;
        self.check_state_has_action()?;
        let (r, n) = (&*self.r, self.n);
        let m = &mut self.m;
        if (self.exit.len() as u64) < n {
            return Err(r
                .err(
                    r.eof(),
                    format!("the file ends after {} of {n} states", self.exit.len()),
                )
                .hint("the file is truncated, or @nr_states is wrong"));
        }
        m.choice_start.push(m.choice_label.len() as u32);
        m.entry_start.push(m.entry_target.len() as u32);
        if let Some((c, sp)) = nr_choices
            && c != m.choice_label.len() as u64
        {
            return Err(r.err(
                sp,
                format!(
                    "@nr_choices is {c}, the model has {} choices",
                    m.choice_label.len()
                ),
            ));
        }
        // The MA's Markovian choice holds probabilities in DRN: scale them to rates.
        match self.model_type {
            ModelType::Ctmc => m.markovian = vec![true; n as usize],
            ModelType::Ma => {
                m.markovian = self.exit.iter().map(|e| *e > 0.0).collect();
                for s in 0..m.num_states {
                    if m.markovian[s as usize] {
                        let c = m.choice_start[s as usize] as usize;
                        for e in m.entries(c) {
                            m.entry_value[e] *= self.exit[s as usize];
                        }
                    }
                }
            }
            _ => {}
        }
        m.initial = self
            .label_index
            .get("init")
            .map(|i| m.labels[*i].1.clone())
            .unwrap_or_default();
        if m.initial.is_empty() {
            return Err(r
                .err(Span::point(0), "no state is labelled init")
                .hint("DRN marks the initial states with the label init"));
        }
        m.rewards = reward_models(reward_names, &self.state_rew, &self.action_rew);
        m.valuations = common_valuations(self.vals);
        Ok(self.m)
    }
}

/// The reward models from the per-state and per-action reward vectors (a missing
/// vector is zero; a kind no line gave is absent).
fn reward_models(
    reward_names: &[String],
    state_rew: &[Option<Vec<f64>>],
    action_rew: &[Option<Vec<f64>>],
) -> Vec<RewardModel> {
    let mut out = Vec::new();
    for (i, name) in reward_names.iter().enumerate() {
        let state = state_rew.iter().any(Option::is_some).then(|| {
            state_rew
                .iter()
                .map(|v| v.as_ref().map_or(0.0, |v| v[i]))
                .collect()
        });
        let action = action_rew.iter().any(Option::is_some).then(|| {
            action_rew
                .iter()
                .map(|v| v.as_ref().map_or(0.0, |v| v[i]))
                .collect()
        });
        out.push(RewardModel {
            name: name.clone(),
            state,
            action,
        });
    }
    out
}

/// The valuations when every state has one over the same variables in the same order.
fn common_valuations(vals: Vec<Option<Vec<(String, Value)>>>) -> Option<Valuations> {
    if vals.iter().all(Option::is_some) && !vals.is_empty() {
        let first: Vec<String> = vals[0]
            .as_ref()
            .unwrap()
            .iter()
            .map(|(v, _)| v.clone())
            .collect();
        let same = vals.iter().all(|v| {
            let v = v.as_ref().unwrap();
            v.len() == first.len() && v.iter().zip(&first).all(|(a, b)| &a.0 == b)
        });
        if same {
            return Some(Valuations {
                variables: first,
                values: vals
                    .into_iter()
                    .map(|v| v.unwrap().into_iter().map(|(_, x)| x).collect())
                    .collect(),
                ranges: Vec::new(),
            });
        }
    }
    None
}

/// Reads a DRN text (`name` is used in diagnostics).
pub fn read_drn(name: &str, src: &str) -> Result<ExplicitModel, Diagnostic> {
    let mut r = Reader::new(name, src);
    let header = read_header(&mut r)?;
    let mut body = Body {
        r: &mut r,
        m: ExplicitModel::empty(header.model_type, header.n as u32),
        model_type: header.model_type,
        n: header.n,
        k: header.reward_names.len(),
        label_index: Default::default(),
        state_rew: Vec::new(),
        action_rew: Vec::new(),
        vals: Vec::new(),
        exit: Vec::new(),
        state_line: None,
        open_choice: None,
        open_rates: false,
    };
    while let Some(l) = body.r.next_content() {
        let toks = tokens(l);
        match toks[0].0 {
            "state" => body.state(&toks)?,
            "action" => body.action(&toks)?,
            _ => body.entry(&toks)?,
        }
    }
    body.finish(&header.reward_names, header.nr_choices)
}

/// Whether `name` can stand as one DRN token (labels, reward model and action names).
fn plain(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with(['[', '{', '!', '"', '/'])
        && !name
            .chars()
            .any(|c| c.is_whitespace() || c == ',' || c == ']')
        && name.parse::<f64>().is_err()
}

/// The DRN text of `m` (doubles written exactly). Errors for names DRN cannot carry.
pub fn to_drn(m: &ExplicitModel) -> crate::Result<String> {
    super::check_shape(m)?;
    for r in &m.rewards {
        if !(r.name.is_empty() || plain(&r.name)) {
            return Err(crate::Error::Input(format!(
                "DRN cannot carry the reward structure name \"{}\" (one word needed)",
                r.name
            )));
        }
    }
    for (l, _) in &m.labels {
        if !plain(l) {
            return Err(crate::Error::Input(format!(
                "DRN cannot carry the label \"{l}\" (one word needed)"
            )));
        }
    }
    for a in m.choice_label.iter().flatten() {
        if !plain(a) || a.starts_with(|c: char| c.is_ascii_digit()) || a == "__NOLABEL__" {
            return Err(crate::Error::Input(format!(
                "DRN cannot carry the action name \"{a}\""
            )));
        }
    }
    let mut out = String::with_capacity(16 * m.num_transitions() + 256);
    let _ = writeln!(out, "// Exported by kobuchi");
    if !m.name.is_empty() {
        let _ = writeln!(out, "// Model: {}", m.name.replace('\n', " "));
    }
    let _ = writeln!(out, "@type: {}", m.model_type.storm_name());
    let _ = writeln!(out, "@value_type: double");
    let _ = writeln!(out, "@parameters\n");
    // Storm's convention: every name followed by a space (so "" can be written).
    let names: String = m.rewards.iter().map(|r| format!("{} ", r.name)).collect();
    let _ = writeln!(out, "@reward_models\n{names}");
    let _ = writeln!(out, "@nr_states\n{}", m.num_states);
    let _ = writeln!(out, "@nr_choices\n{}", m.num_choices());
    let _ = writeln!(out, "@model");
    let labels = {
        let mut per = vec![Vec::new(); m.num_states as usize];
        for s in &m.initial {
            per[*s as usize].push("init");
        }
        for (name, states) in &m.labels {
            if name == "init" {
                continue;
            }
            for s in states {
                if per[*s as usize].last() != Some(&name.as_str()) {
                    per[*s as usize].push(name.as_str());
                }
            }
        }
        per
    };
    let has_state_rew = m.rewards.iter().any(|r| r.state.is_some());
    let has_action_rew = m.rewards.iter().any(|r| r.action.is_some());
    let list = |f: &dyn Fn(&RewardModel) -> f64| -> String {
        let v: Vec<String> = m.rewards.iter().map(|r| fmt_f64(f(r))).collect();
        format!("[{}]", v.join(", "))
    };
    for s in 0..m.num_states {
        let su = s as usize;
        let _ = write!(out, "state {s}");
        if matches!(m.model_type, ModelType::Ctmc | ModelType::Ma) {
            let _ = write!(out, " !{}", fmt_f64(exit_rate(m, s)));
        }
        if has_state_rew {
            let _ = write!(
                out,
                " {}",
                list(&|r| r.state.as_ref().map_or(0.0, |v| v[su]))
            );
        }
        for l in &labels[su] {
            let _ = write!(out, " {l}");
        }
        out.push('\n');
        if let Some(v) = &m.valuations {
            let items: Vec<String> = v
                .variables
                .iter()
                .zip(&v.values[su])
                .map(|(name, x)| match x {
                    Value::Int(i) => format!("{name}={i}"),
                    Value::Bool(true) => name.clone(),
                    Value::Bool(false) => format!("!{name}"),
                })
                .collect();
            if !items.is_empty() {
                let _ = writeln!(out, "//[{}]", items.join("\t& "));
            }
        }
        for c in m.choices(s) {
            let name = m.choice_label[c].as_deref().unwrap_or("__NOLABEL__");
            let _ = write!(out, "\taction {name}");
            if has_action_rew {
                let _ = write!(
                    out,
                    " {}",
                    list(&|r| r.action.as_ref().map_or(0.0, |v| v[c]))
                );
            }
            out.push('\n');
            // An MA's Markovian choice is written as probabilities beside `!E`.
            let scale = if m.model_type == ModelType::Ma && is_rate_choice(m, s, c) {
                exit_rate(m, s)
            } else {
                1.0
            };
            for e in m.entries(c) {
                let _ = writeln!(
                    out,
                    "\t\t{} : {}",
                    m.entry_target[e],
                    fmt_f64(m.entry_value[e] / scale)
                );
            }
        }
    }
    Ok(out)
}

/// Gzipped DRN (`.drn.gz`).
pub fn to_drn_gz(m: &ExplicitModel) -> crate::Result<Vec<u8>> {
    use std::io::Write as _;
    let text = to_drn(m)?;
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(text.as_bytes())
        .and_then(|_| enc.finish())
        .map_err(|e| crate::Error::Failed(format!("gzip: {e}")))
}

/// Decompresses a gzipped DRN; `name` names the file in errors.
pub fn gunzip(name: &str, bytes: &[u8]) -> crate::Result<String> {
    let mut text = String::new();
    flate2::read::GzDecoder::new(bytes)
        .read_to_string(&mut text)
        .map_err(|e| crate::Error::Input(format!("{name}: not a gzipped text file: {e}")))?;
    Ok(text)
}

/// Reads a DRN file, gzipped when its name ends in `.gz` or its bytes start with
/// gzip's magic number. The model is named after the file stem. Text that is not UTF-8
/// is bad input located at its first invalid byte.
pub fn read_drn_file(path: &Path) -> crate::Result<ExplicitModel> {
    let bytes = std::fs::read(path).map_err(|e| crate::Error::read(path, e))?;
    let name = path.display().to_string();
    let text = if bytes.starts_with(&[0x1f, 0x8b]) {
        gunzip(&name, &bytes)?
    } else {
        crate::smdp::parse::utf8_text(&name, &bytes)?.to_string()
    };
    let mut m = read_drn(&name, &text)?;
    m.name = model_name(path);
    Ok(m)
}

/// A model's name from its file name: the stem without `.drn`, `.gz`, `.umb`, `.tra`.
pub(crate) fn model_name(path: &Path) -> String {
    let mut name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    for ext in [".gz", ".drn", ".umb", ".tra"] {
        if let Some(s) = name.strip_suffix(ext) {
            name = s.to_string();
        }
    }
    name
}
