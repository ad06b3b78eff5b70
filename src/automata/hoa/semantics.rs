//! HOA semantics: labels to cubes, the acceptance condition checked against the
//! supported subset, and the conversion of the raw automaton into a state-based [`Nba`].

use std::collections::{HashMap, HashSet};

use fixedbitset::FixedBitSet;

use super::syntax::{Acc, Label, PResult, RawAutomaton, RawState};
use super::{Conversion, HoaAutomaton, MAX_LABEL_CUBES, MAX_STATES};
use crate::automata::nba::Nba;
use crate::automata::{Cube, Guard};
use crate::diag::{Diagnostic, Span};

pub(super) struct Ctx<'a> {
    pub(super) name: &'a str,
    pub(super) text: &'a str,
    /// DNF of each alias and of its negation, computed once (an alias may use another
    /// one twice, so expanding without a cache can take exponential time).
    pub(super) aliases: std::cell::RefCell<HashMap<(String, bool), Vec<Cube>>>,
    /// Cube operations left for the labels of the automaton being read (see
    /// [`LABEL_WORK`]).
    pub(super) work: std::cell::Cell<u64>,
}

impl<'a> Ctx<'a> {
    /// The context of reading `text` (named `name`), with empty caches.
    pub(super) fn new(name: &'a str, text: &'a str) -> Self {
        Ctx {
            name,
            text,
            aliases: Default::default(),
            work: Default::default(),
        }
    }
}

/// The most cube operations (pairs formed by a conjunction, comparisons made by
/// [`absorb`]) the labels of one automaton may take to expand, together: about 0.2 s
/// of work, thousands of times what automata from Spot or kobuchi need. The label that
/// exhausts it is refused as too large, like one of more than [`MAX_LABEL_CUBES`] cubes.
pub const LABEL_WORK: u64 = 1 << 27;

impl Ctx<'_> {
    pub(super) fn err(&self, span: Span, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::new(self.name, self.text, span, msg)
    }

    /// The label at `whole` in DNF, under what is left of the work budget.
    pub(super) fn label(
        &self,
        l: &Label,
        a: &RawAutomaton,
        n_aps: u64,
        whole: Span,
    ) -> PResult<Vec<Cube>> {
        self.dnf(l, true, a, n_aps, 0, whole)
    }

    /// Takes `ops` cube operations from the budget; `false` when it is exhausted.
    fn spend(&self, ops: usize) -> bool {
        let left = self.work.get();
        self.work.set(left.saturating_sub(ops as u64));
        left >= ops as u64
    }

    /// The label in DNF (`positive`) or its negation in DNF.
    fn dnf(
        &self,
        l: &Label,
        positive: bool,
        a: &RawAutomaton,
        n_aps: u64,
        depth: usize,
        whole: Span,
    ) -> PResult<Vec<Cube>> {
        let l_node = l;
        let too_big = |s: Span| {
            self.err(
                s,
                format!(
                    "label too large: more than {MAX_LABEL_CUBES} cubes in disjunctive normal form"
                ),
            )
        };
        Ok(match l {
            Label::True | Label::False => {
                if matches!(l, Label::True) == positive {
                    vec![Cube::TRUE]
                } else {
                    Vec::new()
                }
            }
            Label::Ap(i, s) => {
                if *i >= n_aps {
                    return Err(self
                        .err(*s, format!("AP index {i} out of range"))
                        .expected([if n_aps == 0 {
                            "no AP index (the header declares `AP: 0`)".to_string()
                        } else {
                            format!("an AP index below {n_aps} (`AP: {n_aps}`)")
                        }]));
                }
                let bit = 1u64 << i;
                vec![if positive {
                    Cube { pos: bit, neg: 0 }
                } else {
                    Cube { pos: 0, neg: bit }
                }]
            }
            Label::Alias(name, s) => {
                let Some(def) = a.aliases.get(name) else {
                    return Err(self.err(*s, format!("undefined alias `@{name}`")));
                };
                if depth > 64 {
                    return Err(self.err(*s, format!("alias `@{name}` is defined recursively")));
                }
                let key = (name.clone(), positive);
                if let Some(c) = self.aliases.borrow().get(&key) {
                    return Ok(c.clone());
                }
                let c = self.dnf(def, positive, a, n_aps, depth + 1, whole)?;
                self.aliases.borrow_mut().insert(key, c.clone());
                c
            }
            Label::Not(x) => self.dnf(x, !positive, a, n_aps, depth, whole)?,
            Label::And(x, y) | Label::Or(x, y) => {
                let l = self.dnf(x, positive, a, n_aps, depth, whole)?;
                let r = self.dnf(y, positive, a, n_aps, depth, whole)?;
                // Under negation, De Morgan swaps the two: ¬(x ∧ y) = ¬x ∨ ¬y.
                let conjunction = matches!(l_node, Label::And(..)) == positive;
                let absorbed = |cubes: Vec<Cube>| {
                    let ops = cubes.len().saturating_mul(cubes.len().min(MAX_LABEL_CUBES));
                    if !self.spend(ops) {
                        return Err(too_big(whole));
                    }
                    absorb(cubes).ok_or_else(|| too_big(whole))
                };
                let out = if conjunction {
                    if !self.spend(l.len().saturating_mul(r.len())) {
                        return Err(too_big(whole));
                    }
                    // Each product once (a repeated one is already covered).
                    let mut seen = HashSet::new();
                    let mut out = Vec::new();
                    for &c in &l {
                        for &d in &r {
                            if let Some(e) = c.and(d)
                                && seen.insert(e)
                            {
                                out.push(e);
                            }
                        }
                        if out.len() > 4 * MAX_LABEL_CUBES {
                            out = absorbed(out)?;
                        }
                    }
                    absorbed(out)?
                } else {
                    let mut out = l;
                    out.extend(r);
                    // Labels written as a DNF (ours, Spot's) keep their cubes as
                    // written; only large unions are reduced.
                    if out.len() > 64 { absorbed(out)? } else { out }
                };
                if out.len() > MAX_LABEL_CUBES {
                    return Err(too_big(whole));
                }
                out
            }
        })
    }
}

/// The cubes without duplicates and without cubes contained in another one (same
/// union, first occurrences kept in order); `None` when more than [`MAX_LABEL_CUBES`]
/// remain. Cubes are visited by increasing number of literals, so a cube can only be
/// contained in one visited before it, and those kept are never dropped later: at most
/// `cubes.len() × MAX_LABEL_CUBES` comparisons.
pub(super) fn absorb(cubes: Vec<Cube>) -> Option<Vec<Cube>> {
    let literals = |c: Cube| (c.pos | c.neg).count_ones();
    let mut order: Vec<usize> = (0..cubes.len()).collect();
    order.sort_by_key(|&i| (literals(cubes[i]), i));
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        let c = cubes[i];
        if !kept.iter().any(|&j| c.implies(cubes[j])) {
            if kept.len() == MAX_LABEL_CUBES {
                return None;
            }
            kept.push(i);
        }
    }
    kept.sort_unstable();
    Some(kept.into_iter().map(|i| cubes[i]).collect())
}

/// The acceptance conditions this reader supports.
pub(super) enum Cond {
    /// `f`: no run accepts.
    Nothing,
    /// A conjunction of `Inf(i)` (empty = `t`: every infinite run accepts).
    Inf(Vec<u64>),
}

impl Ctx<'_> {
    /// Classifies the condition, refusing anything but conjunctions of `Inf`.
    pub(super) fn condition(
        &self,
        a: &RawAutomaton,
        acc: &Acc,
        n: u64,
        whole: Span,
    ) -> PResult<Cond> {
        let refuse = |span: Span, what: String| {
            let named = match &a.acc_name {
                Some((name, _))
                    if !matches!(
                        name.split(' ').next(),
                        Some("Buchi" | "generalized-Buchi" | "all" | "none")
                    ) =>
                {
                    format!("{} acceptance (`acc-name: {name}`)", acc_kind(name))
                }
                _ => what,
            };
            self.err(span, format!("{named} is not supported"))
                .expected(["Büchi or generalised Büchi acceptance: `t`, `f`, or `Inf(i)&…&Inf(j)`"])
                .found(format!("`{}`", self.text[whole.start..whole.end].trim()))
                .hint(
                    "an automaton for φ (what `ltl2tgba -D`, Owl or Rabinizer write) goes to --phi-automaton if deterministic, or is complemented first (`autfilt --complement --ba`); one for ¬φ converts with `autfilt --ba` (same language)",
                )
        };
        match acc {
            Acc::True => Ok(Cond::Inf(Vec::new())),
            Acc::False => Ok(Cond::Nothing),
            Acc::Inf(i, false, s) => {
                if *i >= n {
                    return Err(self
                        .err(*s, format!("acceptance set {i} out of range"))
                        .expected([format!("a set below {n} (`Acceptance: {n} …`)")]));
                }
                Ok(Cond::Inf(vec![*i]))
            }
            Acc::Inf(i, true, s) => Err(refuse(*s, format!("the complemented set `Inf(!{i})`"))),
            Acc::Fin(i, neg, s) => Err(refuse(
                *s,
                format!(
                    "the Fin condition `Fin({}{i})`",
                    if *neg { "!" } else { "" }
                ),
            )),
            Acc::Or(_, _, s) => Err(refuse(*s, "a disjunction of acceptance conditions".into())),
            Acc::And(x, y) => {
                let l = self.condition(a, x, n, whole)?;
                let r = self.condition(a, y, n, whole)?;
                Ok(match (l, r) {
                    (Cond::Nothing, _) | (_, Cond::Nothing) => Cond::Nothing,
                    (Cond::Inf(mut u), Cond::Inf(v)) => {
                        for i in v {
                            if !u.contains(&i) {
                                u.push(i);
                            }
                        }
                        Cond::Inf(u)
                    }
                })
            }
        }
    }
}

/// The family of a named acceptance condition, for messages.
pub(super) fn acc_kind(name: &str) -> &str {
    let first = name.split(' ').next().unwrap_or(name);
    match first {
        "co-Buchi" => "co-Büchi",
        "generalized-co-Buchi" => "generalised co-Büchi",
        "Rabin" | "generalized-Rabin" => "Rabin",
        "Streett" => "Streett",
        "parity" => "parity",
        _ => first,
    }
}

/// A transition-based generalised Büchi automaton: the common intermediate form.
pub(super) struct Tgba {
    pub(super) starts: Vec<u32>,
    /// `edges[q]`: (guard, target, marks as a bit set over the condition's sets, of
    /// any width).
    pub(super) edges: Vec<Vec<(Guard, u32, FixedBitSet)>>,
}

/// Starts the conversion of `a`: a fresh label budget and alias cache, the span of
/// its `HOA:` token, and its APs (checked against `model_aps` when given).
pub(super) fn begin(
    ctx: &Ctx<'_>,
    a: &RawAutomaton,
    model_aps: Option<&[String]>,
) -> PResult<(Span, Vec<(String, Span)>)> {
    ctx.aliases.borrow_mut().clear();
    ctx.work.set(LABEL_WORK);
    let aps = a
        .aps
        .as_ref()
        .map(|(names, _)| names.clone())
        .unwrap_or_default();
    check_model_aps(ctx, &aps, model_aps)?;
    Ok((Span::new(a.start, a.start + 4), aps))
}

/// Adds each state's marks to every edge leaving it (a state mark holds on them).
pub(super) fn marks_onto_edges(t: &mut Tgba, state_marks: &[FixedBitSet]) {
    for (q, es) in t.edges.iter_mut().enumerate() {
        for e in es {
            e.2.union_with(&state_marks[q]);
        }
    }
}

pub(super) fn convert(
    ctx: &Ctx<'_>,
    a: &RawAutomaton,
    model_aps: Option<&[String]>,
) -> PResult<HoaAutomaton> {
    let (header_span, aps) = begin(ctx, a, model_aps)?;
    let n_aps = aps.len() as u64;
    let Some((n_sets, acc, acc_span)) = &a.acceptance else {
        return Err(ctx
            .err(header_span, "missing `Acceptance:` header")
            .expected(["`Acceptance: 1 Inf(0)` or another Büchi condition"]));
    };
    let cond = ctx.condition(a, acc, *n_sets, *acc_span)?;
    let n = state_count(ctx, a, header_span)?;
    let mut starts = Vec::new();
    for &(s, span) in &a.starts {
        let q = in_range(ctx, n, s, span, "initial state")?;
        if !starts.contains(&q) {
            starts.push(q);
        }
    }
    let marks = Marks {
        ctx,
        n_sets: *n_sets,
        cond: Some(&cond),
    };
    let body = read_body(ctx, a, n, n_aps, &marks)?;
    let tgba = Tgba {
        starts,
        edges: body.edges,
    };
    let acceptance_sets = match &cond {
        Cond::Nothing => 0,
        Cond::Inf(s) => s.len(),
    };
    let mut info = Conversion {
        hoa_states: n as usize,
        hoa_edges: body.hoa_edges,
        acceptance_sets,
        transition_based: body.transition_based,
        split: false,
        fresh_initial: false,
    };
    let state_marks = body.state_marks;
    let mut nba = match cond {
        Cond::Nothing => state_based(&tgba, &aps, |_| false),
        Cond::Inf(sets) if !body.transition_based && sets.len() <= 1 => {
            let all = sets.is_empty();
            state_based(&tgba, &aps, |q| all || !state_marks[q].is_clear())
        }
        Cond::Inf(sets) => {
            info.split = true;
            let mut t = tgba;
            marks_onto_edges(&mut t, &state_marks);
            let r = degeneralise(&t, &aps, sets.len());
            if r.1 {
                return Err(ctx
                    .err(header_span, "the state-based automaton would be too large")
                    .expected([format!("at most {MAX_STATES} states")]));
            }
            r.0
        }
    };
    info.fresh_initial = nba.1;
    let out = std::mem::replace(
        &mut nba.0,
        Nba {
            aps: Vec::new(),
            initial: 0,
            accepting: Vec::new(),
            edges: Vec::new(),
        },
    );
    Ok(HoaAutomaton {
        name: a.name.clone(),
        tool: a.tool.clone(),
        nba: out,
        info,
        header: header_span,
    })
}

/// With `model_aps` (the model's label names), refuses an AP of the automaton that is
/// not one of them (the one rule of [`crate::ltl::props`]).
fn check_model_aps(
    ctx: &Ctx<'_>,
    aps: &[(String, Span)],
    model_aps: Option<&[String]>,
) -> PResult<()> {
    let Some(model) = model_aps else {
        return Ok(());
    };
    for (ap, s) in aps {
        if !model.contains(ap) {
            return Err(crate::ltl::props::unknown_proposition(
                ctx.name, ctx.text, *s, ap, model, None,
            ));
        }
    }
    Ok(())
}

/// The number of states: `States:` if given, else one more than the largest state
/// mentioned; at most [`MAX_STATES`].
pub(super) fn state_count(ctx: &Ctx<'_>, a: &RawAutomaton, header_span: Span) -> PResult<u64> {
    let declared = a.states.map(|(n, _)| n);
    let mut max_seen: u64 = 0;
    for (s, _) in &a.starts {
        max_seen = max_seen.max(s + 1);
    }
    for st in &a.body {
        max_seen = max_seen.max(st.id + 1);
        for e in &st.edges {
            max_seen = max_seen.max(e.target + 1);
        }
    }
    let n = declared.unwrap_or(max_seen);
    if n as usize > MAX_STATES {
        let span = a.states.map_or(header_span, |(_, s)| s);
        return Err(ctx
            .err(span, format!("too many states ({n})"))
            .expected([format!("at most {MAX_STATES}")]));
    }
    Ok(n)
}

/// State `q` (a `what`, at `span`) as an index below `n`.
pub(super) fn in_range(ctx: &Ctx<'_>, n: u64, q: u64, span: Span, what: &str) -> PResult<u32> {
    if q < n {
        Ok(q as u32)
    } else {
        Err(ctx
            .err(span, format!("{what} {q} out of range"))
            .expected([format!("a state below {n} (`States: {n}`)")]))
    }
}

/// Acceptance marks to bit sets over the sets the condition uses (`cond`), or over
/// all sets as numbered (`None`).
pub(super) struct Marks<'c, 'a> {
    pub(super) ctx: &'c Ctx<'a>,
    pub(super) n_sets: u64,
    pub(super) cond: Option<&'c Cond>,
}

impl Marks<'_, '_> {
    /// The marks as a bit set (bit `k`: the condition's `k`-th `Inf` set, or set `k`),
    /// as wide as the highest bit it holds.
    fn mask(&self, marks: &[(u64, Span)]) -> PResult<FixedBitSet> {
        let n_sets = self.n_sets;
        let mut m = FixedBitSet::new();
        for &(i, span) in marks {
            if i >= n_sets {
                return Err(self
                    .ctx
                    .err(span, format!("acceptance set {i} out of range"))
                    .expected([format!("a set below {n_sets} (`Acceptance: {n_sets} …`)")]));
            }
            let pos = match self.cond {
                None => Some(i as usize),
                Some(Cond::Inf(sets)) => sets.iter().position(|&x| x == i),
                Some(Cond::Nothing) => None,
            };
            if let Some(pos) = pos {
                m.grow(pos + 1);
                m.insert(pos);
            }
        }
        Ok(m)
    }
}

/// The body read into edges with guards and mark sets.
pub(super) struct Body {
    pub(super) edges: Vec<Vec<(Guard, u32, FixedBitSet)>>,
    pub(super) state_marks: Vec<FixedBitSet>,
    pub(super) transition_based: bool,
    pub(super) hoa_edges: usize,
}

/// Reads every state of the body: its marks, its label or its edges' labels (explicit,
/// from the state label, or implicit: one edge per letter) and its targets.
pub(super) fn read_body(
    ctx: &Ctx<'_>,
    a: &RawAutomaton,
    n: u64,
    n_aps: u64,
    marks: &Marks<'_, '_>,
) -> PResult<Body> {
    let mut defined = vec![false; n as usize];
    let mut labels: HashMap<&str, Vec<Cube>> = HashMap::new();
    let mut body = Body {
        edges: vec![Vec::new(); n as usize],
        state_marks: vec![FixedBitSet::new(); n as usize],
        transition_based: false,
        hoa_edges: 0,
    };
    for st in &a.body {
        let q = in_range(ctx, n, st.id, st.span, "state")?;
        if defined[q as usize] {
            return Err(ctx.err(st.span, format!("state {q} is defined twice")));
        }
        defined[q as usize] = true;
        body.state_marks[q as usize] = marks.mask(&st.marks)?;
        let state_guard = match &st.label {
            Some((l, s)) => Some(ctx.label(l, a, n_aps, *s)?),
            None => None,
        };
        check_edge_labels(ctx, st, state_guard.is_some(), n_aps)?;
        for (i, e) in st.edges.iter().enumerate() {
            body.hoa_edges += 1;
            let t = in_range(ctx, n, e.target, e.target_span, "target state")?;
            let cubes = if let Some((l, s)) = &e.label {
                // The same label text on many edges is expanded once.
                let key = &ctx.text[s.start..s.end];
                match labels.get(key) {
                    Some(c) => Vec::clone(c),
                    None => {
                        let c = ctx.label(l, a, n_aps, *s)?;
                        labels.insert(key, c.clone());
                        c
                    }
                }
            } else if let Some(g) = &state_guard {
                g.clone()
            } else {
                let all = (1u64 << n_aps) - 1;
                vec![Cube {
                    pos: i as u64,
                    neg: !(i as u64) & all,
                }]
            };
            if !e.marks.is_empty() {
                body.transition_based = true;
            }
            let m = marks.mask(&e.marks)?;
            if !cubes.is_empty() {
                body.edges[q as usize].push((Guard { cubes }, t, m));
            }
        }
    }
    Ok(body)
}

/// A state's edges are all labelled or all unlabelled; labelled ones only without a
/// state label; implicit ones (no label at all) one per letter.
fn check_edge_labels(ctx: &Ctx<'_>, st: &RawState, state_label: bool, n_aps: u64) -> PResult<()> {
    let explicit = st.edges.iter().filter(|e| e.label.is_some()).count();
    if explicit != 0 && explicit != st.edges.len() {
        let e = st.edges.iter().find(|e| e.label.is_none()).expect("one");
        return Err(ctx
            .err(e.target_span, "edge without a label among labelled edges")
            .expected(["`[label] target`"]));
    }
    if state_label && explicit != 0 {
        let (_, s) = st.edges[0].label.as_ref().expect("labelled");
        return Err(ctx.err(*s, "edge label on a state that has a state label"));
    }
    let implicit = !state_label && explicit == 0 && !st.edges.is_empty();
    if implicit {
        let want = 1u64.checked_shl(n_aps as u32).filter(|_| n_aps < 16);
        if want != Some(st.edges.len() as u64) {
            let last = st.edges.last().expect("non-empty").target_span;
            return Err(ctx
                .err(
                    Span::new(st.edges[0].target_span.start, last.end),
                    format!(
                        "implicit labels need one edge per letter: {} edges for {n_aps} APs",
                        st.edges.len()
                    ),
                )
                .expected([match want {
                    Some(w) => format!("{w} edges"),
                    None => "explicit labels (too many APs for implicit ones)".into(),
                }]));
        }
    }
    Ok(())
}

pub(super) fn names(aps: &[(String, Span)]) -> Vec<String> {
    aps.iter().map(|(n, _)| n.clone()).collect()
}

/// Gives the automaton one initial state: the only start state, or a fresh
/// non-accepting state (appended last) with the edges of all start states. Returns
/// whether a fresh state was added.
pub(super) fn single_initial(nba: &mut Nba, starts: &[u32]) -> bool {
    if let [s] = starts {
        nba.initial = *s;
        return false;
    }
    let mut out: Vec<(Guard, u32)> = Vec::new();
    for &s in starts {
        for e in &nba.edges[s as usize] {
            if !out.contains(e) {
                out.push(e.clone());
            }
        }
    }
    nba.initial = nba.edges.len() as u32;
    nba.edges.push(out);
    nba.accepting.push(false);
    true
}

/// The state-based reading: same states, `accepting(q)` from the state marks.
pub(super) fn state_based(
    t: &Tgba,
    aps: &[(String, Span)],
    accepting: impl Fn(usize) -> bool,
) -> (Nba, bool) {
    let mut nba = Nba {
        aps: names(aps),
        initial: 0,
        accepting: (0..t.edges.len()).map(accepting).collect(),
        edges: t
            .edges
            .iter()
            .map(|es| es.iter().map(|(g, q, _)| (g.clone(), *q)).collect())
            .collect(),
    };
    let fresh = single_initial(&mut nba, &t.starts);
    (nba, fresh)
}

/// Degeneralisation of a transition-based generalised Büchi automaton with `m` sets
/// into a state-based one: states (q, level, entered through an accepting
/// transition), reachable ones only, numbered breadth-first. The level waits for set
/// `level`; a transition advances it over the sets it carries, and reaching `m` makes
/// the transition accepting and resets the level to 0 (with `m = 0` every transition
/// is accepting). The target of an accepting transition is an accepting state, so
/// det(B,K) counts accepting transitions taken. Returns (automaton, fresh initial
/// state added) and whether the size limit was hit.
pub(super) fn degeneralise(t: &Tgba, aps: &[(String, Span)], m: usize) -> ((Nba, bool), bool) {
    let mut index: HashMap<(u32, u32, bool), u32> = HashMap::new();
    let mut queue: Vec<(u32, u32, bool)> = Vec::new();
    let mut nba = Nba {
        aps: names(aps),
        initial: 0,
        accepting: Vec::new(),
        edges: Vec::new(),
    };
    let mut starts = Vec::new();
    for &s in &t.starts {
        let key = (s, 0, false);
        let id = *index.entry(key).or_insert_with(|| {
            queue.push(key);
            (queue.len() - 1) as u32
        });
        starts.push(id);
    }
    let mut head = 0;
    while head < queue.len() {
        if queue.len() > MAX_STATES {
            return ((nba, false), true);
        }
        let (q, level, flag) = queue[head];
        head += 1;
        let mut out = Vec::new();
        for (g, target, marks) in &t.edges[q as usize] {
            let mut l = level as usize;
            while l < m && marks.contains(l) {
                l += 1;
            }
            let accepting = l == m;
            if accepting {
                l = 0;
            }
            let key = (*target, l as u32, accepting);
            let id = *index.entry(key).or_insert_with(|| {
                queue.push(key);
                (queue.len() - 1) as u32
            });
            out.push((g.clone(), id));
        }
        nba.edges.push(out);
        nba.accepting.push(flag);
    }
    let fresh = single_initial(&mut nba, &starts);
    ((nba, fresh), false)
}
