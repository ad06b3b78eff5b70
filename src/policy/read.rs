//! Readers of the kobuchi policy JSON (memoryful or memoryless, deterministic or
//! randomised) and of memoryless CSV policies `state,action[,probability]`, into a
//! [`NamedPolicy`] with the span of every name (docs/policies.md).

use super::json::{self, Json, Value};
use super::{Named, NamedPolicy, Rule};
use crate::diag::{Diagnostic, Span};

/// The `format` value of a kobuchi policy file.
pub(crate) const FORMAT_TAG: &str = "kobuchi-policy";

/// Reads a kobuchi policy JSON document (see docs/policies.md):
/// `{"format": "kobuchi-policy", "version": 1, ..., "policy": [RULE, ...]}`, a RULE being
/// `{"state": S, "memory": M?, "action": A}` or `{"state": S, "memory": M?, "actions":
/// {A: p, ...}}`.
pub fn kobuchi_json(source_name: &str, text: &str) -> Result<NamedPolicy, Diagnostic> {
    let doc = json::parse(source_name, text)?;
    let d = |span: Span, msg: String| Diagnostic::new(source_name, text, span, msg);
    let Value::Object(top) = &doc.value else {
        return Err(d(doc.span, "a kobuchi policy file is a JSON object".into())
            .expected(["`{`"])
            .found(doc.kind()));
    };
    let mut rules_json = None;
    let mut tagged = false;
    for (k, ks, v) in top {
        match k.as_str() {
            "format" => {
                if v.value != Value::String(FORMAT_TAG.into()) {
                    return Err(d(v.span, "unknown policy format".into())
                        .expected([format!("\"{FORMAT_TAG}\"")])
                        .found(snippet(text, v.span)));
                }
                tagged = true;
            }
            "version" => {
                if v.value != Value::Number(1.0) {
                    return Err(d(v.span, "unsupported policy file version".into())
                        .expected(["1"])
                        .found(snippet(text, v.span)));
                }
            }
            // Informational: what produced the policy.
            "model" | "formula" | "k" | "comment" | "product" => {}
            "policy" => rules_json = Some(v),
            _ => {
                return Err(
                    d(*ks, format!("unknown key `{k}` in a policy file")).expected([
                        "`format`",
                        "`version`",
                        "`model`",
                        "`formula`",
                        "`k`",
                        "`comment`",
                        "`policy`",
                    ]),
                );
            }
        }
    }
    if !tagged {
        return Err(d(
            Span::new(doc.span.start, doc.span.start + 1),
            "the policy file has no `format` key".into(),
        )
        .hint(format!(
            "a kobuchi policy file starts with {{\"format\": \"{FORMAT_TAG}\", \"version\": 1, …"
        )));
    }
    let Some(rules_json) = rules_json else {
        return Err(d(
            Span::new(doc.span.start, doc.span.start + 1),
            "the policy file has no `policy` key".into(),
        )
        .hint("\"policy\": [{\"state\": …, \"action\": …}, …]"));
    };
    let Value::Array(items) = &rules_json.value else {
        return Err(
            d(rules_json.span, "`policy` must be an array of rules".into())
                .expected(["`[`"])
                .found(rules_json.kind()),
        );
    };
    let mut rules = Vec::with_capacity(items.len());
    for item in items {
        rules.push(rule(source_name, text, item)?);
    }
    Ok(NamedPolicy {
        source_name: source_name.into(),
        source: text.into(),
        rules,
    })
}

fn snippet(text: &str, span: Span) -> String {
    let s = &text[span.start..span.end.min(text.len())];
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.to_string()
    }
}

fn string_of(source_name: &str, text: &str, v: &Json, what: &str) -> Result<Named, Diagnostic> {
    match &v.value {
        Value::String(s) => Ok(Named {
            name: s.clone(),
            span: v.span,
        }),
        _ => Err(Diagnostic::new(
            source_name,
            text,
            v.span,
            format!("{what} must be a string"),
        )
        .expected(["a string"])
        .found(v.kind())),
    }
}

fn rule(source_name: &str, text: &str, item: &Json) -> Result<Rule, Diagnostic> {
    let d = |span: Span, msg: String| Diagnostic::new(source_name, text, span, msg);
    let Value::Object(fields) = &item.value else {
        return Err(d(item.span, "a policy rule must be an object".into())
            .expected(["{\"state\": …, \"action\": …}"])
            .found(item.kind()));
    };
    // Name spans inside the quotes, so that the caret sits under the name itself.
    let inner = |n: Named| Named {
        span: Span::new(n.span.start + 1, n.span.end.saturating_sub(1)),
        name: n.name,
    };
    let (mut state, mut memory, mut actions) = (None, None, None);
    for (k, ks, v) in fields {
        match k.as_str() {
            "state" => state = Some(inner(string_of(source_name, text, v, "`state`")?)),
            "memory" => memory = Some(inner(string_of(source_name, text, v, "`memory`")?)),
            "action" | "actions" if actions.is_some() => {
                return Err(d(
                    *ks,
                    "a rule has either `action` or `actions`, not both".into(),
                ));
            }
            "action" => {
                let a = inner(string_of(source_name, text, v, "`action`")?);
                let span = a.span;
                actions = Some(vec![(a, 1.0, span)]);
            }
            "actions" => {
                let Value::Object(dist) = &v.value else {
                    return Err(d(
                        v.span,
                        "`actions` must map action names to probabilities".into(),
                    )
                    .expected(["{\"ACTION\": probability, …}"])
                    .found(v.kind()));
                };
                if dist.is_empty() {
                    return Err(
                        d(v.span, "`actions` is empty".into()).hint("give at least one action")
                    );
                }
                let mut out = Vec::with_capacity(dist.len());
                for (a, aspan, pv) in dist {
                    let Value::Number(pr) = pv.value else {
                        return Err(d(
                            pv.span,
                            format!("the probability of action `{a}` must be a number"),
                        )
                        .expected(["a number"])
                        .found(pv.kind()));
                    };
                    out.push((
                        Named {
                            name: a.clone(),
                            span: Span::new(aspan.start + 1, aspan.end.saturating_sub(1)),
                        },
                        pr,
                        pv.span,
                    ));
                }
                actions = Some(out);
            }
            _ => {
                return Err(
                    d(*ks, format!("unknown key `{k}` in a policy rule")).expected([
                        "`state`",
                        "`memory`",
                        "`action`",
                        "`actions`",
                    ]),
                );
            }
        }
    }
    let at = Span::new(item.span.start, item.span.start + 1);
    let state = state.ok_or_else(|| d(at, "a policy rule without `state`".into()))?;
    let actions = actions.ok_or_else(|| {
        d(at, "a policy rule without `action` or `actions`".into()).hint(
            "\"action\": \"NAME\" (deterministic) or \"actions\": {\"NAME\": 0.5, …} (randomised)",
        )
    })?;
    Ok(Rule {
        state,
        memory,
        actions,
    })
}

/// Reads a memoryless CSV policy: rows `state,action` or `state,action,probability`
/// (fields may be double-quoted, `""` escaping a quote; blank lines and lines starting
/// with `#` are skipped; a first row `state,action[,probability]` is a header). Rows of
/// the same state form its distribution.
pub fn csv(source_name: &str, text: &str) -> Result<NamedPolicy, Diagnostic> {
    let d = |span: Span, msg: String| Diagnostic::new(source_name, text, span, msg);
    let mut rules: Vec<Rule> = Vec::new();
    let mut index: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut width: Option<usize> = None;
    let mut offset = 0;
    let mut first = true;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let body = line.trim_end_matches(['\n', '\r']);
        if body.trim().is_empty() || body.trim_start().starts_with('#') {
            continue;
        }
        let fields = csv_fields(source_name, text, body, start)?;
        let header = first
            && fields
                .first()
                .is_some_and(|f| f.name.trim().eq_ignore_ascii_case("state"));
        first = false;
        if !(2..=3).contains(&fields.len()) {
            return Err(d(
                Span::new(start, start + body.len()),
                format!("a policy row has {} fields", fields.len()),
            )
            .expected(["state,action", "state,action,probability"])
            .hint("quote a state name containing commas: \"(5,5)\",UL"));
        }
        match width {
            None => width = Some(fields.len()),
            Some(w) if w != fields.len() => {
                return Err(d(
                    Span::new(start, start + body.len()),
                    format!("this row has {} fields, the first row {w}", fields.len()),
                )
                .expected([format!("{w} fields")]));
            }
            _ => {}
        }
        if header {
            continue;
        }
        let mut it = fields.into_iter();
        let state = it.next().expect("2..=3 fields");
        let action = it.next().expect("2..=3 fields");
        let (prob, pspan) = match it.next() {
            None => (1.0, action.span),
            Some(f) => match f.name.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => (x, f.span),
                _ => {
                    return Err(d(f.span, "the probability is not a number".into())
                        .expected(["a number such as 0.5"])
                        .found(format!("`{}`", f.name))
                        .hint("the third field is the probability; quote a state name that contains commas: \"(5,5)\",UL"));
                }
            },
        };
        let key = state.name.clone();
        match index.get(&key) {
            Some(&ri) => {
                if width == Some(2) {
                    let (l, _) = crate::diag::line_col(text, rules[ri].state.span.start);
                    return Err(d(state.span, format!("state `{key}` is given twice"))
                        .hint(format!("the first row for it is on line {l}; a randomised policy needs the probability column")));
                }
                rules[ri].actions.push((action, prob, pspan));
            }
            None => {
                index.insert(key, rules.len());
                rules.push(Rule {
                    state,
                    memory: None,
                    actions: vec![(action, prob, pspan)],
                });
            }
        }
    }
    Ok(NamedPolicy {
        source_name: source_name.into(),
        source: text.into(),
        rules,
    })
}

/// The fields of one CSV line (`body` starts at byte `start` of `text`), with spans.
fn csv_fields(
    source_name: &str,
    text: &str,
    body: &str,
    start: usize,
) -> Result<Vec<Named>, Diagnostic> {
    let mut out = Vec::new();
    let b = body.as_bytes();
    let mut i = 0;
    loop {
        if i < b.len() && b[i] == b'"' {
            let open = i;
            i += 1;
            let mut s = String::new();
            loop {
                match body[i..].find('"') {
                    None => {
                        return Err(Diagnostic::new(
                            source_name,
                            text,
                            Span::new(start + open, start + body.len()),
                            "unterminated quoted field",
                        )
                        .expected(["`\"`"])
                        .found("end of line"));
                    }
                    Some(j) => {
                        s.push_str(&body[i..i + j]);
                        i += j + 1;
                        if i < b.len() && b[i] == b'"' {
                            s.push('"');
                            i += 1;
                        } else {
                            break;
                        }
                    }
                }
            }
            out.push(Named {
                name: s,
                span: Span::new(start + open + 1, start + i - 1),
            });
            if i < b.len() && b[i] != b',' {
                return Err(Diagnostic::new(
                    source_name,
                    text,
                    Span::new(start + i, start + i + 1),
                    "text after a quoted field",
                )
                .expected(["`,`", "end of line"]));
            }
        } else {
            let j = body[i..].find(',').map_or(body.len(), |j| i + j);
            let raw = &body[i..j];
            let lead = raw.len() - raw.trim_start().len();
            out.push(Named {
                name: raw.trim().to_string(),
                span: Span::new(start + i + lead, start + i + lead + raw.trim().len()),
            });
            i = j;
        }
        if i >= b.len() {
            return Ok(out);
        }
        i += 1; // the comma
    }
}

/// The policy file formats kobuchi reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolicyFormat {
    /// kobuchi policy JSON (memoryful or memoryless).
    Kobuchi,
    /// Memoryless CSV `state,action[,probability]`.
    Csv,
    /// Storm's scheduler JSON (read in `export::scheduler` against a product export).
    Storm,
    /// PRISM's strategy export `state=action` (read in `export::scheduler`).
    Prism,
}

impl PolicyFormat {
    /// The format a file name suggests (`.csv` → CSV, else kobuchi JSON); Storm and
    /// PRISM schedulers must be named explicitly.
    pub fn from_path(path: &std::path::Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("csv") => PolicyFormat::Csv,
            _ => PolicyFormat::Kobuchi,
        }
    }
}
