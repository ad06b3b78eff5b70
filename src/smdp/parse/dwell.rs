//! Dwell laws of model files: families, their parameters and ranges, and the risk
//! check against `[spec]`.

use super::*;

/// Dwell parameter keys, in the order [`RawDwell`] lists them.
pub(super) const DWELL_KEYS: [&str; 12] = [
    "mean", "shape", "scale", "k", "rate", "value", "low", "high", "mu", "sigma", "base", "slope",
];

pub(super) const FAMILIES: [&str; 7] = [
    "exponential",
    "gamma",
    "erlang",
    "deterministic",
    "uniform",
    "lognormal",
    "weibull",
];

/// Where a dwell law is read: a transition (fixed law) or a `[grid]` (may grow with
/// the distance from the centre).
#[derive(Clone, Copy, PartialEq)]
pub(super) enum DwellSite {
    Transition,
    Grid { max_distance: u32 },
}

impl Checker<'_> {
    /// A dwell law of a transition (never grows with a distance).
    pub(super) fn fixed_dwell(&self, raw: &Spanned<RawDwell>) -> Result<Dwell, Diagnostic> {
        match self.dwell(raw, DwellSite::Transition)? {
            GridDwell::Fixed(d) => Ok(d),
            _ => Err(self.diag(
                raw.span(),
                "a transition's dwell law cannot depend on a grid distance",
            )),
        }
    }

    pub(super) fn dwell(
        &self,
        raw: &Spanned<RawDwell>,
        site: DwellSite,
    ) -> Result<GridDwell, Diagnostic> {
        let d = raw.get_ref();
        let family = d.dist.get_ref().as_str();
        if !FAMILIES.contains(&family) {
            return Err(self
                .diag(d.dist.span(), "unknown dwell distribution")
                .expected(FAMILIES.iter().map(|f| format!("\"{f}\"")))
                .found(format!("\"{family}\"")));
        }
        let grid_linear = matches!(site, DwellSite::Grid { .. })
            && matches!(family, "exponential" | "deterministic")
            && (d.base.is_some() || d.slope.is_some());
        let allowed: &[&str] = match family {
            _ if grid_linear => &["base", "slope"],
            "exponential" => &["mean"],
            "gamma" | "weibull" => &["shape", "scale"],
            "erlang" => &["k", "rate"],
            "deterministic" => &["value"],
            "uniform" => &["low", "high"],
            _ => &["mu", "sigma"],
        };
        let given: [Option<Range<usize>>; 12] = [
            d.mean.as_ref().map(Spanned::span),
            d.shape.as_ref().map(Spanned::span),
            d.scale.as_ref().map(Spanned::span),
            d.k.as_ref().map(Spanned::span),
            d.rate.as_ref().map(Spanned::span),
            d.value.as_ref().map(Spanned::span),
            d.low.as_ref().map(Spanned::span),
            d.high.as_ref().map(Spanned::span),
            d.mu.as_ref().map(Spanned::span),
            d.sigma.as_ref().map(Spanned::span),
            d.base.as_ref().map(Spanned::span),
            d.slope.as_ref().map(Spanned::span),
        ];
        let span_of = |key: &str| span_of(&given, key);
        self.check_dwell_keys(raw, family, allowed, &given)?;
        let f = |v: &Option<Spanned<f64>>| v.as_ref().map_or(f64::NAN, |s| *s.get_ref());
        if grid_linear {
            return self.grid_linear_dwell(raw, family, site, &given);
        }
        let law = match family {
            "exponential" => Dwell::Exponential { mean: f(&d.mean) },
            "gamma" => Dwell::Gamma {
                shape: f(&d.shape),
                scale: f(&d.scale),
            },
            "weibull" => Dwell::Weibull {
                shape: f(&d.shape),
                scale: f(&d.scale),
            },
            "erlang" => Dwell::Erlang {
                k: d.k.as_ref().map_or(0, |k| *k.get_ref()),
                rate: f(&d.rate),
            },
            "deterministic" => Dwell::Deterministic { value: f(&d.value) },
            "uniform" => Dwell::Uniform {
                low: f(&d.low),
                high: f(&d.high),
            },
            _ => Dwell::LogNormal {
                mu: f(&d.mu),
                sigma: f(&d.sigma),
            },
        };
        if let Err((key, msg)) = law.check_params() {
            return Err(self.diag(
                span_of(key).unwrap_or(raw.span()),
                format!("invalid parameter of dist = \"{family}\": {msg}"),
            ));
        }
        self.check_risk(raw, &law)?;
        Ok(GridDwell::Fixed(law))
    }

    /// Refuses a parameter the family does not take, and a missing one it needs.
    fn check_dwell_keys(
        &self,
        raw: &Spanned<RawDwell>,
        family: &str,
        allowed: &[&str],
        given: &[Option<Range<usize>>; 12],
    ) -> Result<(), Diagnostic> {
        let span_of = |key: &str| span_of(given, key);
        for (key, span) in DWELL_KEYS.iter().zip(given) {
            if let Some(span) = span
                && !allowed.contains(key)
            {
                let hint = if matches!(*key, "base" | "slope") {
                    "`base`/`slope` (a mean growing with the distance from the centre) exist only \
                     for exponential and deterministic laws in a [grid]"
                        .to_string()
                } else {
                    format!(
                        "dist = \"{family}\" takes {}",
                        allowed
                            .iter()
                            .map(|k| quote(k))
                            .collect::<Vec<_>>()
                            .join(" and ")
                    )
                };
                return Err(self
                    .diag(
                        span.clone(),
                        format!("parameter `{key}` does not belong to dist = \"{family}\""),
                    )
                    .expected(allowed.iter().map(|k| quote(k)))
                    .found(quote(key))
                    .hint(hint));
            }
        }
        for key in allowed {
            if span_of(key).is_none() {
                return Err(self
                    .diag(
                        raw.span(),
                        format!("dist = \"{family}\" needs parameter `{key}`"),
                    )
                    .expected(allowed.iter().map(|k| quote(k))));
            }
        }
        Ok(())
    }

    /// An exponential or deterministic law in a `[grid]` whose mean grows linearly
    /// with the distance from the centre: `base`, `slope` checked on the whole grid.
    fn grid_linear_dwell(
        &self,
        raw: &Spanned<RawDwell>,
        family: &str,
        site: DwellSite,
        given: &[Option<Range<usize>>; 12],
    ) -> Result<GridDwell, Diagnostic> {
        let d = raw.get_ref();
        let span_of = |key: &str| span_of(given, key);
        let f = |v: &Option<Spanned<f64>>| v.as_ref().map_or(f64::NAN, |s| *s.get_ref());
        let (base, slope) = (f(&d.base), f(&d.slope));
        let DwellSite::Grid { max_distance } = site else {
            unreachable!("grid_linear implies a grid site")
        };
        let far = base + slope * f64::from(max_distance);
        let lin = if family == "exponential" {
            GridDwell::Exponential { base, slope }
        } else {
            GridDwell::Deterministic { base, slope }
        };
        let (key, what) = if family == "exponential" {
            ("mean", "> 0")
        } else {
            ("value", ">= 0")
        };
        let ok = |v: f64| {
            v.is_finite()
                && if family == "exponential" {
                    v > 0.0
                } else {
                    v >= 0.0
                }
        };
        if !ok(base) {
            return Err(self
                .diag(
                    span_of("base").unwrap_or(raw.span()),
                    format!("the {key} at the centre (`base`) must be a finite number {what}"),
                )
                .found(format!("{base}")));
        }
        if !slope.is_finite() || !ok(far) {
            return Err(self
                .diag(
                    span_of("slope").unwrap_or(raw.span()),
                    format!("the {key} base + slope·d must stay {what} on the whole grid"),
                )
                .found(format!("{far} at distance {max_distance} from the centre")));
        }
        // Both ends of the linear range must be valid laws with a finite risk (the
        // risk value grows monotonically with the mean of these families).
        for (end, v) in [("base", base), ("slope", far)] {
            let law = if family == "exponential" {
                Dwell::Exponential { mean: v }
            } else {
                Dwell::Deterministic { value: v }
            };
            if let Err((_, msg)) = law.check_params() {
                return Err(self
                    .diag(
                        span_of(end).unwrap_or(raw.span()),
                        format!("invalid {key} of dist = \"{family}\" on the grid: {msg}"),
                    )
                    .hint(format!(
                        "the {key} is base + slope·d, d = 0..={max_distance} (distance from the centre)"
                    )));
            }
            self.check_risk(raw, &law)?;
        }
        Ok(lin)
    }

    /// The `[spec]` risk measure must give `law` a finite value.
    pub(super) fn check_risk(
        &self,
        raw: &Spanned<RawDwell>,
        law: &Dwell,
    ) -> Result<(), Diagnostic> {
        let Some(risk) = self.risk else {
            return Ok(());
        };
        let v = risk.apply(law);
        if v.is_finite() {
            return Ok(());
        }
        let param = match risk {
            RiskMeasure::MeanStd { .. } => "lambda",
            _ => "alpha",
        };
        Err(self
            .diag(
                raw.span(),
                "the risk measure of [spec] is not finite for this dwell law",
            )
            .expected(["a finite risk value"])
            .found(format!("{} = {v} for {law}", risk.name()))
            .hint(format!(
                "use smaller dwell parameters or a smaller `{param}` in [spec] risk = {risk}"
            )))
    }
}

/// The span of dwell parameter `key` if given (`given` in the order of `DWELL_KEYS`).
fn span_of(given: &[Option<Range<usize>>; 12], key: &str) -> Option<Range<usize>> {
    DWELL_KEYS
        .iter()
        .position(|k| *k == key)
        .and_then(|i| given[i].clone())
}
