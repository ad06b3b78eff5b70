//! `kobuchi validate`: R learning runs in parallel, each compared with the exact analysis.

use super::learn::{Format, config_for, load_problem, progress_bar};
use crate::compare::{self, Report, Truth, plot};
use crate::learn::{LearnerKind, ProductKind};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `kobuchi validate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model file (TOML) with a `[spec]`.
    pub model: PathBuf,
    /// Number of independent runs.
    #[arg(long, default_value_t = 10)]
    pub runs: u32,
    /// Seed; run r uses seeds derived from (seed, r).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The phase-1 learner.
    #[arg(long, value_enum, default_value = "shared")]
    pub learner: LearnerKind,
    /// The product state space.
    #[arg(long, value_enum, default_value = "full")]
    pub product: ProductKind,
    /// Phase-1 episode budget per run.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub episodes: Option<u32>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// Folder for the SVG plots (Ind^k curve; grid picture for grid models).
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Print wall time and simulated steps per second to stderr.
    #[arg(long)]
    pub bench: bool,
    /// Output file (default: standard output).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// Writes `contents` to `dir/name` atomically.
pub fn write_plot(dir: &Path, name: &str, contents: &str) -> crate::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
    let path = dir.join(name);
    crate::export::write::write_output(Some(&path), contents)
        .map_err(|e| crate::Error::io(&path, e))
}

/// Runs `kobuchi validate`.
pub fn run(args: Args) -> crate::Result<()> {
    if args.runs == 0 {
        return Err(crate::Error::Input("--runs must be at least 1".into()));
    }
    let p = load_problem(&args.model)?;
    let cfg = config_for(&p, args.learner, args.seed, args.episodes);
    let t0 = Instant::now();
    let truth = Truth::new(&p.smdp, &p.dkcba, args.product, p.spec.risk, p.spec.gamma_r);
    let t_exact = t0.elapsed();
    let pb = progress_bar(args.runs as u64, "validate");
    let tick = || {
        if let Some(pb) = &pb {
            pb.inc(1);
        }
    };
    let t1 = Instant::now();
    let v = compare::validate(&p.smdp, &p.dkcba, truth, &cfg, args.runs, args.seed, &tick);
    let t_runs = t1.elapsed();
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let report = Report::new(&p.smdp.name, args.learner, &v.truth, &v.runs, args.seed);
    if args.bench {
        let steps: u64 = v
            .runs
            .iter()
            .map(|r| r.transitions + r.tr_transitions)
            .sum();
        eprintln!(
            "bench: exact analysis {:.3} s; {} runs in {:.3} s wall ({} threads); {} simulated steps, {:.3e} steps/s",
            t_exact.as_secs_f64(),
            args.runs,
            t_runs.as_secs_f64(),
            rayon::current_num_threads(),
            steps,
            steps as f64 / t_runs.as_secs_f64()
        );
    }
    if let Some(dir) = &args.plots {
        let curve = compare::report::ind_curve(&v.runs);
        let title = format!(
            "{}: Ind^k over {} runs ({:?} learner, {:?} product)",
            p.smdp.name, args.runs, args.learner, args.product
        );
        write_plot(dir, "ind.svg", &plot::ind_svg(&curve, &title)?)?;
        if let Some(first) = &v.first
            && let Some(svg) =
                plot::grid_svg(&p.smdp, first, compare::derive_seed(args.seed, 0, 2))?
        {
            write_plot(dir, "grid.svg", &svg)?;
        }
    }
    let out = match args.format {
        Format::Json => report.to_json(),
        Format::Text => report.to_text(),
    };
    crate::export::write::write_output(args.output.as_deref(), &out)
        .map_err(|e| crate::Error::io(args.output.as_deref().unwrap_or(Path::new("-")), e))
}
