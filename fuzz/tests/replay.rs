//! The stable side of the fuzzing: every committed seed (fuzz/corpus/<target>/) and
//! every regression input (fuzz/regressions/<target>/, crashes found by the fuzzers
//! and fixed) run through the same target bodies the libFuzzer entry points call; and
//! each target gets a few hundred deterministic pseudo-random inputs (seed files with
//! bytes flipped, and raw bytes), a small fuzzing run without nightly.

use std::path::{Path, PathBuf};

fn inputs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.path())
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn run(target: &str, f: fn(&[u8]), path: &Path, bytes: &[u8]) {
    let t0 = std::time::Instant::now();
    if let Err(e) = std::panic::catch_unwind(|| f(bytes)) {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        panic!("{target}: {} panics: {msg}", path.display());
    }
    let dt = t0.elapsed();
    assert!(
        dt.as_secs_f64() < 5.0,
        "{target}: {} takes {dt:?}",
        path.display()
    );
}

/// xorshift: the same inputs on every run.
fn next(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

#[test]
fn corpora_and_regressions_replay() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut total = 0;
    for &(target, f) in kobuchi_fuzz::TARGETS {
        let mut seeds = inputs(&root.join("corpus").join(target));
        seeds.extend(inputs(&root.join("regressions").join(target)));
        // The reproducers of the main crate's tests/fuzz_regressions.rs too.
        let ext = match target {
            "prism" => Some("prism"),
            "hoa" => Some("hoa"),
            _ => None,
        };
        seeds.extend(
            inputs(&root.join("../tests/fuzz_regressions"))
                .into_iter()
                .filter(|p| ext.is_some() && p.extension().and_then(|e| e.to_str()) == ext),
        );
        assert!(
            !seeds.is_empty() || target.ends_with("structured"),
            "{target}: no seeds (run `cargo run --release --example seeds`)"
        );
        for p in &seeds {
            let bytes = std::fs::read(p).expect("readable");
            run(target, f, p, &bytes);
            total += 1;
        }
        // Mutated seeds and raw bytes.
        let mut state = 0x9e37_79b9_7f4a_7c15u64 ^ target.len() as u64;
        for i in 0..200 {
            let mut bytes = match seeds.get(i % seeds.len().max(1)) {
                Some(p) if i % 4 != 3 => std::fs::read(p).expect("readable"),
                _ => (0..(next(&mut state) % 256))
                    .map(|_| next(&mut state) as u8)
                    .collect(),
            };
            for _ in 0..1 + next(&mut state) % 4 {
                if bytes.is_empty() {
                    break;
                }
                let at = (next(&mut state) % bytes.len() as u64) as usize;
                bytes[at] = next(&mut state) as u8;
            }
            run(target, f, Path::new(&format!("<mutation {i}>")), &bytes);
            total += 1;
        }
    }
    println!("{total} inputs replayed");
}

/// The point of `prism_structured`: its programs get past the parser (byte mutations of
/// PRISM text mostly do not). Of 400 pseudo-random inputs, count those that parse and
/// resolve, and those that build a model.
#[test]
fn structured_prism_programs_reach_the_builder() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let (mut parsed, mut built) = (0, 0);
    for _ in 0..400 {
        let bytes: Vec<u8> = (0..512).map(|_| next(&mut state) as u8).collect();
        let mut u = arbitrary::Unstructured::new(&bytes);
        let text = kobuchi_fuzz::prism_program::program(&mut u).expect("enough bytes");
        if kobuchi::prism::program_from_str("g.prism", &text, &[]).is_ok() {
            parsed += 1;
        }
        if kobuchi::prism::build_str("g.prism", &text, &[], &kobuchi_fuzz::prism_options()).is_ok()
        {
            built += 1;
        }
    }
    eprintln!("structured PRISM: {parsed}/400 resolve, {built}/400 build");
    assert!(
        parsed >= 200,
        "only {parsed}/400 generated programs resolve"
    );
    assert!(built >= 40, "only {built}/400 generated programs build");
}

/// The point of `toml_structured`: its models are TOML and mostly get past the checker.
#[test]
fn structured_toml_models_reach_the_checker() {
    let mut state = 0x1234_5678_9abc_def1u64;
    let mut accepted = 0;
    for _ in 0..400 {
        let bytes: Vec<u8> = (0..512).map(|_| next(&mut state) as u8).collect();
        let mut u = arbitrary::Unstructured::new(&bytes);
        let text = kobuchi_fuzz::toml_text::model(&mut u).expect("enough bytes");
        assert!(
            text.parse::<toml::Table>().is_ok(),
            "the generator wrote something that is not TOML:\n{text}"
        );
        if kobuchi::smdp::parse::parse_model("g.toml", &text).is_ok() {
            accepted += 1;
        }
    }
    eprintln!("structured TOML: {accepted}/400 accepted");
    assert!(
        accepted >= 100,
        "only {accepted}/400 generated models are accepted"
    );
}
