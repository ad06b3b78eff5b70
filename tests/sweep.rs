//! K sweeps on robot5: Pr_max is 0 for K ≤ 8 and 249/256 at K = 20 (issue 9, the
//! values `check` and Storm agree on), non-decreasing in K (det(B,K) accepts more
//! words as K grows), and each point equals a separate translation + analysis at that
//! K; the text report is pinned and the plot is an SVG.

use kobuchi::exact::analysis::{Params, ProductKind, analyse};
use kobuchi::exact::sweep::sweep;
use kobuchi::report::Render as _;
use std::path::PathBuf;

#[test]
fn robot5_sweep_from_1_to_20() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let smdp = kobuchi::smdp::parse::load(&dir.join("models/robot5.toml")).unwrap();
    let spec = smdp.spec.clone().unwrap();
    let phi = kobuchi::ltl::parse::parse(&spec.formula).unwrap();
    let params = Params {
        risk: spec.risk,
        gamma_r: spec.gamma_r,
        eps_prob: 1e-12,
        eps_risk: 1e-9,
        eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
        kind: ProductKind::Full,
    };
    let ks: Vec<u32> = (1..=20).collect();
    let r = sweep(&smdp, &phi, &ks, &params, 1e-9).unwrap();
    assert_eq!(r.points.len(), 20);
    for p in &r.points {
        if p.k <= 8 {
            assert_eq!(p.pr_max, 0.0, "K = {}", p.k);
        }
    }
    assert!((r.points[19].pr_max - 249.0 / 256.0).abs() <= 1e-12);
    for w in r.points.windows(2) {
        assert!(w[1].pr_max >= w[0].pr_max - 1e-12, "monotone in K");
    }
    // Each point as a separate translation + analysis.
    for &k in &[5u32, 9, 13, 20] {
        let d = kobuchi::automata::pipeline::translate(&phi, k)
            .unwrap()
            .dkcba;
        let a = analyse(&smdp, &d, &params);
        let p = r.points.iter().find(|p| p.k == k).unwrap();
        assert_eq!(
            p.pr_max,
            a.reach.values[kobuchi::product::ProdState::new(a.product.initial().index())]
        );
        assert_eq!(p.winning_states, a.winning.states.count_ones(..));
        assert_eq!(p.automaton_states, d.num_states());
    }
    let first_w = r.points.iter().find(|p| p.winning_states > 0).map(|p| p.k);
    assert_eq!(r.k_nonempty_winning, first_w);
    let conv = r
        .points
        .iter()
        .find(|p| (p.pr_max - 249.0 / 256.0).abs() <= 1e-9)
        .map(|p| p.k);
    assert_eq!(r.k_converged, conv);
    let svg = kobuchi::compare::sweep_plot::sweep_svg(&r).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("Pr_max"));
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(dir.join("golden/policy"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| insta::assert_snapshot!("robot5_sweep", r.text()));
}
