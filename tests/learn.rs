//! Learning on the running example, compared with the exact analysis: the shared learner
//! finds W_p exactly, its policy attains the optimal satisfaction probability, and the
//! whole validation is deterministic for a seed, whatever the number of threads.

use kobuchi::compare::{self, Report};
use kobuchi::exact::analysis::Analysis;
use kobuchi::learn::{LearnConfig, LearnerKind, ProductKind};
use kobuchi::problem::Problem;
#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};

fn robot5() -> Problem {
    Problem::running_example().expect("robot5 translates")
}

fn config(p: &Problem, kind: LearnerKind) -> LearnConfig {
    compare::config(p, kind, None)
}

#[test]
fn shared_learner_finds_exact_wp_and_an_optimal_policy_on_robot5() {
    let p = robot5();
    let truth = Analysis::of_kind(&p, ProductKind::Full);
    let cfg = config(&p, LearnerKind::Shared);
    for run in 0..6 {
        let r = compare::learn_run(&p.smdp, p.dkcba(), &truth, &cfg, 42, run);
        let m = compare::metrics::compare(&p.smdp, p.dkcba(), &truth, &r);
        // W_p^k = W_p, pair by pair (checked inside `compare`), within the budget.
        let k = m
            .first_exact
            .expect("W_p^k = W_p within the episode budget");
        assert!(k <= cfg.episodes);
        assert_eq!(r.wp_size(), truth.wp_size());
        // The exact satisfaction probability of the learned policy is the optimum.
        assert!(
            (m.sat_prob - truth.sat_opt()).abs() <= 1e-6,
            "run {run}: {} vs {}",
            m.sat_prob,
            truth.sat_opt()
        );
    }
}

#[test]
fn learned_wp_is_always_a_superset_of_the_exact_one() {
    // Both learners are optimistic: W_p ⊆ W_p^k for every k, so Ind^k ≤ 1.
    let p = robot5();
    let truth = Analysis::of_kind(&p, ProductKind::Reachable);
    for kind in [LearnerKind::Shared, LearnerKind::Paper] {
        let mut cfg = config(&p, kind);
        cfg.episodes = 300;
        let r = compare::learn_run(&p.smdp, p.dkcba(), &truth, &cfg, 3, 0);
        let m = compare::metrics::compare(&p.smdp, p.dkcba(), &truth, &r);
        assert!(m.ind.iter().all(|&x| x <= 1.0 + 1e-15), "{kind:?}");
        assert!(
            m.ind.windows(2).all(|w| w[0] <= w[1]),
            "{kind:?}: Ind^k not monotone"
        );
        let prod = &truth.product;
        for i in 0..prod.num_states() {
            for c in prod.choices(ProdState(i as u32)) {
                if truth.winning.pairs.contains(c.index()) {
                    assert!(r.in_wp(
                        prod.model_state[ProdState::new(i)],
                        prod.aut_state[ProdState::new(i)],
                        prod.choice_action[c]
                    ));
                }
            }
        }
    }
}

fn report_json(threads: usize, seed: u64) -> String {
    let p = robot5();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let truth = Analysis::of_kind(&p, ProductKind::Full);
        let cfg = config(&p, LearnerKind::Shared);
        let v = compare::validate(&p.smdp, p.dkcba(), truth, &cfg, 4, seed);
        kobuchi::report::Render::json(&Report::new(
            "robot5",
            LearnerKind::Shared,
            &v.truth,
            &v.runs,
            seed,
        ))
    })
}

#[test]
fn same_seed_same_json_for_any_thread_count() {
    let a = report_json(1, 9);
    let b = report_json(2, 9);
    let c = report_json(3, 9);
    assert_eq!(a, b);
    assert_eq!(a, c);
    assert_ne!(
        a,
        report_json(2, 10),
        "a different seed should change something"
    );
}

mod random_models {
    use super::*;
    use kobuchi::automata::pipeline::translate;
    use proptest::prelude::*;
    use rand::SeedableRng;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]
        /// On random models (probabilities ≥ 1/64) the shared learner, sampling every
        /// alive pair 2000 times ((63/64)^2000 < 1e-13 to miss a successor), ends with
        /// W_p^k equal to the exact W_p, pair by pair; before that W_p ⊆ W_p^k always.
        #[test]
        fn shared_learner_matches_exact_wp(seed in any::<u64>(), n in 2usize..7, m in 1usize..4) {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let smdp = kobuchi::smdp::random::random_smdp(&mut rng, n, m, 2);
            let phi = kobuchi::ltl::parse::parse("G F p0 & G F p1").unwrap();
            let aut = translate(&phi, 2).expect("translates").dkcba;
            let truth = kobuchi::exact::analysis::analyse(&smdp, &aut,
                &kobuchi::exact::analysis::Params::new(&Default::default(), ProductKind::Full));
            let mut cfg = LearnConfig::new(LearnerKind::Shared);
            cfg.min_pair_samples = 2000;
            cfg.episodes = 100_000;
            cfg.tr_episodes = 200;
            let r = compare::learn_run(&smdp, &aut, &truth, &cfg, seed, 0);
            let met = compare::metrics::compare(&smdp, &aut, &truth, &r);
            prop_assert!(met.ind.iter().all(|&x| x <= 1.0 + 1e-15));
            prop_assert!(met.first_exact.is_some(), "learned {} exact {}", r.wp_size(), truth.wp_size());
        }
    }
}

/// A simulator that records every model state an action was taken in: what the learner
/// sampled, seen from outside the learner.
struct Recording {
    sim: kobuchi::smdp::sim::ModelSimulator,
    stepped: Vec<bool>,
}

impl kobuchi::smdp::sim::Simulator for Recording {
    fn num_states(&self) -> usize {
        self.sim.num_states()
    }
    fn num_actions(&self) -> usize {
        self.sim.num_actions()
    }
    fn initial(&self) -> kobuchi::smdp::StateId {
        self.sim.initial()
    }
    fn labels(&self, s: kobuchi::smdp::StateId) -> &[String] {
        self.sim.labels(s)
    }
    fn enabled(&self, s: kobuchi::smdp::StateId) -> &[kobuchi::smdp::ActionId] {
        self.sim.enabled(s)
    }
    fn current(&self) -> kobuchi::smdp::StateId {
        self.sim.current()
    }
    fn reset(&mut self, s: kobuchi::smdp::StateId) {
        self.sim.reset(s)
    }
    fn step(&mut self, a: kobuchi::smdp::ActionId) -> (kobuchi::smdp::StateId, f64) {
        self.stepped[self.sim.current().0 as usize] = true;
        self.sim.step(a)
    }
    fn steps(&self) -> u64 {
        self.sim.steps()
    }
}

/// The unsampled decision states of a run (issue 21) against their definition evaluated
/// directly: the states the learned policy reaches on the true product (a fixpoint over
/// the chosen choices' successors), with two or more actions, not rejecting, at whose
/// model state the simulator never took a step (the shared learner's data is per model
/// pair). Small phase-1 budgets leave such states on robot5.
#[test]
fn unsampled_decision_states_are_those_the_simulator_never_stepped_in() {
    let p = robot5();
    let truth = Analysis::of_kind(&p, ProductKind::Full);
    let prod = &truth.product;
    let mut nonzero = 0;
    for (episodes, seed) in [(1, 1), (3, 2), (10, 3), (100, 4)] {
        let mut cfg = config(&p, LearnerKind::Shared);
        cfg.episodes = episodes;
        cfg.seed = seed;
        let mut sim = Recording {
            sim: kobuchi::smdp::sim::ModelSimulator::new(p.smdp.clone(), seed ^ 0xabc),
            stepped: vec![false; p.smdp.num_states()],
        };
        let r = kobuchi::learn::learn(&mut sim, p.dkcba(), None, &cfg);
        let m = compare::metrics::compare(&p.smdp, p.dkcba(), &truth, &r);
        let policy = compare::metrics::product_policy(&truth, &r);
        let mut reached = vec![false; prod.num_states()];
        reached[prod.initial().index()] = true;
        let mut changed = true;
        while changed {
            changed = false;
            for i in prod.states() {
                let Some(c) = policy.choice(i.index()).filter(|_| reached[i.index()]) else {
                    continue;
                };
                for (t, pr) in prod.succ_pairs(ProdChoice(c)) {
                    if pr > 0.0 && !reached[t.index()] {
                        reached[t.index()] = true;
                        changed = true;
                    }
                }
            }
        }
        let want: Vec<ProdState> = prod
            .states()
            .filter(|&i| {
                reached[i.index()]
                    && prod.choices(i).count() >= 2
                    && !prod.is_rejecting(i)
                    && !sim.stepped[prod.model_state[i] as usize]
            })
            .collect();
        assert_eq!(
            m.unsampled_decisions as usize,
            want.len(),
            "episodes {episodes}"
        );
        let names: Vec<(String, String)> = want
            .iter()
            .take(compare::metrics::UNSAMPLED_EXAMPLES)
            .map(|&i| {
                (
                    p.smdp.states[prod.model_state[i] as usize].clone(),
                    p.dkcba().names[prod.aut_state[i] as usize].clone(),
                )
            })
            .collect();
        let got: Vec<(String, String)> = m
            .unsampled_examples
            .iter()
            .map(|n| (n.state.clone(), n.memory.clone()))
            .collect();
        assert_eq!(got, names, "episodes {episodes}");
        nonzero += usize::from(!want.is_empty());
    }
    assert!(nonzero > 0, "no run left an unsampled decision state");
}
