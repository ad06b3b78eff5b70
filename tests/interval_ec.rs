//! learn::interval's end-component collapsing against src/exact (issue 21): on seeded
//! random MDPs with end components, point intervals must give lo = hi = the exact
//! Pr_max where the plain upper iteration stays at 1; wide intervals must enclose it.
//! (An integration test: the layering rules keep src/learn from using src/exact.)

use kobuchi::learn::interval::{IEdge, IntervalMdp, end_components, reach_bounds};

/// The upper bound without collapsing: every pair untrusted, so no EC is formed.
fn plain_upper(m: &IntervalMdp) -> Vec<f64> {
    let mut u = m.clone();
    u.trusted.iter_mut().for_each(|t| *t = false);
    reach_bounds(&u, 1e-12, 100_000).hi
}

/// A seeded random MDP with ECs as a one-automaton-state [`Product`]: 14 states,
/// two actions each, 1–3 successors (biased towards nearby states, so that cycles
/// that never reach the target abound), state 0 the target, state 13 absorbing.
fn random_product(seed: u64) -> kobuchi::product::Product {
    use kobuchi::product::{ProdChoice, ProdState, Product};
    use kobuchi::smdp::ActionId;
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let n = 14u32;
    let (mut choice_start, mut choice_action, mut choice_model) =
        (vec![0u32], Vec::new(), Vec::new());
    let (mut succ_start, mut succ_target, mut succ_prob) = (vec![0u32], Vec::new(), Vec::new());
    for s in 0..n {
        for a in 0..2u32 {
            let mut ts: Vec<u32> = if s == n - 1 {
                vec![s]
            } else {
                let k = rng.random_range(1..=3);
                (0..k)
                    .map(|_| (s + rng.random_range(0..5u32) + n - 2) % n)
                    .collect()
            };
            ts.sort_unstable();
            ts.dedup();
            let w: Vec<f64> = ts.iter().map(|_| rng.random_range(0.1..1.0)).collect();
            let tot: f64 = w.iter().sum();
            succ_target.extend(ts.iter().map(|&t| ProdState(t)));
            succ_prob.extend(w.iter().map(|x| x / tot));
            succ_start.push(succ_target.len() as u32);
            choice_action.push(ActionId(a));
            choice_model.push(a);
        }
        choice_start.push(choice_action.len() as u32);
    }
    let _ = ProdChoice(0);
    Product {
        num_aut_states: 2,
        aut_sink: 1,
        model_state: (0..n).collect(),
        aut_state: (0..n).map(|_| 0).collect(),
        initial_states: vec![ProdState(1)],
        choice_start,
        choice_action: choice_action.into_iter().collect(),
        choice_model: choice_model.into_iter().collect(),
        succ_start,
        succ_target,
        succ_prob: succ_prob.into(),
    }
}

/// [`random_product`] as an interval MDP whose intervals are the exact probabilities
/// widened by `w` (point intervals for w = 0; lower ends stay positive), with the
/// exact max-reach values of src/exact.
fn random_interval_mdp(seed: u64, w: f64) -> (IntervalMdp, Vec<f64>) {
    use kobuchi::product::ProdState;
    let p = random_product(seed);
    let mut target = fixedbitset::FixedBitSet::with_capacity(p.num_states());
    target.insert(0);
    let exact = kobuchi::exact::reach::max_reach_target(&p, &target, 1e-13);
    let mut m = IntervalMdp::default();
    for s in p.states() {
        if target.contains(s.index()) {
            m.push_state(Some(1.0), &[]);
        } else {
            let pairs: Vec<Vec<IEdge>> = p
                .choices(s)
                .map(|c| {
                    p.succ_pairs(c)
                        .map(|(t, pr)| IEdge {
                            target: t.0,
                            lo: (pr - w).max(pr * 0.5),
                            hi: (pr + w).min(1.0),
                        })
                        .collect()
                })
                .collect();
            m.push_state(None, &pairs);
        }
    }
    let values = (0..p.num_states())
        .map(|i| exact.values[ProdState::new(i)])
        .collect();
    (m, values)
}

#[test]
fn collapsed_upper_bound_meets_exact_pr_max_on_point_intervals() {
    let mut stuck = 0;
    for seed in 0..20 {
        let (m, exact) = random_interval_mdp(seed, 0.0);
        // Without collapsing, the upper iteration stays at 1 inside the ECs.
        let plain = plain_upper(&m);
        stuck += (0..exact.len())
            .filter(|&s| plain[s] == 1.0 && exact[s] < 0.999)
            .count();
        let b = reach_bounds(&m, 1e-13, 1_000_000);
        for (s, &x) in exact.iter().enumerate() {
            let (hi, lo) = (b.hi[s], b.lo[s]);
            assert!(
                (hi - x).abs() < 1e-6,
                "seed {seed} state {s}: hi {hi} exact {x}"
            );
            assert!(
                (lo - x).abs() < 1e-6,
                "seed {seed} state {s}: lo {lo} exact {x}"
            );
        }
    }
    assert!(
        stuck > 20,
        "the test models have too few ECs that keep the plain bound at 1"
    );
}

#[test]
fn collapsed_bounds_enclose_exact_pr_max_on_wide_intervals() {
    let mut narrowed = 0;
    for seed in 0..20 {
        let (m, exact) = random_interval_mdp(seed, 0.05);
        let b = reach_bounds(&m, 1e-12, 100_000);
        for (s, &x) in exact.iter().enumerate() {
            assert!(b.lo[s] <= x + 1e-9 && x <= b.hi[s] + 1e-9, "{seed} {s}");
            narrowed += usize::from(x < 0.999 && b.hi[s] < 0.999);
        }
    }
    assert!(narrowed > 20);
}

#[test]
fn untrusted_pairs_form_no_end_component() {
    // Untrusted pairs: no EC, so the upper bound stays at 1 where an EC could idle
    // (conservative), and stays sound.
    let mut kept_at_one = 0;
    for seed in 0..20 {
        let (mut m, exact) = random_interval_mdp(seed, 0.0);
        m.trusted.iter_mut().for_each(|t| *t = false);
        assert_eq!(end_components(&m).count, 0);
        let b = reach_bounds(&m, 1e-12, 100_000);
        for (s, &x) in exact.iter().enumerate() {
            assert!(x <= b.hi[s] + 1e-9, "seed {seed} state {s}");
            kept_at_one += usize::from(b.hi[s] == 1.0 && x < 0.999);
        }
    }
    assert!(kept_at_one > 20);
}
