//! `kobuchi learn`: learn W_p, T, D and the policy π̃* of a model from simulation only.

use crate::automata::dkcba::Dkcba;
use crate::learn::{self, LearnConfig, LearnResult, LearnerKind, ProductKind};
use crate::smdp::sim::ModelSimulator;
use crate::smdp::{Smdp, Spec};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Readable text.
    Text,
    /// JSON with stable names.
    Json,
}

/// Options of `kobuchi learn`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model file (TOML) with a `[spec]`.
    pub model: PathBuf,
    /// The phase-1 learner.
    #[arg(long, value_enum, default_value = "shared")]
    pub learner: LearnerKind,
    /// The product state space: S × F, or its part reachable from the initial state.
    #[arg(long, value_enum, default_value = "full")]
    pub product: ProductKind,
    /// Seed of the simulator and the learner.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Phase-1 episode budget (default: 2000 shared, 20000 paper).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub episodes: Option<u32>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// Output file (default: standard output).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// A model with its specification and det(B,K).
pub struct Problem {
    /// The model.
    pub smdp: Smdp,
    /// Its `[spec]`.
    pub spec: Spec,
    /// det(B,K) of the spec.
    pub dkcba: Dkcba,
}

/// Loads `path` and translates its specification.
pub fn load_problem(path: &Path) -> crate::Result<Problem> {
    let smdp = crate::smdp::parse::load(path)?;
    problem_of(smdp, &path.display().to_string())
}

/// Translates the specification of `smdp` (`source` names it in diagnostics).
pub fn problem_of(smdp: Smdp, source: &str) -> crate::Result<Problem> {
    let spec = smdp.spec.clone().ok_or_else(|| {
        crate::Error::Input(format!(
            "{source}: the model has no [spec] section (expected formula, k, risk, gamma_r)"
        ))
    })?;
    let phi = crate::ltl::parse::parse_named(&format!("{source} [spec] formula"), &spec.formula)?;
    let dkcba = crate::automata::pipeline::translate(&phi, spec.k)
        .map_err(|e| crate::Error::Input(format!("{source}: [spec] {e}")))?
        .dkcba;
    crate::product::build::check_size(&smdp, &dkcba)
        .map_err(|e| crate::Error::Input(format!("{source}: {e}")))?;
    Ok(Problem { smdp, spec, dkcba })
}

/// The learner configuration for a problem and the common flags.
pub fn config_for(
    p: &Problem,
    learner: LearnerKind,
    seed: u64,
    episodes: Option<u32>,
) -> LearnConfig {
    let mut cfg = LearnConfig::new(learner);
    cfg.seed = seed;
    if let Some(n) = episodes {
        cfg.episodes = n;
    }
    cfg.risk = p.spec.risk;
    cfg.gamma_r = p.spec.gamma_r;
    cfg
}

/// A progress bar on stderr, or nothing when stderr is not a terminal.
pub fn progress_bar(len: u64, prefix: &str) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed})")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_prefix(prefix.to_string());
    Some(pb)
}

#[derive(serde::Serialize)]
struct PolicyRow {
    state: String,
    aut: u32,
    action: String,
    in_w: bool,
}

#[derive(serde::Serialize)]
struct LearnJson {
    model: String,
    learner: LearnerKind,
    product: ProductKind,
    seed: u64,
    episodes: u32,
    transitions: u64,
    tr_transitions: u64,
    w_size: u32,
    wp_size: u32,
    initial_in_w: bool,
    /// π̃* on the product states reachable under it in the learned model.
    policy: Vec<PolicyRow>,
}

/// π̃* on the product states it reaches through the seen successors, from the initial one.
fn reachable_policy(smdp: &Smdp, r: &LearnResult) -> Vec<PolicyRow> {
    let sp = &r.space;
    let mut seen = fixedbitset::FixedBitSet::with_capacity(sp.num_states());
    let mut stack = vec![sp.initial];
    seen.insert(sp.initial as usize);
    let mut rows = Vec::new();
    while let Some(ps) = stack.pop() {
        let (s, q) = sp.split(ps);
        let Some(a) = r.action(s, q) else { continue };
        rows.push((ps, a));
        for (s2, _) in r.t_tilde(s, q, a) {
            let n = sp.succ(q, s2);
            if !seen.put(n as usize) {
                stack.push(n);
            }
        }
    }
    rows.sort_by_key(|&(ps, _)| ps);
    rows.into_iter()
        .map(|(ps, a)| {
            let (s, q) = sp.split(ps);
            PolicyRow {
                state: smdp.states[s as usize].clone(),
                aut: q,
                action: smdp.actions[a.0 as usize].clone(),
                in_w: r.in_w(s, q),
            }
        })
        .collect()
}

/// Runs `kobuchi learn`.
pub fn run(args: Args) -> crate::Result<()> {
    let p = load_problem(&args.model)?;
    let cfg = config_for(&p, args.learner, args.seed, args.episodes);
    let truth_wp = if std::io::stderr().is_terminal() {
        let prod = match args.product {
            ProductKind::Full => crate::product::build::full(&p.smdp, &p.dkcba),
            ProductKind::Reachable => crate::product::build::reachable(&p.smdp, &p.dkcba),
        };
        Some(crate::exact::winning::winning(&prod).pairs.count_ones(..) as u32)
    } else {
        None
    };
    let truth = match args.product {
        ProductKind::Full => None,
        ProductKind::Reachable => Some(crate::product::build::reachable(&p.smdp, &p.dkcba)),
    };
    let nq = p.dkcba.num_states() as u32;
    let mut allowed = vec![false; p.smdp.num_states() * nq as usize];
    if let Some(t) = &truth {
        for i in 0..t.num_states() {
            allowed[(t.model_state[i] * nq + t.aut_state[i]) as usize] = true;
        }
    }
    let keep = |s: u32, q: u32| allowed[(s * nq + q) as usize];
    let usable: Option<&dyn Fn(u32, u32) -> bool> = truth.as_ref().map(|_| &keep as _);
    let pb = progress_bar(cfg.episodes as u64, "learn");
    let mut sim = ModelSimulator::new(p.smdp.clone(), crate::compare::derive_seed(args.seed, 0, 0));
    let mut cfg_run = cfg.clone();
    cfg_run.seed = crate::compare::derive_seed(args.seed, 0, 1);
    let r = learn::learn(&mut sim, &p.dkcba, usable, &cfg_run, &mut |pr| {
        if let Some(pb) = &pb {
            pb.set_position(pr.episode as u64);
            let ind = truth_wp
                .map(|w| format!(" Ind^k {:.4}", w as f64 / pr.wp_size.max(1) as f64))
                .unwrap_or_default();
            pb.set_message(format!("|W_p^k| {}{ind}", pr.wp_size));
        }
    });
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let (s0, q0) = r.space.split(r.space.initial);
    let out = match args.format {
        Format::Json => {
            let j = LearnJson {
                model: p.smdp.name.clone(),
                learner: args.learner,
                product: args.product,
                seed: args.seed,
                episodes: r.phase1.episodes,
                transitions: r.phase1.transitions,
                tr_transitions: r.tr_transitions,
                w_size: (0..r.space.num_states() as u32)
                    .filter(|&ps| {
                        r.space.allowed.contains(ps as usize) && r.phase1.region.alive_state(ps)
                    })
                    .count() as u32,
                wp_size: r.wp_size(),
                initial_in_w: r.in_w(s0, q0),
                policy: reachable_policy(&p.smdp, &r),
            };
            let mut s = serde_json::to_string_pretty(&j).expect("serialises");
            s.push('\n');
            s
        }
        Format::Text => {
            let mut s = format!(
                "learn {} (learner {:?}, product {:?}, seed {})\n",
                p.smdp.name, args.learner, args.product, args.seed
            );
            s += &format!(
                "  phase 1: {} episodes, {} simulated steps; |W_p^k| = {}\n",
                r.phase1.episodes,
                r.phase1.transitions,
                r.wp_size()
            );
            s += &format!("  pi_tr: {} simulated steps\n", r.tr_transitions);
            s += &format!(
                "  initial state {} [{}] in learned W: {}\n",
                p.smdp.states[s0 as usize],
                p.dkcba.names[q0 as usize],
                r.in_w(s0, q0)
            );
            s += "  policy on the product states it reaches (state [automaton state]: action):\n";
            for row in reachable_policy(&p.smdp, &r) {
                let memory = &p.dkcba.names[row.aut as usize];
                s += &format!("    {} [{memory}]: {}\n", row.state, row.action);
            }
            s
        }
    };
    crate::export::write::write_output(args.output.as_deref(), &out)
        .map_err(|e| crate::Error::io(args.output.as_deref().unwrap_or(Path::new("-")), e))
}
