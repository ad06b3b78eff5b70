//! EXPORT stage: every on-disk format (HOA, DOT, PRISM language, PRISM explicit, JSON);
//! reads any upstream type, is read by none. Files are written atomically.

pub mod write;
