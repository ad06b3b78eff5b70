//! `kobuchi validate` end to end: the golden JSON for robot5, plots, and bad input.

use std::path::Path;
use std::process::Command;

fn kobuchi() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kobuchi"))
}

fn crate_path(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(p)
        .display()
        .to_string()
}

fn settings() -> insta::Settings {
    let mut s = insta::Settings::clone_current();
    s.set_snapshot_path(Path::new(env!("CARGO_MANIFEST_DIR")).join("golden/validate"));
    s.set_prepend_module_to_snapshot(false);
    s
}

#[test]
fn robot5_json_golden() {
    let out = kobuchi()
        .args(["validate", &crate_path("models/robot5.toml")])
        .args(["--runs", "4", "--seed", "1", "--format", "json"])
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = String::from_utf8(out.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    // The contract of issue 4, independent of the snapshot.
    assert_eq!(v["runs"], 4);
    assert_eq!(v["converged_runs"], 4);
    for key in ["median", "max"] {
        assert!(v["episodes_to_converge"][key].is_number());
    }
    let opt = v["sat_prob"]["optimal"].as_f64().unwrap();
    assert!((v["sat_prob"]["learned_min"].as_f64().unwrap() - opt).abs() <= 1e-6);
    assert!(v["risk"]["gap_median"].is_number() && v["risk"]["gap_max"].is_number());
    // Every run attains the optimum (learned_min above), so every run is within each ε
    // and the value gap is 0 at every quartile (issue 21's figures).
    for w in v["sat_prob"]["optimal_within"].as_array().unwrap() {
        assert_eq!(w["runs"], 4, "{w}");
    }
    let gap = &v["sat_prob"]["gap"];
    for key in ["min", "q1", "median", "q3", "max"] {
        assert!(gap[key].as_f64().unwrap().abs() <= 1e-6, "gap {key}");
    }
    settings().bind(|| insta::assert_snapshot!("robot5_runs4_seed1", json));
}

#[test]
fn json_does_not_depend_on_the_thread_count() {
    let run = |threads: &str| {
        kobuchi()
            .args(["validate", &crate_path("models/robot5.toml")])
            .args([
                "--runs",
                "3",
                "--seed",
                "5",
                "--format",
                "json",
                "--learner",
                "paper",
            ])
            .args(["--product", "reachable", "--episodes", "400"])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap()
            .stdout
    };
    assert_eq!(run("1"), run("2"));
}

#[test]
fn plots_are_written_for_a_grid() {
    let dir = tempfile::tempdir().unwrap();
    let out = kobuchi()
        .args(["validate", &crate_path("models/robot5.toml"), "--runs", "2"])
        .args(["--plots", &dir.path().display().to_string()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["ind.svg", "grid.svg"] {
        let svg = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("</svg>"), "{f}");
    }
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("W_p^k = W_p in 2/2 runs"), "{text}");
}

#[test]
fn every_small_model_validates_and_non_grids_get_no_grid_picture() {
    let mut n = 0;
    for entry in std::fs::read_dir(crate_path("models")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        // robot20 / robot100 are the scaling models of the benchmarks.
        if path.extension().is_none_or(|e| e != "toml") || name.starts_with("robot") {
            continue;
        }
        let dir = tempfile::tempdir().unwrap();
        let out = kobuchi()
            .args(["validate", &path.display().to_string(), "--runs", "2"])
            .args([
                "--format",
                "json",
                "--plots",
                &dir.path().display().to_string(),
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["runs"], 2, "{name}");
        assert!(dir.path().join("ind.svg").exists());
        assert!(
            !dir.path().join("grid.svg").exists(),
            "{name} is not a grid"
        );
        n += 1;
    }
    assert!(n >= 1, "no non-grid model found in models/");
}

#[test]
fn bad_input_exits_with_2() {
    let out = kobuchi()
        .args(["validate", &crate_path("models/robot5.toml"), "--runs", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[grid]\nsize = \"five\"\n").unwrap();
    for sub in ["validate", "learn"] {
        let out = kobuchi()
            .args([sub, &bad.display().to_string()])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{sub}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("bad.toml"), "{sub}: {err}");
    }
}

#[test]
fn learn_json_is_deterministic_and_names_states() {
    let run = || {
        kobuchi()
            .args(["learn", &crate_path("models/robot5.toml"), "--seed", "4"])
            .args(["--format", "json"])
            .output()
            .unwrap()
    };
    let (a, b) = (run(), run());
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    assert_eq!(a.stdout, b.stdout);
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    // Whether (5,5) is winning, against the exact analysis (it is not: Pr_max < 1).
    let p = kobuchi::problem::Problem::load(
        Path::new(&crate_path("models/robot5.toml")),
        &Default::default(),
    )
    .unwrap();
    let truth = kobuchi::exact::analysis::Analysis::of_kind(&p, kobuchi::learn::ProductKind::Full);
    let init_in_w = truth
        .winning
        .states
        .contains(truth.product.initial().index());
    assert_eq!(v["initial_in_w"], init_in_w);
    assert_eq!(
        v["policy"][0]["state"].as_str().map(|s| s.starts_with('(')),
        Some(true)
    );
}
