//! The PRISM language as a model input (issue 8): a lexer and recursive-descent parser
//! of the subset the stormpy example models use, typed expressions, and an
//! explicit-state builder producing [`ExplicitModel`] with Storm's state space,
//! choices, labels and rewards (docs/models.md, "PRISM language models").

pub(crate) mod build;
pub(crate) mod expr;
pub(crate) mod lexer;
pub(crate) mod parse;
pub(crate) mod program;

pub use build::BuildOptions;
pub use program::Program;

use crate::diag::{Diagnostic, Span};
use crate::smdp::explicit::ExplicitModel;
use std::path::Path;

/// A built PRISM model.
#[derive(Clone, Debug)]
pub struct Built {
    /// The explicit model.
    pub model: ExplicitModel,
    /// Builder warnings (deadlocks fixed).
    pub warnings: Vec<String>,
    /// The resolved program (for quoted propositions).
    pub program: Program,
}

/// Parses and resolves PRISM text named `name` with constants `consts`.
pub fn program_from_str(
    name: &str,
    text: &str,
    consts: &[(String, String)],
) -> Result<Program, Diagnostic> {
    let ast = parse::parse(name, text)?;
    program::resolve(ast, consts, name, text)
}

/// Parses, resolves and builds PRISM text.
pub fn build_str(
    name: &str,
    text: &str,
    consts: &[(String, String)],
    opts: &BuildOptions,
) -> Result<Built, Diagnostic> {
    let program = program_from_str(name, text, consts)?;
    let stem = Path::new(name)
        .file_stem()
        .map_or_else(|| name.to_string(), |s| s.to_string_lossy().into_owned());
    let (model, warnings) = build::build(&program, &stem, opts)?;
    Ok(Built {
        model,
        warnings,
        program,
    })
}

/// Loads a PRISM file (`.prism`, `.pm`, `.nm`, `.sm`, `.ma`) with constant definitions.
/// A file that is not UTF-8 is bad input, located at its first invalid byte (the
/// echoed line cut and escaped, as for every reader).
pub fn load(path: &Path, consts: &[(String, String)]) -> crate::Result<Built> {
    let bytes = std::fs::read(path).map_err(|e| crate::Error::read(path, e))?;
    let name = path.display().to_string();
    let text = crate::smdp::parse::utf8_text(&name, &bytes)?;
    Ok(build_str(&name, text, consts, &BuildOptions::default())?)
}

/// Parses `--const N=2,K=4,p=0.5` into pairs.
pub fn parse_consts(text: &str) -> Result<Vec<(String, String)>, String> {
    let mut out: Vec<(String, String)> = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((n, v)) = part.split_once('=') else {
            return Err(format!("--const: `{part}` is not of the form NAME=VALUE"));
        };
        let (n, v) = (n.trim(), v.trim());
        if n.is_empty()
            || !n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            || n.starts_with(|c: char| c.is_ascii_digit())
        {
            return Err(format!("--const: `{n}` is not a constant name"));
        }
        if v.is_empty() {
            return Err(format!("--const: no value for `{n}`"));
        }
        if out.iter().any(|(x, _)| x == n) {
            return Err(format!("--const: `{n}` is given twice"));
        }
        out.push((n.to_string(), v.to_string()));
    }
    Ok(out)
}

/// The states of `model` (built from `program`) where the Boolean PRISM expression
/// `expr` holds: a quoted proposition such as `"s1=12 & s2=12"` that is not a label.
pub fn expression_states(
    program: &Program,
    model: &ExplicitModel,
    expr: &str,
) -> Result<Vec<u32>, Diagnostic> {
    let e = expr::Code::new(&program.compile_expression(expr)?);
    let Some(vals) = &model.valuations else {
        return Err(Diagnostic::new(
            "<proposition>",
            expr,
            Span::new(0, expr.len()),
            "the model was built without state valuations",
        ));
    };
    let mut out = Vec::new();
    let mut buf = vec![0i64; program.vars.len()];
    for (s, row) in vals.values.iter().enumerate() {
        for (b, v) in buf.iter_mut().zip(row) {
            *b = match v {
                crate::smdp::explicit::Value::Int(i) => *i,
                crate::smdp::explicit::Value::Bool(x) => *x as i64,
            };
        }
        if e.eval_bool(&buf).map_err(|x| {
            Diagnostic::new(
                "<proposition>",
                expr,
                x.span,
                format!("{} in state {}", x.message, model.state_name(s as u32)),
            )
        })? {
            out.push(s as u32);
        }
    }
    Ok(out)
}

/// The SMDP of the PRISM file at `path` (docs/models.md, "The SMDP reading"), with a
/// label added for every proposition of `spec` that is not a label of the model: the
/// states where it holds read as a PRISM expression (`F "s1=12 & s2=12"`). Returns the
/// builder's warnings beside the model.
pub(crate) fn load_smdp(
    path: &Path,
    consts: &[(String, String)],
    reading: &crate::smdp::explicit::SmdpReading,
    spec: Option<&str>,
) -> crate::Result<(crate::smdp::Smdp, Vec<String>)> {
    let mut built = load(path, consts)?;
    if let Some(spec) = spec {
        let (phi, spans) = crate::ltl::parse::parse_with_spans("--spec", spec)?;
        let labels = built.model.label_names();
        for (ap, span) in phi.aps.iter().zip(spans) {
            if built.model.labels.iter().any(|(n, _)| n == ap) {
                continue;
            }
            let states = expression_states(&built.program, &built.model, ap).map_err(|d| {
                let extra = format!(
                    "nor is it a PRISM expression over the variables of {}: {}",
                    path.display(),
                    d.message
                );
                crate::Error::Diagnostic(Box::new(crate::ltl::props::unknown_proposition(
                    "--spec",
                    spec,
                    span,
                    ap,
                    &labels,
                    Some(&extra),
                )))
            })?;
            built.model.labels.push((ap.clone(), states));
        }
    }
    let smdp = built
        .model
        .to_smdp(reading)
        .map_err(|e| crate::Error::Input(format!("{}: {e}", path.display())))?;
    Ok((smdp, built.warnings))
}
