//! The running example end to end, as `kobuchi` with no subcommand runs it: exact check
//! of robot5, one learning run, a small validation of both learners, and the plots.

use super::Render as _;
use crate::compare::{self, Report, plot};
use crate::exact::analysis::Analysis;
use crate::learn::{LearnerKind, ProductKind};
use crate::problem::Problem;
use std::time::Instant;

/// Runs the running example, handing each line of its report to `say` as it is ready;
/// returns the plots as (file name, SVG) for the caller to write under `out/`.
pub fn running_example(say: &mut dyn FnMut(&str)) -> crate::Result<Vec<(String, String)>> {
    let mut plots = Vec::new();
    let t0 = Instant::now();
    let p = Problem::running_example()?;
    let (smdp, aut) = (&p.smdp, p.dkcba());
    say(&format!(
        "kobuchi: the surveillance robot (robot5), phi = {}, K = {}",
        p.spec_text(),
        p.k
    ));
    say(&format!(
        "  det(B,K): {} states; model: {} states, {} actions",
        aut.num_states(),
        smdp.num_states(),
        smdp.actions.len()
    ));
    // 1. Exact check.
    let truth = Analysis::of_kind(&p, ProductKind::Full);
    let init = truth.product.initial();
    say(&format!(
        "1. exact: product {} states, |W| = {}, |W_p| = {}; Pr_max(phi) at (5,5) = {:.6}; {}",
        truth.product.num_states(),
        truth.w_size(),
        truth.wp_size(),
        truth.sat_opt(),
        if truth.winning.states.contains(init.index()) {
            format!("V*(initial) = {:.4}", truth.risk.values[init])
        } else {
            "the initial state is outside W (pi_tr must reach W)".to_string()
        }
    ));
    // 2. One learning run of the default learner.
    let cfg = compare::config(&p, LearnerKind::Shared, None);
    let r = compare::learn_run(smdp, aut, &truth, &cfg, 1, 0);
    let m = compare::metrics::compare(smdp, aut, &truth, &r);
    say(&format!(
        "2. learn (shared): W_p^k = W_p after {} episodes ({} steps); phase 1 ran {} episodes; sat prob {:.6}; risk gap {:.3}%",
        m.first_exact.map_or("-".into(), |k| k.to_string()),
        m.transitions_to_exact.map_or("-".into(), |k| k.to_string()),
        m.episodes,
        m.sat_prob,
        100.0 * m.risk_gap
    ));
    // 3. Validation: the shared learner on the full product, the paper's on the reachable one.
    let v = compare::validate(smdp, aut, truth, &cfg, 8, 1);
    let rep = Report::new(&smdp.name, LearnerKind::Shared, &v.truth, &v.runs, 1);
    say(&format!(
        "3. {}",
        rep.text().trim_end().replace('\n', "\n   ")
    ));
    let curve = compare::report::ind_curve(&v.runs);
    plots.push((
        "ind_shared.svg".to_string(),
        plot::ind_svg(&curve, "robot5: Ind^k, shared learner, full product")?,
    ));
    if let Some(first) = &v.first
        && let Some(svg) = plot::grid_svg(smdp, first, 7)?
    {
        plots.push(("grid.svg".to_string(), svg));
    }
    let truth_r = Analysis::of_kind(&p, ProductKind::Reachable);
    let cfg_p = compare::config(&p, LearnerKind::Paper, Some(12_000));
    let vp = compare::validate(smdp, aut, truth_r, &cfg_p, 4, 1);
    let rep_p = Report::new(&smdp.name, LearnerKind::Paper, &vp.truth, &vp.runs, 1);
    say(&format!(
        "4. {}",
        rep_p.text().trim_end().replace('\n', "\n   ")
    ));
    let curve_p = compare::report::ind_curve(&vp.runs);
    plots.push((
        "ind_paper.svg".to_string(),
        plot::ind_svg(
            &curve_p,
            "robot5: Ind^k, paper's learner, reachable product",
        )?,
    ));
    say(&format!(
        "plots: out/ind_shared.svg, out/ind_paper.svg, out/grid.svg; total {:.1} s",
        t0.elapsed().as_secs_f64()
    ));
    Ok(plots)
}
