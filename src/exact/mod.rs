//! EXACT ANALYSIS stage: on a known product, the winning region W and pairs W_p
//! (greatest fixpoint), maximal satisfaction probabilities with an attaining policy
//! (LP and a sound iterative method), and the minimal discounted dwell-time risk
//! inside W. Depends on `product` and `smdp`. Owner: exact analysis.

pub mod analysis;
pub mod evaluate;
pub(crate) mod explain;
pub(crate) mod graph;
pub mod mec;
pub mod reach;
pub mod risk;
pub mod shield;
pub mod sweep;
pub(crate) mod visits;
pub mod winning;
