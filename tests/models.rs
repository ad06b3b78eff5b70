//! Model files: every file in `models/` loads; robot5 is the running example exactly as
//! SEMANTICS.md states it; the grid files equal the generator; every file in
//! `models/bad/` is rejected with a located diagnostic (snapshots in
//! `golden/errors/models/`), never a panic.

use std::path::{Path, PathBuf};

use kobuchi::smdp::grid::{self, cell_name};
use kobuchi::smdp::parse::{load, parse_model};
use kobuchi::smdp::{Dwell, RiskMeasure, Smdp};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

fn load_model(name: &str) -> Smdp {
    load(&root().join("models").join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Structural sanity every loaded model must have.
fn check_well_formed(m: &Smdp) {
    assert!(m.num_states() > 0);
    assert_eq!(m.labels.len(), m.num_states());
    assert_eq!(m.choices.len(), m.num_states());
    assert!((m.initial.0 as usize) < m.num_states());
    for (s, cs) in m.choices.iter().enumerate() {
        assert!(!cs.is_empty(), "state {} has no action", m.states[s]);
        assert!(cs.windows(2).all(|w| w[0].action < w[1].action));
        for c in cs {
            assert!((c.action.0 as usize) < m.actions.len());
            assert!(c.outcomes.windows(2).all(|w| w[0].target < w[1].target));
            let sum: f64 = c.outcomes.iter().map(|o| o.prob).sum();
            assert!((sum - 1.0).abs() <= 1e-9);
            for o in &c.outcomes {
                assert!(o.prob > 0.0 && (o.target.0 as usize) < m.num_states());
                assert!(o.dwell.validate().is_ok());
            }
        }
    }
    for l in &m.labels {
        assert!(l.windows(2).all(|w| w[0] < w[1]));
    }
}

#[test]
fn every_model_loads() {
    let files = toml_files(&root().join("models"));
    assert!(files.len() >= 5, "{files:?}");
    for f in files {
        let m = load(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        check_well_formed(&m);
        let spec = m
            .spec
            .as_ref()
            .unwrap_or_else(|| panic!("{}: no spec", f.display()));
        assert!(spec.risk.check_params().is_ok());
        assert!((0.0..1.0).contains(&spec.gamma_r));
    }
}

/// robot5 against SEMANTICS.md, written out here independently of the generator.
#[test]
fn robot5_is_the_running_example() {
    let m = load_model("robot5.toml");
    assert_eq!(m.name, "robot5");
    assert_eq!(m.num_states(), 25);
    assert_eq!(m.actions, ["UL", "UR", "DL", "DR"]);
    assert_eq!(m.states[m.initial.0 as usize], "(5,5)");
    let g = m.grid.as_ref().unwrap();
    assert_eq!((g.width, g.height), (5, 5));
    for y in 1..=5i64 {
        for x in 1..=5i64 {
            let s = m.state_by_name(&format!("({x},{y})")).unwrap();
            assert_eq!(s.0 as i64, (y - 1) * 5 + (x - 1));
            let want: &[&str] = match (x, y) {
                (1, 1) => &["a"],
                (5, 1) => &["b"],
                (3, 5) | (5, 3) => &["c"],
                _ => &[],
            };
            assert_eq!(m.labels[s.0 as usize], want);
            let cs = &m.choices[s.0 as usize];
            assert_eq!(cs.len(), 4);
            let mean = 1.0 + 10.0 * (x - 3).abs().max((y - 3).abs()) as f64;
            let dirs = [
                ((0, -1), (-1, 0)),
                ((0, -1), (1, 0)),
                ((0, 1), (-1, 0)),
                ((0, 1), (1, 0)),
            ];
            for (c, (d1, d2)) in cs.iter().zip(dirs) {
                let on = |(dx, dy): (i64, i64)| {
                    let (nx, ny) = (x + dx, y + dy);
                    ((1..=5).contains(&nx) && (1..=5).contains(&ny)).then(|| format!("({nx},{ny})"))
                };
                let mut want: Vec<(String, f64)> = match (on(d1), on(d2)) {
                    (Some(a), Some(b)) => vec![(a, 0.5), (b, 0.5)],
                    (Some(a), None) | (None, Some(a)) => vec![(a, 1.0)],
                    (None, None) => vec![(format!("({x},{y})"), 1.0)],
                };
                want.sort_by(|a, b| a.0.cmp(&b.0));
                let mut got: Vec<(String, f64)> = c
                    .outcomes
                    .iter()
                    .map(|o| (m.states[o.target.0 as usize].clone(), o.prob))
                    .collect();
                got.sort_by(|a, b| a.0.cmp(&b.0));
                assert_eq!(got, want, "({x},{y}) {}", m.actions[c.action.0 as usize]);
                for o in &c.outcomes {
                    assert_eq!(o.dwell, Dwell::Exponential { mean });
                }
            }
        }
    }
    let spec = m.spec.as_ref().unwrap();
    assert_eq!(spec.formula, "G F a & G F b & G !c");
    assert_eq!(spec.k, 20);
    assert_eq!(spec.risk, RiskMeasure::MeanStd { lambda: 1.0 });
    assert_eq!(spec.gamma_r, 0.9);
}

#[test]
fn grid_files_equal_the_generator() {
    for n in [5, 20, 100] {
        let m = load_model(&format!("robot{n}.toml"));
        assert_eq!(m, grid::robot(n), "robot{n}");
    }
}

#[test]
fn explicit_models_read_as_written() {
    let q = load_model("queue.toml");
    assert_eq!(q.states, ["q0", "q1", "q2", "q3", "lost"]);
    assert_eq!(q.actions, ["normal", "boost"]);
    let s = |n: &str| q.state_by_name(n).unwrap();
    // q3 normal: lost 0.4 (exponential mean 2), q2 0.6 (gamma 2, 0.75); sorted by target.
    let c = &q.choices[s("q3").0 as usize][0];
    assert_eq!(q.actions[c.action.0 as usize], "normal");
    assert_eq!(c.outcomes.len(), 2);
    assert_eq!((c.outcomes[0].target, c.outcomes[0].prob), (s("q2"), 0.6));
    assert_eq!(
        c.outcomes[0].dwell,
        Dwell::Gamma {
            shape: 2.0,
            scale: 0.75
        }
    );
    assert_eq!((c.outcomes[1].target, c.outcomes[1].prob), (s("lost"), 0.4));
    assert_eq!(c.outcomes[1].dwell, Dwell::Exponential { mean: 2.0 });
    assert_eq!(q.choices[s("q0").0 as usize].len(), 1);
    assert_eq!(q.labels[s("q0").0 as usize], ["empty"]);
    assert_eq!(
        q.spec.as_ref().unwrap().risk,
        RiskMeasure::Cvar { alpha: 0.1 }
    );

    let m = load_model("maintenance.toml");
    let s = |n: &str| m.state_by_name(n).unwrap();
    assert_eq!(m.labels[s("inspected").0 as usize], ["checked", "up"]);
    let families: std::collections::BTreeSet<&str> = m
        .choices
        .iter()
        .flatten()
        .flat_map(|c| c.outcomes.iter().map(|o| o.dwell.family()))
        .chain(
            q.choices
                .iter()
                .flatten()
                .flat_map(|c| c.outcomes.iter().map(|o| o.dwell.family())),
        )
        .collect();
    // Together with the grid models' exponential law, every family is used.
    assert_eq!(families.len(), 7, "{families:?}");
}

/// Every bad model is rejected with a diagnostic pointing into the file; the rendered
/// text is snapshotted (reviewed by hand) so a wording or position change is seen.
#[test]
fn bad_models_are_rejected_with_located_errors() {
    let files = toml_files(&root().join("models/bad"));
    assert!(files.len() >= 10);
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(root().join("golden/errors/models"));
    settings.set_prepend_module_to_snapshot(false);
    settings.set_omit_expression(true);
    settings.bind(|| {
        for f in files {
            let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
            let text = std::fs::read_to_string(&f).unwrap();
            let shown = format!("models/bad/{stem}.toml");
            let err = match parse_model(&shown, &text) {
                Ok(_) => panic!("{shown} was accepted"),
                Err(d) => d,
            };
            assert!(
                err.span.start <= text.len(),
                "{shown}: span outside the file"
            );
            // load() reports the same problem as an input error (exit code 2).
            let e = load(&f).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{shown}");
            insta::assert_snapshot!(stem, err.to_string());
        }
    });
}

#[test]
fn load_reports_missing_file_as_io_error() {
    let e = load(Path::new("models/does-not-exist.toml")).unwrap_err();
    assert_eq!(e.exit_code(), 1);
}

#[test]
fn name_defaults_to_the_file_stem() {
    let text = "initial = \"s\"\n[[states]]\nname = \"s\"\n[[transitions]]\nfrom = \"s\"\naction = \"a\"\nto = \"s\"\nprob = 1\ndwell = { dist = \"erlang\", k = 2, rate = 1 }\n";
    let m = parse_model("dir/tiny.toml", text).unwrap();
    assert_eq!(m.name, "tiny");
    assert_eq!(m.actions, ["a"]);
    assert_eq!(
        m.choices[0][0].outcomes[0].dwell,
        Dwell::Erlang { k: 2, rate: 1.0 }
    );
    assert!(m.spec.is_none() && m.grid.is_none());
}

#[test]
fn grid_variants() {
    let text = "[grid]\nwidth = 4\nheight = 2\ninitial = \"(4,2)\"\nlabels = { goal = [\"(1,1)\"] }\ndwell = { dist = \"weibull\", shape = 2, scale = 3 }\n";
    let m = parse_model("g.toml", text).unwrap();
    check_well_formed(&m);
    assert_eq!(m.num_states(), 8);
    assert_eq!(m.states[m.initial.0 as usize], cell_name(4, 2));
    assert_eq!(m.states[4], "(1,2)");
    assert!(
        m.choices
            .iter()
            .flatten()
            .all(|c| c.outcomes.iter().all(|o| o.dwell
                == Dwell::Weibull {
                    shape: 2.0,
                    scale: 3.0
                }))
    );
    let det = "[grid]\nsize = 3\ninitial = \"(1,1)\"\ndwell = { dist = \"deterministic\", base = 0.5, slope = 2 }\n";
    let m = parse_model("d.toml", det).unwrap();
    let corner = &m.choices[0][0].outcomes[0].dwell;
    assert_eq!(*corner, Dwell::Deterministic { value: 2.5 });
    assert_eq!(
        m.choices[4][0].outcomes[0].dwell,
        Dwell::Deterministic { value: 0.5 }
    );
}
