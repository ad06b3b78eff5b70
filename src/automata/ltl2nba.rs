//! LTL → state-based Büchi automaton, by the route of LTL2BA (Gastin & Oddoux, "Fast LTL
//! to Büchi automata translation", CAV 2001): negation normal form → very weak
//! alternating automaton ([`vwaa`]) → transition-based generalised Büchi automaton
//! ([`gba`]) → state-based Büchi automaton by levels ([`degen`]), then simulation-based
//! reductions ([`reduce`]). Guards stay cubes / DNFs throughout; no letter is enumerated.
//! See docs/translation.md.

pub mod containment;
pub mod degen;
pub mod gba;
pub mod guards;
pub mod reduce;
pub mod rewrite;
pub mod tgba_reduce;
pub mod vwaa;

use super::nba::Nba;
use crate::ltl::Formula;

/// A state-based Büchi automaton accepting exactly the words satisfying `f`.
///
/// Propositions are bits of a `u64` letter, so `f.aps` must have at most 64 entries.
pub fn ltl_to_nba(f: &Formula) -> Nba {
    let plain = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(&f.ltl));
    let rewritten = containment::simplify(&rewrite::rewrite(&plain));
    from_nnf(&rewritten, &f.aps)
}

fn smaller(a: &Nba, b: &Nba) -> bool {
    (a.num_states(), a.num_edges()) < (b.num_states(), b.num_edges())
}

/// VWAA → TGBA → reduced TGBA → state-based BA for an NNF formula, keeping the smallest
/// of a few degeneralisation choices.
fn from_nnf(ltl: &crate::ltl::Ltl, aps: &[String]) -> Nba {
    let v = vwaa::build(ltl);
    let g = tgba_reduce::reduce(&gba::build(&v));
    let mut best: Option<Nba> = None;
    for entry in [degen::Entry::Top, degen::Entry::Bottom] {
        for reverse in [false, true] {
            if reverse && g.num_sets < 2 {
                continue;
            }
            let b = degen::degeneralise(&g, aps, degen::Options { entry, reverse });
            let b = reduce::reduce(&b);
            if best.as_ref().is_none_or(|a| smaller(&b, a)) {
                best = Some(b);
            }
        }
    }
    best.expect("at least one candidate")
}

/// The Büchi automaton B of ¬φ that det(B,K) is built from.
pub fn translate_negation(phi: &Formula) -> Nba {
    ltl_to_nba(&phi.negated())
}
