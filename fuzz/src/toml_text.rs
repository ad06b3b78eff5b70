//! TOML models built from the fuzzer's bytes (the `toml_structured` target): byte
//! mutations of TOML rarely stay TOML (about 99 % of the `toml_model` target's inputs
//! fail TOML syntax), so this target writes valid TOML whose *content* is fuzzed — the
//! explicit form (states, labels, actions, transitions with probabilities and dwell
//! laws) or the grid form (size, initial cell, labelled cells, a dwell law linear in the
//! distance), each with or without a `[spec]` (formula, K, risk measure, γ_r) — with
//! boundary numbers, unknown names and missing or extra keys among the values, and
//! leaves the semantics to kobuchi's reader.

use crate::chance;
use arbitrary::{Result, Unstructured};

const NUMBERS: &[&str] = &[
    "0.0",
    "1.0",
    "0.5",
    "0.25",
    "0.2",
    "0.8",
    "1e-9",
    "-1.0",
    "2.0",
    "10.0",
    "1e308",
    "nan",
    "inf",
    "-inf",
    "0",
    "1",
    "3",
    "4294967295",
    "9223372036854775807",
];

/// A number: rarely a boundary value, mostly a positive `d.dd`.
fn number(u: &mut Unstructured<'_>) -> Result<String> {
    Ok(if chance(u, 1, 40)? {
        u.choose(NUMBERS)?.to_string()
    } else {
        format!("{}.{}", u.int_in_range(0..=9u8)?, u.int_in_range(1..=99u8)?)
    })
}

/// A number in (0, 1): probabilities of a spec (α, γ_r), rarely a boundary value.
fn fraction(u: &mut Unstructured<'_>) -> Result<String> {
    Ok(if chance(u, 1, 20)? {
        u.choose(NUMBERS)?.to_string()
    } else {
        format!("0.{}", u.int_in_range(1..=99u8)?)
    })
}

/// A dwell law `{ dist = …, … }`: mostly a family with its own parameters.
fn dwell(u: &mut Unstructured<'_>, grid: bool) -> Result<String> {
    let family = *u.choose(&[
        "exponential",
        "deterministic",
        "exponential",
        "gamma",
        "erlang",
        "deterministic",
        "uniform",
        "lognormal",
        "weibull",
    ])?;
    // Rarely a family kobuchi does not know (per law: a model has dozens).
    let family = if chance(u, 1, 500)? { "pareto" } else { family };
    let params: &[&str] = match family {
        "exponential" | "deterministic" if grid && chance(u, 3, 4)? => &["base", "slope"],
        "exponential" => &["mean"],
        "gamma" | "weibull" => &["shape", "scale"],
        "erlang" => &["k", "rate"],
        "deterministic" => &["value"],
        "uniform" => &["low", "high"], // high ≥ 10 > low mostly
        _ => &["mu", "sigma"],
    };
    let mut parts = vec![format!("dist = \"{family}\"")];
    for p in params {
        if !chance(u, 1, 600)? {
            let v = if *p == "k" && !chance(u, 1, 100)? {
                u.int_in_range(1..=5u8)?.to_string()
            } else if *p == "high" && !chance(u, 1, 50)? {
                format!(
                    "{}.{}",
                    u.int_in_range(10..=99u8)?,
                    u.int_in_range(0..=99u8)?
                )
            } else {
                number(u)?
            };
            parts.push(format!("{p} = {v}"));
        }
    }
    if chance(u, 1, 1000)? {
        parts.push(format!("extra = {}", number(u)?));
    }
    Ok(format!("{{ {} }}", parts.join(", ")))
}

fn spec(u: &mut Unstructured<'_>, labels: &[String]) -> Result<String> {
    let ap = |u: &mut Unstructured<'_>| -> Result<String> {
        Ok(if !labels.is_empty() && !chance(u, 1, 10)? {
            u.choose(labels)?.clone()
        } else {
            "nowhere".into()
        })
    };
    let formula = match u.int_in_range(0..=4u8)? {
        0 => format!("G F {} & G !{}", ap(u)?, ap(u)?),
        1 => format!("G ({} -> F {})", ap(u)?, ap(u)?),
        2 => format!("F G {}", ap(u)?),
        3 => format!("{} U {}", ap(u)?, ap(u)?),
        _ => format!("G F {}", ap(u)?),
    };
    let mut s = format!("\n[spec]\nformula = \"{formula}\"\n");
    if !chance(u, 1, 10)? {
        s += &format!("k = {}\n", u.int_in_range(0..=6u8)?);
    }
    match u.int_in_range(0..=4u8)? {
        0 => {
            s += &format!(
                "risk = {{ measure = \"mean+std\", lambda = {} }}\n",
                number(u)?
            )
        }
        1 => {
            s += &format!(
                "risk = {{ measure = \"quantile\", alpha = {} }}\n",
                number(u)?
            )
        }
        2 => {
            s += &format!(
                "risk = {{ measure = \"cvar\", alpha = {} }}\n",
                fraction(u)?
            )
        }
        3 if chance(u, 1, 10)? => s += "risk = { measure = \"mean+std\", alpha = 0.1 }\n",
        _ => {}
    }
    if u.arbitrary::<bool>()? {
        s += &format!("gamma_r = {}\n", fraction(u)?);
    }
    Ok(s)
}

fn explicit(u: &mut Unstructured<'_>) -> Result<(String, Vec<String>)> {
    let n = u.int_in_range(1..=5usize)?;
    let states: Vec<String> = (0..n).map(|i| format!("s{i}")).collect();
    let labels: Vec<String> = (0..u.int_in_range(0..=3u8)?)
        .map(|i| format!("l{i}"))
        .collect();
    let actions: Vec<String> = (0..u.int_in_range(1..=3u8)?)
        .map(|i| format!("a{i}"))
        .collect();
    let quoted = |v: &[String]| {
        v.iter()
            .map(|x| format!("\"{x}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut s = format!(
        "name = \"m\"\ninitial = \"{}\"\nactions = [{}]\n",
        if chance(u, 1, 20)? { "none" } else { "s0" },
        quoted(&actions)
    );
    for st in &states {
        let mut mine = Vec::new();
        for l in &labels {
            if u.arbitrary::<bool>()? {
                mine.push(l.clone());
            }
        }
        s += &format!(
            "\n[[states]]\nname = \"{st}\"\nlabels = [{}]\n",
            quoted(&mine)
        );
    }
    // Per state and action, a distribution over targets: mostly summing to one.
    for st in &states {
        for a in &actions {
            if chance(u, 1, 12)? {
                continue;
            }
            let k = u.int_in_range(1..=3usize)?.min(states.len());
            let mut targets = states.clone();
            for i in 0..k {
                let prob = if chance(u, 1, 300)? {
                    number(u)?
                } else if i + 1 == k {
                    format!("{}", 1.0 - (i as f64) / (k as f64))
                } else {
                    format!("{}", 1.0 / (k as f64))
                };
                let to = if chance(u, 1, 60)? {
                    "elsewhere".to_string()
                } else {
                    let j = u.choose_index(targets.len())?;
                    targets.swap_remove(j)
                };
                s += &format!(
                    "\n[[transitions]]\nfrom = \"{st}\"\naction = \"{a}\"\nto = \"{to}\"\nprob = {prob}\ndwell = {}\n",
                    dwell(u, false)?
                );
            }
        }
    }
    Ok((s, labels))
}

fn grid(u: &mut Unstructured<'_>) -> Result<(String, Vec<String>)> {
    let size = if chance(u, 1, 20)? {
        u.int_in_range(0..=1u8)?
    } else {
        u.int_in_range(2..=6u8)?
    };
    let cell = |u: &mut Unstructured<'_>| -> Result<String> {
        let (x, y) = if chance(u, 1, 30)? {
            (u.int_in_range(0..=size + 1)?, size + 1)
        } else {
            (
                u.int_in_range(1..=size.max(1))?,
                u.int_in_range(1..=size.max(1))?,
            )
        };
        Ok(format!("\"({x},{y})\""))
    };
    let labels: Vec<String> = (0..u.int_in_range(0..=3u8)?)
        .map(|i| format!("l{i}"))
        .collect();
    let mut ls = Vec::new();
    for l in &labels {
        let mut cells = Vec::new();
        for _ in 0..u.int_in_range(0..=3u8)? {
            let c = cell(u)?;
            if !cells.contains(&c) || chance(u, 1, 50)? {
                cells.push(c);
            }
        }
        ls.push(format!("{l} = [{}]", cells.join(", ")));
    }
    let s = format!(
        "name = \"g\"\n\n[grid]\nsize = {size}\ninitial = {}\nlabels = {{ {} }}\ndwell = {}\n",
        cell(u)?,
        ls.join(", "),
        dwell(u, true)?
    );
    Ok((s, labels))
}

/// The whole model's text.
pub fn model(u: &mut Unstructured<'_>) -> Result<String> {
    let (mut s, labels) = if u.arbitrary::<bool>()? {
        grid(u)?
    } else {
        explicit(u)?
    };
    if u.arbitrary::<bool>()? {
        s += &spec(u, &labels)?;
    }
    Ok(s)
}
