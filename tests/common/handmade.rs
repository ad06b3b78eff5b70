//! Models built by hand from docs/semantics.md's text, independent of the model loader and
//! the translator, as oracles for the exact analysis tests: the robot world and
//! counter automata written from the meaning of `G F r & … & G !f`.

#![allow(dead_code)]

use kobuchi::automata::dkcba::Dkcba;
use kobuchi::automata::{AutState, Cube, Guard};
use kobuchi::smdp::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};

/// A counter automaton written from the meaning of `G F r1 & … & G !f1 & …`
/// (docs/semantics.md): one counter per recurring proposition = letters since it last held;
/// more than K in a row, or a forbidden proposition, goes to the sink.
pub fn counter_dkcba(aps: &[&str], recur: &[usize], forbid: &[usize], k: u32) -> Dkcba {
    let radix = k as usize + 1;
    let num = radix.pow(recur.len() as u32);
    let sink = num as u32;
    let nap = aps.len();
    let mut edges = Vec::new();
    let mut names = Vec::new();
    for q in 0..num {
        let counters: Vec<usize> = (0..recur.len())
            .map(|i| (q / radix.pow(i as u32)) % radix)
            .collect();
        names.push(format!("{counters:?}"));
        let mut out = Vec::new();
        for letter in 0..(1u64 << nap) {
            let cube = Guard::cube(Cube {
                pos: letter,
                neg: !letter & ((1u64 << nap) - 1),
            });
            let target = step_counters(&counters, recur, forbid, k, letter)
                .map(|c| {
                    c.iter()
                        .enumerate()
                        .map(|(i, &x)| x * radix.pow(i as u32))
                        .sum::<usize>() as u32
                })
                .unwrap_or(sink);
            out.push((cube, target));
        }
        edges.push(out);
    }
    edges.push(vec![(Guard::tt(), sink)]);
    names.push("sink".into());
    Dkcba {
        aps: aps.iter().map(|s| s.to_string()).collect(),
        k,
        initial: AutState(0),
        sink: AutState(sink),
        edges: Dkcba::typed_edges(edges),
        names,
    }
}

pub fn step_counters(
    c: &[usize],
    recur: &[usize],
    forbid: &[usize],
    k: u32,
    letter: u64,
) -> Option<Vec<usize>> {
    if forbid.iter().any(|&f| letter >> f & 1 == 1) {
        return None;
    }
    let next: Vec<usize> = recur
        .iter()
        .zip(c)
        .map(|(&r, &x)| if letter >> r & 1 == 1 { 0 } else { x + 1 })
        .collect();
    next.iter().all(|&x| x <= k as usize).then_some(next)
}

pub fn phi_ex(k: u32) -> Dkcba {
    counter_dkcba(&["a", "b", "c"], &[0, 1], &[2], k)
}

pub fn exp(mean: f64) -> Dwell {
    Dwell::Exponential { mean }
}

/// The robot world of docs/semantics.md, N×N, written from its text.
pub fn robot(n: u32) -> Smdp {
    let m = n.div_ceil(2) as i64;
    let idx = |x: u32, y: u32| (y - 1) * n + (x - 1);
    let mut states = Vec::new();
    let mut labels = Vec::new();
    let mut choices = Vec::new();
    let dirs: [((i64, i64), (i64, i64)); 4] = [
        ((0, -1), (-1, 0)), // UL: up or left
        ((0, -1), (1, 0)),  // UR
        ((0, 1), (-1, 0)),  // DL
        ((0, 1), (1, 0)),   // DR
    ];
    for y in 1..=n {
        for x in 1..=n {
            states.push(format!("({x},{y})"));
            let mut l = Vec::new();
            if (x, y) == (1, 1) {
                l.push("a".to_string());
            }
            if (x, y) == (n, 1) {
                l.push("b".to_string());
            }
            if (x as i64, y) == (m, n) || (x, y as i64) == (n, m) {
                l.push("c".to_string());
            }
            labels.push(l);
            let mean = 1.0 + 10.0 * ((x as i64 - m).abs().max((y as i64 - m).abs()) as f64);
            let mut cs = Vec::new();
            for (ai, (d1, d2)) in dirs.iter().enumerate() {
                let inside = |(dx, dy): (i64, i64)| {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    (1..=n as i64).contains(&nx) && (1..=n as i64).contains(&ny)
                };
                let go = |(dx, dy): (i64, i64)| idx((x as i64 + dx) as u32, (y as i64 + dy) as u32);
                let mut outs: Vec<(u32, f64)> = match (inside(*d1), inside(*d2)) {
                    (true, true) => vec![(go(*d1), 0.5), (go(*d2), 0.5)],
                    (true, false) => vec![(go(*d1), 1.0)],
                    (false, true) => vec![(go(*d2), 1.0)],
                    (false, false) => vec![(idx(x, y), 1.0)],
                };
                outs.sort_by_key(|o| o.0);
                cs.push(Choice {
                    action: ActionId(ai as u32),
                    outcomes: outs
                        .into_iter()
                        .map(|(t, p)| Outcome {
                            target: StateId(t),
                            prob: p,
                            dwell: exp(mean),
                        })
                        .collect(),
                });
            }
            choices.push(cs);
        }
    }
    Smdp {
        name: format!("robot{n}"),
        states,
        actions: ["UL", "UR", "DL", "DR"].map(String::from).to_vec(),
        labels,
        choices,
        initial_states: vec![StateId(idx(n, n))],
        empty_labels: Vec::new(),
        spec: None,
        grid: None,
    }
}
