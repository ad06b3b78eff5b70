//! `policy::batch::explore`: a policy asked for frontier by frontier (what the Python
//! bindings' callable policies use) is the policy on the states it reaches.

use kobuchi::exact::analysis::Analysis;
use kobuchi::exact::evaluate::evaluate_policy;
use kobuchi::policy::ProductPolicy;
use kobuchi::policy::batch::{Answer, explore};
use kobuchi::policy::{Rejecting, UndefinedPolicy};
use kobuchi::problem::Problem;

/// π* asked for frontier by frontier is π* on the states it reaches (checked against
/// the plain BFS of `complete`), and evaluates to the same numbers.
#[test]
fn explore_reproduces_the_optimal_policy_on_its_reach() {
    let problem = Problem::running_example().unwrap();
    let a = Analysis::of(&problem);
    let p = &a.product;
    let mut calls = 0;
    let mut asked = 0;
    let pol = explore(
        p,
        |f: &[u32]| -> Result<Vec<Answer>, String> {
            calls += 1;
            asked += f.len();
            Ok(f.iter()
                .map(|&s| a.policy.get(s as usize).map(<[_]>::to_vec))
                .collect())
        },
        |g, e| format!("{g} answers for {e} states"),
    )
    .unwrap();
    pol.check(p).unwrap();
    // Every defined state is reachable under π* and not rejecting, and agrees with π*.
    let mut reach = ProductPolicy::undefined(p.num_states());
    for s in 0..p.num_states() {
        if pol.is_defined(s) {
            assert_eq!(pol.get(s), a.policy.get(s));
            assert!(!p.is_rejecting(kobuchi::product::ProdState(s as u32)));
            reach.set(s, a.policy.get(s).map(<[_]>::to_vec));
        }
    }
    // The states reachable under π* (BFS, stopping at rejecting states) are exactly those.
    let mut full = reach.clone();
    assert_eq!(
        kobuchi::policy::complete(&mut full, p, UndefinedPolicy::Error),
        Ok(0)
    );
    assert_eq!(asked, pol.defined());
    assert!(calls < asked, "one call per frontier, not per state");
    let x = evaluate_policy(&a, &pol, UndefinedPolicy::Absorbing, Rejecting::Stop).unwrap();
    let y = evaluate_policy(&a, &a.policy, UndefinedPolicy::Absorbing, Rejecting::Stop).unwrap();
    let i = p.initial().index();
    assert_eq!(x.sat[i], y.sat[i]);
    assert_eq!(x.sat[i], a.sat_opt());
}

#[test]
fn explore_reports_a_wrong_answer_count_and_the_callers_error() {
    let problem = Problem::running_example().unwrap();
    let a = Analysis::of(&problem);
    let r = explore(&a.product, |_| Ok(vec![]), |g, e| format!("{g}/{e}"));
    assert_eq!(r.unwrap_err(), "0/1");
    let r = explore(
        &a.product,
        |_| Err::<Vec<Answer>, _>("boom".to_string()),
        |g, e| format!("{g}/{e}"),
    );
    assert_eq!(r.unwrap_err(), "boom");
}
