//! The PRISM reader on bad input and on the details of the language: every file of
//! `models/prism/bad/` is a located error (pinned under `golden/prism_errors/`), never
//! a panic; `--const` lists, quoted propositions and integer/real arithmetic checked
//! against direct evaluation.

use kobuchi::prism::{BuildOptions, build_str, expression_states, parse_consts};
use kobuchi::smdp::explicit::Value;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn bad_models_are_located_errors() {
    let dir = root().join("models/prism/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("bad corpus")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "prism"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "{} bad files", files.len());
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(root().join("golden/prism_errors"));
    settings.set_prepend_module_to_snapshot(false);
    settings.set_omit_expression(true);
    settings.bind(|| {
        for f in &files {
            let stem = f.file_stem().expect("stem").to_string_lossy().into_owned();
            let text = std::fs::read_to_string(f).expect("read");
            let shown = format!("models/prism/bad/{stem}.prism");
            let err = match build_str(&shown, &text, &[], &BuildOptions::default()) {
                Ok(_) => panic!("{shown} builds"),
                Err(e) => e,
            };
            assert!(err.span.end <= text.len(), "{shown}: span inside the file");
            insta::assert_snapshot!(stem.as_str(), err.to_string());
        }
    });
}

#[test]
fn const_lists_parse_and_name_every_undefined_constant() {
    assert_eq!(
        parse_consts("N=2, K=4,p=0.5").unwrap(),
        vec![
            ("N".into(), "2".into()),
            ("K".into(), "4".into()),
            ("p".into(), "0.5".into())
        ]
    );
    assert!(parse_consts("N").unwrap_err().contains("NAME=VALUE"));
    assert!(parse_consts("N=1,N=2").unwrap_err().contains("twice"));
    let text =
        std::fs::read_to_string(root().join("models/prism/bad/undefined_constant.prism")).unwrap();
    let e = build_str("u.prism", &text, &[], &BuildOptions::default()).unwrap_err();
    assert!(
        e.message.contains("`N`") && e.message.contains("`p`"),
        "{}",
        e.message
    );
    // With one given, the other is still named.
    let e = build_str(
        "u.prism",
        &text,
        &parse_consts("N=3").unwrap(),
        &BuildOptions::default(),
    )
    .unwrap_err();
    assert!(
        e.message.contains("`p`") && !e.message.contains("`N`"),
        "{}",
        e.message
    );
    let b = build_str(
        "u.prism",
        &text,
        &parse_consts("N=3,p=0.25").unwrap(),
        &BuildOptions::default(),
    )
    .unwrap();
    assert_eq!(b.model.num_states, 4);
    // A type mismatch and an unknown name are errors too.
    assert!(
        build_str(
            "u.prism",
            &text,
            &parse_consts("N=0.5,p=0.25").unwrap(),
            &BuildOptions::default()
        )
        .is_err()
    );
    assert!(
        build_str(
            "u.prism",
            &text,
            &parse_consts("N=3,p=0.25,Q=1").unwrap(),
            &BuildOptions::default()
        )
        .is_err()
    );
}

const ARITH: &str = r#"
dtmc
const int N = 7;
formula half = x/2;          // real division
formula q = floor(x/2);      // integer quotient
module m
  x : [0..N] init 0;
  b : bool init false;
  r : [-3..3] init 0;
  [] x<N -> (x'=x+1) & (b'=(mod(x+1,3)=0 <=> x+1>=3)) & (r'=max(-3, min(3, x - 2*ceil(half))));
  [] x=N -> true;
endmodule
label "pow" = pow(2, x) = 8 | pow(2.0, 0.5) > 1.41;
label "log" = log(8, 2) = 3 & x=3;
label "imp" = (x>5 => b) & !(x>2 => false) ;
label "div" = half = 1.5;
label "q" = q = 2;
"#;

fn val_int(v: &Value) -> i64 {
    match v {
        Value::Int(i) => *i,
        Value::Bool(b) => *b as i64,
    }
}

#[test]
fn arithmetic_follows_prism_rules() {
    let b = build_str("arith.prism", ARITH, &[], &BuildOptions::default()).unwrap();
    let m = &b.model;
    assert_eq!(m.num_states, 8);
    let vals = m.valuations.as_ref().unwrap();
    assert_eq!(vals.variables, vec!["x", "b", "r"]);
    for row in &vals.values {
        let x = val_int(&row[0]);
        if x > 0 {
            // b and r as set by the step from x-1 (evaluated here directly).
            let y = x; // value of x+1 in the predecessor
            assert_eq!(
                row[1],
                Value::Bool(((y % 3) == 0) == (y >= 3)),
                "b at x={x}"
            );
            let prev = x - 1;
            let half = prev as f64 / 2.0;
            let r = (prev - 2 * half.ceil() as i64).clamp(-3, 3);
            assert_eq!(val_int(&row[2]), r, "r at x={x}");
        }
    }
    let states_of = |l: &str| m.labels.iter().find(|(n, _)| n == l).unwrap().1.len();
    assert_eq!(states_of("pow"), 8); // pow(2.0,0.5) > 1.41 everywhere
    assert_eq!(states_of("log"), 1);
    // x>5 => b: x=6 (b: 6%3=0 <=> true) holds, x=7 (7%3!=0, 7>=3: false) fails; x<=2 fails the second part.
    assert_eq!(states_of("imp"), 4);
    assert_eq!(states_of("div"), 1);
    assert_eq!(states_of("q"), 2);
}

#[test]
fn quoted_propositions_are_expressions_over_valuations() {
    let b = build_str("arith.prism", ARITH, &[], &BuildOptions::default()).unwrap();
    let vals = b.model.valuations.as_ref().unwrap();
    let got = expression_states(&b.program, &b.model, "x>=N-2 & !b").unwrap();
    let want: Vec<u32> = (0..b.model.num_states)
        .filter(|&s| {
            val_int(&vals.values[s as usize][0]) >= 5
                && vals.values[s as usize][1] == Value::Bool(false)
        })
        .collect();
    assert_eq!(got, want);
    // A formula of the program may be used too.
    assert_eq!(
        expression_states(&b.program, &b.model, "q=3")
            .unwrap()
            .len(),
        2
    );
    let e = expression_states(&b.program, &b.model, "z=1").unwrap_err();
    assert!(e.to_string().contains("undefined identifier `z`"), "{e}");
    let e = expression_states(&b.program, &b.model, "x+1").unwrap_err();
    assert!(e.to_string().contains("Boolean"), "{e}");
}

#[test]
fn deadlocks_get_a_self_loop_a_label_and_a_warning() {
    let text = "mdp\nmodule m\n x : [0..3] init 0;\n [] x<3 -> (x'=x+1);\nendmodule\n";
    let b = build_str("d.prism", text, &[], &BuildOptions::default()).unwrap();
    let m = &b.model;
    let dl = &m.labels.iter().find(|(n, _)| n == "deadlock").unwrap().1;
    assert_eq!(dl.len(), 1);
    let s = dl[0];
    let c = m.choices(s).start;
    assert_eq!(m.entry_target[m.entries(c)].to_vec(), vec![s]);
    assert_eq!(b.warnings.len(), 1);
    assert!(b.warnings[0].contains("x=3"), "{:?}", b.warnings);
}

/// robot5 written in the PRISM language gives the same exact analysis as
/// models/robot5.toml: product size, W, W_p, Pr_max and the min risk (the dwell is the
/// reward "dwell" read as the mean of an exponential law, as the TOML grid states it).
#[test]
fn robot5_in_prism_equals_robot5_toml() {
    use kobuchi::exact::analysis::{Params, ProductKind, analyse};
    use kobuchi::smdp::explicit::SmdpReading;
    let toml = kobuchi::smdp::parse::load(&root().join("models/robot5.toml")).expect("toml loads");
    let spec = toml.spec.clone().expect("spec");
    let b =
        kobuchi::prism::load(&root().join("models/prism/robot5.prism"), &[]).expect("prism loads");
    let reading = SmdpReading {
        dwell_reward: Some("dwell".into()),
        exponential: true,
    };
    let prism = b.model.to_smdp(&reading).expect("SMDP reading");
    assert_eq!(prism.num_states(), toml.num_states());
    // Same moves and dwell laws, state by state ((x,y) ↔ x=..,y=..).
    for (s, name) in prism.states.iter().enumerate() {
        let (x, y) = name.split_once(',').expect("x=..,y=..");
        let cell = format!("({},{})", &x[2..], &y[2..]);
        let t = toml.state_by_name(&cell).expect("cell exists").0 as usize;
        let show = |m: &kobuchi::smdp::Smdp, s: usize| -> Vec<String> {
            let mut v: Vec<String> = m.choices[s]
                .iter()
                .map(|c| {
                    let mut outs: Vec<String> = c
                        .outcomes
                        .iter()
                        .map(|o| {
                            let n = &m.states[o.target.0 as usize];
                            let n = if n.starts_with('x') {
                                let (x, y) = n.split_once(',').unwrap();
                                format!("({},{})", &x[2..], &y[2..])
                            } else {
                                n.clone()
                            };
                            format!("{n}:{}:{:?}", o.prob, o.dwell)
                        })
                        .collect();
                    outs.sort();
                    format!("{} {}", m.actions[c.action.0 as usize], outs.join(" "))
                })
                .collect();
            v.sort();
            v
        };
        assert_eq!(show(&prism, s), show(&toml, t), "state {name}");
        let props: Vec<&String> = prism.labels[s]
            .iter()
            .filter(|l| *l != "init" && *l != "deadlock")
            .collect();
        assert_eq!(
            props,
            toml.labels[t].iter().collect::<Vec<_>>(),
            "labels of {name}"
        );
    }
    let phi = kobuchi::ltl::parse::parse(&spec.formula).unwrap();
    let d = kobuchi::automata::pipeline::translate(&phi, spec.k)
        .unwrap()
        .dkcba;
    let params = Params {
        risk: spec.risk,
        gamma_r: spec.gamma_r,
        eps_prob: 1e-12,
        eps_risk: 1e-11,
        eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
        kind: ProductKind::Full,
    };
    let a = analyse(&toml, &d, &params);
    let c = analyse(&prism, &d, &params);
    assert_eq!(a.product.num_states(), c.product.num_states());
    assert_eq!(a.product.num_transitions(), c.product.num_transitions());
    assert_eq!(
        a.winning.states.count_ones(..),
        c.winning.states.count_ones(..)
    );
    assert_eq!(
        a.winning.pairs.count_ones(..),
        c.winning.pairs.count_ones(..)
    );
    let (ia, ic) = (a.product.initial().index(), c.product.initial().index());
    assert!(
        (a.reach.values[kobuchi::product::ProdState::new(ia)]
            - c.reach.values[kobuchi::product::ProdState::new(ic)])
        .abs()
            <= 1e-9
    );
    assert_eq!(a.winning.states.contains(ia), c.winning.states.contains(ic));
    if a.winning.states.contains(ia) {
        assert!(
            (a.risk.values[kobuchi::product::ProdState::new(ia)]
                - c.risk.values[kobuchi::product::ProdState::new(ic)])
            .abs()
                <= 1e-9,
            "{} vs {}",
            a.risk.values[kobuchi::product::ProdState::new(ia)],
            c.risk.values[kobuchi::product::ProdState::new(ic)]
        );
    }
}

/// `export::prism::to_prism` of every models/*.toml reads back with the same
/// transition structure on the reachable states (matched by valuation).
#[test]
fn exported_prism_reads_back_to_the_same_model() {
    use kobuchi::export::prism::to_prism;
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 3);
    for f in &files {
        let m = kobuchi::smdp::parse::load(f).expect("model loads");
        if m.num_states() > 1000 {
            continue; // robot100: one command per choice makes 40 000 guards per state
        }
        let e = kobuchi::export::mdp::from_smdp(&m, &[]);
        let text = to_prism(&e);
        let b = build_str("export.prism", &text, &[], &BuildOptions::default())
            .unwrap_or_else(|d| panic!("{}: {d}", f.display()));
        let back = &b.model;
        let vals = back.valuations.as_ref().unwrap();
        let key = |row: &[Value]| -> Vec<i64> { row.iter().map(val_int).collect() };
        let orig_of: std::collections::HashMap<Vec<i64>, usize> = (0..e.num_states as usize)
            .map(|s| (e.valuation(s as u32).iter().map(val_int).collect(), s))
            .collect();
        // Reachable part of the original, from its initial state.
        let mut seen = vec![false; e.num_states as usize];
        let mut stack = vec![e.initial[0] as usize];
        seen[stack[0]] = true;
        while let Some(s) = stack.pop() {
            for c in e.choices(s as u32) {
                for k in e.entries(c) {
                    let t = e.entry_target[k] as usize;
                    if !seen[t] {
                        seen[t] = true;
                        stack.push(t);
                    }
                }
            }
        }
        assert_eq!(
            back.num_states as usize,
            seen.iter().filter(|x| **x).count(),
            "{}",
            f.display()
        );
        type Choice = (String, Vec<(Vec<i64>, u64)>);
        for s in 0..back.num_states {
            let o = orig_of[&key(&vals.values[s as usize])];
            let sorted = |mut v: Vec<(Vec<i64>, u64)>| {
                v.sort();
                v
            };
            let mut ours: Vec<Choice> = back
                .choices(s)
                .map(|c| {
                    let t = back
                        .entries(c)
                        .map(|k| {
                            (
                                key(&vals.values[back.entry_target[k] as usize]),
                                back.entry_value[k].to_bits(),
                            )
                        })
                        .collect();
                    (back.choice_label[c].clone().unwrap_or_default(), sorted(t))
                })
                .collect();
            let mut theirs: Vec<Choice> = e
                .choices(o as u32)
                .map(|c| {
                    let t = e
                        .entries(c)
                        .map(|k| {
                            (
                                e.valuation(e.entry_target[k]).iter().map(val_int).collect(),
                                e.entry_value[k].to_bits(),
                            )
                        })
                        .collect();
                    (e.choice_label[c].clone().unwrap(), sorted(t))
                })
                .collect();
            ours.sort();
            theirs.sort();
            assert_eq!(
                ours,
                theirs,
                "{}: state {}",
                f.display(),
                e.display_name(o as u32)
            );
        }
    }
}

/// An imported PRISM model exported again with `export::prism::to_prism` (its SMDP
/// reading: jump chains for rates) reads back to the same SMDP transition structure.
#[test]
fn imported_models_export_and_read_back() {
    use kobuchi::export::prism::to_prism;
    use kobuchi::smdp::explicit::SmdpReading;
    for f in ["rover.nm", "robot5.prism", "queue.sm", "repair.ma"] {
        let b = kobuchi::prism::load(&root().join("models/prism").join(f), &[]).expect("loads");
        let smdp = b.model.to_smdp(&SmdpReading::default()).expect("SMDP");
        let e = kobuchi::export::mdp::from_smdp(&smdp, &[]);
        let text = to_prism(&e);
        let back = build_str("export.prism", &text, &[], &BuildOptions::default())
            .unwrap_or_else(|d| panic!("{f}: {d}"));
        let m = &back.model;
        assert_eq!(m.num_states as usize, smdp.num_states(), "{f}");
        let vals = m.valuations.as_ref().unwrap();
        // The exported state of SMDP state i has the valuation of e's state i.
        let index_of: std::collections::HashMap<Vec<i64>, usize> = (0..e.num_states as usize)
            .map(|i| (e.valuation(i as u32).iter().map(val_int).collect(), i))
            .collect();
        let orig = |s: u32| {
            index_of[&vals.values[s as usize]
                .iter()
                .map(val_int)
                .collect::<Vec<_>>()]
        };
        for s in 0..m.num_states {
            let o = orig(s);
            let mut ours: Vec<(String, Vec<(usize, u64)>)> = m
                .choices(s)
                .map(|c| {
                    let mut t: Vec<(usize, u64)> = m
                        .entries(c)
                        .map(|k| (orig(m.entry_target[k]), m.entry_value[k].to_bits()))
                        .collect();
                    t.sort();
                    (m.choice_label[c].clone().unwrap_or_default(), t)
                })
                .collect();
            let mut theirs: Vec<(String, Vec<(usize, u64)>)> = smdp.choices[o]
                .iter()
                .map(|c| {
                    let mut t: Vec<(usize, u64)> = c
                        .outcomes
                        .iter()
                        .map(|x| (x.target.0 as usize, x.prob.to_bits()))
                        .collect();
                    t.sort();
                    (
                        kobuchi::smdp::names::action_names(&smdp.actions)[c.action.0 as usize]
                            .clone(),
                        t,
                    )
                })
                .collect();
            if e.model_type == kobuchi::smdp::explicit::ModelType::Dtmc {
                // A DTMC export has unlabelled commands.
                theirs.iter_mut().for_each(|c| c.0.clear());
            }
            ours.sort();
            theirs.sort();
            assert_eq!(ours, theirs, "{f}: state {}", smdp.states[o]);
        }
    }
}

/// The CLI reads PRISM files: an undefined constant is a located error naming all of
/// them (exit 2); with `--const` the check runs.
#[test]
fn cli_reads_prism_with_consts() {
    let file = root().join("models/prism/bad/undefined_constant.prism");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "check",
            file.to_str().unwrap(),
            "--spec",
            "F \"x=3\"",
            "-k",
            "5",
        ];
        args.extend(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_kobuchi"))
            .args(&args)
            .output()
            .expect("runs")
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("undefined constants `N`, `p`")
            && err.contains("undefined_constant.prism:3:11"),
        "{err}"
    );
    let o = run(&["--const", "N=3,p=0.5"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The builder's warning reaches standard error.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning:") && err.contains("deadlock in state x=3"),
        "{err}"
    );
    // K = 5: x=3 within 4 steps; the walk moves up with probability p, else stays, so
    // P = P(at least 3 moves in 4 steps) = p⁴ + 4p³(1−p) = p³(1 + 3(1−p)).
    let p: f64 = 0.5;
    let want = p.powi(3) * (1.0 + 3.0 * (1.0 - p));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains(&format!("Pr_max = {want}")), "{out}");
}

/// Pathological input is an error, not a stack overflow: deep nesting, long operator
/// chains, unary towers, huge ranges.
#[test]
fn pathological_expressions_are_errors() {
    let cases = [
        format!("dtmc\nmodule m\n x : [0..1];\n [] {}true{} -> true;\nendmodule\n", "(".repeat(100_000), ")".repeat(100_000)),
        format!("dtmc\nmodule m\n x : [0..1];\n [] x{} = 0 -> true;\nendmodule\n", "+1".repeat(100_000)),
        format!("dtmc\nmodule m\n x : [0..1];\n [] {}true -> true;\nendmodule\n", "!".repeat(100_000)),
        format!("dtmc\nmodule m\n x : [0..1];\n [] x={}1 -> true;\nendmodule\n", "-".repeat(100_000)),
        "dtmc\nmodule m\n x : [-9223372036854775807..9223372036854775807];\n [] true -> true;\nendmodule\n".to_string(),
    ];
    for text in &cases {
        let e = build_str("p.prism", text, &[], &BuildOptions::default()).expect_err("rejected");
        assert!(e.span.end <= text.len());
        assert!(
            e.message.contains("nested")
                || e.message.contains("operators")
                || e.message.contains("too large"),
            "{}",
            e.message
        );
    }
}
