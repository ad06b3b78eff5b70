//! The `crosscheck` reports ([`crate::crosscheck`]) as text and JSON: the size table,
//! the failures with their words, the det(B,K) differences, and what changed against a
//! pinned snapshot.

use super::Render;
use std::fmt::Write as _;

pub use crate::crosscheck::{
    CrosscheckReport, DetSize, Failure, Options, Outcome, Request, SizeTable, SnapshotDiff, Tool,
    compare_snapshots, crosscheck, formulas_of_file, negation_files, run,
};

/// One line describing failure `f` of the formulas `formulas`, with the word.
pub(crate) fn describe(f: &Failure, formulas: &[String]) -> String {
    {
        let name = |i: &usize| formulas.get(*i).map_or("?", String::as_str);
        let blame = |w: &[String]| {
            if w.is_empty() {
                String::new()
            } else {
                format!(" (wrong: {})", w.join(", "))
            }
        };
        match f {
            Failure::Intersection {
                formula,
                pos,
                neg,
                word,
                wrong,
            } => format!(
                "formula {} `{}`: {pos} and {neg} both accept {}{}",
                formula + 1,
                name(formula),
                word.text,
                blame(wrong)
            ),
            Failure::Inclusion {
                formula,
                left,
                right,
                word,
                wrong,
            } => format!(
                "formula {} `{}`: {left} accepts and {right} rejects {}{}",
                formula + 1,
                name(formula),
                word.text,
                blame(wrong)
            ),
            Failure::Membership {
                formula,
                automaton,
                word,
                expected,
            } => format!(
                "formula {} `{}`: {automaton} {} {} (the formula says otherwise)",
                formula + 1,
                name(formula),
                if *expected { "rejects" } else { "accepts" },
                word.text
            ),
            Failure::Tool {
                formula,
                automaton,
                message,
            } => format!(
                "formula {} `{}`: {automaton}: {message}",
                formula + 1,
                name(formula)
            ),
        }
    }
}

impl Render for CrosscheckReport {
    /// The report as text: size table, failures, det(B,K) differences, skipped checks.
    fn text(&self) -> String {
        let mut s = String::new();
        let ks: Vec<u32> = self
            .sizes
            .rows
            .iter()
            .flat_map(|r| r.det.iter().map(|d| d.k))
            .fold(Vec::new(), |mut v, k| {
                if !v.contains(&k) {
                    v.push(k);
                }
                v
            });
        let mut last = None;
        for row in &self.sizes.rows {
            if last != Some(&row.formula) {
                let _ = writeln!(s, "{}", row.formula);
                let mut head = format!(
                    "  {:<24} {:>7} {:>7} {:>4}",
                    "automaton", "states", "edges", "acc"
                );
                for k in &ks {
                    let _ = write!(head, " {:>15}", format!("det K={k} (min)"));
                }
                let _ = writeln!(s, "{head}");
                last = Some(&row.formula);
            }
            let mut line = format!(
                "  {:<24} {:>7} {:>7} {:>4}",
                row.automaton, row.states, row.edges, row.acceptance_sets
            );
            for k in &ks {
                let cell = match row.det.iter().find(|d| d.k == *k) {
                    Some(DetSize {
                        states: Some(a),
                        minimal: Some(b),
                        ..
                    }) => format!("{a} ({b})"),
                    Some(_) => "limit".into(),
                    None => "-".into(),
                };
                let _ = write!(line, " {cell:>15}");
            }
            if !row.ok {
                line.push_str("  BROKEN");
            }
            let _ = writeln!(s, "{line}");
        }
        let _ = writeln!(
            s,
            "\n{} formulas, {} product checks, {} failures, {} det(B,K) differences, {} skipped",
            self.formulas.len(),
            self.product_checks,
            self.failures.len(),
            self.det_differences.len(),
            self.skipped.len()
        );
        for f in &self.failures {
            let _ = writeln!(s, "FAIL {}", describe(f, &self.formulas));
        }
        for d in &self.det_differences {
            let _ = writeln!(
                s,
                "det(B,{}) differs on formula {}: det({}) accepts and det({}) rejects {}",
                d.k,
                d.formula + 1,
                d.accepts,
                d.rejects,
                d.word.text
            );
        }
        for x in &self.skipped {
            let _ = writeln!(s, "skipped: {x}");
        }
        s
    }
    fn json(&self) -> String {
        super::json(self)
    }
}

impl Render for SnapshotDiff {
    /// One line per change.
    fn text(&self) -> String {
        let mut s = String::new();
        for (what, list) in [("grew", &self.grew), ("shrank", &self.shrank)] {
            for c in list {
                let _ = writeln!(
                    s,
                    "{what}: {} / {}: {} {} -> {}",
                    c.formula, c.automaton, c.measure, c.old, c.new
                );
            }
        }
        for (what, list) in [
            ("broke", &self.broke),
            ("fixed", &self.fixed),
            ("added", &self.added),
            ("not run", &self.not_run),
        ] {
            for x in list {
                let _ = writeln!(s, "{what}: {x}");
            }
        }
        if s.is_empty() {
            s.push_str("no change\n");
        }
        s
    }
    fn json(&self) -> String {
        super::json(self)
    }
}

impl Render for Outcome {
    /// The report, then the snapshot changes.
    fn text(&self) -> String {
        let mut s = self.report.text();
        if let Some(d) = &self.snapshot_diff {
            s.push_str("\nagainst the snapshot:\n");
            s.push_str(&d.text());
        }
        s
    }
    fn json(&self) -> String {
        super::json(self)
    }
}
