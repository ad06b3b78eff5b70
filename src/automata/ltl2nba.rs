//! LTL → state-based Büchi automaton, by the route of LTL2BA (Gastin & Oddoux, "Fast LTL
//! to Büchi automata translation", CAV 2001): negation normal form → very weak
//! alternating automaton ([`vwaa`]) → transition-based generalised Büchi automaton
//! ([`gba`]) → state-based Büchi automaton by levels ([`degen`]), then simulation-based
//! reductions ([`reduce`]). Guards stay cubes / DNFs throughout; no letter is enumerated.
//! See docs/translation.md.

pub mod degen;
pub mod gba;
pub mod guards;
pub mod reduce;
pub mod rewrite;
pub mod vwaa;

use super::nba::Nba;
use crate::ltl::Formula;

/// A state-based Büchi automaton accepting exactly the words satisfying `f`.
pub fn ltl_to_nba(f: &Formula) -> Nba {
    let ltl = crate::ltl::simplify::simplify(&crate::ltl::nnf::nnf(&f.ltl));
    let ltl = rewrite::rewrite(&ltl);
    let v = vwaa::build(&ltl);
    let g = gba::build(&v);
    // A small portfolio of degeneralisation choices; keep the smallest result.
    let mut best: Option<Nba> = None;
    for entry in [degen::Entry::Top, degen::Entry::Bottom] {
        for reverse in [false, true] {
            let b = degen::degeneralise(&g, &f.aps, degen::Options { entry, reverse });
            let b = reduce::reduce(&b);
            let better = best
                .as_ref()
                .is_none_or(|a| (b.num_states(), b.num_edges()) < (a.num_states(), a.num_edges()));
            if better {
                best = Some(b);
            }
            if g.num_sets < 2 {
                break;
            }
        }
    }
    best.expect("at least one candidate")
}

/// The Büchi automaton B of ¬φ that det(B,K) is built from.
pub fn translate_negation(phi: &Formula) -> Nba {
    ltl_to_nba(&phi.negated())
}
