//! `kobuchi` with no subcommand: the running example end to end — exact check of robot5,
//! one learning run, a small validation of both learners, plots in `out/`.

use super::learn::{config_for, problem_of};
use super::validate::write_plot;
use crate::compare::{self, Report, Truth, plot};
use crate::learn::{LearnerKind, ProductKind};
use std::path::Path;
use std::time::Instant;

/// Runs `kobuchi` with no subcommand: the running example end to end.
pub fn run() -> crate::Result<()> {
    let t0 = Instant::now();
    let p = problem_of(crate::smdp::grid::robot(5), "robot5")?;
    let spec = &p.spec;
    println!(
        "kobuchi: the surveillance robot (robot5), phi = {}, K = {}",
        spec.formula, spec.k
    );
    println!(
        "  det(B,K): {} states; model: {} states, {} actions",
        p.dkcba.num_states(),
        p.smdp.num_states(),
        p.smdp.actions.len()
    );
    // 1. Exact check.
    let truth = Truth::new(
        &p.smdp,
        &p.dkcba,
        ProductKind::Full,
        spec.risk,
        spec.gamma_r,
    );
    let init = truth.product.initial as usize;
    println!(
        "1. exact: product {} states, |W| = {}, |W_p| = {}; Pr_max(phi) at (5,5) = {:.6}; V*(initial) = {:.4}",
        truth.product.num_states(),
        truth.w_size(),
        truth.wp_size(),
        truth.sat_opt(),
        truth.risk.values[init]
    );
    // 2. One learning run of the default learner.
    let cfg = config_for(&p, LearnerKind::Shared, 1, None);
    let r = compare::learn_run(&p.smdp, &p.dkcba, &truth, &cfg, 1, 0, &mut |_| {});
    let m = compare::metrics::compare(&p.smdp, &truth, &r, &cfg);
    println!(
        "2. learn (shared): W_p^k = W_p after {} episodes ({} steps); phase 1 ran {} episodes; sat prob {:.6}; risk gap {:.3}%",
        m.first_exact.map_or("-".into(), |k| k.to_string()),
        m.transitions_to_exact.map_or("-".into(), |k| k.to_string()),
        m.episodes,
        m.sat_prob,
        100.0 * m.risk_gap
    );
    // 3. Validation: the shared learner on the full product, the paper's on the reachable one.
    let out = Path::new("out");
    let v = compare::validate(&p.smdp, &p.dkcba, truth, &cfg, 8, 1, &|| {});
    let rep = Report::new(&p.smdp.name, LearnerKind::Shared, &v.truth, &v.runs, 1);
    println!("3. {}", rep.to_text().trim_end().replace('\n', "\n   "));
    let curve = compare::report::ind_curve(&v.runs);
    write_plot(
        out,
        "ind_shared.svg",
        &plot::ind_svg(&curve, "robot5: Ind^k, shared learner, full product")?,
    )?;
    if let Some(first) = &v.first
        && let Some(svg) = plot::grid_svg(&p.smdp, first, 7)?
    {
        write_plot(out, "grid.svg", &svg)?;
    }
    let truth_r = Truth::new(
        &p.smdp,
        &p.dkcba,
        ProductKind::Reachable,
        spec.risk,
        spec.gamma_r,
    );
    let cfg_p = config_for(&p, LearnerKind::Paper, 1, Some(12_000));
    let vp = compare::validate(&p.smdp, &p.dkcba, truth_r, &cfg_p, 4, 1, &|| {});
    let rep_p = Report::new(&p.smdp.name, LearnerKind::Paper, &vp.truth, &vp.runs, 1);
    println!("4. {}", rep_p.to_text().trim_end().replace('\n', "\n   "));
    let curve_p = compare::report::ind_curve(&vp.runs);
    write_plot(
        out,
        "ind_paper.svg",
        &plot::ind_svg(
            &curve_p,
            "robot5: Ind^k, paper's learner, reachable product",
        )?,
    )?;
    println!(
        "plots: out/ind_shared.svg, out/ind_paper.svg, out/grid.svg; total {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
