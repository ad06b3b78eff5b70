//! The stages report their progress to a recording sink (issue 16, item 7): det(B,K),
//! the product with its state counts, the fixpoint and the value iterations, the K of a
//! sweep, the runs of a validation and the episodes of learning, each count checked
//! against the object the stage built (counted again directly); the events of one
//! thread nest properly. With standard error piped, the CLI writes no progress bytes.

use kobuchi::automata::counting::determinise;
use kobuchi::automata::pipeline::translate;
use kobuchi::compare;
use kobuchi::exact::analysis::{Analysis, Params, ProductKind};
use kobuchi::learn::LearnerKind;
use kobuchi::problem::Problem;
use kobuchi::product::build::{full, reachable};
use kobuchi::progress::{Detail, Event, Recorder, Task, of_task};
use std::process::Command;

fn robot5() -> Problem {
    Problem::running_example().expect("robot5 translates")
}

/// Every `Finish` closes the innermost open `Start` of the same task, and every
/// `Advance` is of an open task: the events form one properly nested sequence.
fn assert_nested(events: &[Event]) {
    let mut open: Vec<Task> = Vec::new();
    for e in events {
        match e {
            Event::Start { task, .. } => open.push(*task),
            Event::Advance { task, .. } => assert!(open.contains(task), "{e:?} of a closed task"),
            Event::Finish { task, .. } => assert_eq!(open.pop(), Some(*task), "{e:?}"),
        }
    }
    assert!(open.is_empty(), "unfinished: {open:?}");
}

/// The count and detail of the last event of `task` (its `Finish`).
fn finish(events: &[Event], task: Task) -> (u64, Option<Detail>) {
    match of_task(events, task).last() {
        Some(Event::Finish { done, detail, .. }) => (*done, *detail),
        e => panic!("{task:?} ends with {e:?}"),
    }
}

/// det(B,K) reports the states it explored; the final count and size are those of the
/// unminimised automaton (built again without a sink).
#[test]
fn determinisation_reports_its_states() {
    let p = robot5();
    let phi = p.formula().expect("φ").clone();
    let (t, events) = Recorder::record(|| translate(&phi, 20).expect("translates"));
    assert_nested(&events);
    let task = Task::Determinise { k: 20 };
    assert_eq!(
        of_task(&events, task).first(),
        Some(&&Event::Start { task, total: None })
    );
    let again = determinise(&t.nba, 20);
    assert_eq!(again.num_states(), t.unminimised_states);
    assert_eq!(
        finish(&events, task),
        (
            again.num_states() as u64,
            Some(Detail::Size {
                states: again.num_states() as u64,
                transitions: again.num_edges() as u64,
            })
        )
    );
}

/// The full product reports |S| model states laid out and |S|·|F| states with Σ
/// outcomes · |F| transitions (counted on the model); the reachable product reports
/// the states reachable in the full one.
#[test]
fn product_builds_report_their_sizes() {
    let p = robot5();
    let (m, d) = (&p.smdp, p.dkcba());
    let (prod, events) = Recorder::record(|| full(m, d));
    assert_nested(&events);
    let nf = d.num_states() as u64;
    let outcomes: u64 = m
        .choices
        .iter()
        .flatten()
        .map(|c| c.outcomes.len() as u64)
        .sum();
    let ns = m.num_states() as u64;
    assert_eq!(
        of_task(&events, Task::Product).first(),
        Some(&&Event::Start {
            task: Task::Product,
            total: Some(ns)
        })
    );
    assert_eq!(
        finish(&events, Task::Product),
        (
            ns,
            Some(Detail::Size {
                states: ns * nf,
                transitions: outcomes * nf
            })
        )
    );
    let reach_in_full = prod.reachable().into_bits().count_ones(..) as u64;
    let (r, events) = Recorder::record(|| reachable(m, d));
    assert_nested(&events);
    let (done, detail) = finish(&events, Task::Product);
    assert_eq!(done, reach_in_full);
    let Some(Detail::Size { states, .. }) = detail else {
        panic!("{detail:?}");
    };
    assert_eq!(states, reach_in_full);
    assert_eq!(r.num_states() as u64, reach_in_full);
}

/// The exact analysis reports the winning fixpoint (states removed: |S × F| − |W|), one
/// advance per sweep of the value iteration with the interval width (non-increasing;
/// the last one the widest final interval), and the risk components, nested in order.
#[test]
fn the_analysis_reports_fixpoints_and_sweeps() {
    let p = robot5();
    let params = Params::new(&p.settings, ProductKind::Full);
    let (a, events) =
        Recorder::record(|| kobuchi::exact::analysis::analyse(&p.smdp, p.dkcba(), &params));
    assert_nested(&events);
    let tasks: Vec<Task> = events
        .iter()
        .filter_map(|e| match e {
            Event::Start { task, .. } => Some(*task),
            _ => None,
        })
        .collect();
    assert_eq!(
        tasks,
        vec![Task::Product, Task::Winning, Task::Reach, Task::Risk]
    );
    let n = a.product.num_states() as u64;
    assert_eq!(finish(&events, Task::Winning).0, n - a.w_size() as u64);
    let widths: Vec<(u64, f64)> = of_task(&events, Task::Reach)
        .iter()
        .filter_map(|e| match e {
            Event::Advance {
                done,
                detail: Some(Detail::Width(w)),
                ..
            } => Some((*done, *w)),
            _ => None,
        })
        .collect();
    let sweeps = a.reach.iterations as u64;
    assert!(sweeps > 0);
    assert_eq!(
        widths.iter().map(|w| w.0).collect::<Vec<_>>(),
        (1..=sweeps).collect::<Vec<_>>()
    );
    assert!(widths.windows(2).all(|w| w[1].1 <= w[0].1), "{widths:?}");
    let widest = a
        .reach
        .lower
        .iter()
        .zip(a.reach.upper.iter())
        .map(|(l, u)| u - l)
        .fold(0.0, f64::max);
    assert_eq!(
        finish(&events, Task::Reach),
        (sweeps, Some(Detail::Width(widest)))
    );
    assert!(matches!(
        of_task(&events, Task::Risk).first(),
        Some(Event::Start { total: Some(c), .. }) if *c > 0
    ));
}

/// A sweep reports each K, sorted and deduplicated, before analysing it, and nests the
/// det(B,K) of that K inside.
#[test]
fn a_sweep_reports_its_ks() {
    let p = robot5();
    let phi = p.formula().expect("φ").clone();
    let params = Params::new(&p.settings, ProductKind::Full);
    let (r, events) = Recorder::record(|| {
        kobuchi::exact::sweep::sweep(&p.smdp, &phi, &[5, 2, 9, 5], &params, 1e-6).unwrap()
    });
    assert_nested(&events);
    assert_eq!(r.points.len(), 3);
    let sweep: Vec<&Event> = of_task(&events, Task::Sweep);
    let ks: Vec<(u64, Option<Detail>)> = sweep
        .iter()
        .filter_map(|e| match e {
            Event::Advance { done, detail, .. } => Some((*done, *detail)),
            _ => None,
        })
        .collect();
    assert_eq!(
        ks,
        vec![
            (0, Some(Detail::K(2))),
            (1, Some(Detail::K(5))),
            (2, Some(Detail::K(9)))
        ]
    );
    assert_eq!(finish(&events, Task::Sweep), (3, None));
    let dets: Vec<Task> = events
        .iter()
        .filter_map(|e| match e {
            Event::Start {
                task: t @ Task::Determinise { .. },
                ..
            } => Some(*t),
            _ => None,
        })
        .collect();
    assert_eq!(
        dets,
        [2, 5, 9].map(|k| Task::Determinise { k }).to_vec(),
        "one det(B,K) per K, in order"
    );
}

/// A validation counts its runs (from any thread) and nothing else: the runs' own
/// learning and evaluation are silent.
#[test]
fn a_validation_counts_runs_only() {
    let p = robot5();
    let truth = Analysis::of(&p);
    let mut cfg = compare::config(&p, LearnerKind::Shared, Some(30));
    cfg.tr_episodes = 50;
    let (v, events) = Recorder::record(|| compare::validate(&p.smdp, p.dkcba(), truth, &cfg, 3, 1));
    assert_eq!(v.runs.len(), 3);
    assert_nested(&events);
    assert_eq!(of_task(&events, Task::Validate).len(), events.len());
    let mut done: Vec<u64> = events
        .iter()
        .filter_map(|e| match e {
            Event::Advance { done, .. } => Some(*done),
            _ => None,
        })
        .collect();
    done.sort_unstable();
    assert_eq!(done, vec![1, 2, 3]);
    assert_eq!(finish(&events, Task::Validate), (3, None));
}

/// Learning reports |W_p^k| after every episode: the learner's own curve.
#[test]
fn learning_reports_its_curve() {
    let p = robot5();
    let truth = Analysis::of(&p);
    let mut cfg = compare::config(&p, LearnerKind::Shared, Some(40));
    cfg.tr_episodes = 50;
    let (r, events) =
        Recorder::record(|| compare::learn_run(&p.smdp, p.dkcba(), &truth, &cfg, 3, 0));
    assert_nested(&events);
    assert_eq!(
        events.first(),
        Some(&Event::Start {
            task: Task::Learn,
            total: Some(40)
        })
    );
    let reported: Vec<(u64, Option<Detail>)> = of_task(&events, Task::Learn)
        .iter()
        .filter_map(|e| match e {
            Event::Advance { done, detail, .. } => Some((*done, *detail)),
            _ => None,
        })
        .collect();
    let curve = &r.phase1.curve;
    let expected: Vec<(u64, Option<Detail>)> = curve[curve.len() - reported.len()..]
        .iter()
        .enumerate()
        .map(|(i, &w)| (i as u64 + 1, Some(Detail::WpSize(u64::from(w)))))
        .collect();
    assert_eq!(reported.len() as u64, u64::from(cfg.episodes));
    assert_eq!(reported, expected);
}

/// With standard error piped (as here), no stage draws anything: the subcommands that
/// run long stages write nothing to standard error on a model that warns about nothing.
#[test]
fn piped_stderr_stays_empty() {
    let root = env!("CARGO_MANIFEST_DIR");
    let runs: &[&[&str]] = &[
        &["check", "models/robot5.toml"],
        &["check", "models/robot5.toml", "--product", "reachable"],
        &["sweep", "models/robot5.toml", "-k", "1..4"],
        &["learn", "models/robot5.toml", "--episodes", "30"],
        &[
            "validate",
            "models/robot5.toml",
            "--runs",
            "2",
            "--episodes",
            "30",
        ],
        &["check", "models/robot5.toml", "--format", "json"],
    ];
    for args in runs {
        let o = Command::new(env!("CARGO_BIN_EXE_kobuchi"))
            .current_dir(root)
            .args(*args)
            .output()
            .expect("kobuchi runs");
        assert_eq!(o.status.code(), Some(0), "{args:?}");
        assert!(!o.stdout.is_empty(), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&o.stderr),
            "",
            "{args:?} wrote to a piped standard error"
        );
    }
}
