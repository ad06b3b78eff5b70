//! Size-table snapshots: written to a file, read back, and compared with a later run
//! (what grew, shrank, broke, was fixed or added).

use serde::{Deserialize, Serialize};

use super::{SizeRow, SizeTable};

/// One measure that changed between two snapshots.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Change {
    /// The formula.
    pub formula: String,
    /// The automaton.
    pub automaton: String,
    /// `states`, `edges`, `acceptance sets`, `det K=… states` or `det K=… minimal`.
    pub measure: String,
    /// Before.
    pub old: usize,
    /// Now.
    pub new: usize,
}

/// What changed between a pinned size table and a new one.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SnapshotDiff {
    /// Measures that grew.
    pub grew: Vec<Change>,
    /// Measures that shrank.
    pub shrank: Vec<Change>,
    /// `formula / automaton` rows that were fine before and are now broken or gone.
    pub broke: Vec<String>,
    /// Rows that were broken before and are fine now.
    pub fixed: Vec<String>,
    /// Rows only in the new table.
    pub added: Vec<String>,
    /// Rows of automata (tools) the new run has no row of at all: not run this time
    /// (e.g. `--compare-snapshot` without that `--tool`), so neither broken nor fine.
    #[serde(default)]
    pub not_run: Vec<String>,
}

impl SnapshotDiff {
    /// Nothing grew, shrank, broke, was fixed or added.
    pub fn is_empty(&self) -> bool {
        self.grew.is_empty()
            && self.shrank.is_empty()
            && self.broke.is_empty()
            && self.fixed.is_empty()
            && self.added.is_empty()
    }
}

impl SizeTable {
    /// The table as pretty JSON (the snapshot file format).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serialisable")
    }
    /// Reads a snapshot written by [`SizeTable::to_json`].
    pub(crate) fn from_json(text: &str) -> Result<SizeTable, String> {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }
}

fn measures(r: &SizeRow) -> Vec<(String, Option<usize>)> {
    let mut m = vec![
        ("states".to_string(), Some(r.states)),
        ("edges".to_string(), Some(r.edges)),
        ("acceptance sets".to_string(), Some(r.acceptance_sets)),
    ];
    for d in &r.det {
        m.push((format!("det K={} states", d.k), d.states));
        m.push((format!("det K={} minimal", d.k), d.minimal));
    }
    m
}

/// Compares a pinned table with a new one, row by row (rows matched by formula and
/// automaton name).
pub fn compare_snapshots(old: &SizeTable, new: &SizeTable) -> SnapshotDiff {
    let key = |r: &SizeRow| format!("{} / {}", r.formula, r.automaton);
    let mut diff = SnapshotDiff::default();
    for o in &old.rows {
        let Some(n) = new
            .rows
            .iter()
            .find(|n| n.formula == o.formula && n.automaton == o.automaton)
        else {
            if !new.rows.iter().any(|n| n.automaton == o.automaton) {
                diff.not_run.push(key(o));
            } else if o.ok {
                diff.broke.push(format!("{} (gone)", key(o)));
            }
            continue;
        };
        match (o.ok, n.ok) {
            (true, false) => diff.broke.push(key(o)),
            (false, true) => diff.fixed.push(key(o)),
            _ => {}
        }
        if !(o.ok && n.ok) {
            continue;
        }
        let nm = measures(n);
        for (name, ov) in measures(o) {
            let nv = nm.iter().find(|(x, _)| *x == name).and_then(|(_, v)| *v);
            if let (Some(a), Some(b)) = (ov, nv) {
                let c = Change {
                    formula: o.formula.clone(),
                    automaton: o.automaton.clone(),
                    measure: name,
                    old: a,
                    new: b,
                };
                if b > a {
                    diff.grew.push(c);
                } else if b < a {
                    diff.shrank.push(c);
                }
            }
        }
    }
    for n in &new.rows {
        if !old
            .rows
            .iter()
            .any(|o| o.formula == n.formula && o.automaton == n.automaton)
        {
            diff.added.push(key(n));
        }
    }
    diff
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crosscheck::DetSize;

    #[test]
    fn snapshot_comparison() {
        let row = |a: &str, states, ok| SizeRow {
            formula: "F a".into(),
            automaton: a.into(),
            states,
            edges: 2,
            acceptance_sets: 1,
            det: vec![DetSize {
                k: 2,
                states: Some(3),
                minimal: Some(3),
            }],
            ok,
        };
        let other = |a: &str| SizeRow {
            formula: "G b".into(),
            ..row(a, 1, true)
        };
        let old = SizeTable {
            rows: vec![
                row("x", 2, true),
                row("y", 2, true),
                row("z", 1, true),
                row("t", 1, true),
            ],
        };
        let new = SizeTable {
            rows: vec![
                row("x", 3, true),
                row("y", 2, false),
                row("w", 1, true),
                other("z"),
            ],
        };
        let d = compare_snapshots(&old, &new);
        assert_eq!(d.grew.len(), 1);
        assert_eq!(d.grew[0].measure, "states");
        assert_eq!(d.broke, vec!["F a / y", "F a / z (gone)"]);
        assert_eq!(d.added, vec!["F a / w", "G b / z"]);
        // No row of t at all: t was not run.
        assert_eq!(d.not_run, vec!["F a / t"]);
        assert!(compare_snapshots(&old, &old).is_empty());
        let back = SizeTable::from_json(&old.to_json()).unwrap();
        assert_eq!(back, old);
    }
}
