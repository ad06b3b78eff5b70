//! The bodies of kobuchi's fuzz targets, as plain functions of the input bytes: the
//! libFuzzer entry points (fuzz_targets/, `--features libfuzzer`, nightly) call them,
//! and the stable replay test (tests/replay.rs) runs the committed corpora and the
//! regression inputs through them. A body returns normally on any input a reader
//! refuses; it panics only where kobuchi does (a crash) or where an invariant that must
//! hold fails.
//!
//! Budgets keep each input fast enough for fuzzing; they are those of the readers
//! themselves except where a target says otherwise (the PRISM builder's state and
//! transition budgets, det(B,K)'s K and formula size).

use arbitrary::{Arbitrary, Unstructured};
use kobuchi::automata::hoa::{parse_hoa, parse_hoa_stream};
use kobuchi::exact::analysis::{Params, ProductKind, analyse};
use kobuchi::formats::explicit::{Inputs, RewardSource, Source};
use kobuchi::formats::umb::{read_umb, to_umb};
use kobuchi::ltl::Formula;
use kobuchi::prism::{BuildOptions, build_str};
use kobuchi::problem::settings::Settings;
use rand::SeedableRng;
use std::sync::OnceLock;

pub mod prism_program;
pub mod toml_text;
mod umb_archive;

/// `num` in `den`, drawn from the input; false once the input is used up (where
/// `Unstructured::ratio` would say true to every later question: a generator asking
/// "add one more rare thing?" would then add every rare thing).
pub(crate) fn chance(u: &mut Unstructured<'_>, num: u16, den: u16) -> arbitrary::Result<bool> {
    if u.is_empty() {
        return Ok(false);
    }
    u.ratio(num, den)
}

/// Text inputs: the bytes as UTF-8 (a reader of text never sees other bytes: the CLI
/// refuses them first, `smdp::parse::utf8_text`).
fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// An LTL formula.
pub fn ltl(data: &[u8]) {
    if let Some(t) = text(data) {
        let _ = kobuchi::ltl::parse::parse(t);
    }
}

/// A TOML model, explicit or grid form, with or without `[spec]`.
pub fn toml_model(data: &[u8]) {
    let Some(t) = text(data) else { return };
    if let Ok(m) = kobuchi::smdp::parse::parse_model("fuzz.toml", t)
        && m.states.len() <= 20_000
    {
        // What was accepted is a model: its writer's output reads back to it (below
        // 2·10⁴ states: `size = 961` in a grid is a 923 521-state model, read in a
        // fraction of a second, but written out cell by cell and read again in 1.2 s).
        let again = kobuchi::smdp::write::to_toml(&m);
        let back = kobuchi::smdp::parse::parse_model("again.toml", &again)
            .unwrap_or_else(|e| panic!("the written model does not read back: {e}\n{again}"));
        assert_eq!(
            kobuchi::smdp::write::to_toml(&back),
            again,
            "write ∘ read is not the identity on written models"
        );
    }
}

/// A TOML model drawn by [`toml_text`] (valid TOML by construction, fuzzed content),
/// through the `toml_model` target's body.
pub fn toml_structured(data: &[u8]) {
    let mut u = Unstructured::new(data);
    if let Ok(t) = toml_text::model(&mut u) {
        toml_model(t.as_bytes());
    }
}

/// The PRISM builder's budgets in the fuzzer: far above what a fuzzed program reaches
/// without a blow-up, far below what takes a second.
pub fn prism_options() -> BuildOptions {
    BuildOptions {
        valuations: true,
        max_states: 20_000,
        max_transitions: 200_000,
    }
}

/// Largest built model whose second build and DRN round trip `prism_structured` checks.
const ROUND_TRIP_STATES: usize = 4_000;

/// A PRISM program: parse, resolve and build.
pub fn prism(data: &[u8]) {
    if let Some(t) = text(data) {
        let _ = build_str("fuzz.prism", t, &[], &prism_options());
    }
}

/// A PRISM program drawn by [`prism_program`] (parses by construction), built under the
/// fuzzing budget; a built model is well formed, the build is deterministic, and the
/// model's DRN goes through the DRN target.
pub fn prism_structured(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(t) = prism_program::program(&mut u) else {
        return;
    };
    let Ok(built) = build_str("fuzz.prism", &t, &[], &prism_options()) else {
        return;
    };
    let m = &built.model;
    well_formed(m, &t);
    // The second build and the DRN round trip only below ROUND_TRIP_STATES states: near
    // the 2·10⁴-state budget they take 0.3 s in release (two builds, three DRN writes,
    // two reads), over the 3 s timeout under ASan on a loaded machine, and repeat there
    // what smaller models already check.
    if m.num_states as usize > ROUND_TRIP_STATES {
        return;
    }
    let again = build_str("fuzz.prism", &t, &[], &prism_options()).expect("builds again");
    assert!(
        kobuchi::formats::drn::to_drn(&again.model).ok() == kobuchi::formats::drn::to_drn(m).ok(),
        "two builds of one program differ\n{t}"
    );
    // The written DRN through the DRN target (the writer's `// Model:` comment is not
    // data, so identity is asserted from the first read on).
    if let Ok(out) = kobuchi::formats::drn::to_drn(m) {
        let back = kobuchi::formats::drn::read_drn("built.drn", &out)
            .unwrap_or_else(|e| panic!("the built model's DRN does not read: {e}\n{out}"));
        drn_round_trip(&back);
    }
}

/// What every built model satisfies: CSR offsets that fit, targets in range, initial
/// states, and every probability distribution summing to one (rates positive).
fn well_formed(m: &kobuchi::smdp::explicit::ExplicitModel, program: &str) {
    let n = m.num_states as usize;
    assert_eq!(m.choice_start.len(), n + 1, "choice offsets\n{program}");
    assert!(!m.initial.is_empty(), "no initial state\n{program}");
    assert!(
        m.initial.iter().all(|&i| (i as usize) < n),
        "initial out of range"
    );
    let choices = m.choice_start[n] as usize;
    assert_eq!(m.entry_start.len(), choices + 1, "entry offsets\n{program}");
    assert!(
        m.entry_target.iter().all(|&t| (t as usize) < n),
        "target out of range"
    );
    for s in 0..n {
        let rates = m.markovian.get(s).copied().unwrap_or(false);
        let first = m.choice_start[s] as usize;
        for c in first..m.choice_start[s + 1] as usize {
            let vals = &m.entry_value[m.entry_start[c] as usize..m.entry_start[c + 1] as usize];
            assert!(
                vals.iter().all(|v| v.is_finite() && *v > 0.0),
                "a value ≤ 0 or not finite\n{program}"
            );
            if !(rates && c == first) {
                let sum: f64 = vals.iter().sum();
                assert!(
                    (sum - 1.0).abs() <= 1e-6,
                    "state {s} choice {c} sums to {sum}\n{program}"
                );
            }
        }
    }
}

/// A DRN file; an accepted model's DRN reads back to the same DRN.
pub fn drn(data: &[u8]) {
    let Some(t) = text(data) else { return };
    if let Ok(m) = kobuchi::formats::drn::read_drn("fuzz.drn", t) {
        drn_round_trip(&m);
    }
}

/// DRN write ∘ read is the identity on written files — exactly, except for the values
/// of an MA's Markovian states, for the reason [`umb_round_trip`] gives (DRN too writes
/// an exit rate `!E` and branch probabilities there, and kobuchi's model holds rates).
fn drn_round_trip(m: &kobuchi::smdp::explicit::ExplicitModel) {
    use kobuchi::formats::drn::{read_drn, to_drn};
    let Ok(out) = to_drn(m) else { return };
    let back = read_drn("again.drn", &out)
        .unwrap_or_else(|e| panic!("the written DRN does not read back: {e}\n{out}"));
    let again = to_drn(&back).expect("writes again");
    if again == out {
        return;
    }
    let twice = read_drn("twice.drn", &again)
        .unwrap_or_else(|e| panic!("the DRN written twice does not read back: {e}\n{again}"));
    let ma = back.model_type == kobuchi::smdp::explicit::ModelType::Ma;
    assert!(
        ma && same_up_to_rate_rounding(&back, &twice),
        "DRN write ∘ read is not the identity\n{out}\n---\n{again}"
    );
}

/// `a` and `b` are equal but for entry values within a relative 10⁻¹⁴ (the rounding of
/// rate = exit rate · probability and back).
fn same_up_to_rate_rounding(
    a: &kobuchi::smdp::explicit::ExplicitModel,
    b: &kobuchi::smdp::explicit::ExplicitModel,
) -> bool {
    let close = a.entry_value.len() == b.entry_value.len()
        && a
            .entry_value
            .iter()
            .zip(&b.entry_value)
            .all(|(x, y)| (x - y).abs() <= 1e-14 * x.abs().max(y.abs()));
    let mut same_but_values = b.clone();
    same_but_values.entry_value.clone_from(&a.entry_value);
    close && same_but_values == *a
}

/// A UMB archive (tar, gzip or xz) as bytes.
pub fn umb(data: &[u8]) {
    if let Ok(m) = read_umb("fuzz.umb", data) {
        umb_round_trip(&m);
    }
}

/// UMB write ∘ read is the identity on written archives — exactly, except for the
/// values of Markovian states: UMB stores an exit rate and branch probabilities, so a
/// rate r read back is e·(r/e) with e = Σ r, which may differ from r in the last bits.
/// There the model read back must equal the one written but for values within a
/// relative 10⁻¹⁴.
fn umb_round_trip(m: &kobuchi::smdp::explicit::ExplicitModel) {
    let Ok(out) = to_umb(m) else { return };
    let back = read_umb("again.umb", &out)
        .unwrap_or_else(|e| panic!("the written archive does not read back: {e}"));
    let again = to_umb(&back).expect("writes again");
    if again == out {
        return;
    }
    let twice = read_umb("twice.umb", &again)
        .unwrap_or_else(|e| panic!("the archive written twice does not read back: {e}"));
    let rates = back.model_type == kobuchi::smdp::explicit::ModelType::Ctmc
        || back.markovian.iter().any(|&b| b);
    if rates && same_up_to_rate_rounding(&back, &twice) {
        return;
    }
    let (a, b) = (umb_archive::members(&out), umb_archive::members(&again));
    let differ: Vec<&String> = a
        .iter()
        .filter(|m| !b.contains(m))
        .chain(b.iter().filter(|m| !a.contains(m)))
        .map(|(n, _)| n)
        .collect();
    panic!(
        "UMB write ∘ read is not the identity; members that differ: {differ:?} (members {:?} and {:?}, {} and {} bytes)",
        a.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        b.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        out.len(),
        again.len()
    );
}

/// A valid tar whose index.json fields and array lengths are fuzzed (see
/// [`umb_archive`]).
pub fn umb_structured(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(bytes) = umb_archive::archive(&mut u) else {
        return;
    };
    if let Ok(m) = read_umb("fuzz.umb", &bytes) {
        umb_round_trip(&m);
    }
}

/// PRISM explicit files: `.tra`, `.lab`, `.sta`, `.srew`, `.trew` separated by NUL
/// bytes; the first byte's low bit reads a two-number `.tra` as a CTMC.
pub fn explicit(data: &[u8]) {
    let Some((&flags, rest)) = data.split_first() else {
        return;
    };
    let Some(t) = text(rest) else { return };
    let parts: Vec<&str> = t.split('\0').collect();
    let src = |i: usize, name: &'static str| parts.get(i).map(|text| Source { name, text });
    let inputs = Inputs {
        tra: src(0, "f.tra"),
        lab: src(1, "f.lab"),
        sta: src(2, "f.sta"),
        srew: src(3, "f.srew")
            .map(|file| RewardSource {
                file,
                structure: "r",
            })
            .into_iter()
            .collect(),
        trew: src(4, "f.trew")
            .map(|file| RewardSource {
                file,
                structure: "r",
            })
            .into_iter()
            .collect(),
    };
    let _ = kobuchi::formats::explicit::read(&inputs, flags & 1 == 1);
}

/// A HOA stream; every automaton read is well formed and reads back from its export.
pub fn hoa(data: &[u8]) {
    let Some(t) = text(data) else { return };
    if let Ok(auts) = parse_hoa_stream("fuzz.hoa", t, None) {
        for a in auts {
            hoa_invariants(&a.nba);
        }
    }
}

fn hoa_invariants(nba: &kobuchi::automata::nba::Nba) {
    let n = nba.edges.len();
    assert_eq!(nba.accepting.len(), n);
    assert!((nba.initial as usize) < n, "initial state out of range");
    for es in &nba.edges {
        for (_, t) in es {
            assert!((*t as usize) < n, "edge target out of range");
        }
    }
    // The export round trip only below 10⁵ states (the reader's own limit is
    // `automata::hoa::MAX_STATES` = 10⁶: a file declaring 967 295 states and no edges
    // reads in 0.4 s, and writing and reading it again would triple that).
    if n > 100_000 {
        return;
    }
    let out = kobuchi::export::hoa::nba_to_hoa(nba, "again");
    let back = parse_hoa("again.hoa", &out, None)
        .unwrap_or_else(|e| panic!("the exported automaton does not read back: {e}\n{out}"));
    assert_eq!(
        back.nba.edges.len(),
        n,
        "export → import changes the states"
    );
    assert_eq!(back.nba.accepting, nba.accepting);
}

/// A HOA automaton built from the input: a few states and APs, acceptance formulas
/// over any number of sets (beyond 64), labels, state and transition marks.
pub fn hoa_structured(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(text) = hoa_text(&mut u) else { return };
    if let Ok(a) = parse_hoa("fuzz.hoa", &text, None) {
        hoa_invariants(&a.nba);
    }
}

#[derive(Arbitrary, Debug)]
enum LabelAst {
    True,
    False,
    Ap(u8),
    Not(Box<LabelAst>),
    And(Box<LabelAst>, Box<LabelAst>),
    Or(Box<LabelAst>, Box<LabelAst>),
}

fn label_text(l: &LabelAst, n_aps: u8, depth: u32) -> String {
    if depth > 6 {
        return "t".into();
    }
    match l {
        LabelAst::True => "t".into(),
        LabelAst::False => "f".into(),
        LabelAst::Ap(i) => (i % n_aps.max(1)).to_string(),
        LabelAst::Not(x) => format!("!{}", label_text(x, n_aps, depth + 1)),
        LabelAst::And(x, y) => format!(
            "({} & {})",
            label_text(x, n_aps, depth + 1),
            label_text(y, n_aps, depth + 1)
        ),
        LabelAst::Or(x, y) => format!(
            "({} | {})",
            label_text(x, n_aps, depth + 1),
            label_text(y, n_aps, depth + 1)
        ),
    }
}

/// The HOA text `hoa_structured` makes of its input.
pub fn hoa_text(u: &mut Unstructured<'_>) -> arbitrary::Result<String> {
    let n_states = u.int_in_range(1..=5u32)?;
    let n_aps = u.int_in_range(0..=4u8)?;
    let n_sets = u.int_in_range(0..=200u32)?;
    let mut acc: Vec<String> = Vec::new();
    for _ in 0..u.int_in_range(0..=6usize)? {
        let i = u.int_in_range(0..=n_sets.saturating_sub(1).max(1))?;
        acc.push(match u.int_in_range(0..=9u8)? {
            0 => format!("Fin({i})"),
            1 => "t".into(),
            _ => format!("Inf({i})"),
        });
    }
    // Often the conjunction of all sets: the generalised Büchi condition of any width.
    let acc = match u.int_in_range(0..=3u8)? {
        0 => (0..n_sets)
            .map(|i| format!("Inf({i})"))
            .collect::<Vec<_>>()
            .join("&"),
        1 if !acc.is_empty() => acc.join("|"),
        _ if acc.is_empty() => "t".into(),
        _ => acc.join("&"),
    };
    let mark = |u: &mut Unstructured<'_>| -> arbitrary::Result<String> {
        let k = u.int_in_range(0..=3usize)?;
        if k == 0 {
            return Ok(String::new());
        }
        let mut v = Vec::new();
        for _ in 0..k {
            v.push(u.int_in_range(0..=n_sets)?.to_string());
        }
        Ok(format!(" {{{}}}", v.join(" ")))
    };
    let aps: Vec<String> = (0..n_aps).map(|i| format!("\"p{i}\"")).collect();
    let mut s = format!(
        "HOA: v1\nStates: {n_states}\nStart: 0\nAP: {n_aps} {}\nAcceptance: {n_sets} {acc}\n--BODY--\n",
        aps.join(" ")
    );
    for q in 0..n_states {
        s += &format!("State: {q}{}\n", mark(u)?);
        for _ in 0..u.int_in_range(0..=3usize)? {
            let l = LabelAst::arbitrary(u)?;
            let t = u.int_in_range(0..=n_states - 1)?;
            s += &format!("[{}] {t}{}\n", label_text(&l, n_aps, 0), mark(u)?);
        }
    }
    s += "--END--\n";
    Ok(s)
}

/// The problem policies are resolved against: the running example (robot5, φ_ex,
/// K = 20), whose policies the golden files and policies/bad hold.
struct PolicyProblem {
    problem: kobuchi::problem::Problem,
    product: kobuchi::product::Product,
}

fn policy_problem() -> &'static PolicyProblem {
    static P: OnceLock<PolicyProblem> = OnceLock::new();
    P.get_or_init(|| {
        let problem = kobuchi::problem::Problem::running_example().expect("robot5");
        let product =
            kobuchi::product::build::build(&problem.smdp, problem.dkcba(), problem.product);
        PolicyProblem { problem, product }
    })
}

/// A policy file; the first byte picks the format (kobuchi JSON, CSV, Storm's
/// scheduler JSON, PRISM's strategy) and the rule for undefined states, resolved on
/// the running example's product.
pub fn policy(data: &[u8]) {
    use kobuchi::policy::UndefinedPolicy;
    use kobuchi::policy::read::PolicyFormat;
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let p = policy_problem();
    let undefined = if which & 4 == 0 {
        UndefinedPolicy::Error
    } else {
        UndefinedPolicy::Uniform
    };
    let format = [
        PolicyFormat::Kobuchi,
        PolicyFormat::Csv,
        PolicyFormat::Storm,
        PolicyFormat::Prism,
    ][(which & 3) as usize];
    // One file per process: `policy::load` reads a path.
    static PATH: OnceLock<std::path::PathBuf> = OnceLock::new();
    let path = PATH.get_or_init(|| {
        std::env::temp_dir().join(format!("kobuchi-fuzz-policy-{}", std::process::id()))
    });
    if std::fs::write(path, rest).is_err() {
        return;
    }
    let _ = kobuchi::policy::load(path, Some(format), &p.problem, &p.product, undefined);
}

/// Formula → det(B,K): K from the first byte (1..=4), the formula at most 64 bytes.
pub fn det(data: &[u8]) {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let Some(t) = text(rest) else { return };
    if t.len() > 64 {
        return;
    }
    let Ok(phi) = kobuchi::ltl::parse::parse(t) else {
        return;
    };
    let _ = kobuchi::automata::pipeline::translate(&phi, u32::from(k % 4) + 1);
}

/// Formula × small random model → product → exact check, asserting what must hold:
/// Pr_max in [0, 1]; W ⊆ {Pr_max = 1}; the exact value of the optimal policy is Pr_max;
/// the LP and the interval iteration agree; B written as HOA and read back gives the
/// same answer. The formula is the first line (over p0, p1,
/// at most 48 bytes); the model is drawn from the seed the other bytes make.
pub fn invariant(data: &[u8]) {
    let Some(t) = text(data) else { return };
    let (line, rest) = t.split_once('\n').unwrap_or((t, ""));
    if line.len() > 48 {
        return;
    }
    let Ok(phi) = kobuchi::ltl::parse::parse(line) else {
        return;
    };
    if phi.aps.iter().any(|a| a != "p0" && a != "p1") {
        return;
    }
    check_invariants(&phi, rest.as_bytes());
}

fn check_invariants(phi: &Formula, seed_bytes: &[u8]) {
    let mut seed = [0u8; 32];
    for (i, b) in seed_bytes.iter().enumerate() {
        seed[i % 32] ^= b.rotate_left((i / 32) as u32);
    }
    let mut rng = rand_chacha::ChaCha8Rng::from_seed(seed);
    let ns = 1 + (seed[0] % 6) as usize;
    let na = 1 + (seed[1] % 3) as usize;
    let k = u32::from(seed[2] % 3) + 1;
    let smdp = kobuchi::smdp::random::random_smdp(&mut rng, ns, na, 2);
    let Ok(t) = kobuchi::automata::pipeline::translate(phi, k) else {
        return;
    };
    if t.dkcba.num_states() > 200 {
        return;
    }
    let params = Params::new(&Settings::default(), ProductKind::Full);
    let a = analyse(&smdp, &t.dkcba, &params);
    let v = &a.reach.values;
    for (s, &x) in v.iter().enumerate() {
        assert!((0.0..=1.0).contains(&x), "Pr_max({s}) = {x} outside [0, 1]");
        if a.winning.states.contains(s) {
            assert_eq!(x, 1.0, "state {s} in W has Pr_max {x}");
        }
    }
    let pol = kobuchi::policy::ProductPolicy::from_deterministic(&a.reach.policy);
    let ev = kobuchi::exact::evaluate::evaluate_policy(
        &a,
        &pol,
        kobuchi::policy::UndefinedPolicy::Uniform,
        kobuchi::policy::Rejecting::Stop,
    )
    .expect("no undefined state stops a uniform chain");
    for (s, (&x, &y)) in ev.sat.iter().zip(v).enumerate() {
        assert!(
            (x - y).abs() <= 1e-5,
            "state {s}: the optimal policy's exact value {x} differs from Pr_max {y}"
        );
    }
    let lp = kobuchi::exact::reach::max_reach_lp(&a.product, &a.winning).expect("LP solves");
    for (s, (&x, &y)) in lp.iter().zip(v).enumerate() {
        assert!(
            (x - y).abs() <= 1e-6,
            "state {s}: LP {x} vs interval iteration {y}"
        );
    }
    same_answer_for_an_equivalent_automaton(&smdp, &t.nba, k, &a, &params);
}

/// B written as HOA, read back, determinised and minimised again is the same language,
/// so the product from the initial state has the same answer: the initial state in W
/// or not, the same Pr_max (to rounding: the automaton's numbering may differ).
fn same_answer_for_an_equivalent_automaton(
    smdp: &kobuchi::smdp::Smdp,
    nba: &kobuchi::automata::nba::Nba,
    k: u32,
    a: &kobuchi::exact::analysis::Analysis,
    params: &Params,
) {
    let hoa = kobuchi::export::hoa::nba_to_hoa(nba, "b");
    let back = parse_hoa("b.hoa", &hoa, Some(&nba.aps))
        .unwrap_or_else(|e| panic!("B's HOA does not read back: {e}\n{hoa}"));
    let Ok(full) = kobuchi::automata::counting::try_determinise(&back.nba, k) else {
        panic!("det(B,K) of B read back fails where B's succeeded\n{hoa}");
    };
    let d = kobuchi::automata::minimise::minimise(&full);
    let b = analyse(smdp, &d, params);
    let (ia, ib) = (a.product.initial(), b.product.initial());
    assert_eq!(
        a.winning.states.contains(ia.index()),
        b.winning.states.contains(ib.index()),
        "the initial state is in W for B and not for B read back (or the reverse)\n{hoa}"
    );
    let (x, y) = (a.reach.values[ia], b.reach.values[ib]);
    assert!(
        (x - y).abs() <= 1e-9,
        "Pr_max {x} for B, {y} for B read back from HOA\n{hoa}"
    );
}

/// A target: its name and its body.
pub type Target = (&'static str, fn(&[u8]));

/// Every target by name, for the replay test and `run.sh`.
pub const TARGETS: &[Target] = &[
    ("ltl", ltl),
    ("toml_model", toml_model),
    ("toml_structured", toml_structured),
    ("prism", prism),
    ("prism_structured", prism_structured),
    ("drn", drn),
    ("umb", umb),
    ("umb_structured", umb_structured),
    ("explicit", explicit),
    ("hoa", hoa),
    ("hoa_structured", hoa_structured),
    ("policy", policy),
    ("det", det),
    ("invariant", invariant),
];
