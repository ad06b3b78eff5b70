//! Exact analysis against independent computations: the product against the counter
//! semantics of φ_ex, W against a naive iterative recomputation, interval iteration
//! against the LP, extracted policies against exact evaluation of their chains,
//! hand-solved cases, and risk value iteration against its LP.

#[path = "common/eval.rs"]
#[allow(dead_code)]
mod eval;
use eval::{evaluate_reach, evaluate_risk, evaluate_safety};
use fixedbitset::FixedBitSet;
use kobuchi::automata::dkcba::Dkcba;
use kobuchi::automata::{AutState, Cube, Guard};
use kobuchi::exact::reach::{max_reach, max_reach_lp, max_reach_lp_target, max_reach_target};
use kobuchi::exact::risk::{min_risk, min_risk_lp, succ_risk_with};
use kobuchi::exact::winning::{Winning, winning};
use kobuchi::product::Product;
use kobuchi::product::build::{full, letter_of, reachable};
#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};
use kobuchi::smdp::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};
use proptest::prelude::*;

#[path = "common/handmade.rs"]
mod handmade;
use handmade::{counter_dkcba, exp, phi_ex, robot, step_counters};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------- models by hand

/// A transition list entry: (state, action, [(target, prob, mean dwell; ≤ 0 = point mass at −x)]).
type Trans<'a> = (usize, usize, &'a [(usize, f64, f64)]);

/// A small explicit model from transitions (state, action, [(target, prob, mean dwell)]).
fn explicit(states: &[(&str, &[&str])], actions: &[&str], trans: &[Trans], initial: usize) -> Smdp {
    let mut choices: Vec<Vec<Choice>> = vec![Vec::new(); states.len()];
    for &(s, a, outs) in trans {
        let mut outcomes: Vec<Outcome> = outs
            .iter()
            .map(|&(t, p, m)| Outcome {
                target: StateId(t as u32),
                prob: p,
                dwell: if m > 0.0 {
                    exp(m)
                } else {
                    Dwell::Deterministic { value: -m }
                },
            })
            .collect();
        outcomes.sort_by_key(|o| o.target);
        choices[s].push(Choice {
            action: ActionId(a as u32),
            outcomes,
        });
    }
    for c in &mut choices {
        c.sort_by_key(|c| c.action);
    }
    Smdp {
        name: "hand".into(),
        states: states.iter().map(|s| s.0.to_string()).collect(),
        actions: actions.iter().map(|s| s.to_string()).collect(),
        labels: states
            .iter()
            .map(|s| s.1.iter().map(|l| l.to_string()).collect())
            .collect(),
        choices,
        initial_states: vec![StateId(initial as u32)],
        empty_labels: Vec::new(),
        spec: None,
        grid: None,
    }
}

// ---------------------------------------------------------------- random models

fn random_smdp(rng: &mut ChaCha8Rng, aps: &[&str]) -> Smdp {
    let ns = rng.random_range(1..=7usize);
    let na = rng.random_range(1..=3usize);
    let mut choices = Vec::new();
    let mut labels = Vec::new();
    for _ in 0..ns {
        let mut l: Vec<String> = aps
            .iter()
            .filter(|_| rng.random_bool(0.4))
            .map(|s| s.to_string())
            .collect();
        l.sort();
        labels.push(l);
        let mut cs = Vec::new();
        for a in 0..na {
            if a > 0 && rng.random_bool(0.3) {
                continue;
            }
            let k = rng.random_range(1..=ns.min(3));
            let mut targets: Vec<u32> = Vec::new();
            while targets.len() < k {
                let t = rng.random_range(0..ns as u32);
                if !targets.contains(&t) {
                    targets.push(t);
                }
            }
            targets.sort();
            let w: Vec<f64> = targets
                .iter()
                .map(|_| rng.random_range(1..=4) as f64)
                .collect();
            let total: f64 = w.iter().sum();
            cs.push(Choice {
                action: ActionId(a as u32),
                outcomes: targets
                    .iter()
                    .zip(&w)
                    .map(|(&t, &x)| Outcome {
                        target: StateId(t),
                        prob: x / total,
                        dwell: exp(rng.random_range(1..=9) as f64),
                    })
                    .collect(),
            });
        }
        choices.push(cs);
    }
    Smdp {
        name: "random".into(),
        states: (0..ns).map(|i| format!("s{i}")).collect(),
        actions: (0..na).map(|i| format!("a{i}")).collect(),
        labels,
        choices,
        initial_states: vec![StateId(0)],
        empty_labels: Vec::new(),
        spec: None,
        grid: None,
    }
}

/// A random deterministic complete safety automaton over `nap` propositions.
fn random_dkcba(rng: &mut ChaCha8Rng, aps: &[&str]) -> Dkcba {
    let nq = rng.random_range(1..=4u32);
    let nap = aps.len();
    let sink = nq;
    let mut edges = Vec::new();
    for _ in 0..nq {
        let mut out = Vec::new();
        for letter in 0..(1u64 << nap) {
            let t = if rng.random_bool(0.2) {
                sink
            } else {
                rng.random_range(0..nq)
            };
            out.push((
                Guard::cube(Cube {
                    pos: letter,
                    neg: !letter & ((1u64 << nap) - 1),
                }),
                t,
            ));
        }
        edges.push(out);
    }
    edges.push(vec![(Guard::tt(), sink)]);
    Dkcba {
        aps: aps.iter().map(|s| s.to_string()).collect(),
        k: 0,
        initial: AutState(0),
        sink: AutState(sink),
        edges: Dkcba::typed_edges(edges),
        names: (0..=nq).map(|i| format!("q{i}")).collect(),
    }
}

fn random_product(seed: u64) -> (Smdp, Dkcba, Product) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let aps = ["p0", "p1"];
    let m = random_smdp(&mut rng, &aps);
    let d = random_dkcba(&mut rng, &aps);
    let p = if rng.random_bool(0.5) {
        full(&m, &d)
    } else {
        reachable(&m, &d)
    };
    (m, d, p)
}

// ---------------------------------------------------------------- oracles

/// W by the definition, iterated naively: W_{k+1} = {s ∈ W_k | ∃ choice ⊆ W_k}.
fn naive_winning(p: &Product) -> (Vec<bool>, Vec<bool>) {
    let n = p.num_states();
    let mut w: Vec<bool> = (0..n as u32)
        .map(|s| !p.is_rejecting(ProdState(s)))
        .collect();
    let ok = |w: &[bool], c: usize| {
        p.succs(ProdChoice::new(c))
            .all(|e| w[p.succ_target[e].index()])
    };
    loop {
        let next: Vec<bool> = (0..n as u32)
            .map(|s| w[s as usize] && p.choices(ProdState(s)).any(|c| ok(&w, c.index())))
            .collect();
        if next == w {
            break;
        }
        w = next;
    }
    let mut pairs = vec![false; p.num_choices()];
    for s in 0..n as u32 {
        for c in p.choices(ProdState(s)) {
            pairs[c.index()] = w[s as usize] && ok(&w, c.index());
        }
    }
    (w, pairs)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

fn assert_all_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x.is_nan() && y.is_nan()) || close(*x, *y, tol),
            "{what}: state {i}: {x} vs {y}"
        );
    }
}

// ---------------------------------------------------------------- product

#[test]
fn product_follows_counter_semantics_on_robot5() {
    let m = robot(5);
    for k in [1, 3, 20] {
        let d = phi_ex(k);
        let p = full(&m, &d);
        let nf = d.num_states();
        assert_eq!(p.num_states(), 25 * nf);
        let radix = k as usize + 1;
        for i in 0..p.num_states() {
            let (s, q) = (i / nf, i % nf);
            assert_eq!(p.model_state[ProdState::new(i)] as usize, s);
            assert_eq!(p.aut_state[ProdState::new(i)] as usize, q);
            let choices = p.choices(ProdState(i as u32));
            assert_eq!(choices.len(), m.choices[s].len());
            for (ci, c) in choices.enumerate() {
                let mc = &m.choices[s][ci];
                assert_eq!(p.choice_action[c], mc.action);
                let succ = p.succs(c);
                assert_eq!(succ.len(), mc.outcomes.len());
                for (e, o) in succ.zip(&mc.outcomes) {
                    let t = o.target.0 as usize;
                    assert_eq!(p.succ_prob[e], o.prob);
                    // The automaton reads the label of the entered state.
                    let l = &m.labels[t];
                    let letter = ["a", "b", "c"]
                        .iter()
                        .enumerate()
                        .filter(|(_, ap)| l.iter().any(|x| x == *ap))
                        .fold(0u64, |acc, (b, _)| acc | 1 << b);
                    let expect_q = if q == d.sink.index() {
                        d.sink.index()
                    } else {
                        let c = vec![q % radix, q / radix];
                        match step_counters(&c, &[0, 1], &[2], k, letter) {
                            Some(c2) => c2[0] + c2[1] * radix,
                            None => d.sink.index(),
                        }
                    };
                    assert_eq!(p.succ_target[e].index(), t * nf + expect_q);
                }
            }
        }
        // Initial: (5,5) read once: no a, no b → counters (1,1).
        assert_eq!(p.initial().index(), 24 * nf + (1 + radix));
    }
}

#[test]
fn letters_ignore_unknown_propositions() {
    let m = explicit(
        &[("x", &["a", "zz"]), ("y", &[])],
        &["go"],
        &[(0, 0, &[(1, 1.0, 1.0)]), (1, 0, &[(0, 1.0, 1.0)])],
        0,
    );
    let aps: Vec<String> = ["q", "a"].map(String::from).to_vec();
    assert_eq!(letter_of(&m, &aps, StateId(0)), 0b10);
    assert_eq!(letter_of(&m, &aps, StateId(1)), 0);
}

/// The reachable product is the reachable part of the full one, up to renumbering.
fn check_reachable_is_part_of_full(m: &Smdp, d: &Dkcba) {
    let f = full(m, d);
    let r = reachable(m, d);
    let nf = d.num_states() as u32;
    let to_full = |i: u32| r.model_state[ProdState(i)] * nf + r.aut_state[ProdState(i)];
    assert_eq!(to_full(r.initial().0), f.initial().0);
    let reach = f.reachable();
    assert_eq!(reach.count(), r.num_states());
    for i in 0..r.num_states() as u32 {
        let fi = to_full(i);
        assert!(reach.contains(ProdState(fi)));
        let (rc, fc) = (r.choices(ProdState(i)), f.choices(ProdState(fi)));
        assert_eq!(rc.len(), fc.len());
        for (a, b) in rc.zip(fc) {
            assert_eq!(r.choice_action[a], f.choice_action[b]);
            let ra: Vec<(u32, f64)> = r
                .succs(a)
                .map(|e| (to_full(r.succ_target[e].0), r.succ_prob[e]))
                .collect();
            let fb: Vec<(u32, f64)> = f
                .succs(b)
                .map(|e| (f.succ_target[e].0, f.succ_prob[e]))
                .collect();
            assert_eq!(ra, fb);
        }
    }
}

#[test]
fn reachable_product_is_part_of_full_robot5() {
    check_reachable_is_part_of_full(&robot(5), &phi_ex(20));
}

// ---------------------------------------------------------------- winning

fn check_winning(p: &Product) -> Winning {
    let w = winning(p);
    let (ws, wp) = naive_winning(p);
    for (s, &x) in ws.iter().enumerate() {
        assert_eq!(w.states.contains(s), x, "state {s}");
    }
    for (c, &x) in wp.iter().enumerate() {
        assert_eq!(w.pairs.contains(c), x, "choice {c}");
    }
    w
}

#[test]
fn winning_matches_naive_on_robot5() {
    for k in [2, 5, 20] {
        let p = full(&robot(5), &phi_ex(k));
        check_winning(&p);
    }
}

// ---------------------------------------------------------------- max probability

fn check_reach(p: &Product) {
    let w = check_winning(p);
    let r = max_reach(p, &w, 1e-10);
    assert!(r.error_bound() <= 1e-10, "bound {}", r.error_bound());
    for s in 0..p.num_states() {
        assert!(
            r.lower[ProdState::new(s)] <= r.values[ProdState::new(s)]
                && r.values[ProdState::new(s)] <= r.upper[ProdState::new(s)]
        );
        if w.states.contains(s) {
            assert_eq!(r.values[ProdState::new(s)], 1.0);
            let c = r.policy[ProdState::new(s)]
                .expect("W state has a policy")
                .index();
            assert!(w.allows(ProdChoice::new(c)), "policy on W stays in W_p");
        }
    }
    let lp = max_reach_lp(p, &w).expect("LP solves");
    assert_all_close(&r.values, &lp, 1e-7, "iteration vs LP");
    let ev = evaluate_safety(p, &r.policy);
    assert_all_close(&ev, &r.values, 1e-8, "policy attains value");
}

#[test]
fn reach_on_robot5() {
    for k in [3, 5, 8] {
        check_reach(&full(&robot(5), &phi_ex(k)));
        check_reach(&reachable(&robot(5), &phi_ex(k)));
    }
}

proptest! {
    // About one random product in six has fractional values; 600 cases give ~100.
    #![proptest_config(ProptestConfig::with_cases(600))]
    #[test]
    fn reach_on_random_products(seed in any::<u64>()) {
        let (m, d, p) = random_product(seed);
        check_reachable_is_part_of_full(&m, &d);
        check_reach(&p);
    }

    /// Arbitrary targets leave end components outside the target: the collapsed
    /// iteration still converges and the policy still attains the value.
    #[test]
    fn reach_arbitrary_target(seed in any::<u64>()) {
        let (_, _, p) = random_product(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        let target: FixedBitSet = (0..p.num_states()).filter(|_| rng.random_bool(0.2)).collect();
        let mut t = FixedBitSet::with_capacity(p.num_states());
        t.union_with(&target);
        let r = max_reach_target(&p, &t, 1e-10);
        prop_assert!(r.error_bound() <= 1e-10);
        let lp = max_reach_lp_target(&p, &t).expect("LP solves");
        assert_all_close(&r.values, &lp, 1e-7, "iteration vs LP");
        let ev = evaluate_reach(&p, &r.policy, &t);
        assert_all_close(&ev, &r.values, 1e-8, "policy attains value");
    }
}

/// Hand-solved: from s0, `try` reaches g (label a, loops) w.p. 0.6 and stays w.p. 0.4;
/// `risky` reaches g w.p. 0.9 and the danger d (label c) w.p. 0.1. Spec G F a & G !c:
/// after i letters without a, v_K = 0.9 (one more miss is fatal) and
/// v_i = max(0.6 + 0.4·v_{i+1}, 0.9).
#[test]
fn hand_solved_retry_or_risk() {
    let m = explicit(
        &[("s0", &[]), ("g", &["a"]), ("d", &["c"])],
        &["try", "risky", "stay"],
        &[
            (0, 0, &[(1, 0.6, 1.0), (0, 0.4, 1.0)]),
            (0, 1, &[(1, 0.9, 1.0), (2, 0.1, 1.0)]),
            (1, 2, &[(1, 1.0, 1.0)]),
            (2, 2, &[(2, 1.0, 1.0)]),
        ],
        0,
    );
    for k in 1..6u32 {
        let d = counter_dkcba(&["a", "c"], &[0], &[1], k);
        let p = full(&m, &d);
        let w = winning(&p);
        let r = max_reach(&p, &w, 1e-12);
        let mut v = vec![0.0; k as usize + 1];
        v[k as usize] = 0.9;
        for i in (0..k as usize).rev() {
            v[i] = f64::max(0.6 + 0.4 * v[i + 1], 0.9);
        }
        let nf = d.num_states();
        for (i, &vi) in v.iter().enumerate() {
            let s = i; // state (s0, counter i)
            assert!(
                (r.values[ProdState::new(s)] - vi).abs() < 1e-10,
                "K={k} i={i}: {} vs {vi}",
                r.values[ProdState::new(s)]
            );
            assert!(!w.states.contains(s));
        }
        assert!(w.states.contains(nf)); // (g, 0)
        assert_eq!(r.values[ProdState::new(2 * nf)], 0.0); // (d, 0) is doomed
        let ev = evaluate_safety(&p, &r.policy);
        assert!(
            (ev[p.initial().index()] - r.values[ProdState::new(p.initial().index())]).abs() < 1e-10
        );
    }
}

/// Ties with waiting: `wait` loops on s0 and ties with `go` at the optimum, for the
/// plain reachability of g (target = {g}); `go` reaches g w.p. 0.5 and a dead end
/// otherwise. An argmax over values alone may pick `wait` forever (value 0).
#[test]
fn self_loop_tie_does_not_trap_the_policy() {
    let m = explicit(
        &[("s0", &[]), ("g", &[]), ("dead", &[])],
        &["wait", "go", "stay"],
        &[
            (0, 0, &[(0, 1.0, 1.0)]),
            (0, 1, &[(1, 0.5, 1.0), (2, 0.5, 1.0)]),
            (1, 2, &[(1, 1.0, 1.0)]),
            (2, 2, &[(2, 1.0, 1.0)]),
        ],
        0,
    );
    let d = counter_dkcba(&[], &[], &[], 0);
    let p = full(&m, &d);
    let mut target = FixedBitSet::with_capacity(p.num_states());
    target.insert(p.initial().index() + 2); // (g, q0): state 1*|F| + 0 with |F| = 2
    assert_eq!(p.model_state[ProdState::new(p.initial().index() + 2)], 1);
    let r = max_reach_target(&p, &target, 1e-12);
    assert!((r.values[ProdState::new(0)] - 0.5).abs() < 1e-12);
    let ev = evaluate_reach(&p, &r.policy, &target);
    assert!((ev[0] - 0.5).abs() < 1e-12, "policy value {}", ev[0]);
    assert_eq!(
        p.choice_action[r.policy[ProdState::new(0)].unwrap()],
        ActionId(1)
    );
}

/// A cycle of two states (an end component) where looping ties with leaving: the
/// exit state is reached from the other member inside the component.
#[test]
fn end_component_tie_reaches_its_exit() {
    let m = explicit(
        &[("u", &[]), ("v", &[]), ("g", &[]), ("dead", &[])],
        &["next", "exit", "stay"],
        &[
            (0, 0, &[(1, 1.0, 1.0)]),
            (1, 0, &[(0, 1.0, 1.0)]),
            (1, 1, &[(2, 0.25, 1.0), (3, 0.75, 1.0)]),
            (0, 1, &[(2, 0.2, 1.0), (3, 0.8, 1.0)]),
            (2, 2, &[(2, 1.0, 1.0)]),
            (3, 2, &[(3, 1.0, 1.0)]),
        ],
        0,
    );
    let d = counter_dkcba(&[], &[], &[], 0);
    let p = full(&m, &d);
    let nf = d.num_states();
    let mut target = FixedBitSet::with_capacity(p.num_states());
    target.insert(2 * nf);
    let r = max_reach_target(&p, &target, 1e-12);
    let ev = evaluate_reach(&p, &r.policy, &target);
    for s in [0, nf] {
        assert!((r.values[ProdState::new(s)] - 0.25).abs() < 1e-12);
        assert!((ev[s] - 0.25).abs() < 1e-12, "state {s}: {}", ev[s]);
    }
}

// ---------------------------------------------------------------- risk

fn mean_plus_std(d: &Dwell) -> f64 {
    match *d {
        Dwell::Exponential { mean } => 2.0 * mean,
        Dwell::Deterministic { value } => value,
        _ => unreachable!("tests use exponential and point masses"),
    }
}

fn check_risk(m: &Smdp, p: &Product, gamma: f64) {
    let w = winning(p);
    let risk = succ_risk_with(p, m, mean_plus_std);
    let r = min_risk(p, &w, &risk, gamma, 1e-10);
    // Either the requested bound, or the iteration stopped at rounding noise (a change of
    // a few ulps of the largest value), which is what min_risk documents.
    let vmax = w
        .states
        .ones()
        .map(|s| r.values[ProdState::new(s)].abs())
        .fold(1.0, f64::max);
    let noise = gamma / (1.0 - gamma) * 4.0 * f64::EPSILON * vmax;
    assert!(
        r.error_bound(gamma) <= 1e-10_f64.max(noise),
        "bound {} (noise floor {noise})",
        r.error_bound(gamma)
    );
    let lp = min_risk_lp(p, &w, &risk, gamma).expect("LP solves");
    assert_all_close(&r.values, &lp, 1e-7, "risk VI vs LP");
    for s in 0..p.num_states() {
        assert_eq!(w.states.contains(s), r.policy[ProdState::new(s)].is_some());
        if let Some(c) = r.policy[ProdState::new(s)] {
            assert!(w.allows(c));
        }
    }
    let ev = evaluate_risk(p, &r.policy, &risk, gamma);
    for s in w.states.ones() {
        assert!(
            close(ev[s], r.values[ProdState::new(s)], 1e-9),
            "π_win attains V* at {s}"
        );
    }
}

#[test]
fn risk_on_robot5() {
    let m = robot(5);
    for k in [4, 8] {
        check_risk(&m, &full(&m, &phi_ex(k)), 0.9);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]
    #[test]
    fn risk_on_random_products(seed in any::<u64>(), gamma in 0.1f64..0.99) {
        let (m, _, p) = random_product(seed);
        check_risk(&m, &p, gamma);
    }
}

/// Hand-solved: in g, `fast` (point mass 1) and `slow` (point mass 3) both loop:
/// V = 1/(1−γ); Q(slow) = 3 + γ·V.
#[test]
fn hand_solved_risk() {
    let m = explicit(
        &[("g", &[])],
        &["fast", "slow"],
        &[(0, 0, &[(0, 1.0, -1.0)]), (0, 1, &[(0, 1.0, -3.0)])],
        0,
    );
    let d = counter_dkcba(&[], &[], &[], 0);
    let p = full(&m, &d);
    let w = winning(&p);
    let risk = succ_risk_with(&p, &m, mean_plus_std);
    let r = min_risk(&p, &w, &risk, 0.9, 1e-12);
    assert!((r.values[ProdState::new(0)] - 10.0).abs() < 1e-11);
    let q1 = kobuchi::exact::risk::q_value(&p, ProdChoice::new(1), &risk, 0.9, &r.values);
    assert!((q1 - (3.0 + 9.0)).abs() < 1e-11);
    assert_eq!(r.policy[ProdState::new(0)], Some(ProdChoice(0)));
}

/// Asking for more precision than doubles hold stops at the floating-point fixpoint
/// instead of spinning, with honest bounds.
#[test]
fn zero_tolerance_terminates() {
    let m = robot(5);
    let p = full(&m, &phi_ex(6));
    let w = winning(&p);
    let r = max_reach(&p, &w, 0.0);
    assert!(r.iterations < 10_000, "{} sweeps", r.iterations);
    assert!(r.error_bound() < 1e-12);
    let risk = succ_risk_with(&p, &m, mean_plus_std);
    let v = min_risk(&p, &w, &risk, 0.9, 0.0);
    assert!(v.iterations < 10_000, "{} sweeps", v.iterations);
    assert!(v.error_bound(0.9) < 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Every MEC found is an end component (each member has an internal choice, internal
    /// choices stay inside, members are mutually reachable through them) and lies in the
    /// largest closed subset of `within`. (Maximality itself is checked indirectly: the
    /// collapsed interval iteration agrees with the LP on arbitrary targets.)
    #[test]
    fn mecs_are_end_components(seed in any::<u64>()) {
        use kobuchi::exact::mec::mecs;
        let (_, _, p) = random_product(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xec);
        let mut within = FixedBitSet::with_capacity(p.num_states());
        within.extend((0..p.num_states()).filter(|_| rng.random_bool(0.8)));
        let m = mecs(&p, &within);
        for s in 0..p.num_states() {
            let id = m.id[ProdState::new(s)];
            if id == u32::MAX {
                continue;
            }
            prop_assert!(within.contains(s));
            let internal: Vec<ProdChoice> = p.choices(ProdState(s as u32)).filter(|&c| m.internal.contains(c)).collect();
            prop_assert!(!internal.is_empty());
            for c in p.choices(ProdState(s as u32)) {
                let inside = p.succs(c).all(|e| m.id[ProdState::new(p.succ_target[e].index())] == id);
                prop_assert_eq!(inside, m.internal.contains(c));
            }
            // Mutual reachability through internal choices.
            let mut seen = vec![false; p.num_states()];
            let mut stack = vec![s];
            seen[s] = true;
            while let Some(x) = stack.pop() {
                for c in p.choices(ProdState(x as u32)).filter(|&c| m.internal.contains(c)) {
                    for e in p.succs(c) {
                        let t = p.succ_target[e].index();
                        if !seen[t] {
                            seen[t] = true;
                            stack.push(t);
                        }
                    }
                }
            }
            for (t, &seen_t) in seen.iter().enumerate() {
                prop_assert_eq!(seen_t, m.id[ProdState::new(t)] == id, "state {} from {}", t, s);
            }
        }
        // The largest subset of `within` where every state has a choice staying in it
        // contains every end component.
        let mut c: Vec<bool> = (0..p.num_states()).map(|s| within.contains(s)).collect();
        loop {
            let next: Vec<bool> = (0..p.num_states())
                .map(|s| c[s] && p.choices(ProdState(s as u32)).any(|ch| p.succs(ch).all(|e| c[p.succ_target[e].index()])))
                .collect();
            if next == c { break; }
            c = next;
        }
        for (s, &closed) in c.iter().enumerate() {
            prop_assert!(m.id[ProdState::new(s)] == u32::MAX || closed);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]
    /// The models helper's random SMDPs (all dwell families) with every risk measure:
    /// iteration against LP for probabilities and risk, policies against evaluation.
    #[test]
    fn shared_random_models_all_risk_measures(seed in any::<u64>(), which in 0usize..3) {
        use kobuchi::exact::risk::succ_risk;
        use kobuchi::smdp::RiskMeasure;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let ns = rng.random_range(1..=6usize);
        let na = rng.random_range(1..=3usize);
        let m = kobuchi::smdp::random::random_smdp(&mut rng, ns, na, 2);
        let d = random_dkcba(&mut rng, &["p0", "p1"]);
        let p = full(&m, &d);
        check_reach(&p);
        let measure = [
            RiskMeasure::MeanStd { lambda: 1.0 },
            RiskMeasure::Quantile { alpha: 0.05 },
            RiskMeasure::Cvar { alpha: 0.1 },
        ][which];
        let w = winning(&p);
        let risk = succ_risk(&p, &m, measure);
        prop_assert!(risk.iter().all(|r| r.is_finite() && r >= 0.0));
        let r = min_risk(&p, &w, &risk, 0.9, 1e-10);
        let lp = min_risk_lp(&p, &w, &risk, 0.9).expect("LP solves");
        assert_all_close(&r.values, &lp, 1e-7, "risk VI vs LP");
        let ev = evaluate_risk(&p, &r.policy, &risk, 0.9);
        for s in w.states.ones() {
            prop_assert!(close(ev[s], r.values[ProdState::new(s)], 1e-9));
        }
    }
}

/// The parallel full build gives the same product whatever the number of threads.
#[test]
fn full_product_is_thread_count_independent() {
    let m = robot(5);
    let d = phi_ex(20);
    let build = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| full(&m, &d))
    };
    let one = build(1);
    assert_eq!(one, build(3));
    assert_eq!(one.num_states(), 25 * d.num_states());
}

/// The product with only `policy`'s choice kept per state (its induced chain as an MDP).
fn restrict(p: &Product, policy: &[Option<ProdChoice>]) -> Product {
    let mut q = Product {
        choice_start: vec![0],
        choice_action: Default::default(),
        choice_model: Default::default(),
        succ_start: vec![0],
        succ_target: Vec::new(),
        succ_prob: Default::default(),
        ..p.clone()
    };
    for c in policy {
        let c = c.expect("total policy");
        q.choice_action.push(p.choice_action[c]);
        q.choice_model.push(p.choice_model[c]);
        for e in p.succs(c) {
            q.succ_target.push(p.succ_target[e]);
            q.succ_prob.push(p.succ_prob[e]);
        }
        q.succ_start.push(q.succ_target.len() as u32);
        q.choice_start.push(q.choice_action.len() as u32);
    }
    q
}

/// (I − γP) V = r by Gaussian elimination with partial pivoting (dense, small n).
#[allow(clippy::needless_range_loop)] // index arithmetic reads clearer here
fn solve_discounted(
    p: &Product,
    policy: &[Option<ProdChoice>],
    risk: &[f64],
    gamma: f64,
) -> Vec<f64> {
    let n = p.num_states();
    let mut a = vec![vec![0.0; n + 1]; n];
    for s in 0..n {
        a[s][s] += 1.0;
        let c = policy[s].unwrap();
        for e in p.succs(c) {
            a[s][p.succ_target[e].index()] -= gamma * p.succ_prob[e];
            a[s][n] += p.succ_prob[e] * risk[e];
        }
    }
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, piv);
        for row in 0..n {
            if row != col {
                let f = a[row][col] / a[col][col];
                if f != 0.0 {
                    for k in col..=n {
                        a[row][k] -= f * a[col][k];
                    }
                }
            }
        }
    }
    (0..n).map(|i| a[i][n] / a[i][i]).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Arbitrary (not optimal) policies: the chain evaluation against W and the LP on
    /// the policy-restricted product, and the discounted risk against a direct solve.
    #[test]
    fn evaluation_of_arbitrary_policies(seed in any::<u64>()) {
        let (m, _, p) = random_product(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9011c7);
        let policy: Vec<Option<ProdChoice>> = p
            .states()
            .map(|s| Some(ProdChoice(rng.random_range(p.choices(s).raw()))))
            .collect();
        let q = restrict(&p, &policy);
        let wq = winning(&q);
        let lp = max_reach_lp(&q, &wq).expect("LP solves");
        let ev = evaluate_safety(&p, &policy);
        assert_all_close(&ev, &lp, 1e-7, "chain evaluation vs LP on the restricted product");
        let risk = succ_risk_with(&p, &m, mean_plus_std);
        let v = evaluate_risk(&p, &policy, &risk, 0.8);
        let direct = solve_discounted(&p, &policy, &risk.to_vec(), 0.8);
        assert_all_close(&v, &direct, 1e-9, "risk evaluation vs direct solve");
    }
}

// ---------------------------------------------------------------- SCC-ordered risk

/// The SCC-ordered Gauss–Seidel risk against the Jacobi value iteration and the LP,
/// with its own bound, and its policy evaluation against the Jacobi evaluation.
fn check_risk_scc(m: &Smdp, p: &Product, gamma: f64, eps: f64) {
    check_risk_scc_with(m, p, gamma, eps, mean_plus_std);
}

/// [`check_risk_scc`] with the risk measure `f`.
fn check_risk_scc_with(m: &Smdp, p: &Product, gamma: f64, eps: f64, f: impl Fn(&Dwell) -> f64) {
    use kobuchi::exact::risk::min_risk_scc;
    let w = winning(p);
    let risk = succ_risk_with(p, m, f);
    let r = min_risk_scc(p, &w, &risk, gamma, eps);
    // Either `eps`, or every component stopped at rounding noise (a change of a few ulps
    // of the largest value), which the bound then accumulates down the component order:
    // at most γ/(1−γ)·Δ·(1 + γ + γ² + …).
    let vmax = w
        .states
        .ones()
        .map(|s| r.values[ProdState::new(s)].abs())
        .fold(1.0, f64::max);
    let noise = gamma / ((1.0 - gamma) * (1.0 - gamma)) * 4.0 * f64::EPSILON * vmax;
    assert!(
        r.error_bound(gamma) <= eps.max(noise),
        "bound {} (noise floor {noise})",
        r.error_bound(gamma)
    );
    let jacobi = min_risk(p, &w, &risk, gamma, 1e-11);
    assert_all_close(
        &r.values,
        &jacobi.values,
        1e-9,
        "SCC Gauss–Seidel vs Jacobi",
    );
    if p.num_states() <= 400 {
        let lp = min_risk_lp(p, &w, &risk, gamma).expect("LP solves");
        assert_all_close(&r.values, &lp, 1e-7, "SCC Gauss–Seidel vs LP");
    }
    for s in 0..p.num_states() {
        assert_eq!(w.states.contains(s), r.policy[ProdState::new(s)].is_some());
    }
    let ev = evaluate_risk(p, &r.policy, &risk, gamma);
    for s in w.states.ones() {
        assert!(
            close(ev[s], r.values[ProdState::new(s)], 1e-9),
            "π_win attains V* at {s}"
        );
    }
}

#[test]
fn risk_scc_on_robot5() {
    let m = robot(5);
    for k in [4, 8, 20] {
        check_risk_scc(&m, &full(&m, &phi_ex(k)), 0.9, 1e-10);
    }
    check_risk_scc(&m, &full(&m, &phi_ex(8)), 0.99, 1e-9);
}

/// Every entry with the same risk (a model without dwell times): `min_risk_scc`'s closed
/// form V* = r/(1−γ_r) against the Jacobi iteration, the LP and the policy's evaluation.
#[test]
fn risk_scc_constant_risk() {
    let m = robot(5);
    for (r, gamma) in [(1.0, 0.9), (0.0, 0.5), (2.5, 0.99)] {
        check_risk_scc_with(&m, &full(&m, &phi_ex(8)), gamma, 1e-10, |_| r);
    }
    for seed in 0..40 {
        let (m, _, p) = random_product(seed);
        check_risk_scc_with(&m, &p, 0.8, 1e-10, |_| 1.5);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]
    #[test]
    fn risk_scc_on_random_products(seed in any::<u64>(), gamma in 0.1f64..0.99) {
        let (m, _, p) = random_product(seed);
        check_risk_scc(&m, &p, gamma, 1e-10);
    }

    /// Arbitrary policies: the oracle's `evaluate_risk` against a direct linear solve.
    #[test]
    fn policy_risk_of_arbitrary_policies(seed in any::<u64>()) {
        let (m, _, p) = random_product(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5cc);
        let policy: Vec<Option<ProdChoice>> = p
            .states()
            .map(|s| Some(ProdChoice(rng.random_range(p.choices(s).raw()))))
            .collect();
        let risk = succ_risk_with(&p, &m, mean_plus_std);
        let v = evaluate_risk(&p, &policy, &risk, 0.8);
        let direct = solve_discounted(&p, &policy, &risk.to_vec(), 0.8);
        assert_all_close(&v, &direct, 1e-9, "evaluate_risk vs direct solve");
    }
}
