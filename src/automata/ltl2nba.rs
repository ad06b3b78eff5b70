//! LTL → state-based Büchi automaton, by the route of LTL2BA (Gastin & Oddoux, "Fast LTL
//! to Büchi automata translation", CAV 2001): negation normal form → very weak
//! alternating automaton ([`vwaa`]) → transition-based generalised Büchi automaton
//! ([`gba`]) → state-based Büchi automaton by levels ([`degen`]), then simulation-based
//! reductions ([`reduce`]). Guards stay cubes / DNFs throughout; no letter is enumerated.
//! See docs/translation.md.

pub(crate) mod containment;
pub mod degen;
pub mod gba;
pub mod guards;
pub mod reduce;
pub(crate) mod rewrite;
pub mod tgba_reduce;
pub(crate) mod vwaa;

use super::nba::Nba;
use crate::ltl::Formula;

/// The most propositions a formula may have: a letter is a `u64` bitmask.
pub use crate::ltl::MAX_APS;

/// [`ltl_to_nba`] for input that has not been checked: an input error (exit code 2)
/// when `f` has more than [`MAX_APS`] propositions.
pub(crate) fn try_ltl_to_nba(f: &Formula) -> crate::Result<Nba> {
    check_aps(f)?;
    Ok(ltl_to_nba(f))
}

/// [`translate_negation`] for unchecked input; see [`try_ltl_to_nba`].
pub fn try_translate_negation(phi: &Formula) -> crate::Result<Nba> {
    check_aps(phi)?;
    Ok(translate_negation(phi))
}

fn check_aps(f: &Formula) -> crate::Result<()> {
    if f.aps.len() > MAX_APS {
        return Err(crate::Error::Input(format!(
            "the formula has {} atomic propositions; at most {MAX_APS} are supported",
            f.aps.len()
        )));
    }
    Ok(())
}

/// A state-based Büchi automaton accepting exactly the words satisfying `f`.
///
/// Propositions are bits of a `u64` letter: `f` must have at most [`MAX_APS`] of them
/// (panics otherwise; use [`try_ltl_to_nba`] on unchecked input).
pub fn ltl_to_nba(f: &Formula) -> Nba {
    assert!(
        f.aps.len() <= MAX_APS,
        "at most {MAX_APS} propositions (got {}); use try_ltl_to_nba",
        f.aps.len()
    );
    // Our passes after the front end's simplifier, and without it: either can give the
    // smaller automaton (its rules and ours pick different normal forms).
    let nnf = crate::ltl::nnf::nnf(&f.ltl);
    let ours = |g: &crate::ltl::Ltl| containment::simplify(&rewrite::rewrite(g));
    let a = ours(&crate::ltl::simplify::simplify(&nnf));
    let b = ours(&nnf);
    let mut best = from_nnf(&a, &f.aps);
    if b != a {
        let other = from_nnf(&b, &f.aps);
        if smaller(&other, &best) {
            best = other;
        }
    }
    best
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
