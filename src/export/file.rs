//! What `kobuchi export` (and Python's `export_chain`) writes: the model, the product or
//! an induced chain ([`prepare`], from the options), in one of the exchange formats
//! ([`write`], the one format dispatch), atomically.

use super::build::{compact_rewards, model, non_finite_reward, policy_chain, product};
use super::exchange;
use super::model_dot::to_dot;
use super::prism::{product_compact, to_prism};
use crate::exact::analysis::Analysis;
use crate::problem::Problem;
use crate::smdp::Smdp;
use crate::smdp::explicit::ExplicitModel;
use std::path::{Path, PathBuf};

/// An export's file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// PRISM language (`mdp` / `dtmc`).
    Prism,
    /// PRISM explicit files: STEM.tra, STEM.lab, STEM.sta and reward files.
    Explicit,
    /// Graphviz DOT.
    Dot,
    /// Storm's explicit DRN.
    Drn,
    /// The unified Markov binary UMB (a tar archive).
    Umb,
}

/// What an export writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum What {
    /// The time-abstract model.
    Model,
    /// The product with det(B,K) (labels "acc", "win"; rewards "risk", "dwell").
    Product,
    /// The Markov chain a policy induces on the product: π*, or the one of `policy`.
    Chain,
}

/// The options of an export.
#[derive(Clone, Copy, Debug)]
pub struct Options<'a> {
    /// What to write.
    pub what: What,
    /// In which format.
    pub format: Format,
    /// The chain of the policy in this file instead of π* (needs [`What::Chain`]).
    pub policy: Option<&'a Path>,
    /// The compact PRISM product (needs [`What::Product`] and [`Format::Prism`]).
    pub compact: bool,
    /// Every exported state initial.
    pub all_initial: bool,
}

impl Options<'_> {
    /// The combinations an export cannot make.
    pub fn check(&self) -> crate::Result<()> {
        if self.policy.is_some() && self.what != What::Chain {
            return Err(crate::Error::Input(
                "--policy FILE exports the chain it induces: it needs --what chain".into(),
            ));
        }
        if self.compact && (self.what != What::Product || self.format != Format::Prism) {
            return Err(crate::Error::Input(
                "--compact needs --what product and --format prism".into(),
            ));
        }
        Ok(())
    }
}

/// What an export starts from: the model alone ([`What::Model`]) or a problem.
#[derive(Clone, Copy)]
pub enum Source<'a> {
    /// The time-abstract model.
    Model(&'a Smdp),
    /// The product and chains of a problem.
    Problem(&'a Problem),
}

/// An export ready to be written.
pub struct Prepared {
    body: Body,
    format: Format,
}

enum Body {
    /// A model, with the title DOT and the explicit files on stdout name it by.
    Model(Box<ExplicitModel>, String),
    /// The compact PRISM product, as text.
    Compact(String),
}

/// Builds what `opts` asks for from `source` (the analysis and the chain of `opts.policy`
/// included), checking the options and that every reward is finite.
pub fn prepare(source: Source<'_>, opts: &Options<'_>) -> crate::Result<Prepared> {
    opts.check()?;
    let (m, title) = match source {
        Source::Model(smdp) => (model(smdp, opts.all_initial), smdp.name.clone()),
        Source::Problem(problem) => {
            let (m, a) = problem_model(problem, opts)?;
            if opts.compact {
                let rewards = compact_rewards(&problem.smdp, &m, &a);
                let text = product_compact(&problem.smdp, problem.dkcba(), &m, &rewards);
                return Ok(Prepared {
                    body: Body::Compact(text),
                    format: opts.format,
                });
            }
            (m, problem.smdp.name.clone())
        }
    };
    if let Some((name, c, v)) = non_finite_reward(&m) {
        return Err(crate::Error::Failed(format!(
            "reward \"{name}\" of choice {c} is {v} (the risk measure is undefined for its dwell law)"
        )));
    }
    Ok(Prepared {
        body: Body::Model(Box::new(m), title),
        format: opts.format,
    })
}

/// The product or chain of `problem` that `opts` asks for, with its analysis.
fn problem_model(
    problem: &Problem,
    opts: &Options<'_>,
) -> crate::Result<(ExplicitModel, Analysis)> {
    let chain = opts.what == What::Chain;
    Ok(match opts.policy {
        Some(file) => {
            let a = Analysis::of(problem);
            let (pol, _) = crate::policy::load(
                file,
                None,
                problem,
                &a.product,
                crate::policy::UndefinedPolicy::Error,
            )
            .map_err(|e| e.for_option("--policy"))?;
            (policy_chain(problem, &a, &pol, opts.all_initial), a)
        }
        None => product(problem, chain, opts.all_initial),
    })
}

impl Prepared {
    /// A note for the user before a slow PRISM-language file: model checkers build one
    /// in time states × commands.
    pub fn note(&self) -> Option<String> {
        let Body::Model(m, _) = &self.body else {
            return None;
        };
        let big = f64::from(m.num_states) * (m.num_choices() as f64) > 1e8;
        (self.format == Format::Prism && big).then(|| {
            format!(
                "note: {} states and {} commands: model checkers build a PRISM-language file in \
                 time states × commands; --compact (with --what product) or --format explicit is faster",
                m.num_states,
                m.num_choices()
            )
        })
    }

    /// Writes the export to `output` (none or `-`: standard output).
    pub fn write(&self, output: Option<&Path>) -> crate::Result<()> {
        match &self.body {
            Body::Compact(text) => write_text(output, text),
            Body::Model(m, title) => write(m, title, self.format, output),
        }
    }
}

/// `m` written in `format` to `output` (none or `-`: standard output). The explicit
/// files go beside the stem of `output` (`-o m.tra` and `-o m` agree); on standard
/// output they follow each other under `==> TITLE.EXT <==` lines.
pub fn write(
    m: &ExplicitModel,
    title: &str,
    format: Format,
    output: Option<&Path>,
) -> crate::Result<()> {
    match format {
        Format::Prism => write_text(output, &to_prism(m)),
        Format::Dot => write_text(output, &to_dot(m, title)),
        Format::Drn => write_text(output, &exchange::to_drn(m)?),
        Format::Umb => super::write::write_output_bytes(output, &exchange::to_umb(m)?)
            .map_err(|e| crate::Error::write(output.unwrap_or(Path::new("-")), e)),
        Format::Explicit => {
            let files = exchange::to_explicit(m)?;
            match output {
                Some(p) if p.as_os_str() != "-" => {
                    let stem = explicit_stem(p);
                    for (ext, text) in &files {
                        write_text(Some(&PathBuf::from(format!("{stem}.{ext}"))), text)?;
                    }
                    Ok(())
                }
                _ => {
                    let mut all = String::new();
                    for (ext, text) in &files {
                        all.push_str(&format!("==> {title}.{ext} <==\n{text}"));
                    }
                    write_text(None, &all)
                }
            }
        }
    }
}

fn write_text(output: Option<&Path>, text: &str) -> crate::Result<()> {
    super::write::write_output(output, text)
        .map_err(|e| crate::Error::write(output.unwrap_or(Path::new("-")), e))
}

/// FILE without a `.tra`/`.lab`/`.sta` extension.
fn explicit_stem(p: &Path) -> String {
    let s = p.display().to_string();
    for ext in [".tra", ".lab", ".sta"] {
        if let Some(stem) = s.strip_suffix(ext) {
            return stem.to_string();
        }
    }
    s
}
