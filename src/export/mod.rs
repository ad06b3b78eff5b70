//! EXPORT stage: every on-disk format (HOA, DOT, PRISM language, PRISM explicit, JSON);
//! reads any upstream type, is read by none. Files are written atomically.

pub(crate) mod automaton_dot;
pub(crate) mod automaton_json;
pub mod build;
pub mod exchange;
pub mod file;
pub mod hoa;
pub mod mdp;
pub mod model_dot;
pub mod prism;
pub mod scheduler;
pub mod translate;
pub mod write;
