//! B from a file: `--automaton` (a Büchi automaton for ¬φ, used as given) or
//! `--phi-automaton` (a deterministic automaton for φ with any acceptance condition,
//! complemented), each checked against φ when φ is known (`automata::against`). A
//! mismatch is a located error at the automaton's `HOA:` header carrying a word on
//! which the automaton and φ disagree.

use super::Request;
use crate::automata::against::{Verdict, meets};
use crate::automata::nba::Nba;
use crate::automata::source::{AutomatonSource, HoaFile, read_hoa_file};
use crate::diag::{Diagnostic, Span};
use crate::ltl::Formula;
use std::path::Path;

/// B read from a file, with what reports say about it.
pub(super) struct FromFile {
    /// B for ¬φ.
    pub nba: Nba,
    /// The file and its hash.
    pub source: AutomatonSource,
    /// The automaton's HOA `name:`, else the file's path.
    pub name: String,
    /// Checks that could not be decided (a product too large).
    pub warnings: Vec<String>,
}

/// φ as known to the problem, and where it came from (`--spec`, `MODEL [spec]`).
pub(super) struct KnownFormula<'a> {
    pub phi: &'a Formula,
    pub text: &'a str,
    pub origin: &'a str,
}

/// B from `--automaton` or `--phi-automaton` (`None` when neither is given), over
/// the model's labels `aps`, checked against `phi` if known.
pub(super) fn load(
    req: &Request,
    aps: &[String],
    phi: Option<&KnownFormula<'_>>,
) -> crate::Result<Option<FromFile>> {
    match (&req.automaton, &req.phi_automaton) {
        (None, None) => Ok(None),
        (Some(_), Some(_)) => Err(crate::Error::Input(
            "--automaton and --phi-automaton both given: --automaton takes a Büchi automaton for ¬φ, --phi-automaton a deterministic automaton for φ; give one".into(),
        )),
        (Some(path), None) => negation_automaton(path, aps, phi).map(Some),
        (None, Some(path)) => phi_automaton(path, aps, phi).map(Some),
    }
}

fn name_of(hoa_name: &Option<String>, file: &HoaFile) -> String {
    hoa_name.clone().unwrap_or_else(|| file.name.clone())
}

/// `--automaton`: B as given; L(B) ∩ L(φ) must be empty.
fn negation_automaton(
    path: &Path,
    aps: &[String],
    phi: Option<&KnownFormula<'_>>,
) -> crate::Result<FromFile> {
    let file = read_hoa_file(path).map_err(|e| e.of_option("--automaton"))?;
    let a = crate::automata::hoa::parse_hoa(&file.name, &file.text, Some(aps))?;
    let mut warnings = Vec::new();
    if let Some(f) = phi {
        let found = checked(f, &a.nba, true, &file, &mut warnings)?;
        if let Some(word) = found {
            return Err(mismatch(
                &file,
                a.header,
                f,
                "a Büchi automaton for ¬φ",
                "the automaton accepts a word that satisfies φ: it is not an automaton for ¬φ",
            )
                .found(format!("it accepts `{word}`, on which φ holds"))
                .hint(
                    "if it is an automaton for φ, give it with --phi-automaton (deterministic, any acceptance) or complement it first (Spot: `autfilt --complement --ba FILE`); if it is for another formula, give that one with --spec",
                )
                .into());
        }
    }
    Ok(FromFile {
        name: name_of(&a.name, &file),
        nba: a.nba,
        source: AutomatonSource::Hoa {
            path: path.to_path_buf(),
            sha256: file.sha256,
        },
        warnings,
    })
}

/// `--phi-automaton`: B is the complement of D; L(B) ∩ L(φ) and L(D) ∩ L(¬φ) must
/// both be empty, i.e. L(D) = L(φ) and L(B) = L(¬φ).
fn phi_automaton(
    path: &Path,
    aps: &[String],
    phi: Option<&KnownFormula<'_>>,
) -> crate::Result<FromFile> {
    let file = read_hoa_file(path).map_err(|e| e.of_option("--phi-automaton"))?;
    let a = crate::automata::hoa::parse_phi_hoa(&file.name, &file.text, Some(aps))?;
    let mut warnings = Vec::new();
    if let Some(f) = phi {
        let expected = "a deterministic automaton for φ";
        if let Some(word) = checked(f, &a.negation, true, &file, &mut warnings)? {
            return Err(mismatch(
                &file,
                a.header,
                f,
                expected,
                "the automaton rejects a word that satisfies φ: it is not an automaton for φ",
            )
            .found(format!("it rejects `{word}`, on which φ holds"))
            .hint(PHI_HINT)
            .into());
        }
        if let Some(word) = checked(f, &a.positive, false, &file, &mut warnings)? {
            return Err(mismatch(
                &file,
                a.header,
                f,
                expected,
                "the automaton accepts a word that violates φ: it is not an automaton for φ",
            )
            .found(format!("it accepts `{word}`, on which φ does not hold"))
            .hint(PHI_HINT)
            .into());
        }
    }
    Ok(FromFile {
        name: name_of(&a.name, &file),
        nba: a.negation,
        source: AutomatonSource::PhiHoa {
            path: path.to_path_buf(),
            sha256: file.sha256,
        },
        warnings,
    })
}

const PHI_HINT: &str = "if it is a Büchi automaton for ¬φ, give it with --automaton; if it is for another formula, give that one with --spec";

/// The word (in Spot's syntax) on which `a` meets the side of φ it must not meet, or
/// `None`; an undecided check adds a warning.
fn checked(
    f: &KnownFormula<'_>,
    a: &Nba,
    satisfying: bool,
    file: &HoaFile,
    warnings: &mut Vec<String>,
) -> crate::Result<Option<String>> {
    Ok(
        match meets(f.phi, a, satisfying).map_err(|e| e.context(f.origin))? {
            Verdict::Disjoint => None,
            Verdict::Word { lasso, aps } => Some(crate::ltl::print::lasso_text(&lasso, &aps)),
            Verdict::TooLarge => {
                warnings.push(format!(
                    "{}: not checked against φ (the product with φ's automaton is too large)",
                    file.name
                ));
                None
            }
        },
    )
}

/// The diagnostic of a mismatch, at the automaton's header.
fn mismatch(
    file: &HoaFile,
    header: Span,
    f: &KnownFormula<'_>,
    expected: &str,
    message: &str,
) -> Diagnostic {
    Diagnostic::new(&file.name, &file.text, header, message)
        .expected([format!("{expected}, φ = `{}` ({})", f.text, f.origin)])
}
