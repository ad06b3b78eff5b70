//! PRISM's strategy export (`-exportstrat`, "actions" form), read against the product's
//! export naming ([`Naming`]).

use super::naming::{Naming, choice_by_label, enabled, finish, valuation_index};
use super::{Coverage, ProductPolicy, UndefinedPolicy};
use crate::diag::{Diagnostic, Span};
use crate::product::Product;

/// Reads PRISM's strategy export (`-exportstrat`, "actions" form): one `STATE=ACTION`
/// line per state, STATE being the valuation tuple `(5,5,12)` in the export's variable
/// order or a state index, ACTION the export's action name (empty or `-`: undefined).
pub fn read_prism_strategy(
    source_name: &str,
    text: &str,
    e: &Naming,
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
                                .map(|v| v.as_str())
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
