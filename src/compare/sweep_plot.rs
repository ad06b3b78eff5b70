//! The SVG picture of a K sweep (plotters, in the style of [`super::plot`]): Pr_max(K)
//! at the initial state, with the least K where W ≠ ∅ marked.

use crate::exact::sweep::SweepReport;
use plotters::prelude::*;

use super::plot::{failed, legend_line, line_chart_svg, tick};

/// Pr_max over K as SVG.
pub fn sweep_svg(r: &SweepReport) -> crate::Result<String> {
    let lo = r.points.first().map_or(0, |p| p.k) as f64;
    let hi = (r.points.last().map_or(1, |p| p.k) as f64).max(lo + 1.0);
    let title = format!("{}: Pr_max(K) of {}", r.model, r.formula);
    let desc = ("counter bound K", "Pr_max from the initial state");
    line_chart_svg(&title, (lo..hi, 0f64..1.02), (desc, &tick), |chart| {
        let pts: Vec<(f64, f64)> = r.points.iter().map(|p| (p.k as f64, p.pr_max)).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))
            .map_err(failed)?
            .label("Pr_max(K)")
            .legend(legend_line(BLUE));
        chart
            .draw_series(
                pts.iter()
                    .map(|&(x, y)| Circle::new((x, y), 3, BLUE.filled())),
            )
            .map_err(failed)?;
        if let Some(k) = r.k_nonempty_winning {
            let green = RGBColor(40, 150, 60);
            chart
                .draw_series(LineSeries::new(
                    vec![(k as f64, 0.0), (k as f64, 1.02)],
                    green.stroke_width(1),
                ))
                .map_err(failed)?
                .label(format!("least K with W ≠ ∅ ({k})"))
                .legend(legend_line(green));
        }
        Ok(())
    })
}
