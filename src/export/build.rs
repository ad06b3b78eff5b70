//! What `kobuchi export` writes, built from a problem: the time-abstract model, its
//! product with det(B,K), or the Markov chain π* induces on that product, each as an
//! [`ExplicitModel`] with its reward structures (the CLI only picks the format).

use crate::exact::analysis::{Analysis, ProductKind};
use crate::export::mdp::{
    ChoiceRewards, Reward, Start, ensure_props, expected_choice_rewards, expected_product_rewards,
    from_product, from_smdp, induced, lift_rewards, model_rewards, unlift_rewards,
};
use crate::problem::Problem;
use crate::smdp::Smdp;
use crate::smdp::explicit::ExplicitModel;

/// The base model with its reward structures (`dwell`, and `risk` when the model's
/// spec names a risk measure); with `all_initial`, every state is initial.
pub fn model(smdp: &Smdp, all_initial: bool) -> ExplicitModel {
    let rewards = model_rewards(smdp, smdp.spec.as_ref().map(|s| s.risk));
    let mut m = from_smdp(smdp, &rewards);
    if all_initial {
        m.initial = (0..smdp.num_states() as u32).collect();
    }
    m
}

/// The product (or induced chain, with `chain`) of `problem`, with the analysis behind
/// it; labels `acc` and `win`, rewards `risk` and `dwell`, and the header line naming
/// φ, K, the risk measure and γ_r.
pub fn product(problem: &Problem, chain: bool, all_initial: bool) -> (ExplicitModel, Analysis) {
    let smdp = &problem.smdp;
    let d = problem.dkcba();
    let kind = if chain {
        ProductKind::Reachable
    } else {
        problem.product
    };
    let a = Analysis::of_kind(problem, kind);
    let rewards = product_rewards(smdp, &a);
    let start = start(all_initial);
    let p = &a.product;
    let mut m = if chain {
        induced(
            smdp,
            p,
            &d.names,
            Some(&a.winning.states),
            &a.policy,
            &rewards,
            start,
        )
    } else {
        from_product(smdp, p, &d.names, Some(&a.winning.states), &rewards, start)
    };
    describe(&mut m, problem, &a);
    (m, a)
}

/// Where an exported product starts: everywhere with `all_initial`, else at the initial state.
fn start(all_initial: bool) -> Start {
    if all_initial {
        Start::All
    } else {
        Start::Initial
    }
}

/// Gives `m` every proposition of φ and a header line naming φ, K, the risk measure
/// and γ_r.
fn describe(m: &mut ExplicitModel, problem: &Problem, a: &Analysis) {
    ensure_props(m, &problem.formula().aps);
    m.header.push(format!(
        "phi = {}, K = {}, risk = {}, gamma_r = {}",
        problem.formula_text,
        problem.k,
        a.params.risk.name(),
        a.params.gamma_r
    ));
}

/// The reward structures of `m` per model choice, for the compact PRISM product
/// (`export::prism::product_compact`), which lets the model checker build the product.
pub(crate) fn compact_rewards(smdp: &Smdp, m: &ExplicitModel, a: &Analysis) -> Vec<ChoiceRewards> {
    m.rewards
        .iter()
        .map(|r| {
            let r = Reward {
                name: r.name.clone(),
                per_choice: r.action.clone().unwrap_or_default(),
            };
            unlift_rewards(smdp, &a.product, &r)
        })
        .collect()
}

/// The first reward of `m` that is not finite, as (reward name, choice, value): the risk
/// measure is undefined for some dwell law.
pub(crate) fn non_finite_reward(m: &ExplicitModel) -> Option<(String, usize, f64)> {
    m.rewards.iter().find_map(|r| {
        let per_choice = r.action.as_deref().unwrap_or_default();
        per_choice
            .iter()
            .position(|v| !v.is_finite())
            .map(|c| (r.name.clone(), c, per_choice[c]))
    })
}

/// The product's reward structures: `risk` (Σ T·Risk per choice, from the exact
/// analysis' per-successor risk, so the export and `check` use the same numbers) and
/// `dwell` (the model choice's expected mean dwell time).
pub(crate) fn product_rewards(smdp: &Smdp, a: &Analysis) -> Vec<Reward> {
    let dwell = expected_choice_rewards(smdp, "dwell", |o| o.dwell.mean());
    vec![
        expected_product_rewards(&a.product, "risk", &a.succ_risk),
        lift_rewards(smdp, &a.product, &dwell),
    ]
}

/// The chain a (randomised) policy `pol` induces on `a.product` (states reachable from
/// the initial one, or all with `all_initial`), with the `risk`/`dwell` rewards per
/// state: what `export --policy=FILE` writes.
pub fn policy_chain(
    problem: &Problem,
    a: &Analysis,
    pol: &crate::policy::ProductPolicy,
    all_initial: bool,
) -> ExplicitModel {
    let rewards = product_rewards(&problem.smdp, a);
    let start = start(all_initial);
    let mut m = crate::export::scheduler::induced_randomised(
        &problem.smdp,
        &a.product,
        &problem.dkcba().names,
        Some(&a.winning.states),
        pol,
        &rewards,
        start,
    );
    describe(&mut m, problem, a);
    m
}
