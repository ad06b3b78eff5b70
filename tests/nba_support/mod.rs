//! Shared by the nba_* tests: a direct LTL evaluator on lassos (written from the
//! semantics, independent of the automata code), proptest strategies, and a tiny reader
//! for the Spot-syntax corpora (until the crate's parser is merged).
#![allow(dead_code)]

use kobuchi::ltl::eval::Lasso;
use kobuchi::ltl::{Formula, Ltl};
use proptest::prelude::*;

/// `sat[i]`: the suffix from position i satisfies f (positions 0..|u|+|v|; after the
/// last one comes position |u|).
pub fn sat(f: &Ltl, w: &Lasso) -> Vec<bool> {
    let (u, n) = (w.prefix.len(), w.prefix.len() + w.cycle.len());
    let letter = |i: usize| if i < u { w.prefix[i] } else { w.cycle[i - u] };
    let nx = |i: usize| if i + 1 < n { i + 1 } else { u };
    // Least (until-like) or greatest (release-like) fixpoint of x = now | (keep & x')
    // resp. x = now & (stop | x').
    let lfp = |now: &[bool], keep: &[bool]| {
        let mut x = vec![false; n];
        for _ in 0..=n {
            x = (0..n).map(|i| now[i] || (keep[i] && x[nx(i)])).collect();
        }
        x
    };
    let gfp = |now: &[bool], stop: &[bool]| {
        let mut x = vec![true; n];
        for _ in 0..=n {
            x = (0..n).map(|i| now[i] && (stop[i] || x[nx(i)])).collect();
        }
        x
    };
    let all = vec![true; n];
    let none = vec![false; n];
    use Ltl::*;
    match f {
        True => all,
        False => none,
        Ap(p) => (0..n).map(|i| letter(i) >> p & 1 == 1).collect(),
        Not(a) => sat(a, w).iter().map(|b| !b).collect(),
        And(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x && y),
        Or(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x || y),
        Implies(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| !x || y),
        Equiv(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x == y),
        Xor(a, b) => zip(&sat(a, w), &sat(b, w), |x, y| x != y),
        Next(a) => {
            let s = sat(a, w);
            (0..n).map(|i| s[nx(i)]).collect()
        }
        Finally(a) => lfp(&sat(a, w), &all),
        Globally(a) => gfp(&sat(a, w), &none),
        Until(a, b) => lfp(&sat(b, w), &sat(a, w)),
        // a W b = (a U b) | G a
        WeakUntil(a, b) => {
            let (sa, sb) = (sat(a, w), sat(b, w));
            let b_or_a = zip(&sb, &sa, |x, y| x || y);
            gfp(&b_or_a, &sb)
        }
        // a R b: b holds up to and including the first a, or forever
        Release(a, b) => gfp(&sat(b, w), &sat(a, w)),
        // a M b = a R b with the a required
        StrongRelease(a, b) => {
            let (sa, sb) = (sat(a, w), sat(b, w));
            lfp(&zip(&sa, &sb, |x, y| x && y), &sb)
        }
    }
}

fn zip(a: &[bool], b: &[bool], f: impl Fn(bool, bool) -> bool) -> Vec<bool> {
    a.iter().zip(b).map(|(x, y)| f(*x, *y)).collect()
}

pub fn holds(f: &Ltl, w: &Lasso) -> bool {
    sat(f, w)[0]
}

pub fn formula(ltl: Ltl, naps: u32) -> Formula {
    Formula {
        aps: (0..naps).map(|i| format!("p{i}")).collect(),
        ltl,
    }
}

pub fn arb_ltl(naps: u32) -> impl Strategy<Value = Ltl> {
    let leaf = prop_oneof![
        1 => Just(Ltl::True),
        1 => Just(Ltl::False),
        8 => (0..naps).prop_map(Ltl::Ap),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            2 => inner.clone().prop_map(Ltl::lnot),
            2 => inner.clone().prop_map(Ltl::next),
            2 => inner.clone().prop_map(Ltl::finally),
            2 => inner.clone().prop_map(Ltl::globally),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::and(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::or(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::implies(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::equiv(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::xor(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::until(a, b)),
            2 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::release(a, b)),
            1 => (inner.clone(), inner.clone()).prop_map(|(a, b)| Ltl::weak_until(a, b)),
            1 => (inner.clone(), inner).prop_map(|(a, b)| Ltl::strong_release(a, b)),
        ]
    })
}

pub fn arb_lasso(naps: u32) -> impl Strategy<Value = Lasso> {
    let letter = 0u64..(1u64 << naps);
    (
        proptest::collection::vec(letter.clone(), 0..4),
        proptest::collection::vec(letter, 1..4),
    )
        .prop_map(|(prefix, cycle)| Lasso { prefix, cycle })
}

/// Reads one formula in the Spot syntax of the corpora (`GFp0 -> GFp1`,
/// `p0 U (p1 & X(p2 U p3))`): props `p<N>`, `true`/`false`, `! X F G`, `U R W M`, `&`,
/// `|`, `->`, `<->`; runs of `X F G` glued to a name are unary operators, as in Spot.
pub fn read_spot(s: &str) -> Formula {
    let toks = lex(s);
    let mut pos = 0;
    let mut aps: Vec<String> = Vec::new();
    let ltl = parse_equiv(&toks, &mut pos, &mut aps);
    assert_eq!(pos, toks.len(), "trailing input in {s}");
    Formula { aps, ltl }
}

fn lex(s: &str) -> Vec<String> {
    let cs: Vec<char> = s.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < cs.len() {
        let c = cs[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_alphanumeric() || c == '_' {
            let j0 = i;
            while i < cs.len() && (cs[i].is_alphanumeric() || cs[i] == '_') {
                i += 1;
            }
            let word: String = cs[j0..i].iter().collect();
            let mut w = word.as_str();
            while w.len() > 1 && matches!(&w[..1], "X" | "F" | "G") {
                out.push(w[..1].to_string());
                w = &w[1..];
            }
            out.push(w.to_string());
        } else if s[..].chars().skip(i).take(3).collect::<String>() == "<->" {
            out.push("<->".into());
            i += 3;
        } else if cs[i..].starts_with(&['-', '>']) {
            out.push("->".into());
            i += 2;
        } else {
            out.push(c.to_string());
            i += 1;
        }
    }
    out
}

fn parse_equiv(t: &[String], p: &mut usize, aps: &mut Vec<String>) -> Ltl {
    let a = parse_implies(t, p, aps);
    if t.get(*p).map(String::as_str) == Some("<->") {
        *p += 1;
        let b = parse_equiv(t, p, aps);
        return Ltl::equiv(a, b);
    }
    a
}

fn parse_implies(t: &[String], p: &mut usize, aps: &mut Vec<String>) -> Ltl {
    let a = parse_or(t, p, aps);
    if t.get(*p).map(String::as_str) == Some("->") {
        *p += 1;
        let b = parse_implies(t, p, aps);
        return Ltl::implies(a, b);
    }
    a
}

fn parse_or(t: &[String], p: &mut usize, aps: &mut Vec<String>) -> Ltl {
    let mut a = parse_and(t, p, aps);
    while t.get(*p).map(String::as_str) == Some("|") {
        *p += 1;
        let b = parse_and(t, p, aps);
        a = Ltl::or(a, b);
    }
    a
}

fn parse_and(t: &[String], p: &mut usize, aps: &mut Vec<String>) -> Ltl {
    let mut a = parse_binary_temporal(t, p, aps);
    while t.get(*p).map(String::as_str) == Some("&") {
        *p += 1;
        let b = parse_binary_temporal(t, p, aps);
        a = Ltl::and(a, b);
    }
    a
}

fn parse_binary_temporal(t: &[String], p: &mut usize, aps: &mut Vec<String>) -> Ltl {
    let a = parse_unary(t, p, aps);
    let op = t.get(*p).cloned();
    match op.as_deref() {
        Some(o @ ("U" | "R" | "W" | "M")) => {
            *p += 1;
            let b = parse_binary_temporal(t, p, aps);
            match o {
                "U" => Ltl::until(a, b),
                "R" => Ltl::release(a, b),
                "W" => Ltl::weak_until(a, b),
                _ => Ltl::strong_release(a, b),
            }
        }
        _ => a,
    }
}

fn parse_unary(t: &[String], p: &mut usize, aps: &mut Vec<String>) -> Ltl {
    let tok = t[*p].clone();
    *p += 1;
    match tok.as_str() {
        "!" => Ltl::lnot(parse_unary(t, p, aps)),
        "X" => Ltl::next(parse_unary(t, p, aps)),
        "F" => Ltl::finally(parse_unary(t, p, aps)),
        "G" => Ltl::globally(parse_unary(t, p, aps)),
        "(" => {
            let f = parse_equiv(t, p, aps);
            assert_eq!(t[*p], ")");
            *p += 1;
            f
        }
        "true" | "1" => Ltl::True,
        "false" | "0" => Ltl::False,
        name => {
            let i = match aps.iter().position(|a| a == name) {
                Some(i) => i,
                None => {
                    aps.push(name.to_string());
                    aps.len() - 1
                }
            };
            Ltl::Ap(i as u32)
        }
    }
}

/// The formulas of a corpus file (`/work/shared/formulas/<name>.ltl` or the crate's
/// `formulas/literature/<name>.ltl`), or `None` when neither exists.
pub fn corpus(name: &str) -> Option<Vec<(String, Formula)>> {
    let local = format!(
        "{}/formulas/literature/{name}.ltl",
        env!("CARGO_MANIFEST_DIR")
    );
    let shared = format!("/work/shared/formulas/{name}.ltl");
    let text = std::fs::read_to_string(local)
        .or_else(|_| std::fs::read_to_string(shared))
        .ok()?;
    Some(
        text.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(|l| (l.to_string(), read_spot(l)))
            .collect(),
    )
}
