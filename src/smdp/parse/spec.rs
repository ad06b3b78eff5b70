//! The `[spec]` table of a model file: formula, K, risk measure, γ_r.

use super::*;

impl Checker<'_> {
    /// The `[spec]` table; its formula's propositions must be among `labels` (the
    /// model's label names, the one rule of [`crate::ltl::props`]).
    pub(super) fn spec(
        &self,
        raw: Spanned<RawSpec>,
        labels: &[String],
    ) -> Result<Spec, Diagnostic> {
        let s = raw.into_inner();
        let formula = s.formula.get_ref().clone();
        let offset = self.string_content_offset(&s.formula.span());
        let (phi, spans) = crate::ltl::parse::parse_with_spans(self.source_name, &formula)
            .map_err(|d| d.relocate(self.source_name, self.text, offset))?;
        if let Some(d) = crate::ltl::props::check_propositions(
            self.source_name,
            &formula,
            &phi.aps,
            &spans,
            labels,
        ) {
            return Err(d.relocate(self.source_name, self.text, offset));
        }
        let risk = match &s.risk {
            None => RiskMeasure::PAPER,
            Some(r) => self.risk(r)?,
        };
        let gamma_r = match &s.gamma_r {
            None => DEFAULT_GAMMA_R,
            Some(g) => {
                let v = *g.get_ref();
                if !(0.0..1.0).contains(&v) {
                    return Err(self
                        .diag(g.span(), "discount `gamma_r` out of range")
                        .expected(["a number in [0, 1)"])
                        .found(format!("{v}")));
                }
                v
            }
        };
        let k = *s.k.get_ref();
        if k > crate::smdp::MAX_SPEC_K {
            return Err(self
                .diag(s.k.span(), "counter bound `k` is too large")
                .expected([format!("an integer in 0..={}", crate::smdp::MAX_SPEC_K)])
                .found(format!("{k}"))
                .hint(
                    "det(B,K) grows at least linearly in K (K = 10000 takes ~40 s for `G F a`)",
                ));
        }
        Ok(Spec {
            formula,
            k,
            risk,
            gamma_r,
        })
    }

    /// Byte offset of a TOML string's content: past `"`/`'`, or past `"""`/`'''` and
    /// the newline TOML trims right after them. (Escapes before an error shift columns.)
    pub(super) fn string_content_offset(&self, span: &Range<usize>) -> usize {
        let raw = &self.text[span.start.min(self.text.len())..span.end.min(self.text.len())];
        if raw.starts_with("\"\"\"") || raw.starts_with("'''") {
            let rest = &raw[3..];
            let skip = if rest.starts_with("\r\n") {
                2
            } else if rest.starts_with('\n') {
                1
            } else {
                0
            };
            span.start + 3 + skip
        } else {
            span.start + 1
        }
    }

    pub(super) fn risk(&self, raw: &Spanned<RawRisk>) -> Result<RiskMeasure, Diagnostic> {
        let r = raw.get_ref();
        let m = r.measure.get_ref().as_str();
        let (measure, key, unused) = match m {
            "mean+std" => (
                RiskMeasure::MeanStd {
                    lambda: r.lambda.as_ref().map_or(f64::NAN, |v| *v.get_ref()),
                },
                "lambda",
                &r.alpha,
            ),
            "quantile" | "cvar" => {
                let alpha = r.alpha.as_ref().map_or(f64::NAN, |v| *v.get_ref());
                let measure = if m == "quantile" {
                    RiskMeasure::Quantile { alpha }
                } else {
                    RiskMeasure::Cvar { alpha }
                };
                (measure, "alpha", &r.lambda)
            }
            _ => {
                return Err(self
                    .diag(r.measure.span(), "unknown risk measure")
                    .expected(["\"mean+std\"", "\"quantile\"", "\"cvar\""])
                    .found(format!("\"{m}\"")));
            }
        };
        if let Some(u) = unused {
            let other = if key == "lambda" { "alpha" } else { "lambda" };
            return Err(self
                .diag(
                    u.span(),
                    format!("parameter `{other}` does not belong to measure = \"{m}\""),
                )
                .expected([quote(key)]));
        }
        let param = if key == "lambda" { &r.lambda } else { &r.alpha };
        let Some(param) = param else {
            return Err(self
                .diag(
                    raw.span(),
                    format!("measure = \"{m}\" needs parameter `{key}`"),
                )
                .expected([quote(key)]));
        };
        if let Err((_, msg)) = measure.check_params() {
            return Err(self.diag(param.span(), format!("invalid risk parameter: {msg}")));
        }
        Ok(measure)
    }
}
