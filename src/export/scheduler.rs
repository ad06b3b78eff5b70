//! Policies in the formats of Storm and PRISM, read and written against a kobuchi
//! export of a product ([`ExportModel::from_product`]): Storm's scheduler JSON
//! (stormpy `scheduler.to_json_str(model)`, `--io:exportscheduler`) and PRISM's
//! strategy export (`state=action` lines). States map back through the export's
//! valuations (or its numbering), actions through its PRISM-safe action names. Also the
//! Markov chain a randomised policy induces, for Storm to confirm an evaluation.

use super::mdp::{ExportModel, Kind, Reward, Start};
use crate::diag::{Diagnostic, Span};
use crate::policy::json::{self, Json, Value};
use crate::policy::read::PolicyFormat;
use crate::policy::{Coverage, ProductPolicy, Rejecting, UndefinedPolicy, complete};
use crate::product::Product;
use crate::smdp::Smdp;
use fixedbitset::FixedBitSet;
use std::collections::HashMap;

/// Product state of each valuation of a product export whose states are the product's
/// states in order (`from_product`).
fn valuation_index(e: &ExportModel) -> HashMap<Vec<i64>, u32> {
    (0..e.num_states())
        .map(|s| (e.valuation(s).to_vec(), s as u32))
        .collect()
}

/// The product choice of `s` whose action has the export name `name`.
fn choice_by_label(e: &ExportModel, p: &Product, s: u32, name: &str) -> Option<u32> {
    p.choices(s)
        .find(|&c| e.actions[p.choice_action[c].0 as usize] == name)
        .map(|c| c as u32)
}

fn enabled(e: &ExportModel, p: &Product, s: u32) -> Vec<String> {
    p.choices(s)
        .map(|c| format!("`{}`", e.actions[p.choice_action[c].0 as usize]))
        .collect()
}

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
    e: &ExportModel,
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
                    let ok = i >= 0.0 && i.fract() == 0.0 && p.choices(s).contains(&(i as usize));
                    if !ok {
                        let r = p.choices(s);
                        return Err(d(iv.span, format!("choice index {i} is not a choice of state {}", e.names[s as usize]))
                            .expected([format!("{}..{}", r.start, r.end.saturating_sub(1))])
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

fn finish(
    mut pol: ProductPolicy,
    p: &Product,
    undefined: UndefinedPolicy,
    rules: usize,
    err: impl Fn(u32) -> Diagnostic,
) -> Result<(ProductPolicy, Coverage), Diagnostic> {
    let defined = pol.defined();
    let filled = complete(&mut pol, p, undefined).map_err(err)?;
    let cov = Coverage {
        rules,
        defined,
        filled_uniform: filled,
        undefined: pol.num_states() - pol.defined(),
    };
    Ok((pol, cov))
}

fn json_text(text: &str, v: &Json) -> String {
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
    e: &ExportModel,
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
                let x = vals
                    .iter()
                    .find(|(n, _, _)| *n == v.name)
                    .map(|(_, _, x)| x);
                match x.map(|x| &x.value) {
                    Some(Value::Number(x)) if x.fract() == 0.0 => key.push(*x as i64),
                    _ => {
                        return Err(d(
                            sv.span,
                            format!("the state valuation has no integer `{}`", v.name),
                        )
                        .expected([e
                            .variables
                            .iter()
                            .map(|v| v.name.clone())
                            .collect::<Vec<_>>()
                            .join(", ")]));
                    }
                }
            }
            if vals.len() != e.variables.len() {
                let extra = vals
                    .iter()
                    .find(|(n, _, _)| !e.variables.iter().any(|v| v.name == *n));
                if let Some((n, ks, _)) = extra {
                    return Err(d(*ks, format!("unknown state variable `{n}`"))
                        .expected(e.variables.iter().map(|v| format!("`{}`", v.name))));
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

/// Reads PRISM's strategy export (`-exportstrat`, "actions" form): one `STATE=ACTION`
/// line per state, STATE being the valuation tuple `(5,5,12)` in the export's variable
/// order or a state index, ACTION the export's action name (empty or `-`: undefined).
pub fn read_prism_strategy(
    source_name: &str,
    text: &str,
    e: &ExportModel,
    p: &Product,
    undefined: UndefinedPolicy,
) -> Result<(ProductPolicy, Coverage), Diagnostic> {
    let d = |span: Span, msg: String| Diagnostic::new(source_name, text, span, msg);
    let by_val = valuation_index(e);
    let mut pol = ProductPolicy::undefined(p.num_states());
    let mut rules = 0;
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let body = line.trim_end_matches(['\n', '\r']);
        if body.trim().is_empty()
            || body.trim_start().starts_with("//")
            || body.trim_start().starts_with('#')
        {
            continue;
        }
        let full = Span::new(start, start + body.len());
        let Some(eq) = body.rfind('=') else {
            return Err(d(full, "a strategy line is STATE=ACTION".into()).expected(["`=`"]));
        };
        rules += 1;
        let (st, act) = (body[..eq].trim(), body[eq + 1..].trim());
        let sspan = Span::new(start, start + eq);
        let s = if let Some(inner) = st.strip_prefix('(').and_then(|x| x.strip_suffix(')')) {
            let vals: Result<Vec<i64>, _> =
                inner.split(',').map(|x| x.trim().parse::<i64>()).collect();
            let vals = vals.map_err(|_| {
                d(sspan, "a state valuation is a tuple of integers".into()).found(format!("`{st}`"))
            })?;
            if vals.len() != e.variables.len() {
                return Err(
                    d(sspan, format!("the valuation has {} values", vals.len())).expected([
                        format!(
                            "({})",
                            e.variables
                                .iter()
                                .map(|v| v.name.as_str())
                                .collect::<Vec<_>>()
                                .join(",")
                        ),
                    ]),
                );
            }
            *by_val
                .get(&vals)
                .ok_or_else(|| d(sspan, "no state of the export has this valuation".into()))?
        } else {
            match st.parse::<usize>() {
                Ok(i) if i < e.num_states() => i as u32,
                _ => {
                    return Err(d(sspan, "not a state".into())
                        .expected([
                            "a valuation (x,y,q)",
                            format!("an index 0..{}", e.num_states().saturating_sub(1)).as_str(),
                        ])
                        .found(format!("`{st}`")));
                }
            }
        };
        if pol.is_defined(s as usize) {
            return Err(d(sspan, "this state has a second strategy line".into()));
        }
        if act.is_empty() || act == "-" {
            continue;
        }
        let aspan = Span::new(start + eq + 1, start + body.len());
        let c = choice_by_label(e, p, s, act).ok_or_else(|| {
            d(
                aspan,
                format!(
                    "action `{act}` is not enabled in state {}",
                    e.names[s as usize]
                ),
            )
            .expected(enabled(e, p, s))
            .found(format!("`{act}`"))
        })?;
        pol.set_choice(s as usize, c);
    }
    finish(pol, p, undefined, rules, |s| {
        d(Span::point(0), format!(
            "the strategy does not define state {}, which the run can reach from the initial state",
            e.names[s as usize]
        ))
        .hint("pass `--undefined uniform` to take every enabled action with equal probability there")
    })
}

/// The policy as Storm's scheduler JSON over the export `e` (= `from_product` of `p`):
/// one entry per state, `s` the valuation, `c` the choices with `labels` and `prob`, or
/// `"undefined"`.
pub fn write_storm(pol: &ProductPolicy, e: &ExportModel, p: &Product) -> String {
    let entries: Vec<serde_json::Value> = (0..p.num_states())
        .map(|s| {
            let val: serde_json::Map<String, serde_json::Value> = e
                .variables
                .iter()
                .zip(e.valuation(s))
                .map(|(v, &x)| (v.name.clone(), serde_json::Value::from(x)))
                .collect();
            let c = match pol.get(s) {
                None => serde_json::Value::from("undefined"),
                Some(d) => d
                    .iter()
                    .map(|&(c, pr)| {
                        serde_json::json!({
                            "labels": [e.actions[p.choice_action[c as usize].0 as usize]],
                            "prob": pr,
                        })
                    })
                    .collect(),
            };
            serde_json::json!({"s": val, "c": c})
        })
        .collect();
    let mut s = serde_json::to_string_pretty(&entries).expect("serialises");
    s.push('\n');
    s
}

/// The Markov chain the randomised `pol` induces on the product: the states reachable
/// from the initial one (or from all), one merged distribution Σ_c π(c|s)·T(·|c) per
/// state; rewards are per state (Σ_c π(c|s)·reward(c)). Built by [`crate::policy::chain`]
/// with the rules `UndefinedPolicy::Absorbing` and `Rejecting::Stop`: a state where
/// `pol` is undefined (or rejecting) is stopped, written as a self-loop with reward 0.
pub fn induced_randomised(
    smdp: &Smdp,
    p: &Product,
    aut_names: &[String],
    win: Option<&FixedBitSet>,
    pol: &ProductPolicy,
    rewards: &[Reward],
    start: Start,
) -> ExportModel {
    let n = p.num_states();
    let chain = crate::policy::chain(p, pol, UndefinedPolicy::Absorbing, Rejecting::Stop)
        .expect("the absorbing rule never fails");
    let roots: Vec<u32> = match start {
        Start::Initial => vec![p.initial],
        Start::All => (0..n as u32).collect(),
    };
    let keep = chain.reachable_from(&roots);
    // The full product export restricted to `keep` gives variables, labels and names;
    // the choices are rebuilt below.
    let base = ExportModel::from_product(smdp, p, aut_names, win, &[], Start::Initial);
    let index_of = |s: u32| keep.binary_search(&s).expect("kept") as u32;
    let nv = base.variables.len();
    let mut m = ExportModel {
        kind: Kind::Dtmc,
        header: vec![
            format!(
                "Markov chain induced by a randomised policy on the product of the SMDP '{}' with det(B,K)",
                smdp.name
            ),
            format!(
                "{} of {} product states; states where the policy is undefined are absorbing",
                keep.len(),
                n
            ),
        ],
        variables: base.variables.clone(),
        values: Vec::with_capacity(keep.len() * nv),
        names: Vec::with_capacity(keep.len()),
        initial: roots.iter().map(|&r| index_of(r)).collect(),
        actions: base.actions.clone(),
        labels: Vec::new(),
        choice_start: vec![0],
        choice_action: Vec::new(),
        succ_start: vec![0],
        succ_target: Vec::new(),
        succ_prob: Vec::new(),
        rewards: rewards
            .iter()
            .map(|r| Reward {
                name: r.name.clone(),
                per_choice: Vec::new(),
            })
            .collect(),
        value_notes: base.value_notes.clone(),
    };
    for &s in &keep {
        m.values.extend_from_slice(base.valuation(s as usize));
        m.names.push(base.names[s as usize].clone());
        let first_action = p.choice_action[p.choices(s).start].0;
        if chain.stopped.contains(s as usize) {
            m.succ_target.push(index_of(s));
            m.succ_prob.push(1.0);
            for r in &mut m.rewards {
                r.per_choice.push(0.0);
            }
        } else {
            let d = chain.policy.entries(s as usize);
            for e in chain.succ(s as usize) {
                m.succ_target.push(index_of(chain.target[e]));
                m.succ_prob.push(chain.prob[e]);
            }
            for (r, src) in m.rewards.iter_mut().zip(rewards) {
                r.per_choice.push(
                    d.iter()
                        .map(|&(c, pc)| pc * src.per_choice[c as usize])
                        .sum(),
                );
            }
        }
        m.choice_action.push(first_action);
        m.succ_start.push(m.succ_target.len() as u32);
        m.choice_start.push(m.choice_action.len() as u32);
    }
    for l in &base.labels {
        let mut st = FixedBitSet::with_capacity(keep.len());
        for (i, &s) in keep.iter().enumerate() {
            if l.states.contains(s as usize) {
                st.insert(i);
            }
        }
        m.labels.push(super::mdp::Label {
            name: l.name.clone(),
            states: st,
        });
    }
    m
}

/// Reads a policy file in any supported format and resolves it on the product `p` of
/// `smdp` with `d` (Storm and PRISM schedulers are read against the product's PRISM
/// export, as `kobuchi export --product` writes it). I/O errors exit 1, bad content 2.
pub fn load(
    path: &std::path::Path,
    format: Option<PolicyFormat>,
    smdp: &Smdp,
    d: &crate::automata::dkcba::Dkcba,
    p: &Product,
    undefined: UndefinedPolicy,
) -> crate::Result<(ProductPolicy, Coverage)> {
    let bytes = std::fs::read(path).map_err(|e| crate::Error::io(path, e))?;
    let name = path.display().to_string();
    let text = crate::smdp::parse::utf8_text(&name, &bytes)?;
    let format = format.unwrap_or_else(|| PolicyFormat::from_path(path));
    let export = || ExportModel::from_product(smdp, p, &d.names, None, &[], Start::Initial);
    let out = match format {
        PolicyFormat::Kobuchi => {
            crate::policy::read::kobuchi_json(&name, text)?.resolve(smdp, d, p, undefined)?
        }
        PolicyFormat::Csv => {
            crate::policy::read::csv(&name, text)?.resolve(smdp, d, p, undefined)?
        }
        PolicyFormat::Storm => read_storm(&name, text, &export(), p, undefined)?,
        PolicyFormat::Prism => read_prism_strategy(&name, text, &export(), p, undefined)?,
    };
    Ok(out)
}
