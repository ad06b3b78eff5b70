//! Storm's scheduler JSON (stormpy `scheduler.to_json_str(model)`,
//! `--io:exportscheduler`), read against the product's export naming ([`Naming`]).

use super::json::{self, Json, Value};
use super::naming::{Naming, choice_by_label, enabled, finish, valuation_index};
use super::{Coverage, ProductPolicy, UndefinedPolicy};
use crate::diag::{Diagnostic, Span};
use crate::product::{ProdChoice, ProdState, Product};
use fixedbitset::FixedBitSet;
use std::collections::HashMap;

/// Reads Storm's scheduler JSON against `e` = `ExportModel::from_product(smdp, p, …)`
/// (the export Storm was given: PRISM language, or explicit files, where Storm numbers
/// states and choices as the export does). Each entry `{"s": …, "c": [...] |
/// "undefined"}`: `s` is a valuation object (`{"x": 5, "y": 5, "q": 3}`) or a state
/// index; a choice is found by its `labels` (the action) or, without labels, by its
/// global `index` (only meaningful for explicit exports). Schedulers with memory
/// (`"m"` other than 0) are rejected.
pub fn read_storm(
    source_name: &str,
    text: &str,
    e: &Naming,
    p: &Product,
    undefined: UndefinedPolicy,
) -> Result<(ProductPolicy, Coverage), Diagnostic> {
    let doc = json::parse(source_name, text)?;
    let d = |span: Span, msg: String| Diagnostic::new(source_name, text, span, msg);
    let Value::Array(entries) = &doc.value else {
        return Err(d(
            doc.span,
            "a Storm scheduler is a JSON array of state entries".into(),
        )
        .expected(["`[`"])
        .found(doc.kind()));
    };
    let by_val = valuation_index(e);
    let mut pol = ProductPolicy::undefined(p.num_states());
    let mut seen = FixedBitSet::with_capacity(p.num_states());
    for entry in entries {
        let Value::Object(fields) = &entry.value else {
            return Err(d(entry.span, "a scheduler entry must be an object".into())
                .expected(["{\"s\": …, \"c\": …}"])
                .found(entry.kind()));
        };
        let get = |k: &str| fields.iter().find(|(n, _, _)| n == k).map(|(_, _, v)| v);
        let at = Span::new(entry.span.start, entry.span.start + 1);
        let sv =
            get("s").ok_or_else(|| d(at, "a scheduler entry without `s` (the state)".into()))?;
        let s = storm_state(source_name, text, sv, e, &by_val)?;
        if let Some(m) = get("m")
            && m.value != Value::Number(0.0)
        {
            return Err(d(m.span, "schedulers with memory are not supported".into())
                .expected(["memory state 0"])
                .found(json_text(text, m))
                .hint("export the scheduler of a memoryless objective (on the product, the automaton is the memory)"));
        }
        if seen.put(s as usize) {
            return Err(d(sv.span, "this state has a second scheduler entry".into()));
        }
        let cv =
            get("c").ok_or_else(|| d(at, "a scheduler entry without `c` (the choices)".into()))?;
        let choices = match &cv.value {
            Value::String(u) if u == "undefined" => continue,
            Value::Array(cs) => cs,
            _ => {
                return Err(d(
                    cv.span,
                    "`c` must be an array of choices or \"undefined\"".into(),
                )
                .found(cv.kind()));
            }
        };
        let mut dist: Vec<(u32, f64)> = Vec::new();
        for cj in choices {
            let Value::Object(cf) = &cj.value else {
                return Err(d(cj.span, "a choice must be an object".into()).found(cj.kind()));
            };
            let cget = |k: &str| cf.iter().find(|(n, _, _)| n == k).map(|(_, _, v)| v);
            let prob = match cget("prob").map(|v| (&v.value, v.span)) {
                None => 1.0,
                Some((Value::Number(x), sp)) => {
                    if !(*x > 0.0 && *x <= 1.0 + crate::policy::SUM_TOLERANCE) {
                        if *x == 0.0 {
                            continue;
                        }
                        return Err(
                            d(sp, "a probability must be in [0, 1]".into()).found(format!("{x}"))
                        );
                    }
                    *x
                }
                Some((_, sp)) => return Err(d(sp, "`prob` must be a number".into())),
            };
            let c = match (cget("labels"), cget("index")) {
                (Some(lv), _) => {
                    let label = match &lv.value {
                        Value::Array(ls) if ls.len() == 1 => match &ls[0].value {
                            Value::String(l) => l.clone(),
                            _ => return Err(d(lv.span, "a choice label must be a string".into())),
                        },
                        _ => {
                            return Err(d(
                                lv.span,
                                "expected exactly one choice label (the action)".into(),
                            )
                            .found(json_text(text, lv)));
                        }
                    };
                    choice_by_label(e, p, s, &label).ok_or_else(|| {
                        d(
                            lv.span,
                            format!(
                                "action `{label}` is not enabled in state {}",
                                e.names[s as usize]
                            ),
                        )
                        .expected(enabled(e, p, s))
                    })?
                }
                (None, Some(iv)) => {
                    let Value::Number(i) = iv.value else {
                        return Err(d(iv.span, "`index` must be a number".into()));
                    };
                    let ok = i >= 0.0
                        && i.fract() == 0.0
                        && p.choices(ProdState(s)).contains(ProdChoice(i as u32));
                    if !ok {
                        let r = p.choices(ProdState(s));
                        return Err(d(iv.span, format!("choice index {i} is not a choice of state {}", e.names[s as usize]))
                            .expected([format!("{}..{}", r.first().0, (r.first().0 + r.len() as u32).saturating_sub(1))])
                            .hint("without choice labels, indices are only meaningful for an explicit export; build the model with choice labels"));
                    }
                    i as u32
                }
                (None, None) => {
                    return Err(d(cj.span, "a choice without `labels` or `index`".into()));
                }
            };
            if dist.iter().any(|&(x, _)| x == c) {
                return Err(d(cj.span, "the same choice twice".into()));
            }
            dist.push((c, prob));
        }
        let sum: f64 = dist.iter().map(|x| x.1).sum();
        if dist.is_empty() || (sum - 1.0).abs() > crate::policy::SUM_TOLERANCE {
            return Err(d(
                cv.span,
                format!("the choice probabilities sum to {sum}, not 1"),
            ));
        }
        pol.set(s as usize, Some(dist));
    }
    finish(pol, p, undefined, entries.len(), |s| {
        d(Span::point(0), format!(
            "the scheduler does not define state {}, which the run can reach from the initial state",
            e.names[s as usize]
        ))
        .hint("pass `--undefined uniform` to take every enabled action with equal probability there")
    })
}

pub(super) fn json_text(text: &str, v: &Json) -> String {
    let s = &text[v.span.start..v.span.end];
    if s.len() > 40 {
        format!("{}…", &s[..s.floor_char_boundary(40)])
    } else {
        s.to_string()
    }
}

fn storm_state(
    source_name: &str,
    text: &str,
    sv: &Json,
    e: &Naming,
    by_val: &HashMap<Vec<i64>, u32>,
) -> Result<u32, Diagnostic> {
    let d = |span: Span, msg: String| Diagnostic::new(source_name, text, span, msg);
    match &sv.value {
        Value::Number(i) => {
            if *i >= 0.0 && i.fract() == 0.0 && (*i as usize) < e.num_states() {
                Ok(*i as u32)
            } else {
                Err(d(sv.span, format!("state index {i} is out of range"))
                    .expected([format!("0..{}", e.num_states().saturating_sub(1))]))
            }
        }
        Value::Object(vals) => {
            let mut key = Vec::with_capacity(e.variables.len());
            for v in &e.variables {
                let x = vals.iter().find(|(n, _, _)| n == v).map(|(_, _, x)| x);
                match x.map(|x| &x.value) {
                    Some(Value::Number(x)) if x.fract() == 0.0 => key.push(*x as i64),
                    _ => {
                        return Err(d(
                            sv.span,
                            format!("the state valuation has no integer `{v}`"),
                        )
                        .expected([e.variables.join(", ")]));
                    }
                }
            }
            if vals.len() != e.variables.len() {
                let extra = vals
                    .iter()
                    .find(|(n, _, _)| !e.variables.iter().any(|v| v == n));
                if let Some((n, ks, _)) = extra {
                    return Err(d(*ks, format!("unknown state variable `{n}`"))
                        .expected(e.variables.iter().map(|v| format!("`{v}`"))));
                }
            }
            by_val.get(&key).copied().ok_or_else(|| {
                d(sv.span, "no state of the export has this valuation".into())
                    .hint("read the scheduler against the same product export Storm checked")
            })
        }
        _ => Err(d(
            sv.span,
            "`s` must be a state valuation or a state index".into(),
        )
        .found(sv.kind())),
    }
}
