//! Small command-line behaviours (issue 16, item 9): a closed pipe ends output quietly,
//! `--help` says what `kobuchi` alone does, a missing policy file names its option, Storm's scheduler JSON is recognised by its contents, and reports speak
//! in words, not Rust names.

#[path = "common/bin.rs"]
mod bin;
use bin::{crate_dir, kobuchi};
use std::io::Read as _;
use std::process::{Command, Stdio};

/// Runs `kobuchi ARGS` with its standard output closed after the first `n` bytes; the
/// exit status and standard error.
fn closed_after(args: &[&str], n: usize) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_kobuchi"))
        .args(args)
        .current_dir(crate_dir())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    let mut out = child.stdout.take().unwrap();
    let mut buf = vec![0u8; n];
    out.read_exact(&mut buf).expect("some output");
    drop(out);
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (child.wait().unwrap(), err)
}

#[test]
fn a_closed_pipe_is_quiet() {
    let f = std::fs::read_dir(crate_dir().join("formulas"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ltl"))
        .min()
        .unwrap();
    let (status, err) = closed_after(&["translate", "-F", f.to_str().unwrap()], 8);
    assert!(status.success(), "{status}: {err}");
    assert!(
        !err.contains("Broken pipe") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn help_says_what_kobuchi_alone_does() {
    let out = kobuchi(&["--help"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Without a subcommand"), "{text}");
    assert!(text.contains("out/"), "{text}");
}

#[test]
fn a_missing_file_names_its_option() {
    let out = kobuchi(&[
        "evaluate",
        "models/robot5.toml",
        "--policy",
        "no/such/policy.json",
    ]);
    // A missing input file is bad input, exit 2 (tests/robustness.rs); the option is named.
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("--policy no/such/policy.json"), "{err}");
}

#[test]
fn storm_scheduler_json_is_recognised_by_its_contents() {
    let f = "policies/bad/storm-memory.json";
    let run = |extra: &[&str]| {
        let mut args = vec![
            "evaluate",
            "models/robot5.toml",
            "--product",
            "reachable",
            "--policy",
            f,
        ];
        args.extend_from_slice(extra);
        let out = kobuchi(&args);
        (out.status.code(), String::from_utf8(out.stderr).unwrap())
    };
    let given = run(&["--policy-format", "storm"]);
    assert_eq!(given.0, Some(2));
    assert_eq!(run(&[]), given);
}

#[test]
fn reports_name_learners_and_products_in_words() {
    let out = kobuchi(&[
        "validate",
        "models/queue.toml",
        "--runs",
        "1",
        "--seed",
        "1",
        "--episodes",
        "200",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("(learner shared, product full, 1 run, seed 1)"),
        "{text}"
    );
    assert!(
        !text.contains(" 1 runs") && !text.contains("(1 runs"),
        "{text}"
    );
}

/// `--initial` names a PRISM state by its valuation in any order of the variables (or
/// joined by `&`): each spelling picks the same state `x=2,y=3` as its name does.
#[test]
fn initial_accepts_the_variables_in_any_order() {
    let run = |init: &str| {
        let o = kobuchi(&[
            "check",
            "models/prism/robot5.prism",
            "--spec",
            "G F \"a\" & G !\"c\"",
            "-k",
            "5",
            "--initial",
            init,
            "--format",
            "json",
        ]);
        assert!(
            o.status.success(),
            "{init}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
        j["initial"].clone()
    };
    let want = run("x=2,y=3");
    assert_eq!(want["state"], "x=2,y=3", "{want}");
    for other in ["y=3,x=2", "y=3, x=2", "y = 3 & x = 2"] {
        assert_eq!(run(other), want, "{other}");
    }
    let o = kobuchi(&["check", "models/prism/robot5.prism", "--initial", "y=3,z=2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown state `y=3,z=2`"));
}

/// Options that do not apply to the model kind warn on stderr and change nothing:
/// `--const` and `--dwell-reward` on a TOML model.
#[test]
fn options_that_do_not_apply_to_a_toml_model_warn() {
    let plain = kobuchi(&["check", "models/robot5.toml", "--format", "json"]);
    let with = kobuchi(&[
        "check",
        "models/robot5.toml",
        "--format",
        "json",
        "--const",
        "N=2",
        "--dwell-reward",
        "time",
    ]);
    assert!(with.status.success());
    assert_eq!(with.stdout, plain.stdout, "the report is the same");
    let err = String::from_utf8_lossy(&with.stderr);
    assert!(
        err.contains("--const is ignored: a TOML model has no constants"),
        "{err}"
    );
    assert!(
        err.contains("--dwell-reward is ignored: a TOML model gives its own dwell laws"),
        "{err}"
    );
    assert!(!String::from_utf8_lossy(&plain.stderr).contains("ignored"));
}
