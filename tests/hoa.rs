//! HOA input (`automata::hoa`): our own HOA export reads back to the same automaton;
//! Spot's automata (state- and transition-based, generalised, with aliases) read in are
//! language-equivalent to the formula (Spot's `are_equivalent`) and agree with the
//! direct LTL evaluator on random lassos; for φ_ex, Spot's NBA gives kobuchi's numbers
//! on robot5, and an equivalent NBA with one accepting state split in two gives the
//! numbers of a hand-written counter automaton with a doubled a-window.

#[path = "common/corpus.rs"]
mod corpus;
#[path = "common/oracle.rs"]
mod oracle;

use kobuchi::automata::counting::determinise;
use kobuchi::automata::dkcba::Dkcba;
use kobuchi::automata::hoa::{parse_hoa, parse_hoa_stream};
use kobuchi::automata::minimise::minimise;
use kobuchi::automata::nba::Nba;
use kobuchi::automata::pipeline::{nba_of_negation, translate};
use kobuchi::automata::{AutState, Cube, Guard};
use kobuchi::exact::analysis::{Params, ProductKind, analyse};
use kobuchi::export::hoa::nba_to_hoa;
use kobuchi::ltl::eval::{Lasso, eval};
use kobuchi::ltl::parse::{parse, parse_lines};
use kobuchi::ltl::random::random_lasso;
use kobuchi::ltl::{Formula, Ltl};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every formula of the corpora under formulas/ (literature ones included).
fn corpus_formulas() -> Vec<(String, Formula)> {
    let mut out = Vec::new();
    for file in corpus::FILES {
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        for (line, f) in parse_lines(file, &text) {
            let f = f.unwrap_or_else(|d| panic!("{d}"));
            out.push((format!("{file}:{line}"), f));
        }
    }
    out
}

#[test]
fn own_export_reads_back_identically() {
    let mut n = 0;
    for (at, phi) in corpus_formulas() {
        let Ok(b) = nba_of_negation(&phi) else {
            continue;
        };
        let text = nba_to_hoa(&b, &phi.to_spot());
        let back = parse_hoa(&at, &text, Some(&b.aps)).unwrap_or_else(|d| panic!("{at}: {d}"));
        assert_eq!(back.nba, b, "{at}: {}", phi.to_spot());
        assert!(!back.info.split && !back.info.fresh_initial, "{at}");
        assert_eq!(back.name.as_deref(), Some(phi.to_spot().as_str()));
        n += 1;
    }
    assert!(n > 100, "only {n} formulas");
}

/// The letter over `to` that has the propositions of `letter` over `from`.
fn remap(letter: u64, from: &[String], to: &[String]) -> u64 {
    let mut out = 0;
    for (i, ap) in from.iter().enumerate() {
        if letter >> i & 1 == 1
            && let Some(j) = to.iter().position(|x| x == ap)
        {
            out |= 1 << j;
        }
    }
    out
}

fn remap_lasso(w: &Lasso, from: &[String], to: &[String]) -> Lasso {
    Lasso {
        prefix: w.prefix.iter().map(|&l| remap(l, from, to)).collect(),
        cycle: w.cycle.iter().map(|&l| remap(l, from, to)).collect(),
    }
}

/// Runs a Python script with `input` as JSON on stdin; one JSON value on stdout.
fn run_python(py: &Path, script: &str, input: &serde_json::Value) -> serde_json::Value {
    let mut child = Command::new(py)
        .args(["-c", script])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start Python");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(&serde_json::to_vec(input).unwrap())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "the Spot script failed");
    serde_json::from_slice(&out.stdout).unwrap()
}

const SPOT_AUTOMATA: &str = r#"
import sys, json, spot
out = []
for f in json.load(sys.stdin):
    f = spot.formula(f)
    out.append({
        "sba": spot.translate(f, "Buchi", "SBAcc").to_str("hoa"),
        "tba": spot.translate(f, "Buchi").to_str("hoa", "t"),
        "tgba": spot.translate(f).to_str("hoa", "t"),
        "tgba_aliases": spot.translate(f).to_str("hoa", "b"),
    })
print(json.dumps(out))
"#;

const SPOT_EQUIVALENT: &str = r#"
import sys, json, spot
out = []
for job in json.load(sys.stdin):
    a = spot.automaton(job["hoa"])
    out.append(bool(spot.are_equivalent(a, spot.formula(job["formula"]))))
print(json.dumps(out))
"#;

#[test]
fn spot_automata_read_in_are_equivalent() {
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let formulas = corpus_formulas();
    let negs: Vec<String> = formulas
        .iter()
        .map(|(_, f)| f.negated().to_spot())
        .collect();
    let autos = run_python(&py, SPOT_AUTOMATA, &serde_json::json!(negs));
    let mut jobs = Vec::new();
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let (mut split, mut generalised) = (0, 0);
    for ((at, phi), variants) in formulas.iter().zip(autos.as_array().unwrap()) {
        let neg = phi.negated();
        for kind in ["sba", "tba", "tgba", "tgba_aliases"] {
            let text = variants[kind].as_str().unwrap();
            let a = parse_hoa(kind, text, Some(&phi.aps))
                .unwrap_or_else(|d| panic!("{at} {kind}: {d}\n{text}"));
            split += usize::from(a.info.split);
            generalised += usize::from(a.info.acceptance_sets > 1);
            if kind == "sba" {
                assert!(!a.info.split, "{at}: state-based input is not split");
            }
            // The direct evaluator on random lassos over φ's propositions.
            for _ in 0..20 {
                let w = random_lasso(&mut rng, phi.aps.len() as u32, 4, 4);
                let wa = remap_lasso(&w, &phi.aps, &a.nba.aps);
                assert_eq!(
                    a.nba.accepts(&wa),
                    eval(&neg.ltl, &w),
                    "{at} {kind}: {w:?}\n{text}"
                );
            }
            jobs.push(serde_json::json!({
                "hoa": nba_to_hoa(&a.nba, "read back"),
                "formula": neg.to_spot(),
            }));
        }
    }
    assert!(split > 100 && generalised >= 5, "{split} {generalised}");
    let eq = run_python(&py, SPOT_EQUIVALENT, &serde_json::json!(jobs));
    let eq = eq.as_array().unwrap();
    assert_eq!(eq.len(), jobs.len());
    for (job, ok) in jobs.iter().zip(eq) {
        assert_eq!(ok, true, "not equivalent: {job}");
    }
}

// ---------------------------------------------------------------- φ_ex on robot5

/// Spot's state-based NBA for ¬φ_ex (`spot.translate('!(GFa & GFb & G!c)', 'BA')`,
/// Spot 2.13), as Spot prints it.
const SPOT_NEG_PHI_EX: &str = include_str!("../formulas/hoa/phi_ex_spot.hoa");

/// The same automaton with accepting state 2 (`[!a]` loop) split into an accepting
/// state 2 and a non-accepting state 4 that alternate on `!a`: same language.
const SPLIT_NEG_PHI_EX: &str = include_str!("../formulas/hoa/phi_ex_split.hoa");

struct Numbers {
    dkcba_states: usize,
    winning_states: usize,
    winning_pairs: usize,
    sat_prob: f64,
}

fn robot5_numbers(d: &Dkcba) -> Numbers {
    let m = kobuchi::smdp::parse::load(&root().join("models/robot5.toml")).unwrap();
    let spec = m.spec.clone().unwrap();
    let params = Params {
        risk: spec.risk,
        gamma_r: spec.gamma_r,
        eps_prob: 1e-10,
        eps_risk: 1e-10,
        eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
        kind: ProductKind::Full,
    };
    let a = analyse(&m, d, &params);
    Numbers {
        dkcba_states: d.num_states(),
        winning_states: a.winning.states.count_ones(..),
        winning_pairs: a.winning.pairs.count_ones(..),
        sat_prob: a.reach.values[kobuchi::product::ProdState::new(a.product.initial().index())],
    }
}

fn model_aps() -> Vec<String> {
    vec!["a".into(), "b".into(), "c".into()]
}

#[test]
fn spot_nba_for_phi_ex_gives_kobuchis_numbers_on_robot5() {
    let phi = parse("G F a & G F b & G !c").unwrap();
    let ours = translate(&phi, 20).unwrap();
    let spot = parse_hoa("spot.hoa", SPOT_NEG_PHI_EX, Some(&model_aps())).unwrap();
    let d = minimise(&determinise(&spot.nba, 20));
    assert_eq!(d.num_states(), 442);
    assert_eq!(ours.dkcba.num_states(), 442);
    let (x, y) = (robot5_numbers(&ours.dkcba), robot5_numbers(&d));
    assert_eq!(x.dkcba_states, y.dkcba_states);
    assert_eq!(x.winning_states, y.winning_states);
    assert_eq!(x.winning_pairs, y.winning_pairs);
    assert_eq!((x.winning_states, x.winning_pairs), (6668, 19551));
    assert!((x.sat_prob - 249.0 / 256.0).abs() < 1e-9, "{}", x.sat_prob);
    assert!((y.sat_prob - 249.0 / 256.0).abs() < 1e-9, "{}", y.sat_prob);
}

/// A counter automaton for `G F a & G F b & G !c` with separate windows: at most `ka`
/// letters in a row without `a` and `kb` without `b` (written from the meaning, as in
/// tests/common/handmade.rs).
fn two_window_counter(ka: usize, kb: usize) -> Dkcba {
    let (ra, rb) = (ka + 1, kb + 1);
    let sink = (ra * rb) as u32;
    let mut edges = Vec::new();
    let mut names = Vec::new();
    for q in 0..ra * rb {
        let (ca, cb) = (q % ra, q / ra);
        names.push(format!("({ca},{cb})"));
        let mut out = Vec::new();
        for letter in 0..8u64 {
            let (a, b, c) = (letter & 1 == 1, letter & 2 == 2, letter & 4 == 4);
            let na = if a { 0 } else { ca + 1 };
            let nb = if b { 0 } else { cb + 1 };
            let t = if c || na > ka || nb > kb {
                sink
            } else {
                (na + nb * ra) as u32
            };
            out.push((
                Guard::cube(Cube {
                    pos: letter,
                    neg: !letter & 7,
                }),
                t,
            ));
        }
        edges.push(out);
    }
    edges.push(vec![(Guard::tt(), sink)]);
    names.push("sink".into());
    Dkcba {
        aps: model_aps(),
        k: 0,
        initial: AutState(0),
        sink: AutState(sink),
        edges: Dkcba::typed_edges(edges),
        names,
    }
}

#[test]
fn split_accepting_state_changes_the_numbers() {
    let spot = parse_hoa("spot.hoa", SPOT_NEG_PHI_EX, Some(&model_aps())).unwrap();
    let split = parse_hoa("split.hoa", SPLIT_NEG_PHI_EX, Some(&model_aps())).unwrap();
    // Same language: on random lassos both accept exactly the words of ¬φ_ex.
    let phi = parse("G F a & G F b & G !c").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2000 {
        let w = random_lasso(&mut rng, 3, 6, 6);
        let wa = remap_lasso(&w, &phi.aps, &spot.nba.aps);
        let want = eval(&Ltl::lnot(phi.ltl.clone()), &w);
        assert_eq!(spot.nba.accepts(&wa), want);
        assert_eq!(split.nba.accepts(&wa), want);
    }
    // det(B',20) counts a visit every second `!a` letter: its language is "at most 40
    // letters in a row without a, at most 20 without b, never c".
    let k = 20;
    let d = minimise(&determinise(&split.nba, k));
    let oracle = minimise(&two_window_counter(2 * k as usize, k as usize));
    assert_eq!(d.num_states(), (2 * k as usize + 1) * (k as usize + 1) + 1);
    assert_eq!(d.num_states(), oracle.num_states());
    for _ in 0..3000 {
        let w = random_lasso(&mut rng, 3, 50, 50);
        let wa = remap_lasso(&w, &phi.aps, &split.nba.aps);
        let wo = remap_lasso(&w, &phi.aps, &oracle.aps);
        assert_eq!(d.accepts(&wa), oracle.accepts(&wo), "{w:?}");
    }
    let (x, y) = (robot5_numbers(&d), robot5_numbers(&oracle));
    assert_eq!(x.winning_states, y.winning_states);
    assert_eq!(x.winning_pairs, y.winning_pairs);
    assert!((x.sat_prob - y.sat_prob).abs() < 1e-9);
    // And they differ from Spot's B (the numbers are in docs/counting.md).
    let base = robot5_numbers(&minimise(&determinise(&spot.nba, k)));
    println!(
        "split B: det(B',20) {} states, |W| {}, |W_p| {}, Pr_max {}; Spot's B: {} / {} / {} / {}",
        x.dkcba_states,
        x.winning_states,
        x.winning_pairs,
        x.sat_prob,
        base.dkcba_states,
        base.winning_states,
        base.winning_pairs,
        base.sat_prob
    );
    assert_ne!(x.dkcba_states, base.dkcba_states);
    assert_ne!(x.winning_states, base.winning_states);
}

// ---------------------------------------------------------------- HOA features

/// The words of `a` and `b` agree on every lasso over their propositions up to
/// length 4 + 4 sampled with a fixed seed.
fn same_on_lassos(a: &Nba, b: &Nba) {
    assert_eq!(a.aps, b.aps);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..3000 {
        let w = random_lasso(&mut rng, a.aps.len() as u32, 4, 4);
        assert_eq!(a.accepts(&w), b.accepts(&w), "{w:?}");
    }
}

#[test]
fn implicit_state_labels_aliases_and_comments() {
    // G F a over AP a, b: four spellings of the same deterministic automaton.
    let explicit = "HOA: v1 States: 2 Start: 0 AP: 2 \"a\" \"b\" Acceptance: 1 Inf(0)
--BODY-- State: 0 [!0] 0 [0] 1 State: 1 {0} [!0] 0 [0] 1 --END--";
    let implicit = "HOA: v1 /* implicit labels: letters !a!b, a!b, !ab, ab */ States: 2
Start: 0 AP: 2 \"a\" \"b\" Acceptance: 1 Inf(0) --BODY--
State: 0 0 1 0 1 State: 1 {0} 0 1 0 1 --END--";
    let aliases = "HOA: v1 States: 2 Start: 0 AP: 2 \"a\" \"b\" Alias: @x 0 Alias: @nx !@x
Acceptance: 1 Inf(0) acc-name: Buchi tool: \"hand\" \"1\" foo: 1 \"bar\" --BODY--
State: 0 \"zero\" [@nx & (t | 1)] 0 [@x&!f] 1 State: 1 {0} [!(@x)] 0 [@x] 1 --END--";
    let state_labels = "HOA: v1 States: 3 Start: 0 AP: 2 \"a\" \"b\" Acceptance: 1 Inf(0)
--BODY-- State: [!0] 0 0 1 State: [0] 1 {0} 0 1 State: 2 --END--";
    let e = parse_hoa("e", explicit, None).unwrap().nba;
    for (name, text) in [("implicit", implicit), ("aliases", aliases)] {
        let x = parse_hoa(name, text, None).unwrap();
        same_on_lassos(&e, &x.nba);
    }
    // State labels: state 0 reads only !a, state 1 only a, and each guesses the next
    // letter; 2 has no edges. From 0: the words of `!a & G F a`.
    let s = parse_hoa("s", state_labels, None).unwrap().nba;
    assert_eq!(s.num_states(), 3);
    let gfa = parse("!a & G F a").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..500 {
        let w = random_lasso(&mut rng, 2, 4, 4);
        assert_eq!(s.accepts(&w), eval(&gfa.ltl, &w), "{w:?}");
    }
}

#[test]
fn transition_based_and_generalised_acceptance() {
    // G F a & G F b as a one-state TGBA with two sets (transition-based).
    let tgba = "HOA: v1 States: 1 Start: 0 AP: 2 \"a\" \"b\"
acc-name: generalized-Buchi 2 Acceptance: 2 Inf(0)&Inf(1) --BODY--
State: 0 [0&1] 0 {0 1} [0&!1] 0 {0} [!0&1] 0 {1} [!0&!1] 0 --END--";
    let a = parse_hoa("t", tgba, None).unwrap();
    assert!(a.info.split && a.info.transition_based);
    assert_eq!(a.info.acceptance_sets, 2);
    let f = parse("G F a & G F b").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..2000 {
        let w = random_lasso(&mut rng, 2, 4, 5);
        assert_eq!(a.nba.accepts(&w), eval(&f.ltl, &w), "{w:?}");
    }
    // Transition-based Büchi: det(B,K) counts accepting transitions. F a with the
    // accepting transition being the `a` step and then every step.
    let tba = "HOA: v1 States: 2 Start: 0 AP: 1 \"a\" Acceptance: 1 Inf(0) --BODY--
State: 0 [!0] 0 [0] 1 {0} State: 1 [t] 1 {0} --END--";
    let b = parse_hoa("b", tba, None).unwrap();
    assert!(b.info.split && !b.info.fresh_initial);
    // States: (0, not entered by acc), (1, entered by acc).
    assert_eq!(b.nba.num_states(), 2);
    assert_eq!(b.nba.accepting, vec![false, true]);
    // `Acceptance: 0 t`: every state accepting; `0 f`: none.
    let all = "HOA: v1 States: 1 Start: 0 AP: 0 Acceptance: 0 t --BODY-- State: 0 [t] 0 --END--";
    assert_eq!(parse_hoa("t", all, None).unwrap().nba.accepting, vec![true]);
    let none = all.replace("0 t", "0 f");
    assert_eq!(
        parse_hoa("f", &none, None).unwrap().nba.accepting,
        vec![false]
    );
}

#[test]
fn several_initial_states_and_streams() {
    // F G a | F G b with two initial states (one per disjunct).
    let two = "HOA: v1 States: 4 Start: 0 Start: 2 AP: 2 \"a\" \"b\" Acceptance: 1 Inf(0)
--BODY-- State: 0 [t] 0 [0] 1 State: 1 {0} [0] 1 State: 2 [t] 2 [1] 3 State: 3 {0} [1] 3
--END--";
    let stream = format!(
        "{two}\nHOA: v1 States: 1 Start: 0 AP: 1 \"x\" Acceptance: 1 Inf(0) --BODY-- State: 0 --ABORT--\n{two}"
    );
    let a = parse_hoa("two", two, None).unwrap();
    assert!(a.info.fresh_initial);
    assert_eq!(a.nba.initial, 4);
    assert!(!a.nba.accepting[4]);
    let f = parse("F G a | F G b").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..2000 {
        let w = random_lasso(&mut rng, 2, 4, 5);
        assert_eq!(a.nba.accepts(&w), eval(&f.ltl, &w), "{w:?}");
    }
    let all = parse_hoa_stream("s", &stream, None).unwrap();
    assert_eq!(all.len(), 2, "the aborted automaton is skipped");
    assert_eq!(all[0], a);
    assert!(parse_hoa("s", &stream, None).is_err(), "two automata");
}

// ---------------------------------------------------------------- bad input

/// Every file of `formulas/bad_hoa/` is refused with a located diagnostic (read with
/// robot5's labels a, b, c as the model's), pinned under `golden/hoa_errors/`.
#[test]
fn bad_hoa_files_render_pinned_diagnostics() {
    let mut files: Vec<_> = std::fs::read_dir(root().join("formulas/bad_hoa"))
        .expect("formulas/bad_hoa exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "hoa"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "only {} bad inputs", files.len());
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(root().join("golden/hoa_errors"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        for path in &files {
            let name = format!(
                "formulas/bad_hoa/{}",
                path.file_name().and_then(|n| n.to_str()).unwrap()
            );
            let stem = path.file_stem().and_then(|n| n.to_str()).unwrap();
            let text = std::fs::read_to_string(path).unwrap();
            match parse_hoa(&name, &text, Some(&model_aps())) {
                Ok(a) => panic!("{name} read as {a:?}, but it is a bad input"),
                Err(d) => insta::assert_snapshot!(stem, d.to_string()),
            }
        }
    });
}

#[test]
fn load_hoa_names_the_file_and_its_hash() {
    use kobuchi::automata::source::{AutomatonSource, load_hoa_with_source, sha256_hex};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spot.hoa");
    std::fs::write(&path, SPOT_NEG_PHI_EX).unwrap();
    let (a, src) = load_hoa_with_source(&path, Some(&model_aps())).unwrap();
    assert_eq!(a.nba.num_states(), 4);
    let want = sha256_hex(SPOT_NEG_PHI_EX.as_bytes());
    assert_eq!(
        src,
        AutomatonSource::Hoa {
            path: path.clone(),
            sha256: want.clone()
        }
    );
    assert!(src.display_name().contains(&want[..16]));
    // sha256sum's answer, if the tool is there.
    if let Ok(out) = Command::new("sha256sum").arg(&path).output() {
        let line = String::from_utf8(out.stdout).unwrap();
        assert_eq!(line.split_whitespace().next(), Some(want.as_str()));
    }
    let missing = kobuchi::automata::source::load_hoa(&dir.path().join("none.hoa"), None);
    assert!(
        missing
            .unwrap_err()
            .message
            .starts_with("cannot read the file")
    );
}

#[test]
fn hostile_inputs_are_errors_not_crashes() {
    let head = "HOA: v1 States: 1 Start: 0 AP: 2 \"a\" \"b\" Acceptance: 1 Inf(0)";
    // Deep nesting: a diagnostic, no stack overflow.
    let deep = format!(
        "{head} --BODY-- State: 0 [{}0{}] 0 --END--",
        "(".repeat(100_000),
        ")".repeat(100_000)
    );
    let d = parse_hoa("deep", &deep, None).unwrap_err();
    assert_eq!(d.message, "expression nested too deeply");
    let nots = format!(
        "{head} --BODY-- State: 0 [{}0] 0 --END--",
        "!".repeat(100_000)
    );
    assert!(parse_hoa("nots", &nots, None).is_err());
    // 60 aliases each using the previous one twice: expanded once each, not 2^60 times.
    let mut aliases = String::from("Alias: @x0 0 | 1\n");
    for i in 1..60 {
        aliases.push_str(&format!("Alias: @x{i} @x{p} & !!@x{p}\n", p = i - 1));
    }
    let chain = format!("{head}\n{aliases}--BODY-- State: 0 {{0}} [@x59] 0 --END--");
    let a = parse_hoa("chain", &chain, None).unwrap();
    assert_eq!(a.nba.edges[0][0].0.cubes.len(), 2);
    // Every prefix and many one-byte corruptions of a valid file: never a panic, and
    // each prefix short of the whole file is an error.
    let text = SPOT_NEG_PHI_EX;
    for cut in 0..text.len() {
        if text.is_char_boundary(cut) && text[cut..].trim() != "" {
            assert!(parse_hoa("cut", &text[..cut], None).is_err(), "{cut}");
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let alphabet = b"0123456789!&|()[]{}@\"tf :-/*\nxAP";
    for _ in 0..3000 {
        let mut bytes = text.as_bytes().to_vec();
        let i = rand::RngExt::random_range(&mut rng, 0..bytes.len());
        bytes[i] = alphabet[rand::RngExt::random_range(&mut rng, 0..alphabet.len())];
        let s = String::from_utf8_lossy(&bytes);
        let _ = parse_hoa("mutated", &s, Some(&model_aps()));
    }
}

#[test]
fn aliases_belong_to_their_automaton() {
    // The same alias name means different labels in two automata of one stream.
    let one = |def: &str| {
        format!(
            "HOA: v1 States: 1 Start: 0 AP: 1 \"a\" Alias: @x {def} Acceptance: 1 Inf(0) \
             --BODY-- State: 0 {{0}} [@x] 0 --END--\n"
        )
    };
    let stream = one("0") + &one("!0");
    let all = parse_hoa_stream("s", &stream, None).unwrap();
    assert_eq!(
        all[0].nba.edges[0][0].0.cubes,
        vec![Cube { pos: 1, neg: 0 }]
    );
    assert_eq!(
        all[1].nba.edges[0][0].0.cubes,
        vec![Cube { pos: 0, neg: 1 }]
    );
}

#[test]
fn hoa_v1_1_spot_output_reads() {
    // Spot's HOA 1.1 output (`to_str('hoa', '1.1')`), with negated properties (`!complete`).
    let Some(py) = oracle::python("spot") else {
        return;
    };
    let out = Command::new(py)
        .args([
            "-c",
            "import spot; print(spot.translate('!(F G a & G F b)', 'Buchi', 'SBAcc').to_str('hoa', '1.1'))",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("HOA: v1.1"), "{text}");
    let a = parse_hoa("v1.1", &text, None).unwrap_or_else(|d| panic!("{d}\n{text}"));
    let phi = parse("!(F G a & G F b)").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..1000 {
        let w = random_lasso(&mut rng, 2, 4, 4);
        let wa = remap_lasso(&w, &phi.aps, &a.nba.aps);
        assert_eq!(a.nba.accepts(&wa), eval(&phi.ltl, &w), "{w:?}");
    }
}
