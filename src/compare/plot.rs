//! SVG pictures (plotters): the Ind^k curve over episodes (mean, min, max over runs; the
//! paper's Fig. 1a) and, for grid models, the world with the learned policy's actions
//! along a sampled path (the paper's Fig. 1b).

use super::report::IndCurve;
use crate::learn::LearnResult;
use crate::smdp::Smdp;
use crate::smdp::sim::{ModelSimulator, Simulator};
use plotters::prelude::*;

pub(super) fn failed<E: std::fmt::Display>(e: E) -> crate::Error {
    crate::Error::Failed(format!("plot: {e}"))
}

/// The chart a line plot draws its series on.
pub(super) type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A tick label: a whole number as an integer ("2000", not "2000.0"), else as it is.
pub(super) fn tick(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

/// A 720×420 SVG line chart in the house style: `title`, the axes `x` and `y` with their
/// descriptions `desc`, x-axis tick labels by `x_tick`, the series `draw` adds, and their
/// legend in the lower right.
pub(super) fn line_chart_svg(
    title: &str,
    (x, y): (std::ops::Range<f64>, std::ops::Range<f64>),
    (desc, x_tick): ((&str, &str), &dyn Fn(f64) -> String),
    draw: impl FnOnce(&mut Chart<'_, '_>) -> crate::Result<()>,
) -> crate::Result<String> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (720, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(failed)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .build_cartesian_2d(x, y)
            .map_err(failed)?;
        chart
            .configure_mesh()
            .x_desc(desc.0)
            .y_desc(desc.1)
            .x_label_formatter(&|v| x_tick(*v))
            .draw()
            .map_err(failed)?;
        draw(&mut chart)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(failed)?;
        root.present().map_err(failed)?;
    }
    Ok(buf)
}

/// A legend entry: a short line in `color`.
pub(super) fn legend_line<C: Color + Copy + 'static>(
    color: C,
) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color)
}

/// Whether the Ind^k curve is drawn over log10(k + 1): when its mean has made 99 % of
/// its rise within the first 10 % of the episodes (the shared learner's curve rises in
/// the first 4 %, flat on a linear axis).
fn log_episodes(mean: &[f64]) -> bool {
    let (Some(&first), Some(&last)) = (mean.first(), mean.last()) else {
        return false;
    };
    let target = first + 0.99 * (last - first);
    last > first
        && mean.len() >= 100
        && mean.iter().position(|&m| m >= target) < Some(mean.len() / 10)
}

/// The Ind^k curve as SVG; over a log axis of episodes when it rises early
/// ([`log_episodes`]).
pub(crate) fn ind_svg(curve: &IndCurve, title: &str) -> crate::Result<String> {
    let log = log_episodes(&curve.mean);
    let at = |i: usize| {
        if log {
            (i as f64 + 1.0).log10()
        } else {
            i as f64
        }
    };
    let n = at(curve.mean.len().max(2) - 1);
    let lo = curve
        .min
        .iter()
        .cloned()
        .fold(1.0, f64::min)
        .clamp(0.0, 1.0);
    let axes = (0f64..n, (lo - 0.02).max(0.0)..1.02);
    let desc = if log {
        (
            "episode k (log scale: ticks at k + 1 = 10^t)",
            "Ind^k = |W_p| / |W_p^k|",
        )
    } else {
        ("episode k", "Ind^k = |W_p| / |W_p^k|")
    };
    let x_tick = |v: f64| {
        if log {
            tick((10f64.powf(v) - 1.0).round())
        } else {
            tick(v)
        }
    };
    line_chart_svg(title, axes, (desc, &x_tick), |chart| {
        let series = |v: &[f64]| -> Vec<(f64, f64)> {
            // At most ~2000 points per line: the curve is monotone between samples.
            let step = (v.len() / 2000).max(1);
            v.iter()
                .enumerate()
                .filter(|(i, _)| i % step == 0 || *i + 1 == v.len() || (log && *i < 1000))
                .map(|(i, &y)| (at(i), y))
                .collect()
        };
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(LineSeries::new(series(&curve.min), grey.stroke_width(1)))
            .map_err(failed)?
            .label("min / max over runs")
            .legend(legend_line(grey));
        chart
            .draw_series(LineSeries::new(series(&curve.max), grey.stroke_width(1)))
            .map_err(failed)?;
        chart
            .draw_series(LineSeries::new(series(&curve.mean), BLUE.stroke_width(2)))
            .map_err(failed)?
            .label("mean over runs")
            .legend(legend_line(BLUE));
        Ok(())
    })
}

/// The direction (dx, dy) an action name points to on the grid (y grows downwards).
fn direction(name: &str) -> Option<(f64, f64)> {
    match name {
        "UL" => Some((-1.0, -1.0)),
        "UR" => Some((1.0, -1.0)),
        "DL" => Some((-1.0, 1.0)),
        "DR" => Some((1.0, 1.0)),
        "U" | "up" => Some((0.0, -1.0)),
        "D" | "down" => Some((0.0, 1.0)),
        "L" | "left" => Some((-1.0, 0.0)),
        "R" | "right" => Some((1.0, 0.0)),
        _ => None,
    }
}

/// A path of `steps` steps of π̃* on the true model from the initial state:
/// (model state, action taken) per step.
pub(crate) fn sample_path(
    smdp: &Smdp,
    res: &LearnResult,
    steps: u32,
    seed: u64,
) -> Vec<(u32, u32)> {
    let mut sim = ModelSimulator::new(smdp.clone(), seed);
    let (mut s, mut q) = res.space.split(res.space.initial);
    sim.reset(s);
    let mut path = Vec::new();
    for _ in 0..steps {
        let Some(a) = res.action(s.0, q) else { break };
        path.push((s.0, a.0));
        let (s2, _) = sim.step(a);
        let next = res.space.succ(q, s2);
        (s, q) = res.space.split(next);
    }
    path
}

/// The grid world with labels, the learned actions along a sampled path (black arrows
/// at each cell's first visit) and the path itself (red); `None` for non-grid models.
pub(crate) fn grid_svg(smdp: &Smdp, res: &LearnResult, seed: u64) -> crate::Result<Option<String>> {
    let Some(g) = smdp.grid.as_ref() else {
        return Ok(None);
    };
    let cell = 72i32;
    let pad = 24i32;
    let (w, h) = (
        g.width as i32 * cell + 2 * pad,
        g.height as i32 * cell + 2 * pad + 24,
    );
    let path = sample_path(smdp, res, 4 * (g.width + g.height), seed);
    let center = |s: u32| {
        let x = (s % g.width) as i32;
        let y = (s / g.width) as i32;
        (pad + x * cell + cell / 2, pad + y * cell + cell / 2)
    };
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w as u32, h as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(failed)?;
        for s in 0..smdp.num_states() as u32 {
            let (cx, cy) = center(s);
            let labels = &smdp.labels[s as usize];
            let fill = if labels.iter().any(|l| l == "c") {
                RGBColor(240, 150, 150)
            } else if labels.iter().any(|l| l == "a") {
                RGBColor(150, 180, 240)
            } else if labels.iter().any(|l| l == "b") {
                RGBColor(150, 220, 150)
            } else {
                RGBColor(250, 250, 250)
            };
            let (x0, y0) = (cx - cell / 2, cy - cell / 2);
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + cell, y0 + cell)],
                fill.filled(),
            ))
            .map_err(failed)?;
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + cell, y0 + cell)],
                BLACK.stroke_width(1),
            ))
            .map_err(failed)?;
            let text = format!("{} {}", smdp.states[s as usize], labels.join(","));
            root.draw(&Text::new(text, (x0 + 3, y0 + 3), ("sans-serif", 11)))
                .map_err(failed)?;
        }
        let mut seen = vec![false; smdp.num_states()];
        for &(s, a) in &path {
            if std::mem::replace(&mut seen[s as usize], true) {
                continue;
            }
            let Some((dx, dy)) = direction(&smdp.actions[a as usize]) else {
                continue;
            };
            let (cx, cy) = center(s);
            let len = cell as f64 * 0.3;
            let norm = (dx * dx + dy * dy).sqrt();
            let (ux, uy) = (dx / norm, dy / norm);
            let tip = (cx + (ux * len) as i32, cy + (uy * len) as i32);
            let tail = (cx - (ux * len * 0.4) as i32, cy - (uy * len * 0.4) as i32);
            root.draw(&PathElement::new(vec![tail, tip], BLACK.stroke_width(2)))
                .map_err(failed)?;
            for rot in [2.6f64, -2.6] {
                let (c, si) = (rot.cos(), rot.sin());
                let hx = ux * c - uy * si;
                let hy = ux * si + uy * c;
                let end = (tip.0 + (hx * 9.0) as i32, tip.1 + (hy * 9.0) as i32);
                root.draw(&PathElement::new(vec![tip, end], BLACK.stroke_width(2)))
                    .map_err(failed)?;
            }
        }
        let pts: Vec<(i32, i32)> = path
            .iter()
            .enumerate()
            .map(|(i, &(s, _))| {
                let (cx, cy) = center(s);
                let j = (i % 7) as i32 - 3;
                (cx + 2 * j, cy + 2 * j)
            })
            .collect();
        root.draw(&PathElement::new(pts, RED.mix(0.7).stroke_width(2)))
            .map_err(failed)?;
        root.draw(&Text::new(
            "black: learned action (first visit); red: sampled path from the initial state",
            (pad, h - 22),
            ("sans-serif", 12),
        ))
        .map_err(failed)?;
        root.present().map_err(failed)?;
    }
    Ok(Some(buf))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whole ticks print as integers; a curve that rises in its first 4 % is drawn over
    /// log episodes, one that rises steadily is not.
    #[test]
    fn integer_ticks_and_the_log_axis_rule() {
        assert_eq!(tick(2000.0), "2000");
        assert_eq!(tick(-3.0), "-3");
        assert_eq!(tick(0.25), "0.25");
        let early: Vec<f64> = (0..1000)
            .map(|i| if i < 40 { i as f64 / 40.0 } else { 1.0 })
            .collect();
        let steady: Vec<f64> = (0..1000).map(|i| i as f64 / 999.0).collect();
        assert!(log_episodes(&early));
        assert!(!log_episodes(&steady));
        assert!(!log_episodes(&[0.5; 1000]), "a flat curve");
    }
}
