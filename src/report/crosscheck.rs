//! `crosscheck` for the CLI: the formula file, the run of
//! [`automata::crosscheck`](crate::automata::crosscheck), and the size-table snapshot
//! written and compared, as library data with text and JSON renderings.

pub use crate::automata::crosscheck::{
    CrosscheckReport, Options, SizeTable, SnapshotDiff, Tool, compare_snapshots, crosscheck,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What `kobuchi crosscheck` asks for.
#[derive(Clone, Debug)]
pub struct Request {
    /// The formulas (Spot syntax), one per check.
    pub formulas: Vec<String>,
    /// The tools besides kobuchi's translation.
    pub tools: Vec<Tool>,
    /// K values, seed, samples.
    pub options: Options,
    /// Write the size table here (`--snapshot`).
    pub snapshot: Option<PathBuf>,
    /// Compare the size table with this pinned one (`--compare-snapshot`).
    pub compare: Option<PathBuf>,
}

/// The result: the report and, with a pinned table, what changed.
#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    /// Everything the checks found.
    pub report: CrosscheckReport,
    /// Changes against the pinned table, if one was given.
    pub snapshot_diff: Option<SnapshotDiff>,
}

impl Outcome {
    /// No check failed and nothing that was fine in the pinned table broke.
    pub fn ok(&self) -> bool {
        self.report.ok()
            && self
                .snapshot_diff
                .as_ref()
                .is_none_or(|d| d.broke.is_empty())
    }
}

/// The formulas of a file: one a line, blank lines and `#` comments skipped.
pub fn formulas_of_file(path: &Path) -> crate::Result<Vec<String>> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::Error::io(path, e))?;
    Ok(text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(String::from)
        .collect())
}

/// Runs the checks, then writes and/or compares the snapshot.
pub fn run(req: &Request) -> crate::Result<Outcome> {
    let pinned = match &req.compare {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| crate::Error::io(p, e))?;
            Some(SizeTable::from_json(&text).map_err(|e| {
                crate::Error::Input(format!("{}: not a crosscheck snapshot: {e}", p.display()))
            })?)
        }
        None => None,
    };
    let report = crosscheck(&req.formulas, &req.tools, &req.options);
    if let Some(p) = &req.snapshot {
        std::fs::write(p, report.sizes.to_json() + "\n").map_err(|e| crate::Error::io(p, e))?;
    }
    let snapshot_diff = pinned.map(|old| compare_snapshots(&old, &report.sizes));
    Ok(Outcome {
        report,
        snapshot_diff,
    })
}

impl super::Render for Outcome {
    /// The report, then the snapshot changes.
    fn text(&self) -> String {
        let mut s = self.report.to_text();
        if let Some(d) = &self.snapshot_diff {
            s.push_str("\nagainst the snapshot:\n");
            s.push_str(&d.to_text());
        }
        s
    }
    fn json(&self) -> String {
        super::json(self)
    }
}
