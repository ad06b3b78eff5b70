//! `kobuchi validate`: R learning runs in parallel, each compared with the exact analysis.

use super::{
    DEFAULT_SEED, LearnerArg, ModelArgs, OutputArgs, PacArgs, ProductArg, ReportFormat,
    progress_bar, write_out,
};
use crate::compare::{self, Report, coverage, plot};
use crate::exact::analysis::Analysis;
use crate::report::validate::{ExternalPolicy, Validation};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `kobuchi validate`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The model, φ, K and the initial state.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Number of independent runs.
    #[arg(long, default_value_t = 10)]
    pub runs: u32,
    /// Seed; run r uses seeds derived from (seed, r).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// The phase-1 learner.
    #[arg(long, value_enum, default_value = "shared")]
    pub learner: LearnerArg,
    /// The product state space.
    #[arg(long, value_enum, default_value_t = ProductArg::Full)]
    pub product: ProductArg,
    /// Phase-1 episode budget per run.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub episodes: Option<u32>,
    /// PAC guarantees: with --confidence, measure their coverage instead.
    #[command(flatten)]
    pub pac: PacArgs,
    /// Folder for the SVG plots: DIR/ind.svg (Ind^k curve) and, for grid models,
    /// DIR/grid.svg.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Print wall time and simulated steps per second to stderr.
    #[arg(long)]
    pub bench: bool,
    /// Output format and file.
    #[command(flatten)]
    pub out: OutputArgs<ReportFormat>,
    /// Policy files learned elsewhere (any format `evaluate` reads), evaluated exactly
    /// on the same product and reported beside the learned runs.
    #[arg(long, num_args = 1.., value_name = "FILE")]
    pub policy: Vec<PathBuf>,
    /// Run only shard I of N (runs r with r mod N = I) and write its part file (JSON),
    /// for `kobuchi merge` (docs/python.md, "Many runs").
    #[arg(long, value_name = "I/N", value_parser = compare::shard::ShardSpec::parse)]
    pub shard: Option<compare::shard::ShardSpec>,
}

/// Writes `contents` to `dir/name` atomically, creating `dir`.
pub(crate) fn write_plot(dir: &Path, name: &str, contents: &str) -> crate::Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
    write_out(Some(&dir.join(name)), contents)
}

/// Runs `kobuchi validate`.
pub fn run(args: Args) -> crate::Result<()> {
    if args.runs == 0 {
        return Err(crate::Error::Input("--runs must be at least 1".into()));
    }
    let problem = args.model.problem(args.product.into())?;
    let learner = args.learner.into();
    let pac = args.pac;
    let cfg = compare::config(&problem, learner, args.episodes);
    let cfg = pac.apply(cfg)?;
    let t0 = Instant::now();
    let truth = Analysis::of(&problem);
    let t_exact = t0.elapsed();
    let (smdp, aut) = (&problem.smdp, problem.dkcba());
    if let Some(shard) = args.shard {
        check_shardable(&args)?;
        let part = compare::shard::run_shard(&problem, &truth, &cfg, args.runs, args.seed, shard);
        return args.out.write(&part);
    }
    if let Some(runs) = coverage::coverage_runs(smdp, aut, &truth, &cfg, args.runs, args.seed, 1.0)
    {
        let rep = coverage::CoverageReport::new(&smdp.name, &cfg, &truth, &runs, 1.0);
        return args.out.write(&rep);
    }
    let pb = progress_bar(args.runs as u64, "validate");
    let tick = || {
        if let Some(pb) = &pb {
            pb.inc(1);
        }
    };
    let t1 = Instant::now();
    let v = compare::validate(smdp, aut, truth, &cfg, args.runs, args.seed, &tick);
    let t_runs = t1.elapsed();
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let report = Report::new(&smdp.name, learner, &v.truth, &v.runs, args.seed);
    if args.bench {
        let steps = v.simulated_steps();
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
            "{}: Ind^k over {} run{} ({} learner, {} product)",
            smdp.name,
            args.runs,
            if args.runs == 1 { "" } else { "s" },
            learner.name(),
            problem.product.name()
        );
        write_plot(dir, "ind.svg", &plot::ind_svg(&curve, &title)?)?;
        if let Some(first) = &v.first
            && let Some(svg) = plot::grid_svg(smdp, first, compare::derive_seed(args.seed, 0, 2))?
        {
            write_plot(dir, "grid.svg", &svg)?;
        }
    }
    let mut external = Vec::new();
    for file in &args.policy {
        let (pol, cov) = crate::policy::load(
            file,
            None,
            &problem,
            &v.truth.product,
            crate::report::policy::UndefinedPolicy::Error,
        )
        .map_err(|e| e.for_option("--policy"))?;
        let opts = crate::report::policy::EvaluateOptions {
            top: 3,
            all_states: false,
        };
        let r = crate::report::policy::evaluate(&problem, &v.truth, &pol, cov, opts);
        external.push(ExternalPolicy {
            file: file.display().to_string(),
            report: r,
        });
    }
    args.out.write(&Validation {
        validation: report,
        policies: external,
    })
}

/// The options `--shard` cannot take: a part holds per-run figures only.
fn check_shardable(args: &Args) -> crate::Result<()> {
    let unsupported = |what: &str| {
        Err(crate::Error::Input(format!(
            "--shard does not support {what} (a part file holds the runs' figures only; run it unsharded)"
        )))
    };
    if args.pac.confidence.is_some() {
        return unsupported("--confidence (the coverage of the PAC guarantees)");
    }
    if !args.policy.is_empty() {
        return unsupported("--policy");
    }
    if args.plots.is_some() {
        return unsupported("--plots");
    }
    Ok(())
}
