//! `kobuchi translate` end to end: the built binary, its JSON output, formula files,
//! output files and bad input (exit code 2, located diagnostics, no panic).

use std::process::{Command, Output};

fn kobuchi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kobuchi"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const PHI_EX: &str = "G F a & G F b & G !c";

#[test]
fn phi_ex_json_with_k20() {
    let out = kobuchi(&["translate", PHI_EX, "-k", "20", "--format", "json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert_eq!(stdout.lines().count(), 1);
    // Stable field order.
    let keys = ["\"formula\"", "\"aps\"", "\"nba\"", "\"dkcba\""];
    let pos: Vec<usize> = keys.iter().map(|k| stdout.find(k).expect(k)).collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{stdout}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["formula"], PHI_EX);
    assert_eq!(v["aps"], serde_json::json!(["a", "b", "c"]));
    assert!(v["nba"]["states"].as_u64().unwrap() >= 1);
    assert!(v["nba"]["transitions"].as_u64().unwrap() >= 1);
    let d = &v["dkcba"];
    assert_eq!(d["k"], 20);
    // docs/counting.md: (K+1)² + 1 states, the paper reports 443.
    assert_eq!(d["states"], 21 * 21 + 1);
    assert!(d["states"].as_u64().unwrap() <= 443);
    assert!(d["unminimised_states"].as_u64().unwrap() >= d["states"].as_u64().unwrap());
    assert!(d["transitions"].as_u64().unwrap() >= d["states"].as_u64().unwrap());
}

#[test]
fn json_without_k_has_no_dkcba() {
    let out = kobuchi(&["translate", "F a", "--format", "json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&text(&out.stdout)).unwrap();
    assert!(v.get("dkcba").is_none());
    // ¬F a = G !a: one state suffices; no translator needs more than 2.
    let n = v["nba"]["states"].as_u64().unwrap();
    assert!((1..=2).contains(&n), "{n}");
}

#[test]
fn formula_file_one_result_per_line_and_bad_lines_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.ltl");
    std::fs::write(&path, "# comment\nF a\n\na U\nG (b -> X c)\n").unwrap();
    let p = path.to_str().unwrap();
    let out = kobuchi(&["translate", "-F", p, "-k", "2", "--format", "json"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    let first: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    let second: serde_json::Value = serde_json::from_str(lines[1]).unwrap();
    assert_eq!(first["formula"], "F a");
    assert_eq!(second["formula"], "G (b -> X c)");
    let stderr = text(&out.stderr);
    assert!(stderr.contains(&format!("{p}:4:")), "{stderr}");
    assert!(stderr.contains("a U\n"), "{stderr}");
    assert!(stderr.contains('^'), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn bad_formula_exits_2_with_a_caret() {
    for bad in ["a &", "(a U b", "G", "a ? b", ""] {
        let out = kobuchi(&["translate", bad, "--format", "json"]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {stderr}");
        assert!(stderr.contains("<formula>:1:"), "{bad:?}: {stderr}");
        assert!(stderr.contains('^'), "{bad:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{bad:?}: {stderr}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn bad_arguments_exit_2() {
    let out = kobuchi(&["translate", "F a", "-k", "4294967295"]);
    assert_eq!(out.status.code(), Some(2));
    let out = kobuchi(&["translate", "-F", "/nonexistent/formulas.ltl"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "a missing input file is bad input"
    );
    assert!(text(&out.stderr).contains("/nonexistent/formulas.ltl"));
}

#[test]
fn output_file_and_dot() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.dot");
    let p = path.to_str().unwrap();
    let out = kobuchi(&["translate", PHI_EX, "-k", "2", "--format", "dot", "-o", p]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(out.stdout.is_empty());
    let dot = std::fs::read_to_string(&path).unwrap();
    assert!(dot.starts_with("digraph "), "{dot}");
    // One node line per state of the minimal det(B,2): (2+1)² + 1 = 10.
    let nodes = dot.lines().filter(|l| l.contains("[label=\"{")).count()
        + dot
            .lines()
            .filter(|l| l.contains("[label=\"sink\""))
            .count();
    assert_eq!(nodes, 10, "{dot}");
}

#[test]
fn hoa_is_the_default_and_files_give_one_automaton_per_formula() {
    let out = kobuchi(&["translate", PHI_EX, "-k", "3"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let hoa = text(&out.stdout);
    assert!(hoa.starts_with("HOA: v1\n"), "{hoa}");
    // (3+1)² + 1 states, the sink the only marked one.
    assert!(hoa.contains("\nStates: 17\n"), "{hoa}");
    assert_eq!(hoa.matches(" {0}\n").count(), 1, "{hoa}");
    assert!(hoa.contains("deterministic complete"), "{hoa}");

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.ltl");
    std::fs::write(&path, "F a\nG b\n\nGFa -> GFb\n").unwrap();
    let out = kobuchi(&["translate", "-F", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let all = text(&out.stdout);
    assert_eq!(all.matches("HOA: v1\n").count(), 3, "{all}");
    assert_eq!(all.matches("--END--\n").count(), 3, "{all}");
    assert!(all.contains("acc-name: Buchi"));
}
