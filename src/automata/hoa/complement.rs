//! Deterministic automata for φ with any Emerson–Lei acceptance condition (parity,
//! Rabin, Streett, generalised Büchi, co-Büchi, … — whatever `Acceptance:` can state),
//! complemented into a Büchi automaton for ¬φ (`--phi-automaton`).
//!
//! A deterministic automaton D has one run per word, so the word is outside L(D)
//! exactly when that run satisfies ¬α (α the acceptance condition) or does not exist
//! (D is incomplete). ¬α in disjunctive normal form is a disjunction of clauses
//! Fin(F) ∧ Inf(I₁) ∧ … ∧ Inf(Iₘ); the complement B is copy 0 of D without marks, one
//! copy per clause restricted to the edges that avoid F (a run stays there only if it
//! sees F finitely often) with a nondeterministic jump into it from copy 0 on each of
//! those edges, and, for an incomplete D, an accepting sink reached from copy 0 on the missing
//! letters. docs/translation.md ("Automata for φ") gives the size.

use fixedbitset::FixedBitSet;

use super::semantics::{
    Ctx, Marks, Tgba, begin, degeneralise, in_range, marks_onto_edges, names, read_body,
    state_count,
};
use super::syntax::{Acc, PResult, RawAutomaton};
use super::{MAX_STATES, PhiAutomaton, PhiConversion};
use crate::automata::alphabet::partition;
use crate::automata::{Guard, Letter};
use crate::diag::{Diagnostic, Span};

/// A literal over the acceptance sets: `2i` holds on an edge that carries set `i`,
/// `2i + 1` on an edge that does not (`Inf(!i)`, `Fin(!i)`).
pub(super) type Lit = u64;

/// The most clauses the disjunctive normal form of a condition may have.
pub const MAX_CLAUSES: usize = 4096;

/// Fin(every literal of `fin`) ∧ Inf(each literal of `inf`); both sorted, no repeats.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Clause {
    pub(super) fin: Vec<Lit>,
    pub(super) inf: Vec<Lit>,
}

impl Clause {
    /// The conjunction, or `None` when no run can satisfy it: a literal both
    /// finitely and infinitely often, or a set and its complement both finitely often
    /// (every edge has one of the two).
    fn and(&self, other: &Clause) -> Option<Clause> {
        let merge = |a: &[Lit], b: &[Lit]| {
            let mut v: Vec<Lit> = a.iter().chain(b).copied().collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        let c = Clause {
            fin: merge(&self.fin, &other.fin),
            inf: merge(&self.inf, &other.inf),
        };
        let contradicts = c.inf.iter().any(|l| c.fin.binary_search(l).is_ok())
            || c.fin.windows(2).any(|w| w[0] / 2 == w[1] / 2);
        (!contradicts).then_some(c)
    }
    /// Every run satisfying `other` satisfies `self` (fewer requirements).
    fn weaker_than(&self, other: &Clause) -> bool {
        let sub = |a: &[Lit], b: &[Lit]| a.iter().all(|l| b.binary_search(l).is_ok());
        sub(&self.fin, &other.fin) && sub(&self.inf, &other.inf)
    }
}

/// Why a condition has no usable normal form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum DnfError {
    /// `Inf(i)` or `Fin(i)` with `i` not below the declared number of sets.
    OutOfRange(u64, Span),
    /// More than [`MAX_CLAUSES`] clauses.
    TooLarge,
}

/// The clauses without those implied by another one (first occurrences kept).
fn absorb(cs: Vec<Clause>) -> Vec<Clause> {
    let mut out: Vec<Clause> = Vec::new();
    for c in cs {
        if out.iter().any(|d| d.weaker_than(&c)) {
            continue;
        }
        out.retain(|d| !c.weaker_than(d));
        out.push(c);
    }
    out
}

/// The condition (`negate`: its negation) in disjunctive normal form over `n` sets.
pub(super) fn dnf(acc: &Acc, negate: bool, n: u64) -> Result<Vec<Clause>, DnfError> {
    let atom = |i: u64, complemented: bool, span: Span, inf: bool| {
        if i >= n {
            return Err(DnfError::OutOfRange(i, span));
        }
        let lit = 2 * i + u64::from(complemented);
        // ¬Inf(l) = Fin(l), ¬Fin(l) = Inf(l).
        Ok(vec![if inf != negate {
            Clause {
                fin: Vec::new(),
                inf: vec![lit],
            }
        } else {
            Clause {
                fin: vec![lit],
                inf: Vec::new(),
            }
        }])
    };
    let out = match acc {
        Acc::True | Acc::False => {
            if matches!(acc, Acc::True) != negate {
                vec![Clause {
                    fin: Vec::new(),
                    inf: Vec::new(),
                }]
            } else {
                Vec::new()
            }
        }
        Acc::Inf(i, c, s) => atom(*i, *c, *s, true)?,
        Acc::Fin(i, c, s) => atom(*i, *c, *s, false)?,
        Acc::And(x, y) | Acc::Or(x, y, _) => {
            let l = dnf(x, negate, n)?;
            let r = dnf(y, negate, n)?;
            // De Morgan: under negation a conjunction becomes a disjunction.
            let conjunction = matches!(acc, Acc::And(..)) != negate;
            if conjunction {
                if l.len().saturating_mul(r.len()) > MAX_CLAUSES.saturating_mul(64) {
                    return Err(DnfError::TooLarge);
                }
                absorb(
                    l.iter()
                        .flat_map(|a| r.iter().filter_map(|b| a.and(b)))
                        .collect(),
                )
            } else {
                absorb(l.into_iter().chain(r).collect())
            }
        }
    };
    if out.len() > MAX_CLAUSES {
        return Err(DnfError::TooLarge);
    }
    Ok(out)
}

/// Whether literal `l` holds on an edge carrying the sets `marks`.
fn holds(marks: &FixedBitSet, l: Lit) -> bool {
    marks.contains((l / 2) as usize) != (l % 2 == 1)
}

/// Two edges of one state that share a letter but lead to different places: the
/// witness that an automaton is not deterministic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Branching {
    pub(super) state: u32,
    pub(super) letter: Letter,
    pub(super) targets: (u32, u32),
}

/// The first state (in order) with two edges that overlap on a letter and differ in
/// target or marks; `None` for a deterministic automaton.
pub(super) fn branching(d: &Tgba) -> Option<Branching> {
    for (q, es) in d.edges.iter().enumerate() {
        for (i, (g, t, m)) in es.iter().enumerate() {
            for (h, u, n) in &es[i + 1..] {
                if t == u && m == n {
                    continue;
                }
                for &c in &g.cubes {
                    if let Some(x) = h.cubes.iter().find_map(|&e| c.and(e)) {
                        return Some(Branching {
                            state: q as u32,
                            letter: x.pos,
                            targets: (*t, *u),
                        });
                    }
                }
            }
        }
    }
    None
}

/// The letters state `q` of `d` has no edge for (false when `d` is complete there).
fn missing(d: &Tgba, q: usize) -> Guard {
    let gs: Vec<&Guard> = d.edges[q].iter().map(|(g, _, _)| g).collect();
    let cubes = partition(&gs)
        .into_iter()
        .filter(|c| c.guards.is_clear())
        .flat_map(|c| c.cubes)
        .collect();
    Guard { cubes }
}

/// The transition-based generalised Büchi automaton accepting the runs of the
/// deterministic `d` (start `d.starts[0]`) that satisfy one of `clauses`, and with
/// `sink` also every word on which `d` has no run; and its number of sets. A run
/// enters copy `j + 1` on one of that copy's edges (so the first edge in it already
/// counts, as in kobuchi's own translation). Copy 0
/// has states `0..n`, copy `j + 1` of clause `j` states `(j + 1)·n + q`, the sink
/// `(clauses + 1)·n`; unreachable ones have no edges (the degeneralisation visits
/// reachable states only).
pub(super) fn clause_copies(d: &Tgba, clauses: &[Clause], sink: bool) -> (Tgba, usize) {
    let n = d.edges.len();
    let m = clauses
        .iter()
        .map(|c| c.inf.len())
        .max()
        .unwrap_or(0)
        .max(1);
    let all = {
        let mut b = FixedBitSet::with_capacity(m);
        b.insert_range(..);
        b
    };
    let sink_id = ((clauses.len() + 1) * n) as u32;
    // The edge of copy `j + 1` for the edge (marks, target `t`) of D, if it avoids
    // clause j's Fin literals: to (t, j + 1), carrying the sets of the Inf literals
    // it has (and every set beyond the clause's own).
    let copy_edge = |j: usize, t: u32, marks: &FixedBitSet| {
        let c = &clauses[j];
        if c.fin.iter().any(|&l| holds(marks, l)) {
            return None;
        }
        let mut b = all.clone();
        for (k, &l) in c.inf.iter().enumerate() {
            b.set(k, holds(marks, l));
        }
        Some((((j + 1) * n) as u32 + t, b))
    };
    let mut edges: Vec<Vec<(Guard, u32, FixedBitSet)>> = Vec::new();
    for q in 0..n {
        let mut out = Vec::new();
        for (g, t, marks) in &d.edges[q] {
            out.push((g.clone(), *t, FixedBitSet::new()));
            // The jump into copy j is that copy's own edge: a run may jump on any
            // edge that avoids the clause's Fin literals, and eventually all do.
            for j in 0..clauses.len() {
                if let Some((target, b)) = copy_edge(j, *t, marks) {
                    out.push((g.clone(), target, b));
                }
            }
        }
        if sink {
            let g = missing(d, q);
            if !g.is_false() {
                out.push((g, sink_id, FixedBitSet::new()));
            }
        }
        edges.push(out);
    }
    for j in 0..clauses.len() {
        for q in 0..n {
            let out = d.edges[q]
                .iter()
                .filter_map(|(g, t, marks)| {
                    copy_edge(j, *t, marks).map(|(target, b)| (g.clone(), target, b))
                })
                .collect();
            edges.push(out);
        }
    }
    edges.push(if sink {
        vec![(Guard::tt(), sink_id, all)]
    } else {
        Vec::new()
    });
    (
        Tgba {
            starts: d.starts.clone(),
            edges,
        },
        m,
    )
}

/// Reads `a` as a deterministic automaton D for φ: B for ¬φ (its complement) and a
/// Büchi automaton for L(D), both state-based.
pub(super) fn convert_phi(
    ctx: &Ctx<'_>,
    a: &RawAutomaton,
    model_aps: Option<&[String]>,
) -> PResult<PhiAutomaton> {
    let (header_span, aps) = begin(ctx, a, model_aps)?;
    let Some((n_sets, acc, acc_span)) = &a.acceptance else {
        return Err(ctx
            .err(header_span, "missing `Acceptance:` header")
            .expected(["`Acceptance: n …` with any condition over Inf and Fin"]));
    };
    let normal = |negate| {
        dnf(acc, negate, *n_sets).map_err(|e| match e {
            DnfError::OutOfRange(i, s) => ctx
                .err(s, format!("acceptance set {i} out of range"))
                .expected([format!("a set below {n_sets} (`Acceptance: {n_sets} …`)")]),
            DnfError::TooLarge => ctx
                .err(*acc_span, "acceptance condition too large to complement")
                .expected([format!(
                    "at most {MAX_CLAUSES} clauses Fin(…) ∧ Inf(…) ∧ … in the disjunctive normal form of it and of its negation"
                )]),
        })
    };
    let (negated, positive) = (normal(true)?, normal(false)?);
    let n = state_count(ctx, a, header_span)?;
    let start = one_start(ctx, a, n, header_span)?;
    let marks = Marks {
        ctx,
        n_sets: *n_sets,
        cond: None,
    };
    let body = read_body(ctx, a, n, n_aps(&aps), &marks)?;
    let mut d = Tgba {
        starts: vec![start],
        edges: body.edges,
    };
    marks_onto_edges(&mut d, &body.state_marks);
    if let Some(b) = branching(&d) {
        return Err(nondeterministic(ctx, a, &aps, b));
    }
    let completed = (0..d.edges.len()).any(|q| !missing(&d, q).is_false());
    let too_large = || {
        ctx.err(header_span, "the Büchi automaton for ¬φ would be too large")
            .expected([format!("at most {MAX_STATES} states")])
    };
    let (t, m) = clause_copies(&d, &negated, true);
    let ((negation, _), over) = degeneralise(&t, &aps, m);
    if over {
        return Err(too_large());
    }
    let (t, m) = clause_copies(&d, &positive, false);
    let ((positive_nba, _), over) = degeneralise(&t, &aps, m);
    if over {
        return Err(too_large());
    }
    Ok(PhiAutomaton {
        name: a.name.clone(),
        tool: a.tool.clone(),
        negation,
        positive: positive_nba,
        info: PhiConversion {
            hoa_states: n as usize,
            hoa_edges: body.hoa_edges,
            acceptance_sets: *n_sets as usize,
            negated_clauses: negated.len(),
            completed,
        },
        header: header_span,
    })
}

fn n_aps(aps: &[(String, Span)]) -> u64 {
    aps.len() as u64
}

/// The one `Start:` state: none or several is an error (complementing needs one run
/// per word).
fn one_start(ctx: &Ctx<'_>, a: &RawAutomaton, n: u64, header_span: Span) -> PResult<u32> {
    let mut starts: Vec<(u32, Span)> = Vec::new();
    for &(s, span) in &a.starts {
        let q = in_range(ctx, n, s, span, "initial state")?;
        if !starts.iter().any(|&(p, _)| p == q) {
            starts.push((q, span));
        }
    }
    match starts.as_slice() {
        [(q, _)] => Ok(*q),
        [] => Err(ctx
            .err(header_span, "no initial state")
            .expected(["one `Start:` state (a deterministic automaton for φ)"])),
        [_, (_, second), ..] => Err(ctx
            .err(
                *second,
                "a second initial state: the automaton is not deterministic",
            )
            .expected(["one `Start:` state"])
            .hint(DETERMINISM_HINT)),
    }
}

const DETERMINISM_HINT: &str = "complementing by negating the acceptance condition needs one run per word; determinise first (e.g. Spot's `autfilt -D -P` or `ltl2tgba -D -P`), or give a Büchi automaton for ¬φ with --automaton";

/// The located error for two overlapping edges of one state.
fn nondeterministic(
    ctx: &Ctx<'_>,
    a: &RawAutomaton,
    aps: &[(String, Span)],
    b: Branching,
) -> Diagnostic {
    let span = a
        .body
        .iter()
        .find(|st| st.id == u64::from(b.state))
        .map_or(Span::new(a.start, a.start + 4), |st| st.span);
    let letter = crate::ltl::print::letter_text(b.letter, &names(aps));
    let what = if b.targets.0 == b.targets.1 {
        format!("two edges to {} with different marks", b.targets.0)
    } else {
        format!("edges to {} and to {}", b.targets.0, b.targets.1)
    };
    ctx.err(
        span,
        format!(
            "the automaton is not deterministic: state {} has {what} on the letter `{letter}`",
            b.state
        ),
    )
    .expected(["a deterministic automaton for φ (at most one edge per state and letter)"])
    .hint(DETERMINISM_HINT)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lits(c: &Clause) -> (Vec<Lit>, Vec<Lit>) {
        (c.fin.clone(), c.inf.clone())
    }

    #[test]
    fn negated_parity_is_a_chain_of_clauses() {
        // parity max even 3: Inf(2) | (Fin(2) & (Inf(1)... written as Spot writes it:
        // Inf(2) | (Fin(1) & Inf(0)) — no wait, max even 3 is Fin(2) & (Inf(1) | Fin(0))
        // for sets 0..2 shifted; use Spot's "parity max even 3" = Inf(2) | (Fin(1) & Inf(0)).
        let s = Span::new(0, 0);
        let inf = |i| Acc::Inf(i, false, s);
        let fin = |i| Acc::Fin(i, false, s);
        let acc = Acc::Or(
            Box::new(inf(2)),
            Box::new(Acc::And(Box::new(fin(1)), Box::new(inf(0)))),
            s,
        );
        // ¬α = Fin(2) & (Inf(1) | Fin(0)) = Fin(2)&Inf(1) | Fin(2)&Fin(0).
        let neg = dnf(&acc, true, 3).unwrap();
        let got: Vec<_> = neg.iter().map(lits).collect();
        assert_eq!(got, vec![(vec![4], vec![2]), (vec![0, 4], vec![])]);
        let pos = dnf(&acc, false, 3).unwrap();
        let got: Vec<_> = pos.iter().map(lits).collect();
        assert_eq!(got, vec![(vec![], vec![4]), (vec![2], vec![0])]);
        assert_eq!(
            dnf(&inf(3), false, 3),
            Err(DnfError::OutOfRange(3, s)),
            "set 3 of 3"
        );
    }

    #[test]
    fn contradictions_and_absorption() {
        let a = Clause {
            fin: vec![0],
            inf: vec![],
        };
        let b = Clause {
            fin: vec![],
            inf: vec![0],
        };
        assert_eq!(a.and(&b), None, "Fin(0) & Inf(0)");
        let c = Clause {
            fin: vec![1],
            inf: vec![],
        };
        assert_eq!(a.and(&c), None, "Fin(0) & Fin(!0)");
        let ab = Clause {
            fin: vec![0],
            inf: vec![2],
        };
        assert_eq!(absorb(vec![ab.clone(), a.clone()]), vec![a.clone()]);
        assert_eq!(absorb(vec![a.clone(), ab]), vec![a]);
    }
}
