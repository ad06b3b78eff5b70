//! The formula corpora under formulas/ (literature ones included), for the tests that
//! run over all of them.

/// The corpus files, relative to the crate folder.
pub const FILES: [&str; 6] = [
    "formulas/base.ltl",
    "formulas/paper.ltl",
    "formulas/regressions.ltl",
    "formulas/literature/dac.ltl",
    "formulas/literature/eh.ltl",
    "formulas/literature/sb.ltl",
];
