//! Golden snapshots (insta, under golden/automata/): per corpus, a size table of every
//! formula's automata (B for ¬φ, det(B,K) for K = 2 and 5, unminimised and minimal),
//! and φ_ex's HOA (B, and the minimal det(B,3)).

use kobuchi::automata::counting::determinise;
use kobuchi::automata::minimise::minimise;
use kobuchi::automata::pipeline::{nba_of_negation, translate};
use kobuchi::ltl::parse::parse_named;
use std::fmt::Write;
use std::path::Path;

fn settings() -> insta::Settings {
    let mut s = insta::Settings::clone_current();
    s.set_snapshot_path("../golden/automata");
    s.set_prepend_module_to_snapshot(false);
    s
}

/// The size table of one formula file of the crate (`formulas/...`).
fn size_table(rel: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# {rel}: B for ¬φ, det(B,K) states unminimised/minimal"
    );
    let _ = writeln!(out, "# nba_states nba_edges | K=2 | K=5 | formula");
    let mut sums = [0usize; 6];
    for line in text.lines() {
        let f = line.trim();
        if f.is_empty() || f.starts_with('#') {
            continue;
        }
        let phi = parse_named(rel, f).unwrap_or_else(|d| panic!("{d}"));
        let nba = nba_of_negation(&phi).expect("translates");
        let mut row = vec![nba.num_states(), nba.num_edges()];
        for k in [2, 5] {
            let d = determinise(&nba, k);
            row.push(d.num_states());
            row.push(minimise(&d).num_states());
        }
        for (s, v) in sums.iter_mut().zip(&row) {
            *s += v;
        }
        let _ = writeln!(
            out,
            "{:>3} {:>4} | {:>5} {:>5} | {:>6} {:>6} | {f}",
            row[0], row[1], row[2], row[3], row[4], row[5]
        );
    }
    let _ = writeln!(
        out,
        "{:>3} {:>4} | {:>5} {:>5} | {:>6} {:>6} | total",
        sums[0], sums[1], sums[2], sums[3], sums[4], sums[5]
    );
    out
}

#[test]
fn sizes_dac() {
    settings()
        .bind(|| insta::assert_snapshot!("sizes_dac", size_table("formulas/literature/dac.ltl")));
}

#[test]
fn sizes_eh() {
    settings()
        .bind(|| insta::assert_snapshot!("sizes_eh", size_table("formulas/literature/eh.ltl")));
}

#[test]
fn sizes_sb() {
    settings()
        .bind(|| insta::assert_snapshot!("sizes_sb", size_table("formulas/literature/sb.ltl")));
}

#[test]
fn sizes_paper() {
    settings().bind(|| insta::assert_snapshot!("sizes_paper", size_table("formulas/paper.ltl")));
}

#[test]
fn phi_ex_hoa() {
    let text = "G F a & G F b & G !c";
    let phi = parse_named("<formula>", text).unwrap();
    let t = translate(&phi, 3).expect("translates");
    let nba = kobuchi::export::hoa::nba_to_hoa(&t.nba, &format!("!({text})"));
    let det = kobuchi::export::hoa::dkcba_to_hoa(&t.dkcba, &format!("det(B,3) for {text}"));
    settings().bind(|| {
        insta::assert_snapshot!("phi_ex_nba_hoa", nba);
        insta::assert_snapshot!("phi_ex_det3_hoa", det);
    });
}
