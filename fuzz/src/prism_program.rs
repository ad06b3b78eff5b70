//! PRISM programs built from the fuzzer's bytes (the `prism_structured` target): byte
//! mutations of PRISM text rarely survive the parser (about 20 % of the `prism` target's
//! inputs build a model), so this target draws a program that parses by construction —
//! a model type, constants (given, left open, or defined by expressions of other
//! constants), formulas that refer to earlier formulas, global and module variables
//! with fuzzed ranges, modules copied by renaming, synchronised and local commands with
//! fuzzed guards, probabilities or rates and updates, labels, reward structures and an
//! `init … endinit` block — and leaves the semantics (ranges, sums, types,
//! synchronisation blow-ups, deadlocks) to the builder.

use crate::chance;
use arbitrary::{Result, Unstructured};
use std::collections::HashMap;

/// The three types of PRISM expressions.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ty {
    Bool,
    Int,
    Double,
}

/// A name in scope and its type.
type Var = (String, Ty);

/// What the program refers to, by name and type: the generator picks among these.
struct Scope {
    names: Vec<Var>,
    actions: Vec<String>,
    /// The bounds `lo`, `hi` of each integer variable (as written).
    bounds: HashMap<String, (String, String)>,
}

impl Scope {
    /// The constants alone: the scope of a constant expression (bounds, initial values).
    fn constants(&self) -> Scope {
        Scope {
            names: self
                .names
                .iter()
                .filter(|(n, _)| n.starts_with('C'))
                .cloned()
                .collect(),
            actions: Vec::new(),
            bounds: HashMap::new(),
        }
    }

    fn of(&self, ty: Ty) -> Vec<String> {
        self.names
            .iter()
            .filter(|(_, t)| *t == ty || (ty == Ty::Double && *t == Ty::Int))
            .map(|(n, _)| n.clone())
            .collect()
    }
}

/// Boundary numbers the builder's arithmetic must survive.
const INTS: &[&str] = &[
    "0",
    "1",
    "2",
    "3",
    "7",
    "10",
    "255",
    "65535",
    "2147483647",
    "4294967295",
    "9223372036854775807",
];
const DOUBLES: &[&str] = &[
    "0.5", "0.25", "0.1", "0.2", "0.7", "1e-9", "1.5", "1e300", "0.0",
];

fn int_literal(u: &mut Unstructured<'_>) -> Result<String> {
    Ok(if chance(u, 1, 4)? {
        u.choose(INTS)?.to_string()
    } else {
        u.int_in_range(0..=12u8)?.to_string()
    })
}

fn literal(u: &mut Unstructured<'_>, ty: Ty) -> Result<String> {
    Ok(match ty {
        Ty::Bool => (if u.arbitrary::<bool>()? {
            "true"
        } else {
            "false"
        })
        .into(),
        Ty::Int => int_literal(u)?,
        Ty::Double if u.arbitrary::<bool>()? => u.choose(DOUBLES)?.to_string(),
        Ty::Double => int_literal(u)?,
    })
}

/// An expression of type `ty` (rarely of another type, for the type checker) of at
/// most `depth` levels over the names in scope.
fn expr(u: &mut Unstructured<'_>, s: &Scope, ty: Ty, depth: u32) -> Result<String> {
    if chance(u, 1, 1500)? {
        let other = *u.choose(&[Ty::Bool, Ty::Int, Ty::Double])?;
        return literal(u, other);
    }
    if depth == 0 || chance(u, 2, 5)? {
        let names = s.of(ty);
        return if !names.is_empty() && chance(u, 2, 3)? {
            Ok(u.choose(&names)?.clone())
        } else {
            literal(u, ty)
        };
    }
    let d = depth - 1;
    let num = if ty == Ty::Int { Ty::Int } else { Ty::Double };
    Ok(match (ty, u.int_in_range(0..=5u8)?) {
        (_, 0) => format!(
            "({} ? {} : {})",
            expr(u, s, Ty::Bool, d)?,
            expr(u, s, ty, d)?,
            expr(u, s, ty, d)?
        ),
        (Ty::Bool, 1) => format!("(!({}))", expr(u, s, Ty::Bool, d)?),
        (Ty::Bool, 2 | 3) => {
            let op = *u.choose(&["&", "|", "=>", "<=>", "=", "!="])?;
            format!(
                "({} {op} {})",
                expr(u, s, Ty::Bool, d)?,
                expr(u, s, Ty::Bool, d)?
            )
        }
        (Ty::Bool, _) => {
            let op = *u.choose(&["<", "<=", ">", ">=", "=", "!="])?;
            let t = *u.choose(&[Ty::Int, Ty::Double])?;
            format!("({} {op} {})", expr(u, s, t, d)?, expr(u, s, t, d)?)
        }
        (_, 1) => format!("-({})", expr(u, s, num, d)?),
        (Ty::Int, 2) => {
            let f = *u.choose(&["min", "max", "pow", "mod"])?;
            format!(
                "{f}({}, {})",
                expr(u, s, Ty::Int, d)?,
                expr(u, s, Ty::Int, d)?
            )
        }
        (Ty::Int, 3) => {
            let f = *u.choose(&["floor", "ceil"])?;
            format!("{f}({})", expr(u, s, Ty::Double, d)?)
        }
        (Ty::Double, 2) => {
            let f = *u.choose(&["min", "max", "pow", "log"])?;
            format!(
                "{f}({}, {})",
                expr(u, s, Ty::Double, d)?,
                expr(u, s, Ty::Double, d)?
            )
        }
        (Ty::Double, 3) => format!(
            "({} / {})",
            expr(u, s, Ty::Double, d)?,
            expr(u, s, Ty::Double, d)?
        ),
        _ => {
            let op = *u.choose(&["+", "-", "*"])?;
            format!("({} {op} {})", expr(u, s, num, d)?, expr(u, s, num, d)?)
        }
    })
}

/// A bounded integer or boolean variable declaration: its text and type.
/// With an `init … endinit` block (`init_block`), declarations have no `init` (rarely
/// they do: a located error).
fn var_decl(
    u: &mut Unstructured<'_>,
    s: &mut Scope,
    name: &str,
    init_block: bool,
) -> Result<(String, Ty)> {
    let no_init = init_block && !chance(u, 1, 20)?;
    if chance(u, 1, 5)? {
        let init = if !no_init && u.arbitrary::<bool>()? {
            let consts = s.constants();
            format!(" init {}", expr(u, &consts, Ty::Bool, 1)?)
        } else {
            String::new()
        };
        return Ok((format!("{name} : bool{init};"), Ty::Bool));
    }
    // Bounds are constant expressions: only the constants are in their scope.
    let consts = s.constants();
    let bound = |u: &mut Unstructured<'_>, hi: u8| -> Result<String> {
        if chance(u, 1, 6)? {
            expr(u, &consts, Ty::Int, 1)
        } else {
            Ok(u.int_in_range(0..=hi)?.to_string())
        }
    };
    let (lo, hi) = if chance(u, 1, 10)? {
        (bound(u, 2)?, bound(u, 6)?)
    } else {
        let lo = u.int_in_range(0..=2u8)?;
        (lo.to_string(), (lo + u.int_in_range(0..=4u8)?).to_string())
    };
    let init = match u.int_in_range(0..=29u8)? {
        _ if no_init => String::new(),
        0..=8 => String::new(),
        9 => format!(" init {}", expr(u, &consts, Ty::Int, 1)?),
        _ => format!(" init {lo}"),
    };
    let decl = format!("{name} : [{lo}..{hi}]{init};");
    s.bounds.insert(name.to_string(), (lo, hi));
    Ok((decl, Ty::Int))
}

/// One update `(x'=e) & …` over `own` (and, rarely, another module's variable).
fn update(u: &mut Unstructured<'_>, s: &Scope, own: &[Var]) -> Result<String> {
    let n = u.int_in_range(0..=own.len().min(3))?;
    if n == 0 {
        return Ok("true".into());
    }
    // Distinct variables (one assignment each), rarely one of another module.
    let mut pool: Vec<Var> = own.to_vec();
    let foreign: Vec<&Var> = s
        .names
        .iter()
        .filter(|(n, _)| n.starts_with(['m', 'g']) && !own.iter().any(|(o, _)| o == n))
        .collect();
    if !foreign.is_empty() && chance(u, 1, 60)? {
        pool.push((*u.choose(&foreign)?).clone());
    }
    let mut parts = Vec::new();
    for _ in 0..n.min(pool.len()) {
        let i = u.choose_index(pool.len())?;
        let (v, ty) = pool.swap_remove(i);
        let (lo, hi) = s
            .bounds
            .get(&v)
            .cloned()
            .unwrap_or(("0".into(), "1".into()));
        let e = match (ty, u.int_in_range(0..=7u8)?) {
            (Ty::Int, 0) => format!("{v}+1"),
            (Ty::Int, 1 | 4) => format!("min({v}+1, {hi})"),
            (Ty::Int, 2 | 5) => format!("max({v}-1, {lo})"),
            (Ty::Int, 6) => lo.clone(),
            (Ty::Bool, 0) => format!("!{v}"),
            (Ty::Int | Ty::Double, 3) => v.clone(),
            _ => expr(u, s, ty, 2)?,
        };
        parts.push(format!("({v}'={e})"));
    }
    Ok(parts.join(" & "))
}

/// A command `[a] guard -> p:u + …;`.
fn command(u: &mut Unstructured<'_>, s: &Scope, own: &[Var], rates: bool) -> Result<String> {
    let action = if !s.actions.is_empty() && chance(u, 1, 2)? {
        u.choose(&s.actions)?.clone()
    } else {
        String::new()
    };
    let guard = expr(u, s, Ty::Bool, 2)?;
    let n = u.int_in_range(1..=3usize)?;
    let mut branches = Vec::new();
    if n == 1 && !rates && u.arbitrary::<bool>()? {
        branches.push(update(u, s, own)?);
    } else {
        for i in 0..n {
            let p = match u.int_in_range(0..=5u8)? {
                0 => expr(u, s, Ty::Double, 1)?,
                1 if rates => literal(u, Ty::Double)?,
                _ if rates => u.int_in_range(1..=5u8)?.to_string(),
                // Mostly a distribution that sums to one: 1/n each, the rest last.
                _ if i + 1 == n => format!("1-{i}/{n}"),
                _ => format!("1/{n}"),
            };
            branches.push(format!("{p}:{}", update(u, s, own)?));
        }
    }
    Ok(format!(
        "  [{action}] {guard} -> {};\n",
        branches.join(" + ")
    ))
}

/// `const …` declarations: given, left open (rarely), or defined by earlier constants.
fn constants(u: &mut Unstructured<'_>, s: &mut Scope, out: &mut String) -> Result<()> {
    for i in 0..u.int_in_range(0..=4u8)? {
        let name = format!("C{i}");
        let (kind, ty) = *u.choose(&[
            ("int", Ty::Int),
            ("double", Ty::Double),
            ("bool", Ty::Bool),
            ("int", Ty::Int),
        ])?;
        let value = match u.int_in_range(0..=9u8)? {
            0 if chance(u, 1, 6)? => String::new(), // left open: a located error
            0..=4 => format!(" = {}", expr(u, s, ty, 2)?),
            _ => format!(" = {}", literal(u, ty)?),
        };
        out.push_str(&format!("const {kind} {name}{value};\n"));
        s.names.push((name, ty));
    }
    Ok(())
}

/// `formula` definitions over every variable and the formulas before them (and, rarely,
/// one after: a cycle the resolver must refuse).
fn formulas(u: &mut Unstructured<'_>, s: &mut Scope, out: &mut String) -> Result<()> {
    for i in 0..u.int_in_range(0..=4u8)? {
        let ty = *u.choose(&[Ty::Bool, Ty::Int, Ty::Double])?;
        let ahead = (format!("f{}", i + 1), ty);
        let cyclic = chance(u, 1, 30)?;
        if cyclic {
            s.names.push(ahead.clone());
        }
        let body = expr(u, s, ty, 3)?;
        if cyclic {
            s.names.retain(|n| n != &ahead);
        }
        out.push_str(&format!("formula f{i} = {body};\n"));
        s.names.push((format!("f{i}"), ty));
    }
    Ok(())
}

/// A module: its variables' declarations and commands, or a renamed copy of `first`.
fn module(
    u: &mut Unstructured<'_>,
    s: &Scope,
    m: usize,
    decls: &[String],
    vars: &[Var],
    first: &[Var],
    rates: bool,
) -> Result<String> {
    let same_types = first.len() == vars.len() && first.iter().zip(vars).all(|(a, b)| a.1 == b.1);
    if m > 0 && same_types && chance(u, 1, 3)? {
        let map: Vec<String> = first
            .iter()
            .zip(vars)
            .map(|(a, b)| format!("{}={}", a.0, b.0))
            .collect();
        return Ok(format!(
            "\nmodule M{m} = M0 [{}] endmodule\n",
            map.join(", ")
        ));
    }
    let mut out = format!("\nmodule M{m}\n");
    for d in decls {
        out += &format!("  {d}\n");
    }
    for _ in 0..u.int_in_range(0..=4u8)? {
        out += &command(u, s, vars, rates)?;
    }
    out += "endmodule\n";
    Ok(out)
}

/// Labels, a reward structure and the `init … endinit` block if there is one.
fn trailer(u: &mut Unstructured<'_>, s: &Scope, init_block: bool, out: &mut String) -> Result<()> {
    for i in 0..u.int_in_range(0..=2u8)? {
        out.push_str(&format!(
            "\nlabel \"l{i}\" = {};\n",
            expr(u, s, Ty::Bool, 2)?
        ));
    }
    if chance(u, 1, 2)? {
        out.push_str("\nrewards \"r\"\n");
        for _ in 0..u.int_in_range(1..=2u8)? {
            let action = if chance(u, 1, 5)? {
                format!("[{}] ", s.actions.first().cloned().unwrap_or_default())
            } else {
                String::new()
            };
            let g = expr(u, s, Ty::Bool, 1)?;
            let r = expr(u, s, Ty::Double, 1)?;
            out.push_str(&format!("  {action}{g} : {r};\n"));
        }
        out.push_str("endrewards\n");
    }
    if init_block {
        out.push_str(&format!("\ninit {} endinit\n", expr(u, s, Ty::Bool, 2)?));
    }
    Ok(())
}

/// The whole program's text.
pub fn program(u: &mut Unstructured<'_>) -> Result<String> {
    let ty = *u.choose(&["dtmc", "mdp", "ctmc", "ma", "mdp", "dtmc"])?;
    let rates = ty == "ctmc";
    let mut s = Scope {
        bounds: HashMap::new(),
        names: Vec::new(),
        actions: (0..u.int_in_range(0..=3u8)?)
            .map(|i| format!("a{i}"))
            .collect(),
    };
    let mut out = format!("{ty}\n\n");
    constants(u, &mut s, &mut out)?;
    for i in 0..u.int_in_range(0..=2u8)? {
        out += &format!("global g{i} : [0..{}];\n", u.int_in_range(0..=3u8)?);
        s.names.push((format!("g{i}"), Ty::Int));
    }
    let init_block = chance(u, 1, 8)?;
    // Declarations first (their bounds see only constants), then every variable is
    // in scope for formulas and commands.
    // Per module: its declarations and its variables.
    let mut modules: Vec<(Vec<String>, Vec<Var>)> = Vec::new();
    for m in 0..u.int_in_range(1..=3usize)? {
        let (mut decls, mut vars) = (Vec::new(), Vec::new());
        for j in 0..u.int_in_range(1..=3u8)? {
            let name = format!("m{m}v{j}");
            let (d, t) = var_decl(u, &mut s, &name, init_block)?;
            decls.push(d);
            vars.push((name, t));
        }
        modules.push((decls, vars));
    }
    for (_, vars) in &modules {
        s.names.extend(vars.iter().cloned());
    }
    formulas(u, &mut s, &mut out)?;
    let first = modules[0].1.clone();
    for (m, (decls, vars)) in modules.iter().enumerate() {
        out += &module(u, &s, m, decls, vars, &first, rates)?;
    }
    trailer(u, &s, init_block, &mut out)?;
    Ok(out)
}
