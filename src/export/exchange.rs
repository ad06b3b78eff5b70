//! The exchange-format writers an export is written with: Storm's DRN and UMB (the
//! writers of `formats`), and PRISM's explicit files (the writer of
//! `formats::explicit`, given the PRISM form of an induced chain).

pub use crate::formats::drn::to_drn;
pub use crate::formats::umb::to_umb;
use crate::smdp::explicit::{ExplicitModel, ModelType};

/// `m` as PRISM's explicit files (the writer of `formats::explicit`), as (extension,
/// contents). A DTMC (induced chain) has one choice per state: its choice rewards are
/// written as state rewards (`.srew`) and its `.tra` has no action column; an MDP's
/// choice rewards are transition rewards (`.trew`: every successor of a choice carries
/// the choice's reward, so the expected transition reward is the choice reward).
pub fn to_explicit(m: &ExplicitModel) -> crate::Result<Vec<(String, String)>> {
    if m.model_type != ModelType::Dtmc {
        return crate::formats::explicit::to_explicit(m);
    }
    let mut x = m.clone();
    x.choice_label.iter_mut().for_each(|l| *l = None);
    for r in &mut x.rewards {
        if let Some(per_choice) = r.action.take() {
            let per_state = x
                .choice_start
                .windows(2)
                .map(|w| per_choice[w[0] as usize..w[1] as usize].iter().sum())
                .collect();
            r.state = Some(per_state);
        }
    }
    crate::formats::explicit::to_explicit(&x)
}
