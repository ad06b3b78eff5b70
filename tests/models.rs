//! Model files: every file in `models/` loads; robot5 is the running example exactly as
//! docs/semantics.md states it; the grid files equal the generator; every file in
//! `models/bad/` is rejected with a located diagnostic (snapshots in
//! `golden/errors/models/`), never a panic.

#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};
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
    m.check().unwrap();
    assert!(m.num_states() > 0);
    assert_eq!(m.labels.len(), m.num_states());
    assert_eq!(m.choices.len(), m.num_states());
    assert!((m.initial().0 as usize) < m.num_states());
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

/// robot5 against docs/semantics.md, written out here independently of the generator.
#[test]
fn robot5_is_the_running_example() {
    let m = load_model("robot5.toml");
    assert_eq!(m.name, "robot5");
    assert_eq!(m.num_states(), 25);
    assert_eq!(m.actions, ["UL", "UR", "DL", "DR"]);
    assert_eq!(m.states[m.initial().0 as usize], "(5,5)");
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
fn load_reports_missing_file_as_a_read_error() {
    let e = load(Path::new("models/does-not-exist.toml")).unwrap_err();
    // A missing input is bad input (exit 2), told apart from a failed write (exit 1).
    assert!(
        matches!(
            e,
            kobuchi::Error::Io {
                op: kobuchi::IoOp::Read,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("cannot read the file"), "{e}");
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
    assert_eq!(m.states[m.initial().0 as usize], cell_name(4, 2));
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

mod generated {
    use super::check_well_formed;
    use kobuchi::smdp::parse::parse_model;
    use kobuchi::smdp::random::random_smdp;
    use kobuchi::smdp::write::to_toml;
    use kobuchi::smdp::{RiskMeasure, Spec};
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn random_models_are_well_formed_and_exact() {
        for seed in 0..300u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let m = random_smdp(
                &mut rng,
                1 + (seed % 9) as usize,
                1 + (seed % 3) as usize,
                2,
            );
            check_well_formed(&m);
            for c in m.choices.iter().flatten() {
                // Dyadic probabilities: the sum is exactly 1 in any order.
                assert_eq!(c.outcomes.iter().map(|o| o.prob).sum::<f64>(), 1.0);
                assert_eq!(c.outcomes.iter().rev().map(|o| o.prob).sum::<f64>(), 1.0);
            }
            let mut again = ChaCha8Rng::seed_from_u64(seed);
            assert_eq!(
                m,
                random_smdp(
                    &mut again,
                    1 + (seed % 9) as usize,
                    1 + (seed % 3) as usize,
                    2
                )
            );
        }
    }

    #[test]
    fn random_models_use_every_family() {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let mut seen = std::collections::BTreeSet::new();
        for _ in 0..20 {
            let m = random_smdp(&mut rng, 6, 2, 1);
            seen.extend(
                m.choices
                    .iter()
                    .flatten()
                    .flat_map(|c| c.outcomes.iter().map(|o| o.dwell.family())),
            );
        }
        assert_eq!(seen.len(), 7);
    }

    proptest! {
        /// Writing a model and reading it back gives the same model (the reader sorts
        /// choices by action and outcomes by target exactly as the generator does).
        #[test]
        fn write_then_parse_round_trips(seed: u64, n in 1usize..12, a in 1usize..4, p in 0usize..4, with_spec: bool) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut m = random_smdp(&mut rng, n, a, p);
            m.name = "round \"trip\"".to_string();
            if with_spec {
                // No formula parse involved beyond the LTL parser's own acceptance.
                // Over a label of the model (an unknown proposition is refused at load).
                let formula = m.propositions().first().map_or("G F true".to_string(), |p| format!("G F {p}"));
                m.spec = Some(Spec { formula, k: 3, risk: RiskMeasure::Cvar { alpha: 0.125 }, gamma_r: 0.5 });
            }
            let text = to_toml(&m);
            let back = parse_model("rt.toml", &text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert_eq!(back, m);
        }

        /// Arbitrary edits of a valid file never panic the reader.
        #[test]
        fn mutated_files_never_panic(seed: u64, cuts in proptest::collection::vec((0usize..4000, 0usize..6, any::<char>()), 1..6)) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let m = random_smdp(&mut rng, 4, 2, 2);
            let mut text = to_toml(&m);
            for (pos, len, c) in cuts {
                let mut pos = pos.min(text.len());
                while !text.is_char_boundary(pos) { pos -= 1; }
                let mut end = (pos + len).min(text.len());
                while !text.is_char_boundary(end) { end += 1; }
                text.replace_range(pos..end, &c.to_string());
            }
            if let Err(d) = parse_model("m.toml", &text) {
                let _ = d.to_string();
            }
        }
    }
}

/// The explicit models' specs have non-trivial winning regions. Expected W_p (projected
/// on model state and action, over the reachable product) derived by hand from the
/// semantics of det(B,K) (docs/semantics.md: no K+1 consecutive letters without the
/// proposition), written in the model files' comments.
#[test]
fn explicit_models_have_nontrivial_winning_regions() {
    use kobuchi::automata::pipeline::translate;
    use kobuchi::exact::winning::winning;
    use kobuchi::product::build::reachable;
    use std::collections::BTreeSet;

    let cases: [(&str, u32, &[&str], bool); 4] = [
        (
            "queue.toml",
            5,
            &[
                "q0:normal",
                "q1:boost",
                "q1:normal",
                "q2:boost",
                "q2:normal",
                "q3:boost",
            ],
            true,
        ),
        (
            "queue.toml",
            4,
            &["q0:normal", "q1:boost", "q1:normal", "q2:boost"],
            true,
        ),
        (
            "maintenance.toml",
            3,
            &[
                "inspected:run",
                "new:inspect",
                "new:run",
                "worn:inspect",
                "worn:repair",
            ],
            true,
        ),
        // K = 0: the first letter (new) already lacks `checked`.
        ("maintenance.toml", 0, &[], false),
    ];
    for (file, k, want, initial_wins) in cases {
        let m = load_model(file);
        let phi = kobuchi::ltl::parse::parse(&m.spec.as_ref().unwrap().formula).unwrap();
        let t = translate(&phi, k).expect("translates");
        let p = reachable(&m, &t.dkcba);
        let w = winning(&p);
        let mut got = BTreeSet::new();
        for s in 0..p.num_states() as u32 {
            for c in p.choices(ProdState(s)) {
                if w.allows(c) {
                    let ms = &m.states[p.model_state[ProdState::new(s as usize)] as usize];
                    got.insert(format!("{ms}:{}", m.actions[p.choice_action[c].0 as usize]));
                }
            }
        }
        let want: BTreeSet<String> = want.iter().map(|s| s.to_string()).collect();
        assert_eq!(got, want, "{file} K={k}");
        assert_eq!(
            w.states.contains(p.initial().index()),
            initial_wins,
            "{file} K={k}"
        );
    }
}

#[test]
fn check_rejects_broken_models() {
    let good = grid::robot(3);
    assert!(good.check().is_ok());
    assert_eq!(good.action_by_name("DR"), Some(kobuchi::smdp::ActionId(3)));
    assert_eq!(good.action_by_name("XX"), None);
    let mut m = good.clone();
    m.choices[0][0].outcomes[0].prob = 0.25;
    assert!(m.check().unwrap_err().contains("sum"));
    let mut m = good.clone();
    m.choices[4].clear();
    assert!(m.check().unwrap_err().contains("no enabled action"));
    let mut m = good.clone();
    m.choices[4].swap(0, 1);
    assert!(m.check().is_err());
    let mut m = good.clone();
    m.choices[4][0].outcomes[0].dwell = Dwell::Exponential { mean: -1.0 };
    assert!(m.check().is_err());
    let mut m = good;
    m.initial_states = vec![kobuchi::smdp::StateId(9)];
    assert!(m.check().is_err());
}

/// A formula error lands at the same place inside the model file as in the bare
/// formula, for basic, literal and multi-line strings.
#[test]
fn formula_errors_are_relocated_into_the_file() {
    let body = "initial = \"s\"\n[[states]]\nname = \"s\"\nlabels = [\"a\"]\n[[transitions]]\nfrom = \"s\"\naction = \"go\"\nto = \"s\"\nprob = 1.0\ndwell = { dist = \"deterministic\", value = 1 }\n[spec]\nk = 2\n";
    let bad = "G F (a & X)) | b";
    let bare = kobuchi::ltl::parse::parse(bad).unwrap_err();
    for (open, close) in [
        ("\"", "\""),
        ("'", "'"),
        ("'''\n", "'''"),
        ("\"\"\"", "\"\"\""),
    ] {
        let line = format!("formula = {open}{bad}{close}\n");
        let text = format!("{body}{line}");
        let d = parse_model("f.toml", &text).unwrap_err();
        let content = body.len() + "formula = ".len() + open.len();
        assert_eq!(d.span.start, content + bare.span.start, "{open}");
        assert_eq!(d.message, bare.message);
        assert_eq!(d.source_name, "f.toml");
    }
}

#[test]
fn top_level_dwell_is_the_default() {
    let text = "initial = \"s\"\ndwell = { dist = \"uniform\", low = 1, high = 2 }\n[[states]]\nname = \"s\"\n[[states]]\nname = \"t\"\n[[transitions]]\nfrom = \"s\"\naction = \"b\"\nto = \"t\"\nprob = 0.5\n[[transitions]]\nfrom = \"s\"\naction = \"b\"\nto = \"s\"\nprob = 0.5\ndwell = { dist = \"lognormal\", mu = 0, sigma = 1 }\n[[transitions]]\nfrom = \"t\"\naction = \"a\"\nto = \"s\"\nprob = 1\n";
    let m = parse_model("d.toml", text).unwrap();
    // Actions in order of first use; outcomes sorted by target.
    assert_eq!(m.actions, ["b", "a"]);
    let c = &m.choices[0][0];
    assert_eq!(
        c.outcomes[0].dwell,
        Dwell::LogNormal {
            mu: 0.0,
            sigma: 1.0
        }
    );
    assert_eq!(
        c.outcomes[1].dwell,
        Dwell::Uniform {
            low: 1.0,
            high: 2.0
        }
    );
    assert_eq!(
        m.choices[1][0].outcomes[0].dwell,
        Dwell::Uniform {
            low: 1.0,
            high: 2.0
        }
    );
}

mod grids {
    use kobuchi::smdp::Dwell;
    use kobuchi::smdp::parse::parse_model;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Any W×H grid file: every move follows docs/semantics.md's rule (written out here,
        /// independently of the generator) and the dwell mean is base + slope·d with
        /// d the Chebyshev distance to (ceil(W/2), ceil(H/2)).
        #[test]
        fn grid_dynamics_follow_the_wall_rule(w in 1u32..12, h in 1u32..12, ix in 0u32..100, iy in 0u32..100, base in 1u32..5, slope in 0u32..4) {
            let (ix, iy) = (1 + ix % w, 1 + iy % h);
            let text = format!("[grid]\nwidth = {w}\nheight = {h}\ninitial = \"({ix},{iy})\"\ndwell = {{ dist = \"exponential\", base = {base}, slope = {slope} }}\n");
            let m = parse_model("g.toml", &text).unwrap();
            prop_assert_eq!(m.num_states(), (w * h) as usize);
            prop_assert_eq!(&m.states[m.initial().0 as usize], &format!("({ix},{iy})"));
            let (mx, my) = (w.div_ceil(2) as i64, h.div_ceil(2) as i64);
            let dirs = [((0i64, -1i64), (-1i64, 0i64)), ((0, -1), (1, 0)), ((0, 1), (-1, 0)), ((0, 1), (1, 0))];
            for y in 1..=h as i64 {
                for x in 1..=w as i64 {
                    let s = m.state_by_name(&format!("({x},{y})")).unwrap();
                    let mean = base as f64 + slope as f64 * (x - mx).abs().max((y - my).abs()) as f64;
                    for (c, (d1, d2)) in m.choices[s.0 as usize].iter().zip(dirs) {
                        let on = |(dx, dy): (i64, i64)| {
                            let (nx, ny) = (x + dx, y + dy);
                            (nx >= 1 && ny >= 1 && nx <= w as i64 && ny <= h as i64).then(|| format!("({nx},{ny})"))
                        };
                        let mut want: Vec<(String, f64)> = match (on(d1), on(d2)) {
                            (Some(a), Some(b)) => vec![(a, 0.5), (b, 0.5)],
                            (Some(a), None) | (None, Some(a)) => vec![(a, 1.0)],
                            (None, None) => vec![(format!("({x},{y})"), 1.0)],
                        };
                        want.sort_by(|a, b| a.0.cmp(&b.0));
                        let mut got: Vec<(String, f64)> = c.outcomes.iter().map(|o| (m.states[o.target.0 as usize].clone(), o.prob)).collect();
                        got.sort_by(|a, b| a.0.cmp(&b.0));
                        prop_assert_eq!(got, want);
                        for o in &c.outcomes {
                            prop_assert_eq!(&o.dwell, &Dwell::Exponential { mean });
                        }
                    }
                }
            }
        }
    }
}
