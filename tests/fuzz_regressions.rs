//! The ten reader defects of issue 19, each pinned by its reproducer (files under
//! tests/fuzz_regressions/, or archives built here). Each test states the right answer
//! independently of the reader: an error where the input cannot be a model, the value
//! the input's construction fixes otherwise; and each runs in well under a second where
//! the defect took seconds, gigabytes, or the process.

// Diagnostics are returned by value (as in the library); `Built` has no Debug, so its
// errors are taken with `.err().expect(..)`.
#![allow(clippy::result_large_err, clippy::err_expect)]

use kobuchi::automata::hoa::parse_hoa;
use kobuchi::formats::explicit::{Inputs, Source, read};
use kobuchi::formats::umb::{read_umb, to_umb};
use kobuchi::prism::{BuildOptions, build_str};
use serde_json::{Value, json};
use std::path::Path;
use std::time::{Duration, Instant};

fn input(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz_regressions")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs `f`, asserting it takes less than `limit`.
fn quick<T>(limit: Duration, f: impl FnOnce() -> T) -> T {
    let t0 = Instant::now();
    let out = f();
    let dt = t0.elapsed();
    assert!(dt < limit, "took {dt:?}, expected less than {limit:?}");
    out
}

const SECOND: Duration = Duration::from_secs(1);

// ---- UMB archives: a valid one from kobuchi's writer, then edited ----

/// The members of a tar archive, in order.
fn untar(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut ar = tar::Archive::new(bytes);
    ar.entries()
        .expect("a tar")
        .map(|e| {
            let mut e = e.expect("an entry");
            let name = e.path().expect("a name").to_string_lossy().into_owned();
            let mut data = Vec::new();
            std::io::Read::read_to_end(&mut e, &mut data).expect("data");
            (name, data)
        })
        .collect()
}

fn tar_of(members: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut b = tar::Builder::new(Vec::new());
    for (name, data) in members {
        let mut h = tar::Header::new_ustar();
        h.set_size(data.len() as u64);
        h.set_mode(0o644);
        h.set_cksum();
        b.append_data(&mut h, name, data.as_slice())
            .expect("append");
    }
    b.into_inner().expect("tar")
}

/// A small MDP with action names and state valuations, as UMB members.
fn valid_umb() -> Vec<(String, Vec<u8>)> {
    let text = "mdp\nmodule M\n  x : bool init false;\n  [go] !x -> 0.5:(x'=true) + 0.5:(x'=false);\n  [stay] true -> (x'=x);\nendmodule\n";
    let b = build_str("small.prism", text, &[], &BuildOptions::default()).expect("builds");
    let bytes = to_umb(&b.model).expect("writes");
    let members = untar(&bytes);
    read_umb("small.umb", &tar_of(&members)).expect("the unedited archive reads");
    members
}

/// The archive with `edit` applied to its index.json.
fn edited(members: &[(String, Vec<u8>)], edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut members = members.to_vec();
    let idx = members
        .iter_mut()
        .find(|(n, _)| n.ends_with("index.json"))
        .expect("an index.json");
    let mut index: Value = serde_json::from_slice(&idx.1).expect("JSON");
    edit(&mut index);
    idx.1 = serde_json::to_vec(&index).expect("JSON");
    tar_of(&members)
}

fn umb_error(bytes: &[u8]) -> String {
    quick(SECOND, || read_umb("fuzz.umb", bytes))
        .expect_err("an impossible archive is refused")
        .to_string()
}

/// Defect 1: a 12-byte CTMC `.tra` header declaring 2^32 − 1 states and no row
/// allocated 4 GiB before reading a row. The rows must confirm the count first.
#[test]
fn d01_explicit_ctmc_header_allocates_nothing() {
    let text = input("01_explicit_ctmc_header.tra");
    let inputs = Inputs {
        tra: Some(Source {
            name: "h.tra",
            text: &text,
        }),
        ..Inputs::default()
    };
    let e = quick(SECOND, || read(&inputs, true)).expect_err("no rows: not a model");
    assert!(
        e.to_string()
            .contains("transitions for 0 of 4294967295 states"),
        "{e}"
    );
}

/// Defect 2: sizes in index.json (here 2^32 − 1 states, choices, branches) without the
/// members that would hold them were allocated first (231 bytes → 16.8 GB).
#[test]
fn d02_umb_sizes_confirmed_by_members() {
    let index = json!({
        "format-version": 1,
        "transition-system": {
            "time": "discrete", "#players": 0,
            "#states": 4294967295u64, "#choices": 4294967295u64,
            "#branches": 4294967295u64, "#initial-states": 1,
            "branch-probability-type": {"type": "double", "size": 64}
        }
    });
    let bytes = tar_of(&[("index.json".into(), serde_json::to_vec(&index).unwrap())]);
    let e = umb_error(&bytes);
    assert!(e.contains("branch-to-target.bin: missing"), "{e}");
    // The sizes of a valid archive changed: the members disagree, nothing is allocated.
    let m = valid_umb();
    for key in ["#states", "#choices", "#branches"] {
        let e = umb_error(&edited(&m, |i| {
            i["transition-system"][key] = json!(4294967295u64)
        }));
        assert!(e.contains("expected 42949672"), "{key}: {e}");
    }
}

/// Defect 3: `#choice-actions` = 2^64 − 1 overflowed `count + 1` (release: index out of
/// bounds, exit 101).
#[test]
fn d03_umb_choice_actions_overflow() {
    let m = valid_umb();
    let e = umb_error(&edited(&m, |i| {
        i["transition-system"]["#choice-actions"] = json!(u64::MAX)
    }));
    assert!(e.contains("#choice-actions 18446744073709551615"), "{e}");
    // Just below 2^32 the id check applies: the strings member has 2 names.
    let e = umb_error(&edited(&m, |i| {
        i["transition-system"]["#choice-actions"] = json!(u32::MAX)
    }));
    assert!(e.contains("string-mapping.bin"), "{e}");
}

/// Defect 4: a valuation padding of 2^63 bits wrapped the row width (release accepted
/// the impossible layout).
#[test]
fn d04_umb_valuation_padding_overflow() {
    let m = valid_umb();
    let e = umb_error(&edited(&m, |i| {
        let vars = i
            .pointer_mut("/valuations/states/classes/0/variables")
            .and_then(Value::as_array_mut)
            .expect("valuation variables");
        let x = vars[0].clone();
        *vars = vec![
            x,
            json!({"padding": 1u64 << 63}),
            json!({"padding": 1u64 << 63}),
            json!({"padding": 7}),
        ];
    }));
    assert!(e.contains("padding of 9223372036854775808 bits"), "{e}");
    // The multiplication in the size message no longer overflows either.
    let e = umb_error(&edited(&m, |i| {
        let vars = i
            .pointer_mut("/valuations/states/classes/0/variables")
            .and_then(Value::as_array_mut)
            .expect("valuation variables");
        vars.push(json!({"padding": 1u64 << 19}));
    }));
    assert!(e.contains("valuations.bin"), "{e}");
}

/// Defect 5: acceptance set 64 was read as set 0 (u64 shifts). One state, a self-loop
/// in sets 0..63 only: set 64 is never visited, so no run is accepting; with an edge
/// in set 64 in the same cycle every run is.
#[test]
fn d05_hoa_acceptance_sets_beyond_64() {
    let text = input("05_hoa_65_sets.hoa");
    let a = parse_hoa("65.hoa", &text, None).expect("reads");
    assert_eq!(a.info.acceptance_sets, 65);
    assert!(
        a.nba.accepting.iter().all(|x| !x),
        "set 64 is never visited: no accepting state"
    );
    let both = text
        .replace("--END--", "")
        .replace("State: 0\n", "State: 0\n[t] 0 {64}\n")
        + "--END--\n";
    let b = parse_hoa("65b.hoa", &both, None).expect("reads");
    assert!(
        b.nba.accepting.iter().any(|x| *x),
        "all 65 sets are visited"
    );
}

/// Defect 6: a conjunction of two 4096-cube labels ran a quadratic absorption every few
/// thousand cubes, again on every edge (3.4 KB → 6.2 s). Now under one work budget.
#[test]
fn d06_hoa_label_expansion_budget() {
    let text = input("06_hoa_label_blowup.hoa");
    let e = quick(2 * SECOND, || parse_hoa("big.hoa", &text, None)).expect_err("too large");
    assert!(e.to_string().contains("label too large"), "{e}");
    // The same label on many edges alone (4096 cubes, the limit) is expanded once.
    let l: Vec<String> = (0..12)
        .map(|i| format!("({}|{})", 2 * i, 2 * i + 1))
        .collect();
    let l = l.join("&");
    let many: String = (0..200).map(|_| format!("[{l}] 0\n")).collect();
    let text = text
        .lines()
        .filter(|x| !x.starts_with('['))
        .collect::<Vec<_>>()
        .join("\n")
        .replace("--END--", &format!("{many}--END--"));
    let a = quick(2 * SECOND, || parse_hoa("many.hoa", &text, None)).expect("reads");
    assert_eq!(a.nba.edges[0].len(), 200);
    assert_eq!(a.nba.edges[0][0].0.cubes.len(), 4096);
}

/// Defect 7: `mod(i64::MIN, -1)` panicked (`rem_euclid` overflow). Its value is 0.
#[test]
fn d07_prism_mod_min_by_minus_one() {
    let text = input("07_prism_mod_min.prism");
    let b = build_str("m.prism", &text, &[], &BuildOptions::default()).expect("builds");
    let vals = b.model.valuations.expect("valuations");
    assert_eq!(
        vals.values[b.model.initial[0] as usize],
        vec![kobuchi::smdp::explicit::Value::Int(0)]
    );
}

/// Defect 8: formulas expanded by copying doubled memory per formula (f_i = f_{i-1} +
/// f_{i-1}, 41 formulas: 2^41 nodes). Now one node budget across formulas.
#[test]
fn d08_prism_formula_doubling() {
    let text = input("08_prism_formula_doubling.prism");
    // The fixed expansion spends its whole budget (2²¹ nodes) before refusing: about
    // 0.3 s here, over 1 s when the machine is loaded; the defect never finished (it
    // doubled its memory per formula). Ten seconds tells the two apart without flaking.
    let e = quick(10 * SECOND, || {
        build_str("f.prism", &text, &[], &BuildOptions::default())
    })
    .err()
    .expect("too large");
    assert!(e.to_string().contains("expression too large"), "{e}");
    // Within the budget the same scheme builds: f10 = 1024 x.
    let small = text
        .lines()
        .filter(|l| {
            l.strip_prefix("formula f")
                .and_then(|r| r.split(' ').next())
                .and_then(|n| n.parse::<u32>().ok())
                .is_none_or(|n| n <= 10)
        })
        .collect::<Vec<_>>()
        .join("\n")
        .replace("f40 > 0", "f10 = 0");
    let b = build_str("f.prism", &small, &[], &BuildOptions::default()).expect("builds");
    assert_eq!(b.model.num_states, 1);
}

/// Defect 9: nesting depths added across formulas (each one checked alone) until the
/// stack overflowed. 12 formulas of 900 chained operators each: 10 800 levels.
#[test]
fn d09_prism_formula_depth() {
    let text = input("09_prism_formula_depth.prism");
    let e = quick(SECOND, || {
        build_str("g.prism", &text, &[], &BuildOptions::default())
    })
    .err()
    .expect("too deep");
    assert!(
        e.to_string()
            .contains("levels deep with its formulas expanded"),
        "{e}"
    );
}

/// Defect 10: the combinations of synchronised commands were enumerated unbounded by
/// `max_states` (507 bytes → 24 s, 4.8 GB). 10 modules × 8 commands on `[a]`: 8^10
/// combinations in the initial state; the transition budget refuses them up front.
#[test]
fn d10_prism_synchronisation_budget() {
    let text = input("10_prism_sync_blowup.prism");
    let e = quick(SECOND, || {
        build_str("s.prism", &text, &[], &BuildOptions::default())
    })
    .err()
    .expect("too many transitions");
    assert!(
        e.to_string().contains("more than 200000000 transitions"),
        "{e}"
    );
    // Three of the modules: 8^3 = 512 combinations of 1 update each, 8 distinct targets.
    let three: String = text
        .split("endmodule")
        .take(3)
        .collect::<Vec<_>>()
        .join("endmodule")
        + "endmodule\n";
    let b = build_str("s3.prism", &three, &[], &BuildOptions::default()).expect("builds");
    assert_eq!(b.model.num_states, 8);
    assert_eq!(b.model.num_choices(), 8 * 512);
}

// ---- Found by the campaigns after the ten (stop 24) ----

/// prism_structured: a CTMC command whose rates are all 0 became a choice with no
/// successor (exit rate −0), which `check` refused and whose DRN did not read back.
/// PRISM drops rate-0 transitions: the state with only such a command is a deadlock
/// (a self-loop and the label `deadlock`), and in a state with another command only
/// that one's transitions remain.
#[test]
fn f01_prism_ctmc_command_with_rates_all_zero() {
    let text = "ctmc\nmodule M\n  x : [0..2] init 0;\n  [] x=0 -> 0:(x'=1) + (x>5 ? 1 : 0):(x'=2);\n  [] x=0 -> 3:(x'=2);\n  [] x=2 -> 0:(x'=0);\nendmodule\n";
    let b = build_str("zero.sm", text, &[], &BuildOptions::default())
        .map_err(|e| e.to_string())
        .expect("builds");
    let m = &b.model;
    // States in order of discovery: x=0, x=2.
    assert_eq!(m.num_states, 2);
    let entries = |c: usize| {
        let r = m.entry_start[c] as usize..m.entry_start[c + 1] as usize;
        m.entry_target[r.clone()]
            .iter()
            .copied()
            .zip(m.entry_value[r].iter().copied())
            .collect::<Vec<_>>()
    };
    assert_eq!(m.choice_start, vec![0, 1, 2]);
    assert_eq!(entries(0), vec![(1, 3.0)], "x=0: only the rate-3 command");
    assert_eq!(
        entries(1),
        vec![(1, 1.0)],
        "x=2: a deadlock, fixed by a self-loop"
    );
    let deadlock = m
        .labels
        .iter()
        .find(|(n, _)| n == "deadlock")
        .map(|(_, s)| s.clone());
    assert_eq!(deadlock, Some(vec![1]));
    let drn = kobuchi::formats::drn::to_drn(m).expect("writes");
    kobuchi::formats::drn::read_drn("zero.drn", &drn)
        .map_err(|e| e.to_string())
        .expect("its DRN reads back");
}

/// prism_structured: a reward whose expression is not finite in some state (here
/// log(0) = −∞ and 0/0 = NaN) was built into the model, whose DRN then did not read
/// back. It is a located error naming the state, as a probability that is not finite.
#[test]
fn f02_prism_reward_not_finite() {
    for (value, shown) in [("log(x, 2)", "-inf"), ("x/x", "NaN")] {
        let text = format!(
            "dtmc\nmodule M\n  x : [0..1] init 1;\n  [] true -> (x'=0);\nendmodule\nrewards \"r\"\n  true : {value};\nendrewards\n"
        );
        let e = build_str("rew.pm", &text, &[], &BuildOptions::default())
            .err()
            .expect("refused");
        let msg = e.to_string();
        assert!(
            msg.contains(&format!("reward {shown} in state x=0")),
            "{msg}"
        );
        assert!(msg.contains("rew.pm:7:10"), "{msg}");
    }
}

/// umb: labels whose order in the model is not their ids' order ("wornlock" before
/// "init") were written in model order, read back in index.json's (sorted) order, so
/// writing the archive read back gave other bytes. The writer lists the members by id:
/// a model and the same model with its labels permuted write the same archive, and
/// write ∘ read is the identity.
#[test]
fn f03_umb_label_order_is_canonical() {
    let text = "mdp\nlabel \"zeta\" = x;\nlabel \"alpha\" = !x;\nmodule M\n  x : bool init false;\n  [go] !x -> 0.5:(x'=true) + 0.5:(x'=false);\n  [stay] true -> (x'=x);\nendmodule\nrewards \"z\"\n  x : 1;\nendrewards\nrewards \"a\"\n  [go] true : 2;\nendrewards\n";
    let b = build_str("labels.prism", text, &[], &BuildOptions::default()).expect("builds");
    let mut permuted = b.model.clone();
    permuted.labels.reverse();
    permuted.rewards.reverse();
    let out = to_umb(&b.model).expect("writes");
    assert!(to_umb(&permuted).expect("writes") == out);
    let back = read_umb("labels.umb", &out).expect("reads");
    assert!(to_umb(&back).expect("writes again") == out);
    let names: Vec<&str> = back.labels.iter().map(|(n, _)| n.as_str()).collect();
    assert!(names.contains(&"zeta") && names.contains(&"alpha"));
}

/// Found by the drn target (fuzz/regressions/drn/ma_rate_rounding.drn): an MA's
/// Markovian state is written as an exit rate `!E` and branch probabilities, and read
/// as the rates p·E; a probability sum off 1 within the tolerance (1 − 1.5·10⁻⁸ here)
/// makes the exit rate written next time Σ p·E ≠ E, and reading that back can differ
/// in the last bit. Not a defect of the reader: the rates read are p·E exactly, and a
/// round trip keeps every rate within a relative 10⁻¹⁴ and everything else equal (the
/// drn and umb targets compare Markovian values so).
#[test]
fn f04_drn_ma_rates_round_trip_within_rounding() {
    use kobuchi::formats::drn::{read_drn, to_drn};
    let (e, p0, p1) = (
        1.2_f64,
        0.833_333_318_324_706_6_f64,
        0.166_666_666_666_666_69_f64,
    );
    let text = format!(
        "@type: MA\n@value_type: double\n@nr_states\n2\n@nr_choices\n2\n@model\nstate 0 !{e} init\n\taction __NOLABEL__\n\t\t0 : {p0}\n\t\t1 : {p1}\nstate 1 !0\n\taction stay\n\t\t1 : 1\n"
    );
    let m = read_drn("ma.drn", &text).expect("reads: the sum is within the tolerance");
    let c = m.choice_start[0] as usize;
    let rates: Vec<f64> = m.entries(c).map(|i| m.entry_value[i]).collect();
    assert_eq!(rates, vec![p0 * e, p1 * e]);
    let back = read_drn("again.drn", &to_drn(&m).expect("writes")).expect("reads back");
    assert_eq!(back.entry_start, m.entry_start);
    assert_eq!(back.entry_target, m.entry_target);
    for (x, y) in m.entry_value.iter().zip(&back.entry_value) {
        assert!(
            (x - y).abs() <= 1e-14 * x.abs().max(y.abs()),
            "{x} against {y}"
        );
    }
}
