//! PROBLEM stage: one synthesis problem — the model, φ with its automata, K, the initial
//! state, the product kind and the numeric settings — loaded the same way by every
//! subcommand, test, bench and binding. The model file's `[spec]` gives the defaults;
//! a [`Request`] overrides them; [`Settings`] holds the defaults defined once.

mod automaton;
pub mod settings;

pub use crate::formats::detect::InputFormat;
pub use settings::Settings;

mod kspec;
pub use kspec::KSpec;

use crate::automata::dkcba::Dkcba;
use crate::automata::pipeline::{Translation, translate, translate_with_nba};
use crate::automata::source::AutomatonSource;
use crate::ltl::Formula;
use crate::product::ProductKind;
use crate::smdp::Smdp;
use std::path::{Path, PathBuf};

/// What a user asks for on top of the model file: each field, when set, overrides the
/// model's `[spec]` (the command-line options `--spec`, `-k`, `--initial`, `--product`).
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// The LTL formula φ (Spot syntax).
    pub spec: Option<String>,
    /// Counter bound K of det(B,K).
    pub k: Option<u32>,
    /// The initial state, by name (e.g. `(3,3)`): replaces the model's initial states.
    pub initial: Option<String>,
    /// Which product to work on.
    pub product: ProductKind,
    /// A HOA file whose Büchi automaton is B for ¬φ, in place of kobuchi's translation
    /// (`--automaton`); checked against φ when φ is known.
    pub automaton: Option<PathBuf>,
    /// A HOA file with a deterministic automaton for φ (any acceptance condition),
    /// whose complement is B (`--phi-automaton`); checked against φ when φ is known.
    pub phi_automaton: Option<PathBuf>,
    /// Values of undefined PRISM constants (`--const N=2,K=4`).
    pub consts: Vec<(String, String)>,
    /// PRISM models: the reward structure read as the dwell time (`--dwell-reward`).
    pub dwell_reward: Option<String>,
    /// Read that reward as the mean of an exponential law (`--dwell-dist exponential`).
    pub dwell_exponential: bool,
    /// The model file's format (`--input-format`); `None`: detected.
    pub input_format: Option<InputFormat>,
}

impl Default for Request {
    fn default() -> Self {
        Request {
            spec: None,
            k: None,
            initial: None,
            product: ProductKind::Full,
            automaton: None,
            phi_automaton: None,
            consts: Vec::new(),
            input_format: None,
            dwell_reward: None,
            dwell_exponential: false,
        }
    }
}

/// A loaded problem: everything the exact analysis and the learners need.
#[derive(Clone, Debug)]
pub struct Problem {
    /// Where the model came from (a path, or a built-in name): named in every message.
    pub source: String,
    /// The model, with the requested initial state applied.
    pub smdp: Smdp,
    /// φ as written; `None` when an automaton file alone is the specification.
    pub formula_text: Option<String>,
    /// K.
    pub k: u32,
    /// φ, B for ¬φ and the minimal det(B,K).
    pub translation: Translation,
    /// Which product to work on.
    pub product: ProductKind,
    /// Risk measure, discount and tolerances.
    pub settings: Settings,
    /// Where B came from (reports name it: det(B,K) depends on B, not only on L(B)).
    pub automaton: AutomatonSource,
    /// The HOA `name:` of the automaton file (else its path); `None` for kobuchi's
    /// translation.
    pub automaton_name: Option<String>,
    /// What the model reader warned about (a PRISM model's deadlocks fixed by
    /// self-loops); the CLI prints them on standard error.
    pub warnings: Vec<String>,
    /// The reachable product the size check explored at load time, kept for the first
    /// analysis so that it is built once (see [`Prebuilt`]).
    pub(crate) prebuilt: Prebuilt,
}

/// The product the load-time size check built, handed over to the first
/// exact analysis of the problem so that `check --product
/// reachable` explores the reachable product once, not once to check its size and again
/// to analyse it. Taken, not cloned: a second analysis (or a clone of the problem after
/// the first) builds its own.
#[derive(Clone, Debug, Default)]
pub(crate) struct Prebuilt(std::sync::Arc<std::sync::Mutex<Option<crate::product::Product>>>);

impl Prebuilt {
    /// The product, if it is still here and of `kind`.
    pub(crate) fn take(&self, kind: ProductKind) -> Option<crate::product::Product> {
        if kind != ProductKind::Reachable {
            return None;
        }
        self.0.lock().ok()?.take()
    }
}

impl Problem {
    /// Loads the model file at `path` and builds the problem `req` asks for.
    pub fn load(path: &Path, req: &Request) -> crate::Result<Problem> {
        let (smdp, warnings) = load_model_warned(path, req)?;
        let req = Request {
            initial: None,
            ..req.clone()
        };
        let mut problem = Problem::from_smdp(smdp, &path.display().to_string(), &req)?;
        problem.warnings.splice(0..0, warnings);
        Ok(problem)
    }

    /// The problem of a model already in memory; `source` names it in messages.
    pub fn from_smdp(mut smdp: Smdp, source: &str, req: &Request) -> crate::Result<Problem> {
        let spec = smdp.spec.clone();
        let by_file = req.automaton.is_some() || req.phi_automaton.is_some();
        let formula = match (&req.spec, &spec) {
            (Some(f), _) => Some(known_labels(&smdp, f.clone(), "--spec", "--spec".into())?),
            (None, Some(s)) => Some(known_labels(
                &smdp,
                s.formula.clone(),
                &format!("{source} [spec] formula"),
                format!("{source} [spec]"),
            )?),
            (None, None) if by_file => None,
            (None, None) => {
                return Err(crate::Error::Input(format!(
                    "{source}: the model has no [spec]; give the formula with --spec (or an automaton with --automaton or --phi-automaton)"
                )));
            }
        };
        let k = req.k.or(spec.as_ref().map(|s| s.k)).ok_or_else(|| {
            crate::Error::Input(format!(
                "{source}: the model has no [spec] with a K; give the counter bound with -k"
            ))
        })?;
        if k > crate::automata::counting::MAX_K {
            let given = if req.k.is_some() {
                format!("-k {k}")
            } else {
                format!("{source}: [spec] k = {k}")
            };
            return Err(crate::Error::Input(format!(
                "{given} is too large (at most {})",
                crate::automata::counting::MAX_K
            )));
        }
        if let Some(name) = &req.initial {
            smdp.initial_states = vec![initial_state(&smdp, name, source)?];
        }
        let known = formula
            .as_ref()
            .map(|(text, phi, origin)| automaton::KnownFormula { phi, text, origin });
        let phi = formula.as_ref().map(|(_, phi, _)| phi);
        let mut warnings = Vec::new();
        let (translation, automaton, automaton_name) =
            match automaton::load(req, &smdp.label_names(), known.as_ref())? {
                None => {
                    let (text, phi, origin) = formula.as_ref().expect("φ or an automaton file");
                    (
                        translate(phi, k).map_err(|e| located_at_formula(e, origin, text))?,
                        AutomatonSource::Translated,
                        None,
                    )
                }
                Some(b) => {
                    warnings.extend(b.warnings);
                    let path = req.automaton.as_ref().or(req.phi_automaton.as_ref());
                    let t = translate_with_nba(phi, b.nba, k).map_err(|e| {
                        e.context(&path.map(|p| p.display().to_string()).unwrap_or_default())
                    })?;
                    (t, b.source, Some(b.name))
                }
            };
        let prebuilt =
            crate::product::build::check_size_for(&smdp, &translation.dkcba, req.product)
                .map_err(|e| e.context(source))?;
        let settings = spec.as_ref().map_or_else(Settings::default, |s| Settings {
            risk: s.risk,
            gamma_r: s.gamma_r,
            ..Settings::default()
        });
        Ok(Problem {
            source: source.to_string(),
            smdp,
            formula_text: formula.map(|(text, _, _)| text),
            k,
            translation,
            product: req.product,
            settings,
            automaton,
            automaton_name,
            warnings,
            prebuilt: Prebuilt(std::sync::Arc::new(std::sync::Mutex::new(prebuilt))),
        })
    }

    /// The running example: robot5 with its `[spec]` (φ_ex, K = 20), full product.
    pub fn running_example() -> crate::Result<Problem> {
        Problem::from_smdp(crate::smdp::grid::robot(5), "robot5", &Request::default())
    }

    /// φ, unless an automaton file alone is the specification.
    pub fn formula(&self) -> Option<&Formula> {
        self.translation.formula.as_ref()
    }

    /// The specification as reports print it: φ as written, or `automaton NAME` (the
    /// HOA `name:` or the file) when the automaton alone is the specification.
    pub fn spec_text(&self) -> String {
        match (&self.formula_text, &self.automaton_name) {
            (Some(f), _) => f.clone(),
            (None, Some(name)) => format!("automaton {name}"),
            (None, None) => String::new(),
        }
    }

    /// The propositions of the specification: φ's, else B's.
    pub fn spec_propositions(&self) -> &[String] {
        self.formula()
            .map_or(&self.translation.nba.aps, |f| f.aps.as_slice())
    }

    /// det(B,K).
    pub fn dkcba(&self) -> &Dkcba {
        &self.translation.dkcba
    }
}

/// The model file at `path` alone (no specification needed), read as `req` says (the
/// model-related fields: the initial state; format options as readers add them).
pub fn load_model(path: &Path, req: &Request) -> crate::Result<Smdp> {
    Ok(load_model_warned(path, req)?.0)
}

/// [`load_model`] with the reader's warnings (a PRISM model's deadlocks fixed).
pub fn load_model_warned(path: &Path, req: &Request) -> crate::Result<(Smdp, Vec<String>)> {
    let (mut smdp, warnings) = load_by_format(path, req)?;
    if let Some(name) = &req.initial {
        smdp.initial_states = vec![initial_state(&smdp, name, &path.display().to_string())?];
    }
    Ok((smdp, warnings))
}

/// Parses `--const N=2,K=4` (PRISM constants) for a [`Request`].
pub fn parse_consts(text: &str) -> crate::Result<Vec<(String, String)>> {
    crate::prism::parse_consts(text).map_err(crate::Error::Input)
}

/// The model read by the reader of its format (detected unless `req` names it); a file
/// whose format cannot be told is read as TOML, with the TOML reader's diagnostics.
fn load_by_format(path: &Path, req: &Request) -> crate::Result<(Smdp, Vec<String>)> {
    use crate::formats::detect::{Detected, detect, load_explicit};
    let reading = crate::smdp::explicit::SmdpReading {
        dwell_reward: req.dwell_reward.clone(),
        exponential: req.dwell_exponential,
    };
    match detect(path, req.input_format) {
        Ok(Detected::Explicit(f)) => load_explicit(path, Some(f))?
            .to_smdp(&reading)
            .map(|m| (m, unused_options(req, false)))
            .map_err(|e| crate::Error::Input(format!("{}: {e}", path.display()))),
        Ok(Detected::PrismLanguage) => {
            crate::prism::load_smdp(path, &req.consts, &reading, req.spec.as_deref())
        }
        Ok(Detected::Toml) | Err(_) => {
            Ok((crate::smdp::parse::load(path)?, unused_options(req, true)))
        }
    }
}

/// Warnings for the options of `req` that do not apply to a model that is not in the
/// PRISM language: `--const` (no constants), and for a TOML model (`toml`: its own
/// dwell laws) `--dwell-reward` and `--dwell-dist`.
fn unused_options(req: &Request, toml: bool) -> Vec<String> {
    let kind = if toml {
        "a TOML model"
    } else {
        "an explicit model (DRN, UMB, PRISM explicit)"
    };
    let mut w = Vec::new();
    if !req.consts.is_empty() {
        w.push(format!(
            "--const is ignored: {kind} has no constants (PRISM-language models do)"
        ));
    }
    if toml && req.dwell_reward.is_some() {
        w.push("--dwell-reward is ignored: a TOML model gives its own dwell laws".into());
    }
    if toml && req.dwell_exponential {
        w.push("--dwell-dist is ignored: a TOML model gives its own dwell laws".into());
    }
    w
}

/// The state called `name` (exactly, or once white space is removed); the error lists
/// a few state names.
fn initial_state(smdp: &Smdp, name: &str, source: &str) -> crate::Result<crate::smdp::StateId> {
    smdp.state_by_name(name).ok_or_else(|| {
        let shown: Vec<&str> = smdp.states.iter().take(6).map(String::as_str).collect();
        crate::Error::Input(format!(
            "unknown state `{name}` given to --initial; {source} has {} states: {}{}",
            smdp.num_states(),
            shown.join(", "),
            if smdp.num_states() > shown.len() {
                ", …"
            } else {
                ""
            }
        ))
    })
}

/// φ parsed from `text` (errors named `name`), with `origin`, once every proposition
/// is checked to be a label of `smdp`.
fn known_labels(
    smdp: &Smdp,
    text: String,
    name: &str,
    origin: String,
) -> crate::Result<(String, Formula, String)> {
    let phi = formula_over(smdp, name, &text)?;
    Ok((text, phi, origin))
}

/// φ parsed from `text` (errors named `name`), every proposition checked to be a
/// label of `smdp` (the one rule of [`crate::ltl::props`]).
pub fn formula_over(smdp: &Smdp, name: &str, text: &str) -> crate::Result<Formula> {
    let (phi, spans) = crate::ltl::parse::parse_with_spans(name, text)?;
    let labels = smdp.label_names();
    match crate::ltl::props::check_propositions(name, text, &phi.aps, &spans, &labels) {
        Some(d) => Err(crate::Error::Diagnostic(Box::new(d))),
        None => Ok(phi),
    }
}

/// A translation limit hit by φ as a whole (too many propositions, a det(B,K) budget):
/// an error located at the formula, like its syntax errors; others keep their kind.
fn located_at_formula(e: crate::Error, origin: &str, text: &str) -> crate::Error {
    match e {
        crate::Error::Input(msg) => crate::Error::Diagnostic(Box::new(crate::Diagnostic::new(
            origin,
            text,
            crate::Span::new(0, text.len()),
            msg,
        ))),
        e => e.context(origin),
    }
}
