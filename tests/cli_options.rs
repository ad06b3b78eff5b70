//! One option vocabulary and one loader: the same options mean the same thing in every
//! subcommand, and the same bad input gives the same message (and exit code) from each.

#[path = "common/bin.rs"]
mod bin;
use bin::kobuchi;

/// Every subcommand that loads a problem, with the options that make it do so.
const COMMANDS: &[&[&str]] = &[
    &["check"],
    &["learn", "--episodes", "1"],
    &["validate", "--runs", "1", "--episodes", "1"],
    &["evaluate", "--policy", "policies/bad/unknown_state.json"],
    &["sweep", "--format", "json"],
    &["export", "--what", "product"],
];

/// Runs every command on `model` with `extra` and returns (exit code, stderr) of each.
fn all(model: &str, extra: &[&str]) -> Vec<(Option<i32>, String)> {
    COMMANDS
        .iter()
        .map(|cmd| {
            let mut args = vec![cmd[0], model];
            args.extend_from_slice(&cmd[1..]);
            args.extend_from_slice(extra);
            let out = kobuchi(&args);
            (
                out.status.code(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            )
        })
        .collect()
}

fn assert_same(results: &[(Option<i32>, String)], code: i32, needle: &str) {
    for (i, (c, err)) in results.iter().enumerate() {
        assert_eq!(*c, Some(code), "{:?}: {err}", COMMANDS[i]);
        assert!(err.contains(needle), "{:?}: {err}", COMMANDS[i]);
        assert!(!err.contains("error: error:"), "{err}");
        assert_eq!(err, &results[0].1, "{:?} differs from check", COMMANDS[i]);
    }
}

#[test]
fn a_bad_spec_gives_one_located_message_everywhere() {
    let r = all("models/robot5.toml", &["--spec", "G F a &"]);
    assert_same(&r, 2, "--spec:1:8: error:");
}

#[test]
fn a_bad_model_spec_names_the_file_everywhere() {
    let r = all("models/bad/bad_formula.toml", &[]);
    assert_same(&r, 2, "models/bad/bad_formula.toml:");
}

#[test]
fn limits_and_unknown_states_name_their_source_everywhere() {
    let r = all("models/robot5.toml", &["-k", "100000"]);
    assert_same(&r, 2, "error: -k 100000 is too large");
    let r = all("models/robot5.toml", &["--initial", "(9,9)"]);
    assert_same(
        &r,
        2,
        "error: unknown state `(9,9)` given to --initial; models/robot5.toml has 25 states",
    );
    let r = all(
        "models/queue.toml",
        &[
            "--spec",
            // queue's labels (an unknown proposition would be refused first).
            "G F empty <-> full <-> lost <-> empty <-> full <-> lost <-> empty <-> full <-> lost <-> empty <-> full <-> lost <-> empty <-> full <-> lost",
        ],
    );
    assert_same(&r, 2, "--spec:1:1: error: the negation normal form");
}

#[test]
fn learn_and_validate_take_k_spec_and_initial() {
    // The overrides change the problem learn and validate solve, as they do check's.
    let out = kobuchi(&[
        "learn",
        "models/robot5.toml",
        "--initial",
        "(3,3)",
        "-k",
        "12",
        "--spec",
        "G F a & G !c",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("initial state (3,3) ["), "{text}");
    let out = kobuchi(&[
        "validate",
        "models/robot5.toml",
        "-k",
        "12",
        "--runs",
        "2",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Pr_max at (5,5) for K = 12 is 9/16 (docs/counting.md), the same truth check sees.
    let c = kobuchi(&[
        "check",
        "models/robot5.toml",
        "-k",
        "12",
        "--format",
        "json",
    ]);
    let c: serde_json::Value = serde_json::from_slice(&c.stdout).unwrap();
    assert_eq!(c["initial"]["sat_prob"].as_f64(), Some(9.0 / 16.0));
    assert_eq!(v["wp_size"].as_u64(), c["winning"]["pairs"].as_u64(), "{v}");
}

#[test]
fn export_format_and_product_kind_are_the_common_options() {
    let new = kobuchi(&[
        "export",
        "models/queue.toml",
        "--format",
        "dot",
        "--product=full",
    ]);
    let old = kobuchi(&[
        "export",
        "models/queue.toml",
        "--to",
        "dot",
        "--what",
        "product",
        "--full",
    ]);
    assert!(
        new.status.success(),
        "{}",
        String::from_utf8_lossy(&new.stderr)
    );
    assert_eq!(new.stdout, old.stdout);
    // `--product full` and `--product=full` are one option; `--product KIND` alone
    // implies `--what product`.
    let spaced = kobuchi(&[
        "export",
        "models/queue.toml",
        "--format",
        "dot",
        "--what",
        "product",
        "--product",
        "full",
    ]);
    assert_eq!(spaced.stdout, new.stdout);
    let reach = kobuchi(&[
        "export",
        "--product",
        "reachable",
        "models/queue.toml",
        "--format",
        "dot",
    ]);
    assert!(reach.status.success());
    assert_ne!(
        reach.stdout, new.stdout,
        "reachable and full products differ"
    );
}

/// The eight subcommands, each with what it needs besides the options under test
/// (`MODEL` is replaced by the model, `PHI` by the formula).
const ALL: &[&[&str]] = &[
    &["translate", "PHI"],
    &["check", "MODEL"],
    &["learn", "MODEL", "--episodes", "1"],
    &["validate", "MODEL", "--runs", "1", "--episodes", "1"],
    &[
        "evaluate",
        "MODEL",
        "--policy",
        "policies/bad/unknown_state.json",
    ],
    &["sweep", "MODEL"],
    &["export", "MODEL"],
    &["crosscheck", "-f", "PHI"],
];

fn run_all(commands: &[&[&str]], extra: &[&str]) -> Vec<(Option<i32>, String, String)> {
    commands
        .iter()
        .map(|cmd| {
            let mut args: Vec<&str> = cmd
                .iter()
                .map(|a| match *a {
                    "MODEL" => "models/robot5.toml",
                    "PHI" => "G F a",
                    a => a,
                })
                .collect();
            args.extend_from_slice(extra);
            let out = kobuchi(&args);
            (
                out.status.code(),
                String::from_utf8_lossy(&out.stdout).into_owned(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            )
        })
        .collect()
}

#[test]
fn one_k_grammar_everywhere() {
    // A bad -k is the same error, exit 2, in all eight subcommands.
    let r = run_all(ALL, &["-k", "3..x"]);
    for (i, (code, _, err)) in r.iter().enumerate() {
        assert_eq!(*code, Some(2), "{:?}: {err}", ALL[i]);
        assert!(
            err.contains("`3..x`: expected K, K1,K2,… or A..B"),
            "{:?}: {err}",
            ALL[i]
        );
        assert_eq!(err, &r[0].2, "{:?} differs from translate", ALL[i]);
    }
    // A list where one K is needed: one message from the six that take one K.
    let single: Vec<&[&str]> = ALL
        .iter()
        .copied()
        .filter(|c| !["sweep", "crosscheck"].contains(&c[0]))
        .collect();
    let r = run_all(&single, &["-k", "1,5,9"]);
    for (i, (code, _, err)) in r.iter().enumerate() {
        assert_eq!(*code, Some(2), "{:?}: {err}", single[i]);
        assert!(err.contains("-k: this subcommand takes one K"), "{err}");
        assert_eq!(err, &r[0].2, "{:?} differs", single[i]);
    }
    // The same list and range are Ks of sweep and crosscheck.
    for k in ["8,9", "8..9"] {
        let out = kobuchi(&["sweep", "models/robot5.toml", "-k", k, "--format", "json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["points"].as_array().unwrap().len(), 2);
        let out = kobuchi(&["crosscheck", "-f", "G F a", "-k", k, "--format", "json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn every_subcommand_takes_format_json_and_output() {
    let dir = tempfile::tempdir().unwrap();
    for cmd in ALL {
        if cmd[0] == "evaluate" {
            continue; // needs a good policy: below
        }
        let file = dir.path().join(format!("{}.out", cmd[0]));
        let format = match cmd[0] {
            "export" => "dot",
            _ => "json",
        };
        let extra = ["--format", format, "-o", file.to_str().unwrap(), "-k", "2"];
        let r = run_all(&[cmd], &extra);
        assert_eq!(r[0].0, Some(0), "{cmd:?}: {}", r[0].2);
        assert!(r[0].1.is_empty(), "{cmd:?} wrote to stdout");
        let text = std::fs::read_to_string(&file).unwrap();
        if format == "json" {
            let first = text.lines().next().unwrap_or("");
            assert!(first.starts_with('{'), "{cmd:?}: {text}");
        }
    }
    let p = dir.path().join("p.json");
    let p = p.to_str().unwrap();
    let out = kobuchi(&["check", "models/robot5.toml", "--save-policy", p]);
    assert!(out.status.success());
    let o = dir.path().join("e.json");
    let out = kobuchi(&[
        "evaluate",
        "models/robot5.toml",
        "--policy",
        p,
        "--format",
        "json",
        "-o",
        o.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&o).unwrap()).unwrap();
    assert_eq!(v["initial"]["sat_prob"].as_f64(), Some(249.0 / 256.0));
}

#[test]
fn sweep_takes_the_model_options() {
    // A PRISM model with undefined constants can be swept: --const reaches the loader.
    let model = "models/prism/bad/undefined_constant.prism";
    let base = ["sweep", model, "--spec", "F \"x=3\"", "-k", "1..3"];
    let out = kobuchi(&base);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--const"));
    let mut args = base.to_vec();
    args.extend(["--const", "N=3,p=0.5", "--format", "json"]);
    let out = kobuchi(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // F "x=3" within K-1 steps of a chain that moves with probability 1/2: 0 for K < 4.
    for p in v["points"].as_array().unwrap() {
        assert_eq!(p["pr_max"].as_f64(), Some(0.0), "{p}");
    }
    // The other model options are accepted too.
    let out = kobuchi(&[
        "sweep",
        "models/prism/robot5.prism",
        "--spec",
        "G F a & G F b & G !c",
        "-k",
        "20",
        "--dwell-reward",
        "dwell",
        "--dwell-dist",
        "exponential",
        "--input-format",
        "prism",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["points"][0]["pr_max"].as_f64(), Some(249.0 / 256.0));
    // --automaton: Spot's B for ¬φ gives the Pr_max and |W| of kobuchi's translation
    // (as `check --automaton` does at K = 20, README).
    let sweep = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            "models/robot5.toml",
            "-k",
            "19,20",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        let out = kobuchi(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let pts = v["points"].as_array().unwrap().clone();
        pts.iter()
            .map(|p| (p["pr_max"].as_f64(), p["winning_states"].as_u64()))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        sweep(&["--automaton", "formulas/hoa/phi_ex_spot.hoa"]),
        sweep(&[])
    );
}

#[test]
fn one_default_seed_and_distinct_tolerances() {
    // --seed defaults to 0 wherever it exists: the default run equals --seed 0.
    for cmd in [
        &["learn", "models/robot5.toml", "--episodes", "50"][..],
        &[
            "validate",
            "models/robot5.toml",
            "--runs",
            "1",
            "--episodes",
            "50",
        ][..],
        &["crosscheck", "-f", "G F a"][..],
    ] {
        let a = kobuchi(cmd);
        let mut with = cmd.to_vec();
        with.extend(["--seed", "0"]);
        let b = kobuchi(&with);
        assert!(a.status.success(), "{cmd:?}");
        assert_eq!(a.stdout, b.stdout, "{cmd:?}");
    }
    // sweep's convergence tolerance is --sweep-tolerance; --epsilon is the PAC width
    // of learn and validate only.
    let out = kobuchi(&[
        "sweep",
        "models/robot5.toml",
        "-k",
        "19..20",
        "--epsilon",
        "0.1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = kobuchi(&[
        "sweep",
        "models/robot5.toml",
        "-k",
        "19..20",
        "--sweep-tolerance",
        "0.1",
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["epsilon"].as_f64(), Some(0.1));
}

#[test]
fn formula_and_formula_file_are_the_same_options_where_given() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f.ltl");
    std::fs::write(&f, "G F a\n").unwrap();
    let f = f.to_str().unwrap();
    let a = kobuchi(&["translate", "-f", "G F a"]);
    let b = kobuchi(&["translate", "-F", f]);
    let c = kobuchi(&["translate", "G F a"]);
    assert!(a.status.success() && b.status.success());
    assert_eq!(a.stdout, b.stdout);
    assert_eq!(a.stdout, c.stdout);
    let a = kobuchi(&["crosscheck", "-f", "G F a"]);
    let b = kobuchi(&["crosscheck", "-F", f]);
    let c = kobuchi(&["crosscheck", "--formula-file", f]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(a.stdout, b.stdout);
    assert_eq!(a.stdout, c.stdout);
}

/// One rule for a proposition that is no label, on every kind of model and in every
/// subcommand: exit 2 with the same located error, listing the model's labels (robot5's
/// are a, b, c; the PRISM builder, DRN and `.lab` add Storm's `init`) and suggesting the closest. The
/// explicit files are robot5 exported by `kobuchi export`.
#[test]
fn an_unknown_proposition_is_one_error_in_every_model_kind() {
    let dir = tempfile::tempdir().expect("temp dir");
    let stem = dir.path().join("r5");
    let stem = stem.to_str().unwrap();
    for (to, out) in [
        ("drn", format!("{stem}.drn")),
        ("umb", format!("{stem}.umb")),
        ("explicit", stem.to_string()),
    ] {
        let o = kobuchi(&[
            "export",
            "models/robot5.toml",
            "--what",
            "model",
            "--to",
            to,
            "-o",
            &out,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (drn, umb, tra) = (
        format!("{stem}.drn"),
        format!("{stem}.umb"),
        format!("{stem}.tra"),
    );
    let head = "--spec:1:5: error: proposition \"zz\" is not a label of the model";
    let cases: &[(&str, &str)] = &[
        ("models/robot5.toml", "expected \"a\", \"b\", \"c\"\n"),
        (
            "models/prism/robot5.prism",
            "expected \"a\", \"b\", \"c\", \"init\"\n",
        ),
        (&drn, "expected \"a\", \"b\", \"c\", \"init\"\n"),
        (&umb, "expected \"a\", \"b\", \"c\"\n"),
        (&tra, "expected \"a\", \"b\", \"c\", \"init\"\n"),
    ];
    for (model, labels) in cases {
        let r = all(model, &["--spec", "G F zz", "-k", "2"]);
        assert_same(&r, 2, head);
        assert!(r[0].1.contains(labels), "{model}: {}", r[0].1);
        let r = all(model, &["--spec", "G F a & G F bb", "-k", "2"]);
        assert_same(&r, 2, "did you mean \"b\"?");
    }
    // The APs of an automaton file, for ¬φ or for φ: the same error, at the AP.
    let hoa = dir.path().join("gfzz.hoa");
    std::fs::write(
        &hoa,
        "HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"zz\"\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[0] 0 {0}\n[!0] 0\n--END--\n",
    )
    .expect("write");
    let hoa = hoa.to_str().unwrap();
    for option in ["--automaton", "--phi-automaton"] {
        let r = all("models/robot5.toml", &[option, hoa, "-k", "2"]);
        assert_same(
            &r,
            2,
            &format!("{hoa}:4:7: error: proposition \"zz\" is not a label of the model"),
        );
        assert!(
            r[0].1.contains("expected \"a\", \"b\", \"c\"\n"),
            "{}",
            r[0].1
        );
    }
}

/// Options that do not apply to a model kind warn in every subcommand that loads one
/// (`--const` and `--dwell-reward` on a TOML model: it has no constants and gives its
/// own dwell laws), and `export --what model` too.
#[test]
fn options_that_do_not_apply_warn_in_every_subcommand() {
    let extra = ["--const", "N=2", "--dwell-reward", "time"];
    let mut results = all("models/robot5.toml", &extra);
    let mut args = vec!["export", "models/robot5.toml", "--what", "model"];
    args.extend(extra);
    let o = kobuchi(&args);
    results.push((
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    ));
    for (i, (_, err)) in results.iter().enumerate() {
        let cmd = COMMANDS.get(i).map_or("export --what model", |c| c[0]);
        assert!(
            err.contains(
                "warning: models/robot5.toml: --const is ignored: a TOML model has no constants"
            ),
            "{cmd}: {err}"
        );
        assert!(
            err.contains("--dwell-reward is ignored: a TOML model gives its own dwell laws"),
            "{cmd}: {err}"
        );
    }
}
