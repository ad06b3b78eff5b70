//! Exchange formats: every format kobuchi writes reads back to the same model
//! (property tests on random models of every type), the readers agree with each other
//! on Storm's example files, and every file of `models/bad_formats/` is refused with a
//! pinned diagnostic (snapshots in `golden/format_errors/`), never a panic.

use kobuchi::formats::{canonical, detect, drn, explicit, umb};
use kobuchi::smdp::explicit::{ExplicitModel, ModelType, RewardModel, Valuations, Value};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A random model of type `ty` with labels, choice labels, rewards and valuations.
fn random_model(ty: ModelType, seed: u64) -> ExplicitModel {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n: u32 = rng.random_range(1..8);
    let mut m = ExplicitModel {
        model_type: ty,
        name: format!("random{seed}"),
        num_states: n,
        initial: Vec::new(),
        choice_start: vec![0],
        choice_label: Vec::new(),
        entry_start: vec![0],
        entry_target: Vec::new(),
        entry_value: Vec::new(),
        markovian: Vec::new(),
        labels: Vec::new(),
        rewards: Vec::new(),
        valuations: None,
        state_names: Vec::new(),
        header: Vec::new(),
        value_notes: Vec::new(),
    };
    for s in 0..n {
        let markovian = match ty {
            ModelType::Ctmc => true,
            ModelType::Ma => rng.random_bool(0.5),
            _ => false,
        };
        if matches!(ty, ModelType::Ctmc | ModelType::Ma) {
            m.markovian.push(markovian);
        }
        let k = match ty {
            ModelType::Dtmc | ModelType::Ctmc => 1,
            _ => rng.random_range(1..4),
        };
        for c in 0..k {
            m.choice_label.push(match rng.random_range(0..4) {
                0 => None,
                1 => Some("a".to_string()),
                2 => Some("go".to_string()),
                _ => Some(format!("act{}", s % 2)),
            });
            let mut targets: Vec<u32> = (0..n).collect();
            let width = rng.random_range(1..=targets.len().min(3));
            let mut chosen = Vec::new();
            for _ in 0..width {
                let i = rng.random_range(0..targets.len());
                chosen.push(targets.swap_remove(i));
            }
            let rates = markovian && c == 0;
            let weights: Vec<f64> = chosen
                .iter()
                .map(|_| rng.random_range(0.05..10.0))
                .collect();
            let total: f64 = weights.iter().sum();
            for (t, w) in chosen.iter().zip(&weights) {
                m.entry_target.push(*t);
                m.entry_value.push(if rates { *w } else { w / total });
            }
            m.entry_start.push(m.entry_target.len() as u32);
        }
        m.choice_start.push(m.choice_label.len() as u32);
    }
    m.initial = (0..n).filter(|_| rng.random_bool(0.3)).collect();
    if m.initial.is_empty() {
        m.initial.push(rng.random_range(0..n));
    }
    for name in ["goal", "Trap", "a_1"] {
        if rng.random_bool(0.7) {
            let states: Vec<u32> = (0..n).filter(|_| rng.random_bool(0.4)).collect();
            m.labels.push((name.to_string(), states));
        }
    }
    let k = m.choice_label.len();
    for name in ["r0", "dwell"] {
        if rng.random_bool(0.6) {
            fn vals(rng: &mut ChaCha8Rng, len: usize) -> Vec<f64> {
                (0..len)
                    .map(|_| {
                        if rng.random_bool(0.3) {
                            0.0
                        } else {
                            rng.random_range(0.0..5.0)
                        }
                    })
                    .collect()
            }
            let state = if rng.random_bool(0.5) {
                Some(vals(&mut rng, n as usize))
            } else {
                None
            };
            let action = if rng.random_bool(0.5) {
                Some(vals(&mut rng, k))
            } else {
                None
            };
            m.rewards.push(RewardModel {
                name: name.to_string(),
                state,
                action,
            });
        }
    }
    if rng.random_bool(0.6) {
        m.valuations = Some(Valuations {
            variables: vec!["x".into(), "flag".into()],
            values: (0..n)
                .map(|_| {
                    vec![
                        Value::Int(rng.random_range(-5..40)),
                        Value::Bool(rng.random_bool(0.5)),
                    ]
                })
                .collect(),
            ranges: Vec::new(),
        });
    }
    m
}

/// `got` is `want` in the form every format preserves; rates that a format stores as
/// probabilities times an exit rate may differ by rounding (relative 1e-12).
fn assert_same(want: &ExplicitModel, got: &ExplicitModel, what: &str) {
    let (a, mut b) = (canonical(want), canonical(got));
    assert_eq!(a.entry_value.len(), b.entry_value.len(), "{what}: entries");
    for (i, (x, y)) in a.entry_value.iter().zip(&b.entry_value).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * x.abs().max(1.0),
            "{what}: entry {i}: {x} vs {y}"
        );
    }
    b.entry_value = a.entry_value.clone();
    assert_eq!(a, b, "{what}");
}

const TYPES: [ModelType; 4] = [
    ModelType::Dtmc,
    ModelType::Ctmc,
    ModelType::Mdp,
    ModelType::Ma,
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn drn_round_trip(seed in any::<u64>(), t in 0usize..4) {
        let m = random_model(TYPES[t], seed);
        let text = drn::to_drn(&m).unwrap();
        let mut back = drn::read_drn("<drn>", &text).unwrap_or_else(|d| panic!("{d}\n{text}"));
        back.name = m.name.clone(); // DRN has no model name
        assert_same(&m, &back, &text);
    }

    #[test]
    fn drn_gz_round_trip(seed in any::<u64>(), t in 0usize..4) {
        let m = random_model(TYPES[t], seed);
        let bytes = drn::to_drn_gz(&m).unwrap();
        let text = drn::gunzip("<gz>", &bytes).unwrap();
        let mut back = drn::read_drn("<drn.gz>", &text).unwrap();
        back.name = m.name.clone();
        assert_same(&m, &back, "drn.gz");
    }

    #[test]
    fn umb_round_trip(seed in any::<u64>(), t in 0usize..4) {
        let m = random_model(TYPES[t], seed);
        let bytes = umb::to_umb(&m).unwrap();
        let back = umb::read_umb("<umb>", &bytes).unwrap();
        assert_same(&m, &back, "umb");
        // Deterministic bytes.
        prop_assert_eq!(bytes, umb::to_umb(&m).unwrap());
    }

    #[test]
    fn explicit_round_trip(seed in any::<u64>(), t in 0usize..3) {
        let m = random_model(TYPES[t], seed);
        let files = explicit::to_explicit(&m).unwrap();
        let get = |ext: &str| files.iter().find(|(e, _)| e == ext).map(|(e, t)| explicit::Source { name: e, text: t });
        let rewards = |ext: &str| -> Vec<explicit::RewardSource<'_>> {
            files
                .iter()
                .filter_map(|(e, t)| {
                    let name = e.strip_suffix(ext)?;
                    Some(explicit::RewardSource { file: explicit::Source { name: e, text: t }, structure: name })
                })
                .collect()
        };
        let inputs = explicit::Inputs {
            tra: get("tra"),
            lab: get("lab"),
            sta: get("sta"),
            srew: rewards(".srew"),
            trew: rewards(".trew"),
        };
        let mut back = explicit::read(&inputs, TYPES[t] == ModelType::Ctmc).unwrap_or_else(|d| panic!("{d}"));
        back.name = m.name.clone();
        // PRISM explicit lists reward structures by file: state part first.
        back.rewards.sort_by(|a, b| a.name.cmp(&b.name));
        let mut want = m.clone();
        want.rewards.sort_by(|a, b| a.name.cmp(&b.name));
        assert_same(&want, &back, "explicit");
    }
}

/// Files written to disk are found again by the loader, by extension and by content.
#[test]
fn load_explicit_detects_every_written_format() {
    let dir = tempfile::tempdir().unwrap();
    for (i, ty) in TYPES.iter().enumerate() {
        let m = random_model(*ty, 7 + i as u64);
        let d = dir.path();
        std::fs::write(d.join(format!("m{i}.drn")), drn::to_drn(&m).unwrap()).unwrap();
        std::fs::write(d.join(format!("m{i}.drn.gz")), drn::to_drn_gz(&m).unwrap()).unwrap();
        std::fs::write(d.join(format!("m{i}.umb")), umb::to_umb(&m).unwrap()).unwrap();
        // Without a telling extension: content sniffing.
        std::fs::write(d.join(format!("m{i}-drn.txt")), drn::to_drn(&m).unwrap()).unwrap();
        std::fs::write(d.join(format!("m{i}-umb.bin")), umb::to_umb(&m).unwrap()).unwrap();
        std::fs::write(d.join(format!("m{i}-gz.bin")), drn::to_drn_gz(&m).unwrap()).unwrap();
        for f in [
            format!("m{i}.drn"),
            format!("m{i}.drn.gz"),
            format!("m{i}.umb"),
            format!("m{i}-drn.txt"),
            format!("m{i}-umb.bin"),
            format!("m{i}-gz.bin"),
        ] {
            let mut back = detect::load_explicit(&d.join(&f), None).unwrap();
            back.name = m.name.clone();
            assert_same(&m, &back, &f);
        }
        if *ty != ModelType::Ma {
            for (ext, text) in explicit::to_explicit(&m).unwrap() {
                std::fs::write(d.join(format!("e{i}.{ext}")), text).unwrap();
            }
            let fmt = (*ty == ModelType::Ctmc).then_some(detect::InputFormat::ExplicitCtmc);
            let mut back = detect::load_explicit(&d.join(format!("e{i}.tra")), fmt).unwrap();
            assert_eq!(back.name, format!("e{i}"));
            back.name = m.name.clone();
            back.rewards.sort_by(|a, b| a.name.cmp(&b.name));
            let mut want = m.clone();
            want.rewards.sort_by(|a, b| a.name.cmp(&b.name));
            assert_same(&want, &back, "explicit files");
        }
    }
    let toml = root().join("models/robot5.toml");
    assert_eq!(detect::detect(&toml, None).unwrap(), detect::Detected::Toml);
}

fn stormpy_files() -> PathBuf {
    root().join(".venv/lib/python3.11/site-packages/stormpy/examples/files")
}

/// Storm's shipped DRN files: the CTMC reads with its rates; the interval MDP and the
/// parametric DTMC are refused with located errors naming the feature.
#[test]
fn storm_shipped_drn_files() {
    let dir = stormpy_files();
    if !dir.is_dir() {
        println!("skipped: no stormpy examples at {}", dir.display());
        return;
    }
    let m = drn::read_drn_file(&dir.join("ctmc/dft.drn")).unwrap();
    assert_eq!(m.model_type, ModelType::Ctmc);
    assert_eq!(m.num_states, 16);
    // State 1: `!2` with four rates 0.5.
    let c = m.choices(1).start;
    let rates: Vec<f64> = m.entries(c).map(|e| m.entry_value[e]).collect();
    assert_eq!(rates, vec![0.5; 4]);
    let interval = drn::read_drn_file(&dir.join("imdp/tiny-01.drn")).unwrap_err();
    let shown = interval.to_string();
    assert!(
        shown.contains("tiny-01.drn:13:7: error: interval values are not supported"),
        "{shown}"
    );
    let param = drn::read_drn_file(&dir.join("pdtmc/die.drn"))
        .unwrap_err()
        .to_string();
    assert!(
        param.contains("parametric models are not supported"),
        "{param}"
    );
    let pomdp = drn::read_drn_file(&dir.join("pomdp/maze.drn"))
        .unwrap_err()
        .to_string();
    assert!(
        pomdp.contains("model type POMDP is not supported"),
        "{pomdp}"
    );
}

fn bad_files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("models/bad_formats"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.ends_with(".drn") || n.ends_with(".umb") || n.ends_with(".tra") || n.ends_with(".gz")
        })
        .collect();
    v.sort();
    v
}

/// Every bad file is refused by the loader; the rendered error is pinned.
#[test]
fn bad_format_files_are_refused_with_pinned_errors() {
    let files = bad_files();
    assert!(files.len() >= 12, "{files:?}");
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(root().join("golden/format_errors"));
    settings.set_prepend_module_to_snapshot(false);
    settings.set_omit_expression(true);
    let base = root();
    settings.bind(|| {
        for f in files {
            let name = f.file_name().unwrap().to_string_lossy().into_owned();
            // cargo runs integration tests from the crate root: relative paths in snapshots.
            let rel = f.strip_prefix(&base).unwrap();
            let err = match detect::load_explicit(rel, None) {
                Ok(_) => panic!("{name} was accepted"),
                Err(e) => e.to_string(),
            };
            insta::assert_snapshot!(name.replace('.', "_"), err);
        }
    });
}

/// The SMDP as an exchange model, read back with `dwell` as the dwell reward: the same
/// states, actions, probabilities and labels, and each choice dwells (deterministically)
/// its mean dwell Σ T·E[D], computed here from the model directly.
#[test]
fn smdp_through_an_exchange_format_keeps_probabilities_and_mean_dwells() {
    use kobuchi::export::mdp::smdp_to_explicit;
    use kobuchi::smdp::Dwell;
    use kobuchi::smdp::explicit::SmdpReading;
    for f in ["robot5.toml", "queue.toml", "maintenance.toml"] {
        let smdp = kobuchi::smdp::parse::load(&root().join("models").join(f)).unwrap();
        let x = smdp_to_explicit(&smdp);
        let bytes = umb::to_umb(&x).unwrap();
        let back = umb::read_umb("<umb>", &bytes).unwrap();
        let reading = SmdpReading {
            dwell_reward: Some("dwell".into()),
            exponential: false,
        };
        let again = back.to_smdp(&reading).unwrap();
        assert_eq!(again.num_states(), smdp.num_states(), "{f}");
        assert_eq!(again.initial_states, smdp.initial_states, "{f}");
        assert_eq!(again.labels, smdp.labels, "{f}");
        for s in 0..smdp.num_states() {
            let (a, b) = (&smdp.choices[s], &again.choices[s]);
            assert_eq!(a.len(), b.len(), "{f}: state {s}");
            for (ca, cb) in a.iter().zip(b) {
                assert_eq!(
                    smdp.actions[ca.action.0 as usize], again.actions[cb.action.0 as usize],
                    "{f}: state {s}"
                );
                let mean: f64 = ca.outcomes.iter().map(|o| o.prob * o.dwell.mean()).sum();
                for (oa, ob) in ca.outcomes.iter().zip(&cb.outcomes) {
                    assert_eq!((oa.target, oa.prob), (ob.target, ob.prob), "{f}: state {s}");
                    match ob.dwell {
                        Dwell::Deterministic { value } => {
                            assert!(
                                (value - mean).abs() <= 1e-12 * mean.max(1.0),
                                "{f}: {value} vs {mean}"
                            )
                        }
                        ref d => panic!("{f}: dwell {d:?}"),
                    }
                }
            }
        }
    }
}

/// A hybrid MA state (Markovian and immediate choices): only its first choice is read
/// as rates (exponential dwell 1/E); the immediate ones dwell 0.
#[test]
fn hybrid_ma_states_read_first_choice_as_rates() {
    let text = "@type: MA\n@parameters\n\n@reward_models\n\n@nr_states\n2\n@nr_choices\n3\n@model\n\
                state 0 !4 init\n\taction __NOLABEL__\n\t\t0 : 0.25\n\t\t1 : 0.75\n\taction go\n\t\t1 : 1\n\
                state 1 !0\n\taction __NOLABEL__\n\t\t1 : 1\n";
    let m = drn::read_drn("<ma>", text).unwrap();
    assert_eq!(m.entry_value, vec![1.0, 3.0, 1.0, 1.0]);
    let smdp = m.to_smdp(&Default::default()).unwrap();
    let tau = smdp.action_by_name("tau").unwrap();
    let go = smdp.action_by_name("go").unwrap();
    let c = smdp.choice(kobuchi::smdp::StateId(0), tau).unwrap();
    assert_eq!(
        c.outcomes[0].dwell,
        kobuchi::smdp::Dwell::Exponential { mean: 0.25 }
    );
    assert_eq!(c.outcomes[1].prob, 0.75);
    let c = smdp.choice(kobuchi::smdp::StateId(0), go).unwrap();
    assert_eq!(
        c.outcomes[0].dwell,
        kobuchi::smdp::Dwell::Deterministic { value: 0.0 }
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Damaged files (cut short, one byte changed, one line dropped) are read or
    /// refused, never a panic; a refused DRN points inside the file.
    #[test]
    fn damaged_files_never_panic(seed in any::<u64>(), t in 0usize..4, cut in any::<prop::sample::Index>(), byte in any::<u8>()) {
        let m = random_model(TYPES[t], seed);
        let text = drn::to_drn(&m).unwrap();
        let mut variants: Vec<Vec<u8>> = Vec::new();
        let bytes = text.as_bytes();
        let at = cut.index(bytes.len());
        variants.push(bytes[..at].to_vec());
        let mut flipped = bytes.to_vec();
        flipped[at] = byte;
        variants.push(flipped);
        let lines: Vec<&str> = text.lines().collect();
        let drop = cut.index(lines.len());
        variants.push(lines.iter().enumerate().filter(|(i, _)| *i != drop).map(|(_, l)| format!("{l}\n")).collect::<String>().into_bytes());
        for v in variants {
            if let Ok(s) = std::str::from_utf8(&v)
                && let Err(d) = drn::read_drn("<damaged>", s)
            {
                prop_assert!(d.span.start <= s.len());
            }
        }
        let u = umb::to_umb(&m).unwrap();
        let at = cut.index(u.len());
        let _ = umb::read_umb("<cut>", &u[..at]);
        let mut flipped = u.clone();
        flipped[at] ^= byte | 1;
        let _ = umb::read_umb("<flipped>", &flipped);
        if TYPES[t] != ModelType::Ma {
            for (ext, body) in explicit::to_explicit(&m).unwrap() {
                let at = cut.index(body.len() + 1);
                let Some(cut_body) = body.get(..at) else { continue };
                let files = explicit::to_explicit(&m).unwrap();
                let get = |e: &str| files.iter().find(|(x, _)| x == e).map(|(x, t)| explicit::Source { name: x, text: if *x == ext { cut_body } else { t } });
                let inputs = explicit::Inputs { tra: get("tra"), lab: get("lab"), sta: get("sta"), srew: Vec::new(), trew: Vec::new() };
                let _ = explicit::read(&inputs, TYPES[t] == ModelType::Ctmc);
            }
        }
    }
}

/// Every reader has the one tolerance on probability sums, `smdp::SUM_TOLERANCE`
/// (1e-6): a choice summing to 1 − 5e-7 is read by DRN, PRISM explicit, UMB and TOML
/// alike, one summing to 1 − 2e-6 is refused by each (PRISM: tests/prism_storm.rs).
#[test]
fn every_reader_has_the_one_sum_tolerance() {
    use kobuchi::smdp::explicit::SmdpReading;
    assert_eq!(kobuchi::smdp::SUM_TOLERANCE, 1e-6);
    let src = "mdp\nmodule m\n  x : [0..2] init 0;\n  [go] x=0 -> 0.5:(x'=1) + 0.5:(x'=2);\n  \
               [] x>0 -> true;\nendmodule\n";
    let base = kobuchi::prism::build_str("<m>", src, &[], &Default::default())
        .expect("builds")
        .model;
    for (d, ok) in [(5e-7, true), (2e-6, false)] {
        let mut m = base.clone();
        let e = (0..m.entry_value.len())
            .find(|&e| m.entry_value[e] == 0.5)
            .expect("an entry of 0.5");
        m.entry_value[e] = 0.5 - d;
        let read = |m: Result<ExplicitModel, String>| {
            m.and_then(|m| m.to_smdp(&SmdpReading::default()).map(|_| ()))
        };
        let drn =
            read(drn::read_drn("<drn>", &drn::to_drn(&m).unwrap()).map_err(|e| e.to_string()));
        let umb =
            read(umb::read_umb("<umb>", &umb::to_umb(&m).unwrap()).map_err(|e| e.to_string()));
        let files = explicit::to_explicit(&m).unwrap();
        let get = |ext: &str| {
            files
                .iter()
                .find(|(e, _)| e == ext)
                .map(|(e, t)| explicit::Source { name: e, text: t })
        };
        let inputs = explicit::Inputs {
            tra: get("tra"),
            lab: get("lab"),
            sta: get("sta"),
            srew: vec![],
            trew: vec![],
        };
        let tra = read(explicit::read(&inputs, false).map_err(|e| e.to_string()));
        let toml = format!(
            "name = \"t\"\ninitial = \"a\"\ndwell = {{ dist = \"deterministic\", value = 1.0 }}\nactions = [\"go\"]\n[[states]]\nname = \"a\"\n\
             [[states]]\nname = \"b\"\n[[transitions]]\nfrom = \"a\"\naction = \"go\"\nto = \"a\"\n\
             prob = 0.5\n[[transitions]]\nfrom = \"a\"\naction = \"go\"\nto = \"b\"\nprob = {}\n\
             [[transitions]]\nfrom = \"b\"\naction = \"go\"\nto = \"b\"\nprob = 1.0\n",
            0.5 - d
        );
        let toml = kobuchi::smdp::parse::parse_model("<toml>", &toml)
            .map(|_| ())
            .map_err(|e| e.to_string());
        for (what, r) in [("drn", drn), ("umb", umb), ("tra", tra), ("toml", toml)] {
            assert_eq!(r.is_ok(), ok, "{what} with a sum of 1 − {d}: {r:?}");
        }
    }
}
