//! REPORT stage: the results of `check` and `learn` as library data (serde types with
//! stable field names) and their text renderings; the validation report lives with the
//! comparison it summarises ([`crate::compare::report`]). The CLI only chooses a
//! rendering and writes it.

pub mod check;
pub mod crosscheck;
pub mod demo;
pub mod evaluate;
pub mod learn;
pub mod policy;
