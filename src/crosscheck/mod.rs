//! CROSSCHECK stage: ltlcross-style regression checks of Büchi automata for φ and ¬φ: kobuchi's own
//! translation beside automata from HOA files or from any translator run through a
//! command template (`CMD %f > %O`).
//!
//! Checks per formula (every counterexample is a lasso word, re-checked by running
//! both automata on it and classified by evaluating φ on it directly):
//! - every pair A(φ), B(¬φ): L(A) ∩ L(B) = ∅ (Büchi product with a flag);
//! - every pair X, Y for the same formula: L(X) ⊆ L(Y) up to det(Y,K) (the product
//!   X × det(Y,K) is empty: det(Y,K) accepts only words Y rejects, so a lasso found is
//!   a word of X missing from Y; sound, complete for words on which Y's runs visit
//!   accepting states at most K times);
//! - on sampled lassos: every automaton agrees with the direct LTL evaluator;
//! - for automata for ¬φ and every K given: det(B,K) on the sampled lassos. Differences
//!   are reported, not failures: det(B,K) depends on B, not only on L(B).
//!
//! A size table per formula (states, edges, acceptance sets, det(B,K) per K) renders as
//! text or JSON and can be pinned as a snapshot and compared with a later run.
//!
//! The products' emptiness checks are automata computations
//! ([`crate::automata::witness`]); this stage runs the translators ([`tools`]), drives
//! the checks per formula and keeps the size snapshots ([`snapshot`]). It comes after
//! `compare` in the data flow, as the other comparison of kobuchi with a reference;
//! the report stage (`report::crosscheck`) renders its results.

pub mod snapshot;
pub mod tools;

use std::path::{Path, PathBuf};
use std::time::Duration;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::automata::Letter;
use crate::automata::counting::try_determinise;
use crate::automata::dkcba::Dkcba;
use crate::automata::minimise::minimise;
use crate::automata::nba::Nba;
use crate::automata::pipeline::nba_of_negation;
use crate::automata::witness::{
    MAX_PRODUCT_STATES, TooLarge, align, intersection_witness, safety_witness,
};
use crate::ltl::Formula;
use crate::ltl::eval::{Lasso, eval};
use crate::ltl::parse::parse;
use crate::ltl::random::random_lasso;

pub use snapshot::{Change, SnapshotDiff, compare_snapshots};
pub use tools::{run_template, shell_quote};

/// A source of automata besides kobuchi's own translation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Tool {
    /// A shell command template run with `sh -c`: `%f` is replaced by the formula in
    /// Spot syntax (single-quoted for the shell), `%O` by an output file to write HOA
    /// to (without `%O`, HOA is read from standard output). Run for φ and for ¬φ.
    Command {
        /// Name used in reports.
        name: String,
        /// The template.
        template: String,
        /// Time allowed per run.
        timeout: Duration,
    },
    /// HOA files for φ and/or ¬φ; `%i` in a path is replaced by the formula's 1-based
    /// index in the list.
    Hoa {
        /// Name used in reports.
        name: String,
        /// File with an automaton for φ.
        phi: Option<String>,
        /// File with an automaton for ¬φ.
        neg: Option<String>,
    },
}

impl Tool {
    /// A command tool from `{name}template` or a bare template (named by its first
    /// word), with the given timeout.
    pub fn command(spec: &str, timeout: Duration) -> Tool {
        let (name, template) = match spec.strip_prefix('{').and_then(|r| r.split_once('}')) {
            Some((n, t)) => (n.to_string(), t.trim_start().to_string()),
            None => (
                spec.split_whitespace().next().unwrap_or("tool").to_string(),
                spec.to_string(),
            ),
        };
        Tool::Command {
            name,
            template,
            timeout,
        }
    }
    /// The tool's name.
    pub fn name(&self) -> &str {
        match self {
            Tool::Command { name, .. } | Tool::Hoa { name, .. } => name,
        }
    }
}

/// (source name, HOA text) of one automaton a tool gave, or why there is none.
type Fetched = Result<(String, String), String>;

/// The name of kobuchi's own translation in reports.
pub(crate) const KOBUCHI: &str = "kobuchi";

/// Options of a cross-check run.
#[derive(Clone, Debug)]
pub struct Options {
    /// K values for det(B,K) sizes and the det(B,K) comparison.
    pub ks: Vec<u32>,
    /// Seed of the sampled lassos.
    pub seed: u64,
    /// Number of sampled lassos per formula.
    pub samples: usize,
    /// K of the inclusion checks X × det(Y,K).
    pub inclusion_k: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            ks: vec![2],
            seed: 1,
            samples: 200,
            inclusion_k: 2,
        }
    }
}

/// An automaton under test.
#[derive(Clone, Debug)]
struct Entry {
    /// `tool(φ)` or `tool(!φ)`.
    name: String,
    negated: bool,
    nba: Nba,
    acceptance_sets: usize,
}

/// A lasso word in Spot's syntax (`a&!b; cycle{!a&b}`) and as letters.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Word {
    /// Spot's word syntax over the formula's propositions.
    pub text: String,
    /// Prefix letters (bit i = proposition i of `aps`).
    pub prefix: Vec<Letter>,
    /// Cycle letters.
    pub cycle: Vec<Letter>,
}

/// A check that failed: some automaton has a wrong language.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Failure {
    /// Both automata accept `word`, but one is for φ and the other for ¬φ.
    Intersection {
        /// Formula index (0-based).
        formula: usize,
        /// The automaton for φ.
        pos: String,
        /// The automaton for ¬φ.
        neg: String,
        /// A word both accept.
        word: Word,
        /// Which of them is wrong on the word, by direct evaluation of φ.
        wrong: Vec<String>,
    },
    /// `left` accepts `word`, `right` (same formula) rejects it.
    Inclusion {
        /// Formula index.
        formula: usize,
        /// Accepts the word.
        left: String,
        /// Rejects it.
        right: String,
        /// The word.
        word: Word,
        /// Which of them is wrong on the word.
        wrong: Vec<String>,
    },
    /// The automaton disagrees with the direct evaluation of φ on a sampled lasso.
    Membership {
        /// Formula index.
        formula: usize,
        /// The automaton.
        automaton: String,
        /// The word.
        word: Word,
        /// Whether the automaton should accept it.
        expected: bool,
    },
    /// A tool failed, timed out or gave a bad automaton.
    Tool {
        /// Formula index.
        formula: usize,
        /// The automaton that could not be had.
        automaton: String,
        /// What went wrong.
        message: String,
    },
}

/// Two automata for ¬φ whose det(B,K) differ on a word (allowed: B matters).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DetDifference {
    /// Formula index.
    pub formula: usize,
    /// The bound.
    pub k: u32,
    /// det of this automaton accepts the word.
    pub accepts: String,
    /// det of this one rejects it.
    pub rejects: String,
    /// The word.
    pub word: Word,
}

/// det(B,K)'s size for one K.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DetSize {
    /// The bound.
    pub k: u32,
    /// States as built (sink included); `None` when a limit was hit.
    pub states: Option<usize>,
    /// States of the minimal det(B,K).
    pub minimal: Option<usize>,
}

/// One automaton's sizes.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SizeRow {
    /// The formula as given.
    pub formula: String,
    /// `tool(φ)` or `tool(!φ)`.
    pub automaton: String,
    /// States of the state-based Büchi automaton.
    pub states: usize,
    /// Its edges.
    pub edges: usize,
    /// Acceptance sets of the automaton as given (before degeneralisation).
    pub acceptance_sets: usize,
    /// det(B,K) per K (automata for ¬φ only).
    pub det: Vec<DetSize>,
    /// No failure involves this automaton.
    pub ok: bool,
}

/// The size table of a run (what `--snapshot` writes).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SizeTable {
    /// One row per (formula, automaton), in formula then automaton order.
    pub rows: Vec<SizeRow>,
}

/// Everything a cross-check run found.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct CrosscheckReport {
    /// The formulas, in order.
    pub formulas: Vec<String>,
    /// Checks that failed.
    pub failures: Vec<Failure>,
    /// det(B,K) differences between automata for ¬φ (informative).
    pub det_differences: Vec<DetDifference>,
    /// Checks skipped because of a size limit, with the reason.
    pub skipped: Vec<String>,
    /// Number of emptiness and inclusion checks done.
    pub product_checks: usize,
    /// Sizes.
    pub sizes: SizeTable,
}

fn word(w: &Lasso, aps: &[String]) -> Word {
    Word {
        text: crate::ltl::print::lasso_text(w, aps),
        prefix: w.prefix.clone(),
        cycle: w.cycle.clone(),
    }
}

/// Cross-checks kobuchi's translation and `tools` on every formula (Spot syntax).
pub fn crosscheck(formulas: &[String], tools: &[Tool], opts: &Options) -> CrosscheckReport {
    let mut report = CrosscheckReport {
        formulas: formulas.to_vec(),
        ..CrosscheckReport::default()
    };
    for (i, text) in formulas.iter().enumerate() {
        check_formula(i, text, tools, opts, &mut report);
    }
    report
}

/// The library entry point of the brief: [`crosscheck`] with `ks`, `seed` and the
/// other options at their defaults.
pub fn crosscheck_with(
    formulas: &[String],
    tools: &[Tool],
    ks: &[u32],
    seed: u64,
) -> CrosscheckReport {
    crosscheck(
        formulas,
        tools,
        &Options {
            ks: ks.to_vec(),
            seed,
            ..Options::default()
        },
    )
}

/// All checks of formula `i` (`text`), in order: translations, products, samples,
/// sizes; failures and rows go into `r`.
fn check_formula(i: usize, text: &str, tools: &[Tool], opts: &Options, r: &mut CrosscheckReport) {
    let phi = match parse(text) {
        Ok(f) => f,
        Err(d) => {
            r.failures.push(Failure::Tool {
                formula: i,
                automaton: "formula".into(),
                message: d.to_string(),
            });
            return;
        }
    };
    let mut entries = translations(i, &phi, tools, &mut r.failures);
    let aps = common_aps(&phi, &entries);
    if aps.len() > 64 {
        r.skipped
            .push(format!("formula {}: more than 64 propositions", i + 1));
        return;
    }
    for e in &mut entries {
        e.nba = align(&e.nba, &aps);
    }
    let start_failures = r.failures.len();
    let c = Checks {
        i,
        phi: &phi,
        aps: &aps,
        entries: &entries,
    };
    c.intersections(r);
    c.inclusions(opts.inclusion_k, r);
    let samples = sample_lassos(opts, i, aps.len());
    c.memberships(&samples, r);
    let (mut rows, det_by_k) = c.size_rows(text, &opts.ks);
    c.det_differences(&opts.ks, &det_by_k, &samples, r);
    mark_broken_rows(text, &r.failures[start_failures..], &mut rows);
    r.sizes.rows.extend(rows);
}

/// kobuchi's automata for φ and ¬φ, then each tool's; failures for those that fail.
fn translations(
    i: usize,
    phi: &Formula,
    tools: &[Tool],
    failures: &mut Vec<Failure>,
) -> Vec<Entry> {
    let mut entries = Vec::new();
    for (negated, f) in [(false, phi.negated()), (true, phi.clone())] {
        let name = format!("{KOBUCHI}({})", if negated { "!φ" } else { "φ" });
        match nba_of_negation(&f) {
            Ok(nba) => entries.push(Entry {
                name,
                negated,
                nba,
                acceptance_sets: 1,
            }),
            Err(e) => failures.push(Failure::Tool {
                formula: i,
                automaton: name,
                message: e.to_string(),
            }),
        }
    }
    for t in tools {
        tools::tool_automata(t, i, phi, &mut entries, failures);
    }
    entries
}

/// One proposition list for all: φ's, then any the automata add.
fn common_aps(phi: &Formula, entries: &[Entry]) -> Vec<String> {
    let mut aps = phi.aps.clone();
    for e in entries {
        for a in &e.nba.aps {
            if !aps.contains(a) {
                aps.push(a.clone());
            }
        }
    }
    aps
}

/// The sampled lassos of formula `i` (seeded from the options' seed and `i`).
fn sample_lassos(opts: &Options, i: usize, num_aps: usize) -> Vec<Lasso> {
    let mut rng =
        ChaCha8Rng::seed_from_u64(opts.seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    (0..opts.samples)
        .map(|_| random_lasso(&mut rng, num_aps as u32, 5, 5))
        .collect()
}

/// The automata of one formula, on one proposition list, and the checks among them.
struct Checks<'a> {
    i: usize,
    phi: &'a Formula,
    aps: &'a [String],
    entries: &'a [Entry],
}

impl Checks<'_> {
    /// Whether `w` satisfies φ (the direct evaluator).
    fn truth(&self, w: &Lasso) -> bool {
        eval(&self.phi.ltl, w)
    }

    /// The automata of `es` that disagree with the evaluator on `w`.
    fn wrong_on(&self, w: &Lasso, es: &[&Entry]) -> Vec<String> {
        let t = self.truth(w);
        es.iter()
            .filter(|e| e.nba.accepts(w) != (t != e.negated))
            .map(|e| e.name.clone())
            .collect()
    }

    /// Emptiness of every A(φ) × B(¬φ).
    fn intersections(&self, r: &mut CrosscheckReport) {
        let (i, entries) = (self.i, self.entries);
        for a in entries.iter().filter(|e| !e.negated) {
            for b in entries.iter().filter(|e| e.negated) {
                r.product_checks += 1;
                match intersection_witness(&a.nba, &b.nba) {
                    Ok(Some(w)) => r.failures.push(Failure::Intersection {
                        formula: i,
                        pos: a.name.clone(),
                        neg: b.name.clone(),
                        word: word(&w, self.aps),
                        wrong: self.wrong_on(&w, &[a, b]),
                    }),
                    Ok(None) => {}
                    Err(TooLarge) => r.skipped.push(format!(
                        "formula {}: {} × {} exceeds {MAX_PRODUCT_STATES} states",
                        i + 1,
                        a.name,
                        b.name
                    )),
                }
            }
        }
    }

    /// Inclusion up to det(Y, K) for every ordered pair of the same polarity.
    fn inclusions(&self, k: u32, r: &mut CrosscheckReport) {
        let (i, entries) = (self.i, self.entries);
        let dets: Vec<Option<Dkcba>> = entries
            .iter()
            .map(|e| try_determinise(&e.nba, k).ok().map(|d| minimise(&d)))
            .collect();
        for (x, ex) in entries.iter().enumerate() {
            for (y, ey) in entries.iter().enumerate() {
                if x == y || ex.negated != ey.negated {
                    continue;
                }
                let Some(d) = &dets[y] else {
                    r.skipped.push(format!(
                        "formula {}: det({}, {k}) exceeds the limits",
                        i + 1,
                        ey.name,
                    ));
                    continue;
                };
                r.product_checks += 1;
                match safety_witness(&ex.nba, d) {
                    Ok(Some(w)) => r.failures.push(Failure::Inclusion {
                        formula: i,
                        left: ex.name.clone(),
                        right: ey.name.clone(),
                        word: word(&w, self.aps),
                        wrong: self.wrong_on(&w, &[ex, ey]),
                    }),
                    Ok(None) => {}
                    Err(TooLarge) => r.skipped.push(format!(
                        "formula {}: {} × det({}) exceeds {MAX_PRODUCT_STATES} states",
                        i + 1,
                        ex.name,
                        ey.name
                    )),
                }
            }
        }
    }

    /// Every automaton against the direct evaluator on the sampled lassos.
    fn memberships(&self, samples: &[Lasso], r: &mut CrosscheckReport) {
        for e in self.entries {
            if let Some(w) = samples
                .iter()
                .find(|w| e.nba.accepts(w) != (self.truth(w) != e.negated))
            {
                r.failures.push(Failure::Membership {
                    formula: self.i,
                    automaton: e.name.clone(),
                    word: word(w, self.aps),
                    expected: self.truth(w) != e.negated,
                });
            }
        }
    }

    /// The size rows, and det(B,K) (minimal) per K of each automaton for ¬φ.
    fn size_rows(&self, text: &str, ks: &[u32]) -> (Vec<SizeRow>, Vec<Vec<Option<Dkcba>>>) {
        let mut rows: Vec<SizeRow> = Vec::new();
        let mut det_by_k: Vec<Vec<Option<Dkcba>>> = Vec::new();
        for e in self.entries {
            let mut det = Vec::new();
            let mut built = Vec::new();
            if e.negated {
                for &k in ks {
                    let d = try_determinise(&e.nba, k).ok();
                    let m = d.as_ref().map(minimise);
                    det.push(DetSize {
                        k,
                        states: d.as_ref().map(Dkcba::num_states),
                        minimal: m.as_ref().map(Dkcba::num_states),
                    });
                    built.push(m);
                }
            }
            det_by_k.push(built);
            rows.push(SizeRow {
                formula: text.to_string(),
                automaton: e.name.clone(),
                states: e.nba.num_states(),
                edges: e.nba.num_edges(),
                acceptance_sets: e.acceptance_sets,
                det,
                ok: true,
            });
        }
        (rows, det_by_k)
    }

    /// det(B,K) of every two automata for ¬φ on the samples (differences, not failures).
    fn det_differences(
        &self,
        ks: &[u32],
        det_by_k: &[Vec<Option<Dkcba>>],
        samples: &[Lasso],
        r: &mut CrosscheckReport,
    ) {
        let entries = self.entries;
        let negs: Vec<usize> = (0..entries.len()).filter(|&j| entries[j].negated).collect();
        for (ki, &k) in ks.iter().enumerate() {
            for (n, &x) in negs.iter().enumerate() {
                for &y in &negs[n + 1..] {
                    let (Some(dx), Some(dy)) = (&det_by_k[x][ki], &det_by_k[y][ki]) else {
                        continue;
                    };
                    if let Some(w) = samples.iter().find(|w| dx.accepts(w) != dy.accepts(w)) {
                        let (acc, rej) = if dx.accepts(w) { (x, y) } else { (y, x) };
                        r.det_differences.push(DetDifference {
                            formula: self.i,
                            k,
                            accepts: entries[acc].name.clone(),
                            rejects: entries[rej].name.clone(),
                            word: word(w, self.aps),
                        });
                    }
                }
            }
        }
    }
}

/// Marks the rows of automata named in `failures` (this formula's) broken, and adds a
/// broken row for a tool that failed and has none, so snapshots see it.
fn mark_broken_rows(text: &str, failures: &[Failure], rows: &mut Vec<SizeRow>) {
    for f in failures {
        let named: Vec<&String> = match f {
            Failure::Intersection { wrong, .. } | Failure::Inclusion { wrong, .. } => {
                wrong.iter().collect()
            }
            Failure::Membership { automaton, .. } | Failure::Tool { automaton, .. } => {
                vec![automaton]
            }
        };
        for row in rows.iter_mut() {
            if named.contains(&&row.automaton) {
                row.ok = false;
            }
        }
    }
    for f in failures {
        if let Failure::Tool { automaton, .. } = f
            && !rows.iter().any(|x| &x.automaton == automaton)
        {
            rows.push(SizeRow {
                formula: text.to_string(),
                automaton: automaton.clone(),
                states: 0,
                edges: 0,
                acceptance_sets: 0,
                det: Vec::new(),
                ok: false,
            });
        }
    }
}

impl CrosscheckReport {
    /// Whether no check failed.
    pub fn ok(&self) -> bool {
        self.failures.is_empty()
    }
}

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

    /// [`Outcome::ok`] as a result: the failure `kobuchi crosscheck` exits with
    /// (failed checks, broken pinned rows).
    pub fn verdict(&self) -> crate::Result<()> {
        if self.ok() {
            return Ok(());
        }
        let broke = match &self.snapshot_diff {
            Some(d) if !d.broke.is_empty() => format!(", {} rows broke", d.broke.len()),
            _ => String::new(),
        };
        Err(crate::Error::Failed(format!(
            "crosscheck: {} failed checks{broke}",
            self.report.failures.len()
        )))
    }
}

/// The HOA files for ¬φ of `--neg-automaton` as tools `hoa1`, `hoa2`, … (a path may
/// hold `%i`, the formula number).
pub fn negation_files(patterns: &[String]) -> impl Iterator<Item = Tool> + '_ {
    patterns.iter().enumerate().map(|(i, p)| Tool::Hoa {
        name: format!("hoa{}", i + 1),
        phi: None,
        neg: Some(p.clone()),
    })
}

/// The formulas of a file: one a line, blank lines and `#` comments skipped.
pub fn formulas_of_file(path: &Path) -> crate::Result<Vec<String>> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::Error::read(path, e))?;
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
            let text = std::fs::read_to_string(p).map_err(|e| crate::Error::read(p, e))?;
            Some(SizeTable::from_json(&text).map_err(|e| {
                crate::Error::Input(format!("{}: not a crosscheck snapshot: {e}", p.display()))
            })?)
        }
        None => None,
    };
    let report = crosscheck(&req.formulas, &req.tools, &req.options);
    if let Some(p) = &req.snapshot {
        std::fs::write(p, report.sizes.to_json() + "\n").map_err(|e| crate::Error::write(p, e))?;
    }
    let snapshot_diff = pinned.map(|old| compare_snapshots(&old, &report.sizes));
    Ok(Outcome {
        report,
        snapshot_diff,
    })
}
