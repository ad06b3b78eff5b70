//! The batched product simulator (`product::sim::BatchSim`): same seed → same runs;
//! each environment's run depends only on its own stream and actions; one-step
//! frequencies and mean sojourns against T and D; truncation, termination and the
//! next-step autoreset; an action not enabled moves nothing.

#[path = "common/bin.rs"]
#[allow(dead_code)]
mod bin;
use bin::crate_dir;
use kobuchi::exact::analysis::Analysis;
use kobuchi::problem::{Problem, Request};
use kobuchi::product::sim::{BatchSim, BatchStep};

fn robot5() -> (Problem, Analysis) {
    let pr = Problem::load(&crate_dir().join("models/robot5.toml"), &Request::default()).unwrap();
    let a = Analysis::of(&pr);
    (pr, a)
}

/// A fixed pseudo-random action sequence (LCG), independent of the simulator's streams.
fn actions(n: usize, t: u64, salt: u64) -> Vec<u32> {
    (0..n as u64)
        .map(|i| ((i * 2654435761 + t * 40503 + salt * 97) >> 3) as u32 % 4)
        .collect()
}

fn trace(pr: &Problem, a: &Analysis, n: usize, seed: u64, salt: u64) -> Vec<BatchStep> {
    let mut sim = BatchSim::new(&a.product, n, seed);
    let mut out = Vec::new();
    for t in 0..200 {
        let mut o = BatchStep::default();
        let acts = actions(n, t, salt);
        sim.step(&pr.smdp, &a.product, &acts, Some(50), true, &mut o)
            .unwrap();
        out.push(o);
    }
    out
}

#[test]
fn same_seed_same_runs_and_streams_are_per_environment() {
    let (pr, a) = robot5();
    assert_eq!(trace(&pr, &a, 8, 3, 0), trace(&pr, &a, 8, 3, 0));
    assert_ne!(trace(&pr, &a, 8, 3, 0), trace(&pr, &a, 8, 4, 0));
    // Environment 0 alone, with the same actions, runs as environment 0 of eight.
    let one = trace(&pr, &a, 1, 3, 0);
    let eight = trace(&pr, &a, 8, 3, 0);
    for (x, y) in one.iter().zip(&eight) {
        assert_eq!((x.state[0], x.dwell[0]), (y.state[0], y.dwell[0]));
    }
}

#[test]
fn one_step_frequencies_and_sojourns_follow_t_and_d() {
    let (pr, a) = robot5();
    let p = &a.product;
    let n = 40_000;
    let mut sim = BatchSim::new(p, n, 11);
    let c = p.choices(p.initial()).next().unwrap();
    let act = p.choice_action[c].0;
    let mut o = BatchStep::default();
    sim.step(&pr.smdp, p, &vec![act; n], None, false, &mut o)
        .unwrap();
    let ms = p.model_state[p.initial()] as usize;
    let mc = &pr.smdp.choices[ms][p.choice_model[c] as usize];
    for e in p.succs(c) {
        let t = p.succ_target[e].0;
        let hits: Vec<usize> = (0..n).filter(|&i| o.state[i] == t).collect();
        let f = hits.len() as f64 / n as f64;
        let pr_e = p.succ_prob[e];
        let sd = (pr_e * (1.0 - pr_e) / n as f64).sqrt();
        assert!((f - pr_e).abs() <= 5.0 * sd, "successor {t}: {f} vs {pr_e}");
        let d = &mc.outcomes[p.outcome(c, e)].dwell;
        let mean = hits.iter().map(|&i| o.dwell[i]).sum::<f64>() / hits.len() as f64;
        let se = d.std() / (hits.len() as f64).sqrt();
        assert!(
            (mean - d.mean()).abs() <= 5.0 * se + 1e-12,
            "dwell {mean} vs {}",
            d.mean()
        );
    }
    assert_eq!(sim.steps(), n as u64);
}

#[test]
fn truncation_termination_and_autoreset() {
    let (pr, a) = robot5();
    let p = &a.product;
    let n = 64;
    let mut sim = BatchSim::new(p, n, 5);
    let mut o = BatchStep::default();
    let mut ended = vec![false; n];
    for t in 0..40u32 {
        let acts = actions(n, t as u64, 1);
        sim.step(&pr.smdp, p, &acts, Some(3), true, &mut o).unwrap();
        for (i, end) in ended.iter_mut().enumerate() {
            if *end {
                assert!(o.reset[i] && o.state[i] == p.initial().0 && o.dwell[i] == 0.0);
                assert!(!o.terminated[i] && !o.truncated[i]);
            } else {
                assert!(!o.reset[i]);
                let rejecting = p.is_rejecting(kobuchi::product::ProdState(o.state[i]));
                assert_eq!(o.terminated[i], rejecting);
                if o.truncated[i] {
                    assert!(!rejecting && sim.elapsed()[i] == 3);
                }
            }
            *end = o.terminated[i] || o.truncated[i];
        }
    }
    // Without autoreset the run goes on past the end (Acc⊗ is absorbing).
    let before = sim.states().to_vec();
    let bad = vec![99u32; n];
    let err = sim
        .step(&pr.smdp, p, &bad, None, false, &mut o)
        .unwrap_err();
    assert_eq!((err.env, err.action), (0, 99));
    assert_eq!(sim.states(), &before[..]);
}
