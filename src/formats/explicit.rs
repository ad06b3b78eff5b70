//! PRISM's explicit files, read and written: `.tra` (transitions; MDP rows `s c t p
//! [action]`, chain rows `s t v [action]`), `.lab` (labels), `.sta` (state valuations),
//! `.srew` (state rewards) and `.trew` (transition rewards), as PRISM's `-exportmodel`
//! and kobuchi's `export --to explicit` write them. Errors are located
//! (`file:line:col`).
//!
//! A transition reward becomes the reward of its choice: the reward all successors
//! carry when they agree (what kobuchi writes), else its expectation over the
//! successors (what Storm does with PRISM transition rewards). A two-number `.tra`
//! header is a DTMC unless the caller says CTMC (the file cannot tell). Without a
//! `.lab`, state 0 is the initial state.

use super::fmt_f64;
use crate::diag::{Diagnostic, Span};
use crate::smdp::explicit::{ExplicitModel, ModelType, RewardModel, Valuations, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A text file: its name (for diagnostics) and contents.
#[derive(Clone, Copy, Debug)]
pub struct Source<'a> {
    /// The file name shown in diagnostics.
    pub name: &'a str,
    /// Its contents.
    pub text: &'a str,
}

/// A reward file with the name of its reward structure (taken from a `# Reward
/// structure "r"` comment in the file when it has one).
#[derive(Clone, Copy, Debug)]
pub struct RewardSource<'a> {
    /// The file.
    pub file: Source<'a>,
    /// The reward structure's name when the file does not say.
    pub structure: &'a str,
}

/// The files of one explicit model.
#[derive(Clone, Debug, Default)]
pub struct Inputs<'a> {
    /// `.tra`, required.
    pub tra: Option<Source<'a>>,
    /// `.lab`.
    pub lab: Option<Source<'a>>,
    /// `.sta`.
    pub sta: Option<Source<'a>>,
    /// `.srew` files.
    pub srew: Vec<RewardSource<'a>>,
    /// `.trew` files.
    pub trew: Vec<RewardSource<'a>>,
}

/// Lines of a file with their byte offsets; `#` comment lines and blank lines skipped.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut start = 0;
    text.split_inclusive('\n').filter_map(move |piece| {
        let at = start;
        start += piece.len();
        let t = piece.trim_end_matches(['\n', '\r']);
        let tt = t.trim();
        (!tt.is_empty() && !tt.starts_with('#')).then_some((at, t))
    })
}

/// Whitespace-separated tokens with absolute spans.
fn words(at: usize, line: &str) -> Vec<(&str, Span)> {
    let mut out = Vec::new();
    let mut pos = 0;
    for w in line.split_whitespace() {
        let i = line[pos..].find(w).map_or(pos, |i| pos + i);
        out.push((w, Span::new(at + i, at + i + w.len())));
        pos = i + w.len();
    }
    out
}

fn err(src: Source<'_>, span: Span, msg: impl Into<String>) -> Diagnostic {
    Diagnostic::new(src.name, src.text, span, msg)
}

fn eof(src: Source<'_>) -> Span {
    Span::point(src.text.len())
}

fn uint(src: Source<'_>, (w, sp): (&str, Span), what: &str) -> Result<u64, Diagnostic> {
    w.parse::<u64>().map_err(|_| {
        err(src, sp, format!("expected {what}"))
            .expected(["a non-negative integer"])
            .found(w)
    })
}

fn real(src: Source<'_>, (w, sp): (&str, Span), what: &str) -> Result<f64, Diagnostic> {
    w.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| {
            err(src, sp, format!("expected {what}"))
                .expected(["a number"])
                .found(w)
        })
}

/// Reads the header line; `None` when the file has no content line.
fn header<'a>(
    src: Source<'a>,
    it: &mut impl Iterator<Item = (usize, &'a str)>,
) -> Result<Vec<(&'a str, Span)>, Diagnostic> {
    match it.next() {
        Some((at, l)) => Ok(words(at, l)),
        None => {
            Err(err(src, eof(src), "the file is empty").expected(["a header line with counts"]))
        }
    }
}

/// Reads an explicit model. `ctmc`: read a two-number `.tra` as rates of a CTMC.
pub fn read(inputs: &Inputs<'_>, ctmc: bool) -> Result<ExplicitModel, Diagnostic> {
    let Some(tra) = inputs.tra else {
        return Err(Diagnostic::new(
            "<explicit>",
            "",
            Span::point(0),
            "no .tra file",
        ));
    };
    let mut it = lines(tra.text);
    let head = read_tra_header(tra, &mut it)?;
    let (mdp, n) = (head.mdp, head.n);
    let model_type = match (mdp, ctmc) {
        (true, _) => ModelType::Mdp,
        (false, true) => ModelType::Ctmc,
        (false, false) => ModelType::Dtmc,
    };
    let mut rows = TraRows {
        tra,
        m: ExplicitModel {
            initial: vec![0],
            choice_start: vec![0],
            // `markovian` is filled once the rows have confirmed the header's state count.
            ..ExplicitModel::empty(model_type, n as u32)
        },
        mdp,
        n,
        cur: None,
        rows: 0,
    };
    for (at, l) in it {
        rows.row(at, l)?;
    }
    let mut m = rows.finish(&head)?;
    // Every state has a row now: `n` is confirmed by the data.
    if model_type == ModelType::Ctmc {
        m.markovian = vec![true; n as usize];
    }
    if let Some(lab) = inputs.lab {
        read_lab(lab, &mut m)?;
    }
    if let Some(sta) = inputs.sta {
        m.valuations = Some(read_sta(sta, n as usize)?);
    }
    m.rewards = read_rewards(inputs, &m)?;
    Ok(m)
}

/// The `.tra` header: `states transitions` or `states choices transitions`.
struct TraHeader {
    mdp: bool,
    n: u64,
    choices_decl: Option<(u64, Span)>,
    trans_decl: (u64, Span),
}

fn read_tra_header<'a>(
    tra: Source<'a>,
    it: &mut impl Iterator<Item = (usize, &'a str)>,
) -> Result<TraHeader, Diagnostic> {
    let head = header(tra, it)?;
    if let [(w, sp)] = head.as_slice()
        && w.parse::<u64>().is_err()
    {
        return Err(err(
            tra,
            *sp,
            "this is Storm's explicit format (model type on the first line), not PRISM's",
        )
        .expected(["`states transitions` or `states choices transitions`"])
        .hint("export the model from PRISM or as DRN"));
    }
    let mdp = match head.len() {
        2 => false,
        3 => true,
        _ => {
            let sp = Span::new(head[0].1.start, head.last().map_or(0, |w| w.1.end));
            return Err(err(tra, sp, "expected the .tra header").expected([
                "`states transitions` (DTMC, CTMC)",
                "`states choices transitions` (MDP)",
            ]));
        }
    };
    let n = uint(tra, head[0], "the number of states")?;
    if n == 0 || n > u32::MAX as u64 {
        return Err(err(
            tra,
            head[0].1,
            format!("{n} states is not a model size kobuchi reads"),
        ));
    }
    let choices_decl = if mdp {
        Some((uint(tra, head[1], "the number of choices")?, head[1].1))
    } else {
        None
    };
    let last = *head.last().expect("2 or 3 words");
    let trans_decl = (uint(tra, last, "the number of transitions")?, last.1);
    Ok(TraHeader {
        mdp,
        n,
        choices_decl,
        trans_decl,
    })
}

/// The transition rows read so far.
struct TraRows<'a> {
    tra: Source<'a>,
    m: ExplicitModel,
    mdp: bool,
    n: u64,
    /// (state, local choice) of the current choice, and where it started.
    cur: Option<(u64, u64, Span)>,
    rows: u64,
}

impl TraRows<'_> {
    /// Closes the current choice: its probabilities sum to one (not for a CTMC).
    fn close(&self) -> Result<(), Diagnostic> {
        let (m, tra, mdp) = (&self.m, self.tra, self.mdp);
        if let Some((_, _, sp)) = &self.cur
            && m.model_type != ModelType::Ctmc
        {
            let c = m.choice_label.len() - 1;
            let sum: f64 = m.entry_value[m.entry_start[c] as usize..].iter().sum();
            if (sum - 1.0).abs() > crate::smdp::SUM_TOLERANCE {
                return Err(err(
                    tra,
                    *sp,
                    format!("the probabilities of this choice sum to {sum}, not 1"),
                )
                .hint(if mdp {
                    "rows `s c t p` of one (s, c) form a distribution"
                } else {
                    "the rows of a state form a distribution; for a CTMC, read the file as one"
                }));
            }
        }
        Ok(())
    }

    /// One row `source [choice] target value [action]`.
    fn row(&mut self, at: usize, l: &str) -> Result<(), Diagnostic> {
        let (tra, mdp, n, model_type) = (self.tra, self.mdp, self.n, self.m.model_type);
        let w = words(at, l);
        let need = if mdp { 4 } else { 3 };
        if w.len() < need || w.len() > need + 1 {
            return Err(err(
                tra,
                Span::new(w[0].1.start, w.last().map_or(0, |x| x.1.end)),
                "expected a transition row",
            )
            .expected([if mdp {
                "`source choice target probability [action]`"
            } else {
                "`source target value [action]`"
            }]));
        }
        let s = uint(tra, w[0], "a source state")?;
        let c = if mdp {
            uint(tra, w[1], "a choice index")?
        } else {
            0
        };
        let tw = w[need - 2];
        let t = uint(tra, tw, "a target state")?;
        let vw = w[need - 1];
        let v = real(
            tra,
            vw,
            if model_type == ModelType::Ctmc {
                "a rate"
            } else {
                "a probability"
            },
        )?;
        let action = w.get(need).map(|x| x.0.to_string());
        for (x, sp) in [(s, w[0].1), (t, tw.1)] {
            if x >= n {
                return Err(err(
                    tra,
                    sp,
                    format!("state {x} beyond the {n} states of the header"),
                ));
            }
        }
        if v < 0.0 || (model_type != ModelType::Ctmc && v > 1.0 + crate::smdp::SUM_TOLERANCE) {
            return Err(err(
                tra,
                vw.1,
                format!(
                    "{v} is not a {}",
                    if model_type == ModelType::Ctmc {
                        "rate"
                    } else {
                        "probability"
                    }
                ),
            ));
        }
        let same = self.cur.is_some_and(|(cs, cc, _)| cs == s && cc == c);
        if !same {
            self.open_choice(&w, (s, c), action)?;
        } else {
            let m = &self.m;
            let cl = m.choice_label.len() - 1;
            if m.choice_label[cl] != action {
                let sp = w.get(need).map_or(Span::point(vw.1.end), |x| x.1);
                return Err(err(
                    tra,
                    sp,
                    "the action of this row differs from the other rows of its choice",
                )
                .found(action.unwrap_or_else(|| "no action".into())));
            }
        }
        self.m.entry_target.push(t as u32);
        self.m.entry_value.push(v);
        self.rows += 1;
        Ok(())
    }

    /// A new choice `(s, c)` at row `w`: the next of this state, or the first of the
    /// next state.
    fn open_choice(
        &mut self,
        w: &[(&str, Span)],
        (s, c): (u64, u64),
        action: Option<String>,
    ) -> Result<(), Diagnostic> {
        let (tra, mdp) = (self.tra, self.mdp);
        let (ps, pc) = self.cur.map_or((0, None), |(a, b, _)| (a, Some(b)));
        let ok = match pc {
            None => s == 0 && c == 0,
            Some(pc) => (s == ps && c == pc + 1) || (s == ps + 1 && c == 0),
        };
        if !ok {
            let expected = match pc {
                None => "state 0, choice 0".to_string(),
                Some(pc) if mdp => {
                    format!("state {ps} choice {} or state {} choice 0", pc + 1, ps + 1)
                }
                Some(_) => format!("state {ps} or state {}", ps + 1),
            };
            let sp = Span::new(w[0].1.start, w[if mdp { 1 } else { 0 }].1.end);
            return Err(
                err(tra, sp, "rows out of order, or a state without transitions")
                    .expected([expected])
                    .hint("rows are sorted by source state (and choice); every state needs a row"),
            );
        }
        self.close()?;
        let m = &mut self.m;
        if pc.is_some() && s != ps {
            m.choice_start.push(m.choice_label.len() as u32);
        }
        m.choice_label.push(action);
        m.entry_start.push(m.entry_target.len() as u32);
        self.cur = Some((
            s,
            c,
            Span::new(w[0].1.start, w.last().map_or(0, |x| x.1.end)),
        ));
        Ok(())
    }

    /// Closes the last choice and checks the counts against the header.
    fn finish(self, head: &TraHeader) -> Result<ExplicitModel, Diagnostic> {
        self.close()?;
        let (tra, n, cur, rows) = (self.tra, self.n, self.cur, self.rows);
        let mut m = self.m;
        let last = cur.map_or(0, |c| c.0);
        if cur.is_none() || last + 1 != n {
            return Err(err(
                tra,
                eof(tra),
                format!(
                    "transitions for {} of {n} states",
                    if cur.is_none() { 0 } else { last + 1 }
                ),
            )
            .hint("the file is truncated, or the header is wrong"));
        }
        m.choice_start.push(m.choice_label.len() as u32);
        m.entry_start.push(m.entry_target.len() as u32);
        let k = m.choice_label.len();
        let (trans_decl, trans_span) = head.trans_decl;
        if rows != trans_decl {
            return Err(err(
                tra,
                trans_span,
                format!("the header says {trans_decl} transitions, the file has {rows}"),
            ));
        }
        if let Some((c, sp)) = head.choices_decl
            && c != k as u64
        {
            return Err(err(
                tra,
                sp,
                format!("the header says {c} choices, the file has {k}"),
            ));
        }
        Ok(m)
    }
}

/// The reward models of the `.srew` and `.trew` files, merged by name.
fn read_rewards(inputs: &Inputs<'_>, m: &ExplicitModel) -> Result<Vec<RewardModel>, Diagnostic> {
    let n = m.num_states as usize;
    let mut rewards: Vec<RewardModel> = Vec::new();
    for r in &inputs.srew {
        let (name, v) = read_srew(*r, n)?;
        match rewards.iter_mut().find(|x| x.name == name) {
            Some(x) => x.state = Some(v),
            None => rewards.push(RewardModel {
                name,
                state: Some(v),
                action: None,
            }),
        }
    }
    for r in &inputs.trew {
        let (name, v) = read_trew(*r, m)?;
        match rewards.iter_mut().find(|x| x.name == name) {
            Some(x) => x.action = Some(v),
            None => rewards.push(RewardModel {
                name,
                state: None,
                action: Some(v),
            }),
        }
    }
    Ok(rewards)
}

fn read_lab(lab: Source<'_>, m: &mut ExplicitModel) -> Result<(), Diagnostic> {
    let mut it = lines(lab.text);
    let (at, l) = it.next().ok_or_else(|| {
        err(lab, eof(lab), "the file is empty").expected(["0=\"init\" 1=\"deadlock\" …"])
    })?;
    let mut names: Vec<(u64, String)> = Vec::new();
    for (w, sp) in words(at, l) {
        let parsed = w.split_once('=').and_then(|(i, name)| {
            let name = name.strip_prefix('"')?.strip_suffix('"')?;
            Some((i.parse::<u64>().ok()?, name.to_string()))
        });
        match parsed {
            Some(p) => names.push(p),
            None => {
                return Err(err(lab, sp, "expected a label declaration")
                    .expected(["<index>=\"<name>\""])
                    .found(w));
            }
        }
    }
    let mut states: Vec<Vec<u32>> = vec![Vec::new(); names.len()];
    for (at, l) in it {
        let w = words(at, l);
        let (sw, ssp) = w[0];
        let Some(s) = sw.strip_suffix(':') else {
            return Err(err(lab, ssp, "expected `state: label indices`").found(sw));
        };
        let s = uint(lab, (s, Span::new(ssp.start, ssp.end - 1)), "a state index")?;
        if s >= m.num_states as u64 {
            return Err(err(
                lab,
                ssp,
                format!("state {s} beyond the {} states of the .tra", m.num_states),
            ));
        }
        for &(iw, isp) in &w[1..] {
            let i = uint(lab, (iw, isp), "a label index")?;
            let Some(k) = names.iter().position(|(j, _)| *j == i) else {
                return Err(err(lab, isp, format!("unknown label index {i}"))
                    .hint("the header declares the label indices"));
            };
            states[k].push(s as u32);
        }
    }
    m.labels = names
        .into_iter()
        .zip(states)
        .map(|((_, name), mut v)| {
            v.sort_unstable();
            v.dedup();
            (name, v)
        })
        .collect();
    m.initial = m
        .labels
        .iter()
        .find(|(n, _)| n == "init")
        .map(|(_, v)| v.clone())
        .unwrap_or_else(|| vec![0]);
    if m.initial.is_empty() {
        return Err(err(lab, Span::point(0), "no state is labelled init"));
    }
    Ok(())
}

fn read_sta(sta: Source<'_>, n: usize) -> Result<Valuations, Diagnostic> {
    let mut it = lines(sta.text);
    let (at, l) = it
        .next()
        .ok_or_else(|| err(sta, eof(sta), "the file is empty").expected(["(x,y,…)"]))?;
    let t = l.trim();
    let Some(inner) = t.strip_prefix('(').and_then(|t| t.strip_suffix(')')) else {
        return Err(err(
            sta,
            Span::new(at, at + l.len()),
            "expected the variable list",
        )
        .expected(["(x,y,…)"]));
    };
    let variables: Vec<String> = if inner.trim().is_empty() {
        Vec::new()
    } else {
        inner.split(',').map(|v| v.trim().to_string()).collect()
    };
    let mut values = Vec::with_capacity(n);
    for (at, l) in it {
        let sp = Span::new(at, at + l.len());
        let Some((i, rest)) = l.split_once(':') else {
            return Err(err(sta, sp, "expected `index:(values)`"));
        };
        let i = uint(
            sta,
            (i.trim(), Span::new(at, at + i.len())),
            "a state index",
        )?;
        if i != values.len() as u64 {
            return Err(err(
                sta,
                Span::new(at, at + l.find(':').unwrap_or(0)),
                format!("state {i} out of order"),
            )
            .expected([format!("state {}", values.len())]));
        }
        if i >= n as u64 {
            return Err(err(
                sta,
                sp,
                format!("state {i} beyond the {n} states of the .tra"),
            ));
        }
        let rest_at = at + l.len() - rest.len();
        let Some(inner) = rest
            .trim()
            .strip_prefix('(')
            .and_then(|t| t.strip_suffix(')'))
        else {
            return Err(err(sta, Span::new(rest_at, sp.end), "expected `(values)`"));
        };
        let mut row = Vec::with_capacity(variables.len());
        if !inner.trim().is_empty() {
            for v in inner.split(',') {
                let v = v.trim();
                row.push(match v {
                    "true" => Value::Bool(true),
                    "false" => Value::Bool(false),
                    _ => Value::Int(v.parse().map_err(|_| {
                        err(
                            sta,
                            Span::new(rest_at, sp.end),
                            "expected an integer or a Boolean value",
                        )
                        .found(v)
                    })?),
                });
            }
        }
        if row.len() != variables.len() {
            return Err(err(
                sta,
                Span::new(rest_at, sp.end),
                format!("{} values for {} variables", row.len(), variables.len()),
            ));
        }
        values.push(row);
    }
    if values.len() != n {
        return Err(err(
            sta,
            eof(sta),
            format!("valuations for {} of {n} states", values.len()),
        ));
    }
    Ok(Valuations {
        variables,
        values,
        ranges: Vec::new(),
    })
}

/// The name in a `# Reward structure "r"` comment line, if the file has one.
fn structure_name(text: &str) -> Option<String> {
    text.lines().find_map(|l| {
        let rest = l
            .trim()
            .strip_prefix('#')?
            .trim()
            .strip_prefix("Reward structure")?
            .trim();
        Some(rest.strip_prefix('"')?.strip_suffix('"')?.to_string())
    })
}

/// A reward file's state count `w`, which must be the .tra's `n`.
fn reward_states(src: Source<'_>, w: (&str, Span), n: usize) -> Result<(), Diagnostic> {
    let hn = uint(src, w, "the number of states")?;
    if hn != n as u64 {
        return Err(err(src, w.1, format!("{hn} states, the .tra has {n}")));
    }
    Ok(())
}

/// A reward row's state `w` (`what`), below `n`.
fn reward_state(src: Source<'_>, w: (&str, Span), what: &str, n: usize) -> Result<u64, Diagnostic> {
    let s = uint(src, w, what)?;
    if s >= n as u64 {
        return Err(err(src, w.1, format!("state {s} beyond the {n} states")));
    }
    Ok(s)
}

/// The header's entry `count` (at `at`) against the `rows` the file has.
fn entry_count(src: Source<'_>, at: Span, count: u64, rows: u64) -> Result<(), Diagnostic> {
    if rows != count {
        return Err(err(
            src,
            at,
            format!("the header says {count} entries, the file has {rows}"),
        ));
    }
    Ok(())
}

fn read_srew(r: RewardSource<'_>, n: usize) -> Result<(String, Vec<f64>), Diagnostic> {
    let src = r.file;
    let mut it = lines(src.text);
    let head = header(src, &mut it)?;
    if head.len() != 2 {
        return Err(err(src, head[0].1, "expected the header `states entries`"));
    }
    reward_states(src, head[0], n)?;
    let count = uint(src, head[1], "the number of entries")?;
    let mut v = vec![0.0; n];
    let mut rows = 0;
    for (at, l) in it {
        let w = words(at, l);
        if w.len() != 2 {
            return Err(err(src, w[0].1, "expected `state reward`"));
        }
        let s = reward_state(src, w[0], "a state index", n)?;
        v[s as usize] = real(src, w[1], "a reward")?;
        rows += 1;
    }
    entry_count(src, head[1].1, count, rows)?;
    Ok((
        structure_name(src.text).unwrap_or_else(|| r.structure.to_string()),
        v,
    ))
}

fn read_trew(r: RewardSource<'_>, m: &ExplicitModel) -> Result<(String, Vec<f64>), Diagnostic> {
    let src = r.file;
    let mdp = m.model_type == ModelType::Mdp;
    let n = m.num_states as usize;
    let mut it = lines(src.text);
    let head = header(src, &mut it)?;
    if head.len() != if mdp { 3 } else { 2 } {
        return Err(
            err(src, head[0].1, "expected the header").expected([if mdp {
                "states choices entries"
            } else {
                "states entries"
            }]),
        );
    }
    reward_states(src, head[0], n)?;
    let count = uint(src, *head.last().expect("header"), "the number of entries")?;
    // Per choice: (reward per entry), to combine once all rows are in.
    let mut per_entry: Vec<Option<f64>> = vec![None; m.num_transitions()];
    let mut rows = 0;
    for (at, l) in it {
        let w = words(at, l);
        let need = if mdp { 4 } else { 3 };
        if w.len() != need {
            return Err(
                err(src, w[0].1, "expected a transition reward row").expected([if mdp {
                    "`source choice target reward`"
                } else {
                    "`source target reward`"
                }]),
            );
        }
        let s = reward_state(src, w[0], "a source state", n)?;
        let local = if mdp {
            uint(src, w[1], "a choice index")?
        } else {
            0
        };
        let range = m.choices(s as u32);
        if local >= range.len() as u64 {
            return Err(err(
                src,
                w[1].1,
                format!("state {s} has {} choices", range.len()),
            ));
        }
        let c = range.start + local as usize;
        let t = uint(src, w[need - 2], "a target state")?;
        let Some(e) = m.entries(c).find(|e| m.entry_target[*e] as u64 == t) else {
            return Err(err(
                src,
                w[need - 2].1,
                format!("no transition from state {s} to {t} in the .tra"),
            ));
        };
        per_entry[e] = Some(real(src, w[need - 1], "a reward")?);
        rows += 1;
    }
    entry_count(src, head.last().expect("header").1, count, rows)?;
    let mut v = vec![0.0; m.num_choices()];
    for (c, x) in v.iter_mut().enumerate() {
        let es = m.entries(c);
        let first = per_entry[es.start].unwrap_or(0.0);
        if es.clone().all(|e| per_entry[e].unwrap_or(0.0) == first) {
            *x = first;
        } else {
            let total: f64 = es.clone().map(|e| m.entry_value[e]).sum();
            *x = es
                .map(|e| m.entry_value[e] / total * per_entry[e].unwrap_or(0.0))
                .sum();
        }
    }
    Ok((
        structure_name(src.text).unwrap_or_else(|| r.structure.to_string()),
        v,
    ))
}

/// The explicit files of `m` as (extension, contents), the one PRISM-explicit writer:
/// `tra`, `lab` (`init`, `deadlock`, then the other labels), `sta` (when it has
/// valuations), then `<reward>.srew` and `<reward>.trew` per reward part, without
/// comment lines (the structure is named by the file). An MA has no PRISM explicit
/// form; action names must be single words.
pub fn to_explicit(m: &ExplicitModel) -> crate::Result<Vec<(String, String)>> {
    check_writable(m)?;
    let mdp = m.model_type == ModelType::Mdp;
    let mut out = vec![("tra".to_string(), tra_text(m, mdp))];
    out.push(("lab".to_string(), lab_text(m)?));
    if let Some(v) = &m.valuations {
        let mut sta = format!("({})\n", v.variables.join(","));
        for (s, row) in v.values.iter().enumerate() {
            let vals: Vec<String> = row.iter().map(Value::to_string).collect();
            let _ = writeln!(sta, "{s}:({})", vals.join(","));
        }
        out.push(("sta".to_string(), sta));
    }
    for r in &m.rewards {
        reward_files(m, r, mdp, &mut out)?;
    }
    Ok(out)
}

/// What PRISM's explicit files cannot hold: a Markov automaton, a chain state with
/// other than one choice, an action name that is not one word.
fn check_writable(m: &ExplicitModel) -> crate::Result<()> {
    super::check_shape(m)?;
    if m.model_type == ModelType::Ma {
        return Err(crate::Error::Input(
            "PRISM's explicit format has no Markov automata; write DRN or UMB".into(),
        ));
    }
    let mdp = m.model_type == ModelType::Mdp;
    if !mdp && let Some(s) = (0..m.num_states).find(|s| m.choices(*s).len() != 1) {
        return Err(crate::Error::Input(format!(
            "state {s} of a Markov chain has {} choices",
            m.choices(s).len()
        )));
    }
    for a in m.choice_label.iter().flatten() {
        if a.is_empty() || a.chars().any(char::is_whitespace) {
            return Err(crate::Error::Input(format!(
                "the action name \"{a}\" is not one word"
            )));
        }
    }
    Ok(())
}

/// The `.tra` file: a header, then `s [choice] t p [action]` per transition.
fn tra_text(m: &ExplicitModel, mdp: bool) -> String {
    let mut tra = String::with_capacity(24 * m.num_transitions() + 32);
    if mdp {
        let _ = writeln!(
            tra,
            "{} {} {}",
            m.num_states,
            m.num_choices(),
            m.num_transitions()
        );
    } else {
        let _ = writeln!(tra, "{} {}", m.num_states, m.num_transitions());
    }
    for s in 0..m.num_states {
        for (local, c) in m.choices(s).enumerate() {
            for e in m.entries(c) {
                let _ = write!(tra, "{s} ");
                if mdp {
                    let _ = write!(tra, "{local} ");
                }
                let _ = write!(tra, "{} {}", m.entry_target[e], fmt_f64(m.entry_value[e]));
                if let Some(a) = &m.choice_label[c] {
                    let _ = write!(tra, " {a}");
                }
                tra.push('\n');
            }
        }
    }
    tra
}

/// The `.lab` file: `init` (the initial states), `deadlock`, then the other labels.
fn lab_text(m: &ExplicitModel) -> crate::Result<String> {
    let mut names: Vec<(&str, Vec<u32>)> = vec![("init", m.initial.clone())];
    names.push((
        "deadlock",
        m.labels
            .iter()
            .find(|(n, _)| n == "deadlock")
            .map(|(_, v)| v.clone())
            .unwrap_or_default(),
    ));
    for (n, v) in &m.labels {
        if n != "init" && n != "deadlock" {
            names.push((n, v.clone()));
        }
    }
    for (n, _) in &names {
        if n.contains('"') {
            return Err(crate::Error::Input(format!(
                "the label {n} contains a quote"
            )));
        }
    }
    let mut lab = String::new();
    let decl: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(i, (n, _))| format!("{i}=\"{n}\""))
        .collect();
    let _ = writeln!(lab, "{}", decl.join(" "));
    let mut per = vec![Vec::new(); m.num_states as usize];
    for (i, (_, v)) in names.iter().enumerate() {
        for s in v {
            if per[*s as usize].last() != Some(&i) {
                per[*s as usize].push(i);
            }
        }
    }
    for (s, ids) in per.iter().enumerate() {
        if !ids.is_empty() {
            let ids: Vec<String> = ids.iter().map(usize::to_string).collect();
            let _ = writeln!(lab, "{s}: {}", ids.join(" "));
        }
    }
    Ok(lab)
}

/// The `<name>.srew` (state part; a structure with neither part is written as zero
/// state rewards) and `<name>.trew` (action part, on every successor) files of `r`.
fn reward_files(
    m: &ExplicitModel,
    r: &RewardModel,
    mdp: bool,
    out: &mut Vec<(String, String)>,
) -> crate::Result<()> {
    if r.name
        .chars()
        .any(|c| c.is_whitespace() || c == '"' || c == '/')
    {
        return Err(crate::Error::Input(format!(
            "the reward structure name \"{}\" cannot name a file",
            r.name
        )));
    }
    let state = match (&r.state, &r.action) {
        (None, None) => Some(vec![0.0; m.num_states as usize]),
        (v, _) => v.clone(),
    };
    if let Some(v) = state {
        let nz: Vec<(usize, f64)> = v
            .iter()
            .copied()
            .enumerate()
            .filter(|x| x.1 != 0.0)
            .collect();
        let mut t = format!("{} {}\n", m.num_states, nz.len());
        for (s, x) in nz {
            let _ = writeln!(t, "{s} {}", fmt_f64(x));
        }
        out.push((format!("{}.srew", r.name), t));
    }
    if let Some(v) = &r.action {
        let mut body = String::new();
        let mut count = 0;
        for s in 0..m.num_states {
            for (local, c) in m.choices(s).enumerate() {
                if v[c] == 0.0 {
                    continue;
                }
                for e in m.entries(c) {
                    let _ = write!(body, "{s} ");
                    if mdp {
                        let _ = write!(body, "{local} ");
                    }
                    let _ = writeln!(body, "{} {}", m.entry_target[e], fmt_f64(v[c]));
                    count += 1;
                }
            }
        }
        let head = if mdp {
            format!("{} {} {count}", m.num_states, m.num_choices())
        } else {
            format!("{} {count}", m.num_states)
        };
        out.push((format!("{}.trew", r.name), format!("{head}\n{body}")));
    }
    Ok(())
}

/// The files beside `tra` that belong to it: `<stem>.lab`, `<stem>.sta`, and every
/// `<stem>*.srew` / `<stem>*.trew` (the reward structure named by what follows the
/// stem, e.g. `m.dwell.trew` → `dwell`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Files {
    /// The `.tra` file.
    pub tra: PathBuf,
    /// The `.lab` file, if present.
    pub lab: Option<PathBuf>,
    /// The `.sta` file, if present.
    pub sta: Option<PathBuf>,
    /// State reward files with their structure names, sorted by path.
    pub srew: Vec<(PathBuf, String)>,
    /// Transition reward files with their structure names, sorted by path.
    pub trew: Vec<(PathBuf, String)>,
}

impl Files {
    /// Finds the siblings of `tra` in its directory.
    pub(crate) fn discover(tra: &Path) -> crate::Result<Files> {
        let dir = tra
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let file = tra
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        let stem = file.strip_suffix(".tra").unwrap_or(&file).to_string();
        let mut out = Files {
            tra: tra.to_path_buf(),
            ..Files::default()
        };
        let entries = std::fs::read_dir(dir).map_err(|e| crate::Error::read(dir, e))?;
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for name in names {
            let Some(rest) = name.strip_prefix(&stem) else {
                continue;
            };
            let path = dir.join(&name);
            match rest {
                ".lab" => out.lab = Some(path),
                ".sta" => out.sta = Some(path),
                _ => {
                    for (ext, list) in [(".srew", &mut out.srew), (".trew", &mut out.trew)] {
                        if let Some(mid) = rest.strip_suffix(ext) {
                            list.push((path.clone(), mid.trim_start_matches('.').to_string()));
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}

/// Reads the explicit model whose `.tra` is `tra` (siblings found by [`Files::discover`]).
pub(crate) fn read_files(tra: &Path, ctmc: bool) -> crate::Result<ExplicitModel> {
    let files = Files::discover(tra)?;
    let slurp = |p: &Path| std::fs::read_to_string(p).map_err(|e| crate::Error::read(p, e));
    let name_of = |p: &Path| p.display().to_string();
    let tra_text = slurp(&files.tra)?;
    let lab = files
        .lab
        .as_deref()
        .map(|p| Ok::<_, crate::Error>((name_of(p), slurp(p)?)))
        .transpose()?;
    let sta = files
        .sta
        .as_deref()
        .map(|p| Ok::<_, crate::Error>((name_of(p), slurp(p)?)))
        .transpose()?;
    let load = |v: &[(PathBuf, String)]| -> crate::Result<Vec<(String, String, String)>> {
        v.iter()
            .map(|(p, s)| Ok((name_of(p), slurp(p)?, s.clone())))
            .collect()
    };
    let srew = load(&files.srew)?;
    let trew = load(&files.trew)?;
    let tra_name = name_of(&files.tra);
    fn src(x: &(String, String)) -> Source<'_> {
        Source {
            name: &x.0,
            text: &x.1,
        }
    }
    fn rs(v: &[(String, String, String)]) -> Vec<RewardSource<'_>> {
        v.iter()
            .map(|(n, t, s)| RewardSource {
                file: Source { name: n, text: t },
                structure: s,
            })
            .collect()
    }
    let inputs = Inputs {
        tra: Some(Source {
            name: &tra_name,
            text: &tra_text,
        }),
        lab: lab.as_ref().map(src),
        sta: sta.as_ref().map(src),
        srew: rs(&srew),
        trew: rs(&trew),
    };
    let mut m = read(&inputs, ctmc)?;
    m.name = super::drn::model_name(tra);
    Ok(m)
}
