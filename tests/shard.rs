//! `kobuchi validate --shard I/N` and `kobuchi merge`: robot5 with 50 runs in 5 shards
//! merges into output byte-identical to the unsharded run's (JSON and text), and bad
//! part sets are located errors (exit 2).

#[path = "common/bin.rs"]
mod bin;
use bin::kobuchi;
use std::path::{Path, PathBuf};

const MODEL: &str = "models/robot5.toml";

fn ok(args: &[&str]) -> Vec<u8> {
    let out = kobuchi(args);
    assert!(
        out.status.success(),
        "kobuchi {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// The part files of `runs` runs in `n` shards, written to `dir`.
fn parts(dir: &Path, runs: u32, n: u32, seed: &str) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let path = dir.join(format!("part-{i}.json"));
            let (shard, runs) = (format!("{i}/{n}"), runs.to_string());
            let p = path.display().to_string();
            ok(&[
                "validate", MODEL, "--runs", &runs, "--seed", seed, "--shard", &shard, "-o", &p,
            ]);
            path
        })
        .collect()
}

fn merge(parts: &[PathBuf], format: &str) -> std::process::Output {
    let mut args = vec!["merge".to_string()];
    args.extend(parts.iter().map(|p| p.display().to_string()));
    args.extend(["--format".into(), format.into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    kobuchi(&args)
}

#[test]
fn fifty_runs_in_five_shards_merge_byte_identically() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = parts(dir.path(), 50, 5, "7");
    // The order of the part files does not matter.
    files.reverse();
    for format in ["json", "text"] {
        let whole = ok(&[
            "validate", MODEL, "--runs", "50", "--seed", "7", "--format", format,
        ]);
        let out = merge(&files, format);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            String::from_utf8(out.stdout).unwrap(),
            String::from_utf8(whole).unwrap(),
            "merge --format {format}"
        );
    }
    // Each shard holds its runs r ≡ I (mod 5), run in the unsharded run's seeds.
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("part-3.json")).unwrap())
            .unwrap();
    let runs: Vec<u64> = p["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["run"].as_u64().unwrap())
        .collect();
    assert_eq!(runs, (3..50).step_by(5).collect::<Vec<u64>>());
    // The figures of issue 21 recomputed from the parts' per-run records.
    let merged: serde_json::Value = serde_json::from_slice(&merge(&files, "json").stdout).unwrap();
    let sp = &merged["sat_prob"];
    let opt = sp["optimal"].as_f64().unwrap();
    let mut gaps: Vec<f64> = Vec::new();
    let mut unsampled: Vec<u64> = Vec::new();
    for f in &files {
        let p: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        for r in p["results"].as_array().unwrap() {
            gaps.push(opt - r["metrics"]["sat_prob"].as_f64().unwrap());
            unsampled.push(r["metrics"]["unsampled_decisions"].as_u64().unwrap());
        }
    }
    gaps.sort_by(f64::total_cmp);
    for (w, eps) in sp["optimal_within"]
        .as_array()
        .unwrap()
        .iter()
        .zip([1e-6, 1e-3, 1e-2])
    {
        assert_eq!(w["epsilon"].as_f64(), Some(eps));
        let want = gaps.iter().filter(|g| g.abs() <= eps).count() as u64;
        assert_eq!(w["runs"].as_u64(), Some(want), "within {eps}");
    }
    // 50 gaps: the quartiles sit at (n − 1)p = 12.25, 24.5, 36.75.
    let at = |h: f64| {
        let (i, f) = (h.floor() as usize, h - h.floor());
        gaps[i] + f * (gaps[(i + 1).min(49)] - gaps[i])
    };
    let g = &sp["gap"];
    assert_eq!(g["min"].as_f64(), Some(gaps[0]));
    assert_eq!(g["max"].as_f64(), Some(gaps[49]));
    for (key, h) in [("q1", 12.25), ("median", 24.5), ("q3", 36.75)] {
        let want = at(h);
        assert!((g[key].as_f64().unwrap() - want).abs() <= 1e-15, "{key}");
    }
    let u = &merged["unsampled_decisions"];
    let with = unsampled.iter().filter(|&&n| n > 0).count() as u64;
    assert_eq!(u["runs"].as_u64(), Some(with));
    assert_eq!(
        u["per_run"]["max"].as_f64(),
        unsampled.iter().max().map(|&n| n as f64)
    );
}

fn fails_with(out: std::process::Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
}

#[test]
fn bad_part_sets_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let files = parts(dir.path(), 4, 2, "1");
    fails_with(merge(&files[..1], "json"), "shard 1/2 is missing");
    fails_with(
        merge(&[files[0].clone(), files[0].clone()], "json"),
        "shard 0/2 is also",
    );
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    let seed2 = parts(&other, 4, 2, "2");
    fails_with(
        merge(&[files[0].clone(), seed2[1].clone()], "json"),
        "its seed differs",
    );
    // A damaged part is a located error naming the file and the line.
    let bad = dir.path().join("bad.json");
    let text = std::fs::read_to_string(&files[1]).unwrap();
    std::fs::write(&bad, text.replacen("\"seed\": 1", "\"seed\": \"one\"", 1)).unwrap();
    fails_with(merge(&[files[0].clone(), bad], "json"), "bad.json:");
    fails_with(
        kobuchi(&["validate", MODEL, "--shard", "2/2"]),
        "expected I/N with 0 ≤ I < N",
    );
    fails_with(
        kobuchi(&["validate", MODEL, "--shard", "0/2", "--confidence", "0.9"]),
        "--shard does not support --confidence",
    );
}
