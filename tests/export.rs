//! Export round trips: every exported (state, action, successor, probability) must be a
//! transition of the input model (base model, product, induced chain), and every input
//! transition must be exported. The exports are read back by small readers written
//! here, independent of the writers, for the PRISM language and the explicit files.

use kobuchi::export::exchange::to_explicit;
use kobuchi::export::mdp::expected_choice_rewards;
use kobuchi::export::model_dot::to_dot;
use kobuchi::export::prism::to_prism;
use kobuchi::policy::ProductPolicy;
#[allow(unused_imports)]
use kobuchi::product::{ProdChoice, ProdState};
use kobuchi::smdp::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, BTreeSet};

// ---------------------------------------------------------------------------------
// A reader for the PRISM language as kobuchi writes it (one module, integer
// variables, one command per line, labels as boolean expressions over comparisons).

/// A read-back command: action, guard valuation, [(probability, successor valuation)].
type Command = (String, Vec<i64>, Vec<(f64, Vec<i64>)>);

/// A read-back PRISM model: variables, commands, labels, rewards.
#[derive(Debug, Default)]
struct Prism {
    kind: String,
    vars: Vec<(String, i64, i64, Option<i64>)>,
    /// (action, guard valuation, [(prob, successor valuation)])
    commands: Vec<Command>,
    labels: BTreeMap<String, Expr>,
    init: Option<Expr>,
    /// reward name → [(action or "", guard valuation, value)]
    rewards: BTreeMap<String, Vec<(String, Vec<i64>, f64)>>,
}

#[derive(Debug, Clone)]
enum Expr {
    Const(bool),
    Cmp(String, String, i64),
    And(Vec<Expr>),
    Or(Vec<Expr>),
}

impl Expr {
    fn eval(&self, vars: &[String], val: &[i64]) -> bool {
        match self {
            Expr::Const(b) => *b,
            Expr::Cmp(v, op, k) => {
                let i = vars.iter().position(|x| x == v).expect("known variable");
                match op.as_str() {
                    "=" => val[i] == *k,
                    ">=" => val[i] >= *k,
                    "<=" => val[i] <= *k,
                    _ => panic!("operator {op}"),
                }
            }
            Expr::And(es) => es.iter().all(|e| e.eval(vars, val)),
            Expr::Or(es) => es.iter().any(|e| e.eval(vars, val)),
        }
    }
}

/// Recursive descent over `|`, `&`, parentheses, `v=k`, `v>=k`, `v<=k`, true/false.
fn parse_expr(text: &str) -> Expr {
    let toks: Vec<String> = tokenize(text);
    let mut pos = 0;
    let e = parse_or(&toks, &mut pos);
    assert_eq!(pos, toks.len(), "trailing tokens in {text}");
    e
}

fn tokenize(text: &str) -> Vec<String> {
    let mut toks = Vec::new();
    let cs: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < cs.len() {
        let c = cs[i];
        if c.is_whitespace() {
            i += 1;
        } else if "()|&=".contains(c) {
            toks.push(c.to_string());
            i += 1;
        } else if c == '>' || c == '<' {
            assert_eq!(cs[i + 1], '=');
            toks.push(format!("{c}="));
            i += 2;
        } else {
            let start = i;
            while i < cs.len() && (cs[i].is_ascii_alphanumeric() || cs[i] == '_' || cs[i] == '-') {
                i += 1;
            }
            assert!(i > start, "unexpected {c} in {text}");
            toks.push(cs[start..i].iter().collect());
        }
    }
    toks
}

fn parse_or(t: &[String], p: &mut usize) -> Expr {
    let mut v = vec![parse_and(t, p)];
    while *p < t.len() && t[*p] == "|" {
        *p += 1;
        v.push(parse_and(t, p));
    }
    if v.len() == 1 {
        v.pop().unwrap()
    } else {
        Expr::Or(v)
    }
}

fn parse_and(t: &[String], p: &mut usize) -> Expr {
    let mut v = vec![parse_atom(t, p)];
    while *p < t.len() && t[*p] == "&" {
        *p += 1;
        v.push(parse_atom(t, p));
    }
    if v.len() == 1 {
        v.pop().unwrap()
    } else {
        Expr::And(v)
    }
}

fn parse_atom(t: &[String], p: &mut usize) -> Expr {
    let tok = &t[*p];
    *p += 1;
    match tok.as_str() {
        "(" => {
            let e = parse_or(t, p);
            assert_eq!(t[*p], ")");
            *p += 1;
            e
        }
        "true" => Expr::Const(true),
        "false" => Expr::Const(false),
        var => {
            let op = t[*p].clone();
            let k: i64 = t[*p + 1].parse().expect("integer");
            *p += 2;
            Expr::Cmp(var.to_string(), op, k)
        }
    }
}

fn guard_valuation(vars: &[String], guard: &str) -> Vec<i64> {
    let mut val = vec![i64::MIN; vars.len()];
    for part in guard.split(" & ") {
        let (v, k) = part.trim().split_once('=').expect("v=k");
        let i = vars.iter().position(|x| x == v).expect("variable");
        val[i] = k.parse().expect("integer");
    }
    assert!(
        val.iter().all(|&x| x != i64::MIN),
        "guard {guard} names every variable"
    );
    val
}

fn read_prism(text: &str) -> Prism {
    let mut m = Prism::default();
    // Join multi-line label/init bodies into statements.
    let lines: Vec<&str> = text
        .lines()
        .map(|l| l.split("//").next().unwrap())
        .filter(|l| !l.trim().is_empty())
        .collect();
    let mut i = 0;
    let mut reward: Option<String> = None;
    let names = |m: &Prism| m.vars.iter().map(|v| v.0.clone()).collect::<Vec<_>>();
    while i < lines.len() {
        let l = lines[i].trim();
        i += 1;
        if l == "mdp" || l == "dtmc" {
            m.kind = l.to_string();
        } else if l.starts_with("module ") || l == "endmodule" {
        } else if l == "init" {
            let mut body = String::new();
            while lines[i].trim() != "endinit" {
                body.push_str(lines[i]);
                i += 1;
            }
            i += 1;
            m.init = Some(parse_expr(&body));
        } else if let Some(rest) = l.strip_prefix("label \"") {
            let (name, after) = rest.split_once('"').unwrap();
            let mut body = after.trim().trim_start_matches('=').to_string();
            while !body.trim_end().ends_with(';') {
                body.push_str(lines[i]);
                i += 1;
            }
            let body = body.trim().trim_end_matches(';');
            m.labels.insert(name.to_string(), parse_expr(body));
        } else if let Some(rest) = l.strip_prefix("rewards \"") {
            let name = rest.trim_end_matches('"').to_string();
            m.rewards.insert(name.clone(), Vec::new());
            reward = Some(name);
        } else if l == "endrewards" {
            reward = None;
        } else if let Some(r) = &reward {
            let body = l.trim_end_matches(';');
            let (lhs, v) = body.rsplit_once(" : ").expect("guard : value");
            let (act, guard) = if let Some(rest) = lhs.strip_prefix('[') {
                let (a, g) = rest.split_once("] ").unwrap();
                (a.to_string(), g)
            } else {
                (String::new(), lhs)
            };
            let val = guard_valuation(&names(&m), guard);
            m.rewards
                .get_mut(r)
                .unwrap()
                .push((act, val, v.parse().unwrap()));
        } else if l.starts_with('[') {
            let body = l.trim_end_matches(';');
            let (lhs, rhs) = body.split_once(" -> ").expect("command");
            let (act, guard) = lhs[1..].split_once("] ").unwrap();
            let vars = names(&m);
            let src = guard_valuation(&vars, guard);
            let mut succ = Vec::new();
            for part in rhs.split(" + ") {
                let (p, upd) = part.split_once(':').unwrap();
                let mut val = src.clone();
                for u in upd.split('&') {
                    let u = u.trim().trim_start_matches('(').trim_end_matches(')');
                    let (v, k) = u.split_once("'=").unwrap();
                    let idx = vars.iter().position(|x| x == v).unwrap();
                    val[idx] = k.parse().unwrap();
                }
                succ.push((p.parse::<f64>().unwrap(), val));
            }
            m.commands.push((act.to_string(), src, succ));
        } else if let Some((name, decl)) = l.split_once(" : [") {
            let (range, rest) = decl.split_once(']').unwrap();
            let (lo, hi) = range.split_once("..").unwrap();
            let init = rest
                .trim()
                .trim_end_matches(';')
                .strip_prefix("init ")
                .map(|k| k.trim().parse().unwrap());
            m.vars.push((
                name.trim().to_string(),
                lo.parse().unwrap(),
                hi.parse().unwrap(),
                init,
            ));
        } else {
            panic!("unexpected PRISM line: {l}");
        }
    }
    m
}

// ---------------------------------------------------------------------------------
// A reader for the explicit files.

struct Explicit {
    /// (src, local choice, dst, prob, action)
    rows: Vec<(usize, usize, usize, f64, String)>,
    header: Vec<usize>,
    sta_vars: Vec<String>,
    sta: Vec<Vec<i64>>,
    lab_names: Vec<String>,
    lab: BTreeMap<usize, BTreeSet<String>>,
}

fn read_explicit(tra: &str, lab: &str, sta: &str, mdp: bool) -> Explicit {
    let mut lines = tra.lines();
    let header: Vec<usize> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let rows = lines
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            if mdp {
                (
                    f[0].parse().unwrap(),
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                    f[3].parse().unwrap(),
                    f[4].to_string(),
                )
            } else {
                (
                    f[0].parse().unwrap(),
                    0,
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                    String::new(),
                )
            }
        })
        .collect();
    let mut sl = sta.lines();
    let sta_vars = sl
        .next()
        .unwrap()
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(String::from)
        .collect();
    let sta = sl
        .enumerate()
        .map(|(i, l)| {
            let (idx, vals) = l.split_once(':').unwrap();
            assert_eq!(idx.parse::<usize>().unwrap(), i);
            vals.trim_matches(|c| c == '(' || c == ')')
                .split(',')
                .map(|x| x.parse().unwrap())
                .collect()
        })
        .collect();
    let mut ll = lab.lines();
    let lab_names: Vec<String> = ll
        .next()
        .unwrap()
        .split_whitespace()
        .enumerate()
        .map(|(i, d)| {
            let (k, n) = d.split_once('=').unwrap();
            assert_eq!(k.parse::<usize>().unwrap(), i);
            n.trim_matches('"').to_string()
        })
        .collect();
    let mut labm = BTreeMap::new();
    for l in ll {
        let (s, ids) = l.split_once(':').unwrap();
        let set = ids
            .split_whitespace()
            .map(|i| lab_names[i.parse::<usize>().unwrap()].clone())
            .collect();
        labm.insert(s.parse().unwrap(), set);
    }
    Explicit {
        rows,
        header,
        sta_vars,
        sta,
        lab_names,
        lab: labm,
    }
}

// ---------------------------------------------------------------------------------
// Models

/// A small random SMDP (local generator: exponential dwell times with known means).
fn random_model(rng: &mut ChaCha8Rng, name: &str) -> Smdp {
    let n = rng.random_range(1..=7usize);
    let na = rng.random_range(1..=3usize);
    let props = ["p0", "p1", "init"];
    let mut choices = Vec::new();
    let mut labels = Vec::new();
    for _ in 0..n {
        let mut cs = Vec::new();
        for a in 0..na {
            if a > 0 && rng.random_bool(0.3) {
                continue;
            }
            let k = rng.random_range(1..=n.min(3));
            let mut targets: Vec<u32> = (0..n as u32).collect();
            for i in 0..k {
                let j = rng.random_range(i..n);
                targets.swap(i, j);
            }
            let mut targets = targets[..k].to_vec();
            targets.sort();
            let w: Vec<f64> = (0..k).map(|_| rng.random_range(0.05..1.0)).collect();
            let total: f64 = w.iter().sum();
            let outcomes = targets
                .iter()
                .zip(&w)
                .map(|(&t, &x)| Outcome {
                    target: StateId(t),
                    prob: x / total,
                    dwell: Dwell::Exponential {
                        mean: rng.random_range(0.5..10.0),
                    },
                })
                .collect();
            cs.push(Choice {
                action: ActionId(a as u32),
                outcomes,
            });
        }
        choices.push(cs);
        let mut l: Vec<String> = props
            .iter()
            .filter(|_| rng.random_bool(0.4))
            .map(|s| s.to_string())
            .collect();
        l.sort();
        labels.push(l);
    }
    Smdp {
        name: name.to_string(),
        states: (0..n).map(|i| format!("st {i}")).collect(),
        actions: ["go", "go-left", "max"][..na]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        labels,
        choices,
        initial_states: vec![StateId(rng.random_range(0..n as u32))],
        empty_labels: Vec::new(),
        spec: None,
        grid: None,
    }
}

fn exp_mean(d: &Dwell) -> f64 {
    match d {
        Dwell::Exponential { mean } => *mean,
        _ => panic!("local generator uses exponential dwell only"),
    }
}

/// The model's transitions as (src, action name, dst) → prob.
fn model_transitions(m: &Smdp) -> BTreeMap<(usize, String, usize), f64> {
    let mut t = BTreeMap::new();
    for (s, cs) in m.choices.iter().enumerate() {
        for c in cs {
            for o in &c.outcomes {
                t.insert(
                    (
                        s,
                        m.actions[c.action.0 as usize].clone(),
                        o.target.0 as usize,
                    ),
                    o.prob,
                );
            }
        }
    }
    t
}

/// The valuation each model state must get, derived here from the state names: a grid
/// model's `(x,y)` cells are `x`, `y`; any other model's states are `s` = index.
struct Naming {
    vars: Vec<String>,
    vals: Vec<Vec<i64>>,
    index: std::collections::HashMap<Vec<i64>, usize>,
}

fn naming(m: &Smdp) -> Naming {
    let cell = |n: &str| -> Option<Vec<i64>> {
        let (x, y) = n.strip_prefix('(')?.strip_suffix(')')?.split_once(',')?;
        Some(vec![x.parse().ok()?, y.parse().ok()?])
    };
    let grid: Option<Vec<Vec<i64>>> = m
        .grid
        .as_ref()
        .and_then(|_| m.states.iter().map(|n| cell(n)).collect());
    let (vars, vals) = match grid {
        Some(v) => (vec!["x".to_string(), "y".to_string()], v),
        None => (
            vec!["s".to_string()],
            (0..m.num_states() as i64).map(|i| vec![i]).collect(),
        ),
    };
    let index = vals
        .iter()
        .cloned()
        .enumerate()
        .map(|(i, v)| (v, i))
        .collect();
    Naming { vars, vals, index }
}

fn check_base_export(m: &Smdp) {
    let nm = naming(m);
    let state_of_valuation = |vars: &[String], val: &[i64]| -> usize {
        assert_eq!(vars, nm.vars.as_slice());
        nm.index[val]
    };
    let dwell = expected_choice_rewards(m, "dwell", |o| o.dwell.mean());
    let e = kobuchi::export::mdp::from_smdp(m, std::slice::from_ref(&dwell));
    let want = model_transitions(m);
    // Action names may be made PRISM-safe: map them back by position.
    let safe = kobuchi::smdp::names::action_names(&m.actions);
    let unsafe_name = |a: &str| m.actions[safe.iter().position(|x| x == a).unwrap()].clone();

    // PRISM language.
    let text = to_prism(&e);
    let p = read_prism(&text);
    assert_eq!(p.kind, "mdp");
    let vars: Vec<String> = p.vars.iter().map(|v| v.0.clone()).collect();
    let init: Vec<i64> = p.vars.iter().map(|v| v.3.unwrap()).collect();
    assert_eq!(state_of_valuation(&vars, &init), m.initial().0 as usize);
    let mut got = BTreeMap::new();
    for (a, src, succ) in &p.commands {
        let s = state_of_valuation(&vars, src);
        let mut total = 0.0;
        for (prob, dst) in succ {
            let d = state_of_valuation(&vars, dst);
            let key = (s, unsafe_name(a), d);
            assert_eq!(
                want.get(&key),
                Some(prob),
                "exported {key:?} is in the model"
            );
            assert!(got.insert(key, *prob).is_none(), "exported once");
            total += prob;
        }
        assert!((total - 1.0).abs() < 1e-9);
    }
    assert_eq!(got, want, "every model transition is exported");
    // Labels: each proposition's label holds exactly where the model has it.
    for prop in m.propositions() {
        let name = kobuchi::smdp::names::label_name(&prop);
        let expr = &p.labels[&name];
        for s in 0..m.num_states() {
            assert_eq!(
                expr.eval(&vars, &nm.vals[s]),
                m.labels[s].contains(&prop),
                "label {prop} at state {s}"
            );
        }
    }
    // Dwell reward: Σ T · mean, computed here from the generator's parameters.
    let mut rew = BTreeMap::new();
    // (Means from Dwell::mean; for the local generator's exponentials that is the
    // parameter, checked in base_model_round_trips_random through exp_mean.)
    for (a, val, v) in &p.rewards["dwell"] {
        rew.insert((state_of_valuation(&vars, val), unsafe_name(a)), *v);
    }
    for (s, cs) in m.choices.iter().enumerate() {
        for c in cs {
            let want: f64 = c.outcomes.iter().map(|o| o.prob * o.dwell.mean()).sum();
            let got = rew
                .get(&(s, m.actions[c.action.0 as usize].clone()))
                .copied()
                .unwrap_or(0.0);
            assert!((got - want).abs() <= 1e-12 * want.max(1.0));
        }
    }

    // Explicit files.
    let files = to_explicit(&e).unwrap();
    let file = |ext: &str| files.iter().find(|(x, _)| x == ext).unwrap().1.as_str();
    let x = read_explicit(file("tra"), file("lab"), file("sta"), true);
    let nchoices: usize = m.choices.iter().map(Vec::len).sum();
    assert_eq!(x.header, vec![m.num_states(), nchoices, want.len()]);
    assert_eq!(x.sta_vars, nm.vars);
    let mut got = BTreeMap::new();
    let mut local_action = BTreeMap::new();
    for (s, c, d, prob, a) in &x.rows {
        let s = state_of_valuation(&x.sta_vars, &x.sta[*s]);
        let d = state_of_valuation(&x.sta_vars, &x.sta[*d]);
        let key = (s, unsafe_name(a), d);
        assert_eq!(want.get(&key), Some(prob));
        got.insert(key, *prob);
        // One action per (state, local choice).
        let prev = local_action.insert((s, *c), a.clone());
        assert!(prev.is_none() || prev.as_ref() == Some(a));
    }
    assert_eq!(got, want);
    assert_eq!(
        &x.lab_names[..2],
        &["init".to_string(), "deadlock".to_string()]
    );
    for s in 0..m.num_states() {
        let mut expect: BTreeSet<String> = m.labels[s]
            .iter()
            .map(|l| kobuchi::smdp::names::label_name(l))
            .collect();
        if s == m.initial().0 as usize {
            expect.insert("init".into());
        }
        assert_eq!(x.lab.get(&s).cloned().unwrap_or_default(), expect);
    }

    // DOT: one edge per transition, stable.
    let dot = to_dot(&e, &m.name);
    let edges = dot.lines().filter(|l| l.contains("-> s")).count();
    assert_eq!(edges, want.len() + e.initial.len());
    assert_eq!(dot, to_dot(&e, &m.name));
}

/// `smdp::random::random_smdp` models (every dwell family; means via `Dwell::mean`).
#[test]
fn base_model_round_trips_random_smdp() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7261_6e64);
    for _ in 0..200 {
        let n = rng.random_range(1..=12usize);
        let na = rng.random_range(1..=4usize);
        let m = kobuchi::smdp::random::random_smdp(&mut rng, n, na, 3);
        check_base_export(&m);
    }
}

#[test]
fn base_model_round_trips_random() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x6b6f_6275);
    for i in 0..300 {
        let m = random_model(&mut rng, &format!("random{i}"));
        check_base_export(&m);
    }
}

// ---------------------------------------------------------------------------------
// One small golden (reviewed by hand): a three-state machine.

fn toy() -> Smdp {
    let o = |t: u32, prob: f64, mean: f64| Outcome {
        target: StateId(t),
        prob,
        dwell: Dwell::Exponential { mean },
    };
    Smdp {
        name: "toy".into(),
        states: vec!["idle".into(), "busy".into(), "broken".into()],
        actions: vec!["work".into(), "repair".into()],
        labels: vec![vec!["ok".into()], vec!["ok".into(), "paid".into()], vec![]],
        choices: vec![
            vec![Choice {
                action: ActionId(0),
                outcomes: vec![o(1, 0.9, 2.0), o(2, 0.1, 4.0)],
            }],
            vec![Choice {
                action: ActionId(0),
                outcomes: vec![o(0, 0.75, 1.0), o(2, 0.25, 3.0)],
            }],
            vec![
                Choice {
                    action: ActionId(0),
                    outcomes: vec![o(2, 1.0, 0.5)],
                },
                Choice {
                    action: ActionId(1),
                    outcomes: vec![o(0, 1.0, 10.0)],
                },
            ],
        ],
        initial_states: vec![StateId(0)],
        empty_labels: Vec::new(),
        spec: None,
        grid: None,
    }
}

#[test]
fn toy_golden() {
    let m = toy();
    check_base_export(&m);
    let dwell = expected_choice_rewards(&m, "dwell", |o| exp_mean(&o.dwell));
    let e = kobuchi::export::mdp::from_smdp(&m, &[dwell]);
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(concat!(env!("CARGO_MANIFEST_DIR"), "/golden/export"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        insta::assert_snapshot!("toy_prism", to_prism(&e));
        let files = to_explicit(&e).unwrap();
        let mut all = String::new();
        for (ext, text) in &files {
            all.push_str(&format!("==> toy.{ext} <==\n{text}"));
        }
        insta::assert_snapshot!("toy_explicit", all);
        insta::assert_snapshot!("toy_dot", to_dot(&e, "toy"));
    });
}

// ---------------------------------------------------------------------------------
// Products and induced chains: every exported (s,q) -a-> (s',q') must be a model
// transition s -a-> s' with the same probability and q' = δ(q, L(s')).

use fixedbitset::FixedBitSet;
use kobuchi::automata::dkcba::Dkcba;
use kobuchi::automata::{AutState, Cube, Guard};
use kobuchi::export::mdp::Start;
use kobuchi::product::Product;

/// A random deterministic complete automaton over `aps` (one guard per letter) whose
/// last state is a rejecting sink.
fn random_automaton(rng: &mut ChaCha8Rng, aps: &[&str]) -> Dkcba {
    let n = rng.random_range(2..=4u32);
    let sink = n - 1;
    let letters = 1u64 << aps.len();
    let all = letters - 1;
    let edges = (0..n)
        .map(|q| {
            (0..letters)
                .map(|l| {
                    let t = if q == sink {
                        sink
                    } else {
                        rng.random_range(0..n)
                    };
                    (
                        Guard::cube(Cube {
                            pos: l,
                            neg: all & !l,
                        }),
                        AutState(t),
                    )
                })
                .collect()
        })
        .collect();
    Dkcba {
        aps: aps.iter().map(|s| s.to_string()).collect(),
        k: 1,
        initial: AutState(0),
        sink: AutState(sink),
        edges,
        names: (0..n).map(|q| format!("F{q}")).collect(),
    }
}

fn letter(m: &Smdp, d: &Dkcba, s: usize) -> u64 {
    d.aps
        .iter()
        .enumerate()
        .filter(|(_, a)| m.labels[s].contains(a))
        .fold(0, |acc, (i, _)| acc | 1 << i)
}

/// The reachable product, built here by breadth-first search (test-local builder).
fn local_product(m: &Smdp, d: &Dkcba) -> Product {
    let nq = d.num_states() as u32;
    let mut index = std::collections::HashMap::new();
    let mut states: Vec<(u32, u32)> = Vec::new();
    let init = (
        m.initial().0,
        d.step(d.initial, letter(m, d, m.initial().0 as usize)).0,
    );
    index.insert(init, 0u32);
    states.push(init);
    let mut p = Product {
        num_aut_states: nq,
        aut_sink: d.sink.0,
        model_state: vec![].into(),
        aut_state: vec![].into(),
        initial_states: vec![ProdState(0)],
        choice_start: vec![0],
        choice_action: vec![].into(),
        choice_model: vec![].into(),
        succ_start: vec![0],
        succ_target: vec![],
        succ_prob: Default::default(),
    };
    let mut i = 0;
    while i < states.len() {
        let (s, q) = states[i];
        p.model_state.push(s);
        p.aut_state.push(q);
        for (ci, c) in m.choices[s as usize].iter().enumerate() {
            p.choice_action.push(c.action);
            p.choice_model.push(ci as u32);
            for o in &c.outcomes {
                let t = o.target.0;
                let key = (t, d.step(AutState(q), letter(m, d, t as usize)).0);
                let next = states.len() as u32;
                let id = *index.entry(key).or_insert_with(|| {
                    states.push(key);
                    next
                });
                p.succ_target.push(ProdState(id));
                p.succ_prob.push(o.prob);
            }
            p.succ_start.push(p.succ_target.len() as u32);
        }
        p.choice_start.push(p.choice_action.len() as u32);
        i += 1;
    }
    p
}

/// Checks a PRISM export of a product or induced chain against the model and the
/// automaton directly; `policy` = Some(π) for an induced chain. Returns the number
/// of exported states.
fn check_product_export(
    m: &Smdp,
    d: &Dkcba,
    p: &Product,
    win: &FixedBitSet,
    policy: Option<&[Option<ProdChoice>]>,
    text: &str,
) -> usize {
    let want = model_transitions(m);
    let safe = kobuchi::smdp::names::action_names(&m.actions);
    let unsafe_name = |a: &str| m.actions[safe.iter().position(|x| x == a).unwrap()].clone();
    let r = read_prism(text);
    assert_eq!(r.kind, if policy.is_some() { "dtmc" } else { "mdp" });
    let vars: Vec<String> = r.vars.iter().map(|v| v.0.clone()).collect();
    let nm = naming(m);
    let k = nm.vars.len();
    assert_eq!(&vars[..k], nm.vars.as_slice());
    assert_eq!(vars[k], "q");
    let split = |v: &[i64]| (nm.index[&v[..k]] as i64, v[k]);
    // Product states by (s, q).
    let by_pair: std::collections::HashMap<(i64, i64), usize> = (0..p.num_states())
        .map(|i| {
            (
                (
                    p.model_state[ProdState::new(i)] as i64,
                    p.aut_state[ProdState::new(i)] as i64,
                ),
                i,
            )
        })
        .collect();
    let mut seen = BTreeSet::new();
    let mut actions_of: BTreeMap<(i64, i64), Vec<String>> = BTreeMap::new();
    for (a, src, succ) in &r.commands {
        let (s, q) = split(src);
        actions_of.entry((s, q)).or_default().push(unsafe_name(a));
        seen.insert((s, q));
        let mut total = 0.0;
        for (prob, dst) in succ {
            let (t, q2) = split(dst);
            let key = (s as usize, unsafe_name(a), t as usize);
            assert_eq!(want.get(&key), Some(prob), "model has {key:?}");
            assert_eq!(
                q2,
                i64::from(d.step(AutState(q as u32), letter(m, d, t as usize)).0),
                "q' = δ(q, L(s'))"
            );
            total += prob;
        }
        assert!((total - 1.0).abs() < 1e-9);
    }
    for (&(s, q), acts) in &actions_of {
        let i = by_pair[&(s, q)];
        match policy {
            None => {
                // All the product state's choices, once each.
                let mut all: Vec<String> = p
                    .choices(ProdState(i as u32))
                    .map(|c| m.actions[p.choice_action[c].0 as usize].clone())
                    .collect();
                all.sort();
                let mut got = acts.clone();
                got.sort();
                assert_eq!(got, all);
            }
            Some(pi) => {
                assert_eq!(acts.len(), 1, "one choice per state in the induced chain");
                let c = pi[i]
                    .map(|c| c.index())
                    .unwrap_or(p.choices(ProdState(i as u32)).first().index());
                assert_eq!(
                    acts[0],
                    m.actions[p.choice_action[ProdChoice::new(c)].0 as usize]
                );
            }
        }
    }
    // Labels acc / win / propositions, at every exported state.
    for &(s, q) in &seen {
        let i = by_pair[&(s, q)];
        let mut val = nm.vals[s as usize].clone();
        val.push(q);
        assert_eq!(r.labels["acc"].eval(&vars, &val), q as u32 == d.sink.0);
        assert_eq!(r.labels["win"].eval(&vars, &val), win.contains(i));
        for prop in m.propositions() {
            let name = kobuchi::smdp::names::label_name(&prop);
            assert_eq!(
                r.labels[&name].eval(&vars, &val),
                m.labels[s as usize].contains(&prop)
            );
        }
    }
    // The product's initial state is the one initial state.
    let init: Vec<i64> = r.vars.iter().map(|v| v.3.unwrap()).collect();
    assert_eq!(
        split(&init),
        (
            p.model_state[ProdState::new(p.initial().index())] as i64,
            p.aut_state[ProdState::new(p.initial().index())] as i64
        )
    );
    seen.len()
}

#[test]
fn product_and_induced_round_trip_random() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7072_6f64);
    for i in 0..200 {
        let mut m = random_model(&mut rng, &format!("random{i}"));
        // The automaton reads p0, p1 and one proposition no state has.
        m.labels.iter_mut().for_each(|l| l.retain(|x| x != "init"));
        let d = random_automaton(&mut rng, &["p0", "p1", "never"]);
        let p = local_product(&m, &d);
        let mut win = FixedBitSet::with_capacity(p.num_states());
        for s in 0..p.num_states() {
            if !p.is_rejecting(ProdState(s as u32)) && rng.random_bool(0.5) {
                win.insert(s);
            }
        }
        let risk = kobuchi::export::mdp::lift_rewards(
            &m,
            &p,
            &expected_choice_rewards(&m, "risk", |o| exp_mean(&o.dwell) * 2.0),
        );
        let e = kobuchi::export::mdp::from_product(
            &m,
            &p,
            &d.names,
            Some(&win),
            std::slice::from_ref(&risk),
            Start::Initial,
        );
        let n = check_product_export(&m, &d, &p, &win, None, &to_prism(&e));
        assert_eq!(n, p.num_states());
        let policy: Vec<Option<ProdChoice>> = p
            .states()
            .map(|s| {
                let cs = p.choices(s);
                (rng.random_bool(0.9)).then(|| ProdChoice(rng.random_range(cs.raw())))
            })
            .collect();
        let e = kobuchi::export::mdp::induced(
            &m,
            &p,
            &d.names,
            Some(&win),
            &ProductPolicy::from_deterministic(&policy),
            std::slice::from_ref(&risk),
            Start::Initial,
        );
        let text = to_prism(&e);
        let n = check_product_export(&m, &d, &p, &win, Some(&policy), &text);
        assert_eq!(n, e.num_states as usize);
        // Rewards of the chain: the chosen choice's expected risk.
        let r = read_prism(&text);
        for (_, val, v) in &r.rewards["risk"] {
            let (s, q) = (val[0] as u32, val[1] as u32);
            let i = (0..p.num_states())
                .find(|&i| {
                    p.model_state[ProdState::new(i)] == s && p.aut_state[ProdState::new(i)] == q
                })
                .unwrap();
            let c = policy[i]
                .map(|c| c.index())
                .unwrap_or(p.choices(ProdState(i as u32)).first().index());
            let ch = &m.choices[s as usize][p.choice_model[ProdChoice::new(c)] as usize];
            let want: f64 = ch
                .outcomes
                .iter()
                .map(|o| o.prob * 2.0 * exp_mean(&o.dwell))
                .sum();
            assert!((v - want).abs() <= 1e-12 * want.max(1.0));
        }
    }
}

/// The models in `models/`: base model, reachable and full product (built by
/// `product::build`), and π*'s chain, all checked against the model and automaton.
#[test]
fn models_round_trip() {
    use kobuchi::exact::analysis::{Params, ProductKind, analyse};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 3);
    for f in &files {
        let m = kobuchi::smdp::parse::load(f).expect("model loads");
        check_base_export(&m);
        if m.num_states() > 1000 {
            continue; // robot100: the base model only
        }
        let spec = m.spec.clone().expect("models carry a spec");
        let phi = kobuchi::ltl::parse::parse(&spec.formula).unwrap();
        let d = kobuchi::automata::pipeline::translate(&phi, spec.k)
            .expect("translates")
            .dkcba;
        for kind in [ProductKind::Reachable, ProductKind::Full] {
            let params = Params {
                risk: spec.risk,
                gamma_r: spec.gamma_r,
                eps_prob: 1e-9,
                eps_risk: 1e-9,
                eps_eval_risk: kobuchi::problem::settings::EPS_EVAL_RISK,
                kind,
            };
            let a = analyse(&m, &d, &params);
            let w = &a.winning.states;
            let e = kobuchi::export::mdp::from_product(
                &m,
                &a.product,
                &d.names,
                Some(w),
                &[],
                Start::Initial,
            );
            let n = check_product_export(&m, &d, &a.product, w, None, &to_prism(&e));
            assert_eq!(
                n,
                a.product.num_states(),
                "{}: every product state exported",
                m.name
            );
            let e = kobuchi::export::mdp::induced(
                &m,
                &a.product,
                &d.names,
                Some(w),
                &a.policy,
                &[],
                Start::Initial,
            );
            check_product_export(
                &m,
                &d,
                &a.product,
                w,
                Some(&a.policy.to_deterministic()),
                &to_prism(&e),
            );
        }
    }
}

// ---------------------------------------------------------------------------------
// The command line, end to end.

fn kobuchi(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_kobuchi"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run kobuchi")
}

#[test]
fn cli_writes_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("r5");
    let stem_s = stem.display().to_string();
    let o = kobuchi(&[
        "export",
        "models/robot5.toml",
        "--to",
        "explicit",
        "-o",
        &format!("{stem_s}.tra"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for ext in ["tra", "lab", "sta", "dwell.trew", "risk.trew"] {
        assert!(
            dir.path().join(format!("r5.{ext}")).exists(),
            "r5.{ext} written"
        );
    }
    let tra = std::fs::read_to_string(format!("{stem_s}.tra")).unwrap();
    let lab = std::fs::read_to_string(format!("{stem_s}.lab")).unwrap();
    let sta = std::fs::read_to_string(format!("{stem_s}.sta")).unwrap();
    let x = read_explicit(&tra, &lab, &sta, true);
    let m = kobuchi::smdp::parse::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/robot5.toml"
    )))
    .unwrap();
    assert_eq!(x.header, vec![25, 100, model_transitions(&m).len()]);

    // Standard output: the explicit files one after another, with headers.
    let o = kobuchi(&["export", "models/queue.toml", "--to", "explicit", "-o", "-"]);
    let out = String::from_utf8(o.stdout).unwrap();
    for h in [
        "==> queue.tra <==",
        "==> queue.lab <==",
        "==> queue.sta <==",
    ] {
        assert!(out.contains(h), "{h} in {out}");
    }

    // Product and chain in the PRISM language and DOT; deterministic output.
    for extra in [
        &["--what", "product", "--product", "reachable"][..],
        &["--what", "chain"][..],
        &["--what", "product", "--full"][..],
    ] {
        for to in ["prism", "dot"] {
            let mut args = vec!["export", "models/robot5.toml", "--to", to];
            args.extend_from_slice(extra);
            let a = kobuchi(&args);
            assert!(
                a.status.success(),
                "{args:?}: {}",
                String::from_utf8_lossy(&a.stderr)
            );
            assert_eq!(a.stdout, kobuchi(&args).stdout, "{args:?} is deterministic");
            let text = String::from_utf8(a.stdout).unwrap();
            if to == "prism" {
                let want = if extra.contains(&"chain") {
                    "dtmc"
                } else {
                    "mdp"
                };
                assert_eq!(read_prism(&text).kind, want);
            } else {
                assert!(text.starts_with("digraph"));
            }
        }
    }
}

#[test]
fn cli_bad_input_is_exit_2() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["export", "models/robot5.toml", "--initial", "(9,9)"],
            "(9,9)",
        ),
        (
            &[
                "export",
                "models/robot5.toml",
                "--what",
                "product",
                "--spec",
                "G F",
            ],
            "error",
        ),
        (&["export", "models/robot5.toml", "--to", "svg"], "svg"),
        (&["export", "models/robot5.toml", "--compact"], "--compact"),
    ];
    for (args, needle) in cases {
        let o = kobuchi(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // A file that cannot be written is an I/O error (exit 1), not a panic.
    let o = kobuchi(&[
        "export",
        "models/queue.toml",
        "-o",
        "/nonexistent/dir/q.prism",
    ]);
    assert_eq!(o.status.code(), Some(1));
}
