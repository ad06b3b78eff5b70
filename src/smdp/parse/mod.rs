//! Model files (TOML, explicit or `grid`) → [`Smdp`](super::Smdp), with diagnostics
//! naming file, line and column. Owner: models.
//!
//! Reading is two passes: serde + toml deserialise the text into `Raw*` structs that
//! keep every value's byte span ([`toml::Spanned`]) and reject unknown keys and wrong
//! types; then [`Checker`] validates the meaning (names, probabilities, parameters,
//! the formula) and builds the model, pointing every error at the offending value.
//! The format is documented in `docs/models.md`.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::marker::PhantomData;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use serde::de::{MapAccess, Visitor};
use toml::Spanned;

use super::grid::{GridDwell, GridSpec, MAX_CELLS, parse_cell};
use super::{ActionId, Choice, Dwell, Outcome, RiskMeasure, Smdp, Spec, StateId};
use crate::diag::{Diagnostic, Span, line_col};

mod dwell;
mod explicit;
mod grid;
mod spec;

use dwell::DwellSite;

/// Default γ_r when `[spec]` omits `gamma_r` (the paper's 0.9).
pub(crate) const DEFAULT_GAMMA_R: f64 = super::risk::PAPER_GAMMA_R;

/// Reads and parses the model file at `path` (errors: unreadable file or bad model → exit 2).
/// A file that is not UTF-8 is bad input, located at its first invalid byte.
pub fn load(path: &Path) -> crate::Result<Smdp> {
    let bytes = std::fs::read(path).map_err(|e| crate::Error::read(path, e))?;
    let name = path.display().to_string();
    let text = utf8_text(&name, &bytes)?;
    Ok(parse_model(&name, text)?)
}

/// `bytes` as UTF-8 text, or a diagnostic at the first byte that is not (the source
/// shown is the valid prefix followed by the rest decoded lossily).
pub(crate) fn utf8_text<'a>(source_name: &str, bytes: &'a [u8]) -> Result<&'a str, Diagnostic> {
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let shown = String::from_utf8_lossy(bytes);
        Diagnostic::new(source_name, &shown, Span::new(at, at + 1), "invalid UTF-8")
            .expected(["UTF-8 text"])
            .found(format!("byte 0x{:02x}", bytes[at]))
    })
}

/// Parses a model from `text`; `source_name` names it in diagnostics and, through its
/// file stem, gives the model name when the file has no `name`.
pub fn parse_model(source_name: &str, text: &str) -> Result<Smdp, Diagnostic> {
    let raw: RawModel = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        // serde names Rust types; say what a model author writes instead.
        let message = e
            .message()
            .trim()
            .replace("expected f64", "expected a number")
            .replace("expected u32", "expected an integer in 0..=4294967295");
        Diagnostic::new(source_name, text, Span::new(span.start, span.end), message)
    })?;
    let mut ck = Checker {
        source_name,
        text,
        risk: None,
    };
    // The spec's risk measure, if valid, to check every dwell law's risk value as it
    // is read (an invalid measure is reported later, in file order).
    ck.risk = raw.spec.as_ref().and_then(|s| match &s.get_ref().risk {
        None => Some(RiskMeasure::PAPER),
        Some(r) => ck.risk(r).ok(),
    });
    ck.model(raw)
}

// ---------------------------------------------------------------------------------
// Raw (spanned) form

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    name: Option<Spanned<String>>,
    initial: Option<Spanned<String>>,
    actions: Option<Vec<Spanned<String>>>,
    states: Option<Spanned<Vec<Spanned<RawState>>>>,
    transitions: Option<Spanned<Vec<Spanned<RawTransition>>>>,
    dwell: Option<Spanned<RawDwell>>,
    grid: Option<Spanned<RawGrid>>,
    spec: Option<Spanned<RawSpec>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawState {
    name: Spanned<String>,
    #[serde(default)]
    labels: Vec<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTransition {
    from: Spanned<String>,
    action: Spanned<String>,
    to: Spanned<String>,
    prob: Spanned<f64>,
    dwell: Option<Spanned<RawDwell>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDwell {
    dist: Spanned<String>,
    mean: Option<Spanned<f64>>,
    shape: Option<Spanned<f64>>,
    scale: Option<Spanned<f64>>,
    k: Option<Spanned<u32>>,
    rate: Option<Spanned<f64>>,
    value: Option<Spanned<f64>>,
    low: Option<Spanned<f64>>,
    high: Option<Spanned<f64>>,
    mu: Option<Spanned<f64>>,
    sigma: Option<Spanned<f64>>,
    base: Option<Spanned<f64>>,
    slope: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    formula: Spanned<String>,
    k: Spanned<u32>,
    risk: Option<Spanned<RawRisk>>,
    gamma_r: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRisk {
    measure: Spanned<String>,
    lambda: Option<Spanned<f64>>,
    alpha: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGrid {
    size: Option<Spanned<u32>>,
    width: Option<Spanned<u32>>,
    height: Option<Spanned<u32>>,
    initial: Spanned<String>,
    #[serde(default)]
    labels: Ordered<Spanned<String>, Vec<Spanned<String>>>,
    dwell: Spanned<RawDwell>,
}

/// A TOML table read as a list of (key, value) in file order (keys keep their spans).
struct Ordered<K, V>(Vec<(K, V)>);

impl<K, V> Default for Ordered<K, V> {
    fn default() -> Self {
        Ordered(Vec::new())
    }
}

impl<'de, K: Deserialize<'de>, V: Deserialize<'de>> Deserialize<'de> for Ordered<K, V> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V2<K, V>(PhantomData<(K, V)>);
        impl<'de, K: Deserialize<'de>, V: Deserialize<'de>> Visitor<'de> for V2<K, V> {
            type Value = Ordered<K, V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry()? {
                    out.push((k, v));
                }
                Ok(Ordered(out))
            }
        }
        d.deserialize_map(V2(PhantomData))
    }
}

// ---------------------------------------------------------------------------------
// Checking and building

struct Checker<'a> {
    source_name: &'a str,
    text: &'a str,
    /// The `[spec]` risk measure (if any and valid): every dwell law must give it a
    /// finite value.
    risk: Option<RiskMeasure>,
}

fn quote(s: &str) -> String {
    format!("`{s}`")
}

impl<'a> Checker<'a> {
    fn diag(&self, span: Range<usize>, message: impl Into<String>) -> Diagnostic {
        Diagnostic::new(
            self.source_name,
            self.text,
            Span::new(span.start, span.end),
            message,
        )
    }

    fn line(&self, span: &Range<usize>) -> usize {
        line_col(self.text, span.start).0
    }

    fn model(&self, raw: RawModel) -> Result<Smdp, Diagnostic> {
        let name = match &raw.name {
            Some(n) => {
                if n.get_ref().trim().is_empty() {
                    return Err(self
                        .diag(n.span(), "the model name is empty")
                        .expected(["a non-empty string"]));
                }
                n.get_ref().clone()
            }
            None => Path::new(self.source_name)
                .file_stem()
                .map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into_owned()),
        };
        let mut smdp = if let Some(grid) = raw.grid {
            let explicit_keys: [(&str, Option<Range<usize>>); 5] = [
                ("initial", raw.initial.as_ref().map(|s| s.span())),
                (
                    "actions",
                    raw.actions
                        .as_ref()
                        .and_then(|a| a.first())
                        .map(|s| s.span()),
                ),
                ("states", raw.states.as_ref().map(|s| s.span())),
                ("transitions", raw.transitions.as_ref().map(|s| s.span())),
                ("dwell", raw.dwell.as_ref().map(|s| s.span())),
            ];
            for (key, span) in explicit_keys {
                if let Some(span) = span {
                    return Err(self
                        .diag(span, format!("`{key}` cannot be used in a grid model"))
                        .hint(match key {
                            "initial" | "dwell" => {
                                format!("put `{key}` inside the [grid] table")
                            }
                            _ => "a model is either explicit (states, transitions) or a [grid], \
                                  not both"
                                .to_string(),
                        }));
                }
            }
            self.grid(&name, grid)?
        } else {
            self.explicit(
                &name,
                raw.initial,
                raw.actions,
                raw.states,
                raw.transitions,
                raw.dwell,
            )?
        };
        if let Some(spec) = raw.spec {
            smdp.spec = Some(self.spec(spec, &smdp.label_names())?);
        }
        Ok(smdp)
    }

    // ----- names

    /// A proposition name: an identifier starting with a lower-case letter or `_`
    /// (upper-case initials clash with LTL operators such as `G`, `F`, `X`).
    fn proposition(&self, s: &Spanned<String>) -> Result<String, Diagnostic> {
        let v = s.get_ref();
        let mut chars = v.chars();
        let ok = matches!(chars.next(), Some(c) if c.is_ascii_lowercase() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
            && !matches!(v.as_str(), "true" | "false" | "xor");
        if ok {
            Ok(v.clone())
        } else {
            Err(self
                .diag(s.span(), "invalid proposition name")
                .expected(["an identifier starting with a lower-case letter or `_` (not `true`, `false`, `xor`)"])
                .found(quote(v)))
        }
    }

    fn state_ref(
        &self,
        s: &Spanned<String>,
        index: &HashMap<String, StateId>,
        what: &str,
    ) -> Result<StateId, Diagnostic> {
        index.get(s.get_ref()).copied().ok_or_else(|| {
            let mut known: Vec<&String> = index.keys().collect();
            known.sort();
            let shown: Vec<String> = known.iter().take(8).map(|k| quote(k)).collect();
            let more = if known.len() > 8 { ", …" } else { "" };
            self.diag(s.span(), format!("unknown {what} state"))
                .expected([format!("a declared state ({}{more})", shown.join(", "))])
                .found(quote(s.get_ref()))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first invalid byte is located (line and column counted by hand) and shown.
    #[test]
    fn invalid_utf8_is_located() {
        let e = utf8_text("m.toml", b"name = \"x\xff\"\n").unwrap_err();
        let shown = e.to_string();
        assert!(
            shown.starts_with("m.toml:1:10: error: invalid UTF-8"),
            "{shown}"
        );
        assert_eq!(e.found.as_deref(), Some("byte 0xff"));
        assert_eq!(e.expected, ["UTF-8 text"]);
        // A truncated two-byte sequence on line 3, after a valid multi-byte character.
        let e = utf8_text("m.toml", b"a = 1\n\nb = \"\xc3\xa9\xc3(\"\n").unwrap_err();
        assert!(e.to_string().starts_with("m.toml:3:7: error:"), "{e}");
        assert_eq!(e.found.as_deref(), Some("byte 0xc3"));
        assert_eq!(utf8_text("m.toml", "ok é".as_bytes()), Ok("ok é"));
    }

    /// `load` reports a non-UTF-8 file as bad input (exit 2), not as an I/O error.
    #[test]
    fn load_rejects_invalid_utf8_with_exit_2() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.toml");
        std::fs::write(&path, b"name = \"x\xff\"\ninitial = \"s\"\n").unwrap();
        let e = load(&path).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{e}");
    }

    fn with_k(k: &str) -> String {
        format!(
            "initial = \"s\"\n[[states]]\nname = \"s\"\nlabels = [\"a\"]\n[[transitions]]\n\
             from = \"s\"\naction = \"go\"\nto = \"s\"\nprob = 1.0\n\
             dwell = {{ dist = \"exponential\", mean = 1.0 }}\n[spec]\nformula = \"G F a\"\nk = {k}\n"
        )
    }

    /// `k` up to [`MAX_SPEC_K`](super::super::MAX_SPEC_K) loads; one more is a located error.
    #[test]
    fn spec_k_limit() {
        let max = super::super::MAX_SPEC_K;
        let m = parse_model("m.toml", &with_k(&max.to_string())).unwrap();
        assert_eq!(m.spec.unwrap().k, max);
        for k in [max + 1, u32::MAX] {
            let e = parse_model("m.toml", &with_k(&k.to_string())).unwrap_err();
            assert!(e.to_string().starts_with("m.toml:13:5: error:"), "{e}");
        }
    }

    /// The risk check runs for the default measure too, and a risk error in `[spec]`
    /// itself is still reported as such (not as an infinite risk of a dwell law).
    #[test]
    fn risk_values_are_checked_at_load() {
        let text = |dwell: &str, risk: &str| {
            format!(
                "initial = \"s\"\n[[states]]\nname = \"s\"\nlabels = [\"a\"]\n[[transitions]]\nfrom = \"s\"\n\
                 action = \"go\"\nto = \"s\"\nprob = 1.0\ndwell = {dwell}\n[spec]\n\
                 formula = \"G F a\"\nk = 1\n{risk}"
            )
        };
        let big = "{ dist = \"exponential\", mean = 1e100 }";
        assert!(parse_model("m.toml", &text(big, "")).is_ok());
        let e = parse_model(
            "m.toml",
            &text(big, "risk = { measure = \"mean+std\", lambda = 1e300 }\n"),
        )
        .unwrap_err();
        assert!(e.message.contains("not finite"), "{e}");
        assert!(e.to_string().starts_with("m.toml:10:9: error:"), "{e}");
        let e = parse_model(
            "m.toml",
            &text(big, "risk = { measure = \"quantile\", alpha = 2.0 }\n"),
        )
        .unwrap_err();
        assert!(e.message.contains("invalid risk parameter"), "{e}");
    }
}
