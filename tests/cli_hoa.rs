//! The CLI ends of issue 10's automaton part: `check --automaton FILE.hoa` with Spot's
//! NBA for ¬φ_ex gives the numbers of kobuchi's own translation on robot5 and names the
//! file; the split (equivalent) NBA gives other numbers; a bad file is a located error
//! (exit 2); `crosscheck` passes against Spot, fails (exit 1) with a broken automaton,
//! and pins and compares snapshots.

#[path = "common/oracle.rs"]
mod oracle;

#[path = "common/bin.rs"]
mod bin;

use bin::{crate_dir, json_of, kobuchi};
use serde_json::Value;

#[test]
fn check_with_spots_automaton_gives_the_same_numbers() {
    let ours = json_of(&["check", "models/robot5.toml", "--format", "json"]);
    let mut spot = json_of(&[
        "check",
        "models/robot5.toml",
        "--automaton",
        "formulas/hoa/phi_ex_spot.hoa",
        "--format",
        "json",
    ]);
    let src = spot
        .as_object_mut()
        .unwrap()
        .remove("automaton_source")
        .expect("the automaton is named");
    assert!(
        spot.as_object_mut()
            .unwrap()
            .remove("automaton_name")
            .is_some()
    );
    let sha = kobuchi::automata::source::sha256_hex(
        &std::fs::read(crate_dir().join("formulas/hoa/phi_ex_spot.hoa")).unwrap(),
    );
    assert_eq!(
        src,
        format!("formulas/hoa/phi_ex_spot.hoa (sha256 {})", &sha[..16])
    );
    assert!(ours.get("automaton_source").is_none());
    // Everything else (sizes, W, W_p, Pr_max, risk, policy, explanation) is identical,
    // except the memory names, which spell counting functions over B's own state numbers.
    let strip = |v: &Value| {
        let mut v = v.clone();
        for e in v["policy"].as_array_mut().unwrap() {
            e.as_object_mut().unwrap().remove("memory");
        }
        v["initial"].as_object_mut().unwrap().remove("memory");
        for e in v["initial_states"].as_array_mut().unwrap() {
            e.as_object_mut().unwrap().remove("memory");
        }
        if let Some(path) = v["explanation"]["witness"]["path"].as_array_mut() {
            for e in path {
                e.as_object_mut().unwrap().remove("memory");
            }
        }
        v
    };
    assert!(strip(&ours) == strip(&spot), "the reports differ");
    assert_eq!(ours["initial"]["sat_prob"], 249.0 / 256.0);
    let split = json_of(&[
        "check",
        "models/robot5.toml",
        "--automaton",
        "formulas/hoa/phi_ex_split.hoa",
        "--format",
        "json",
    ]);
    assert_eq!(split["automaton_states"], 862);
    assert_eq!(split["winning"]["states"], 13968);
    let p = split["initial"]["sat_prob"].as_f64().unwrap();
    assert!((p - 4051.0 / 4096.0).abs() < 1e-9, "{p}");
    let text = kobuchi(&[
        "check",
        "models/robot5.toml",
        "--automaton",
        "formulas/hoa/phi_ex_split.hoa",
    ]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("B from formulas/hoa/phi_ex_split.hoa"));
}

#[test]
fn check_with_a_bad_automaton_is_a_located_error() {
    let out = kobuchi(&[
        "check",
        "models/robot5.toml",
        "--automaton",
        "formulas/bad_hoa/ap_model_lacks.hoa",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with(
            "formulas/bad_hoa/ap_model_lacks.hoa:4:15: error: proposition \"d\" is not a label of the model"
        ),
        "{err}"
    );
    let out = kobuchi(&[
        "check",
        "models/robot5.toml",
        "--automaton",
        "formulas/bad_hoa/rabin.hoa",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Rabin acceptance"));
    // A missing file is bad input too (exit 2), and the option is named.
    for option in ["--automaton", "--phi-automaton"] {
        let out = kobuchi(&["check", "models/robot5.toml", option, "no/such.hoa"]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with(&format!(
                "error: {option} no/such.hoa: cannot read the file: "
            )),
            "{err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn crosscheck_subcommand() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let tool = format!(
        "{{spot}}{} -c 'import spot,sys; open(sys.argv[2],\"w\").write(spot.translate(sys.argv[1],\"Buchi\",\"SBAcc\").to_str(\"hoa\"))' %f %O",
        py.display()
    );
    let dir = tempfile::tempdir().unwrap();
    let snap = dir.path().join("sizes.json");
    let snap_s = snap.to_str().unwrap();
    let out = kobuchi(&[
        "crosscheck",
        "-F",
        "formulas/paper.ltl",
        "--tool",
        &tool,
        "-k",
        "2,3",
        "--snapshot",
        snap_s,
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains(" 0 failures"), "{text}");
    assert!(text.contains("spot(!φ)"), "{text}");
    // The same run against its own snapshot: no change.
    let out = kobuchi(&[
        "crosscheck",
        "-F",
        "formulas/paper.ltl",
        "-k",
        "2,3",
        "--tool",
        &tool,
        "--compare-snapshot",
        snap_s,
        "--format",
        "json",
    ]);
    assert!(out.status.success());
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    let d = &j["snapshot_diff"];
    assert_eq!(d["grew"], serde_json::json!([]));
    assert_eq!(d["broke"], serde_json::json!([]));
    assert_eq!(d["added"], serde_json::json!([]));
    // A broken automaton for ¬φ_ex (the split file with its loop edge removed).
    let broken = std::fs::read_to_string(crate_dir().join("formulas/hoa/phi_ex_spot.hoa"))
        .unwrap()
        .replace("[!0&!1] 2\n", "");
    let bad = dir.path().join("broken.hoa");
    std::fs::write(&bad, broken).unwrap();
    let out = kobuchi(&[
        "crosscheck",
        "-f",
        "G F a & G F b & G !c",
        "--neg-automaton",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("FAIL formula 1"), "{text}");
    assert!(text.contains("(wrong: hoa1(!φ))"), "{text}");
    assert!(text.contains("cycle{"), "{text}");
}

#[test]
fn learn_names_the_automaton() {
    let j = json_of(&[
        "learn",
        "models/robot5.toml",
        "--automaton",
        "formulas/hoa/phi_ex_split.hoa",
        "--format",
        "json",
    ]);
    assert!(
        j["automaton_source"]
            .as_str()
            .unwrap()
            .starts_with("formulas/hoa/phi_ex_split.hoa (sha256 ")
    );
    let plain = json_of(&["learn", "models/robot5.toml", "--format", "json"]);
    assert!(plain.get("automaton_source").is_none());
}

/// The diagnostic `kobuchi ARGS` writes (exit 2), pinned under golden/hoa_errors/.
fn refusal(name: &str, args: &[&str]) {
    let out = kobuchi(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    assert!(out.stdout.is_empty(), "no report on a refusal");
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(crate_dir().join("golden/hoa_errors"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| insta::assert_snapshot!(name, String::from_utf8_lossy(&out.stderr)));
}

/// Issue 16, item 1: `kobuchi translate 'F a'` writes B for ¬(F a), an automaton for
/// `G !a`; given as `--automaton` for φ = `G !a` it is refused with a word B accepts
/// and φ satisfies (φ evaluated on it directly); for φ = `F a` it is accepted.
#[test]
fn an_automaton_for_phi_given_as_automaton_is_refused_with_a_lasso() {
    let file = "formulas/hoa/translate_f_a.hoa";
    let translated = kobuchi(&["translate", "F a"]);
    assert_eq!(
        String::from_utf8_lossy(&translated.stdout),
        std::fs::read_to_string(crate_dir().join(file)).unwrap(),
        "the file is what `kobuchi translate 'F a'` writes"
    );
    refusal(
        "automaton_for_phi",
        &[
            "check",
            "models/robot5.toml",
            "--spec",
            "G !a",
            "--automaton",
            file,
        ],
    );
    // The word of the message, read back: B accepts it and G !a holds on it.
    use kobuchi::automata::against::{Verdict, meets};
    let b = kobuchi::automata::source::load_hoa(&crate_dir().join(file), None).unwrap();
    let phi = kobuchi::ltl::parse::parse("G !a").unwrap();
    let Verdict::Word { lasso, aps } = meets(&phi, &b, true).unwrap() else {
        panic!("L(B) ∩ L(G !a) is not empty");
    };
    assert_eq!(kobuchi::ltl::print::lasso_text(&lasso, &aps), "cycle{!a}");
    assert!(b.accepts(&lasso) && kobuchi::ltl::eval::eval(&phi.ltl, &lasso));
    let ok = json_of(&[
        "check",
        "models/robot5.toml",
        "--spec",
        "F a",
        "--automaton",
        file,
        "--format",
        "json",
    ]);
    assert_eq!(ok["formula"], "F a");
    assert_eq!(ok["automaton_name"], "!(F a)");
    // The model's own [spec] φ_ex is checked too: G !a excludes G F a, so B is fine.
    assert!(
        kobuchi(&["check", "models/robot5.toml", "--automaton", file])
            .status
            .success()
    );
}

/// With `--automaton` alone on a model without [spec], the automaton is the
/// specification: the reports name it (text and JSON) and give no formula.
#[test]
fn an_automaton_alone_is_the_specification() {
    let args = [
        "check",
        "models/prism/robot5.prism",
        "-k",
        "3",
        "--automaton",
        "formulas/hoa/phi_ex_spot.hoa",
    ];
    let j = json_of(&[&args[..], &["--format", "json"]].concat());
    assert_eq!(j["formula"], Value::Null);
    let name = j["automaton_name"].as_str().unwrap().to_string();
    assert!(!name.is_empty());
    let text = String::from_utf8(kobuchi(&args).stdout).unwrap();
    assert!(
        text.contains(&format!(
            "spec       the automaton {name} (no formula)   K = 3"
        )),
        "{text}"
    );
    // The same numbers as with the formula the automaton is for.
    let with = json_of(
        &[
            &args[..],
            &["--spec", "G F a & G F b & G !c", "--format", "json"],
        ]
        .concat(),
    );
    assert_eq!(with["initial"], j["initial"]);
    assert_eq!(with["winning"], j["winning"]);
    // Without formula and automaton it is still an error naming both ways out.
    let out = kobuchi(&["check", "models/prism/robot5.prism", "-k", "3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--automaton or --phi-automaton"));
}

/// `--phi-automaton`: a deterministic automaton for φ with any acceptance, checked
/// against φ both ways; refusals are pinned.
#[test]
fn phi_automata_are_checked_both_ways() {
    // φ_ex from the model's [spec]; both hand-written automata are for it.
    for file in [
        "formulas/hoa/phi_ex_parity.hoa",
        "formulas/hoa/phi_ex_rabin.hoa",
    ] {
        let j = json_of(&[
            "check",
            "models/robot5.toml",
            "--phi-automaton",
            file,
            "--format",
            "json",
        ]);
        assert_eq!(j["formula"], "G F a & G F b & G !c");
        assert!(
            j["automaton_source"]
                .as_str()
                .unwrap()
                .starts_with("the complement of ")
        );
    }
    // An automaton for another formula: it accepts a word violating φ_ex.
    refusal(
        "phi_automaton_accepts_violation",
        &[
            "check",
            "models/robot5.toml",
            "--phi-automaton",
            "formulas/hoa/fg_not_a_or_gf_b.hoa",
        ],
    );
    // A formula weaker than the automaton: it rejects a word satisfying φ.
    refusal(
        "phi_automaton_rejects_satisfying",
        &[
            "check",
            "models/robot5.toml",
            "--spec",
            "F G !a | G F b | G a",
            "--phi-automaton",
            "formulas/hoa/fg_not_a_or_gf_b.hoa",
        ],
    );
    // A nondeterministic automaton cannot be complemented by negating its condition.
    refusal(
        "phi_automaton_nondeterministic",
        &[
            "check",
            "models/robot5.toml",
            "--phi-automaton",
            "formulas/hoa/phi_ex_spot.hoa",
        ],
    );
    let out = kobuchi(&[
        "check",
        "models/robot5.toml",
        "--phi-automaton",
        "formulas/hoa/phi_ex_parity.hoa",
        "--automaton",
        "formulas/hoa/phi_ex_spot.hoa",
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "the two options exclude each other"
    );
}
