//! Every line of every formula corpus in `formulas/` (except `bad/`) parses, prints
//! back to the same tree, and keeps its meaning through `nnf` and `simplify`
//! (checked with the lasso evaluator on random words).

use kobuchi::ltl::Ltl;
use kobuchi::ltl::eval::eval;
use kobuchi::ltl::nnf::{negate, nnf};
use kobuchi::ltl::parse::{parse, parse_lines};
use kobuchi::ltl::random::random_lasso;
use kobuchi::ltl::simplify::simplify;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

fn corpus_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("formulas");
    let mut files = Vec::new();
    for dir in [root.clone(), root.join("literature")] {
        for entry in std::fs::read_dir(&dir).expect("corpus directory exists") {
            let path = entry.expect("readable entry").path();
            if path.extension().is_some_and(|x| x == "ltl") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn read(rel: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    std::fs::read_to_string(&path).expect("corpus file exists")
}

#[test]
fn every_corpus_line_parses_and_round_trips() {
    let files = corpus_files();
    let names: Vec<String> = files
        .iter()
        .map(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("")
                .to_string()
        })
        .collect();
    for want in [
        "base.ltl",
        "paper.ltl",
        "regressions.ltl",
        "dac.ltl",
        "eh.ltl",
        "sb.ltl",
    ] {
        assert!(names.iter().any(|n| n == want), "missing {want}");
    }
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut total = 0;
    for path in &files {
        let text = std::fs::read_to_string(path).expect("readable corpus file");
        let name = path.display().to_string();
        for (line, result) in parse_lines(&name, &text) {
            let f = match result {
                Ok(f) => f,
                Err(d) => panic!("{name}:{line} does not parse:\n{d}"),
            };
            total += 1;
            let printed = f.to_spot();
            assert_eq!(parse(&printed).as_ref(), Ok(&f), "{name}:{line}: {printed}");
            let n = nnf(&f.ltl);
            let neg = negate(&f.ltl);
            let s = simplify(&n);
            assert!(s.size() <= n.size());
            let aps = f.aps.len() as u32;
            for _ in 0..200 {
                let w = random_lasso(&mut rng, aps, 4, 4);
                let v = eval(&f.ltl, &w);
                assert_eq!(eval(&n, &w), v, "{name}:{line} nnf");
                assert_eq!(eval(&neg, &w), !v, "{name}:{line} negate");
                assert_eq!(eval(&s, &w), v, "{name}:{line} simplify");
            }
        }
    }
    let paper_and_base = 5 + 20;
    assert!(
        total >= 55 + 12 + 27 + paper_and_base,
        "only {total} formulas"
    );
}

#[test]
fn literature_corpora_have_their_published_sizes() {
    for (file, count) in [
        ("formulas/literature/dac.ltl", 55),
        ("formulas/literature/eh.ltl", 12),
        ("formulas/literature/sb.ltl", 27),
    ] {
        let text = read(file);
        assert!(text.starts_with('#'), "{file} lacks its header comment");
        let n = parse_lines(file, &text).len();
        assert_eq!(n, count, "{file}");
    }
    assert!(parse_lines("base", &read("formulas/base.ltl")).len() >= 20);
}

#[test]
fn paper_corpus_starts_with_phi_ex() {
    let text = read("formulas/paper.ltl");
    let lines = parse_lines("formulas/paper.ltl", &text);
    let (_, first) = &lines[0];
    let f = first.as_ref().expect("phi_ex parses");
    assert_eq!(f.aps, vec!["a", "b", "c"]);
    let gf = |i| Ltl::globally(Ltl::finally(Ltl::Ap(i)));
    let want = Ltl::and(Ltl::and(gf(0), gf(1)), Ltl::globally(Ltl::lnot(Ltl::Ap(2))));
    assert_eq!(f.ltl, want);
}
