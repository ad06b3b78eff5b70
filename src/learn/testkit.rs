//! Test models built by hand, independent of the model loader and the translator: the
//! robot grid of docs/semantics.md, the counting automaton of φ_ex written directly from its
//! meaning (counters since the last `a` and the last `b`), and W_p by a plain fixpoint.

use crate::automata::dkcba::Dkcba;
use crate::automata::{AutState, Cube, Guard};
use crate::smdp::{ActionId, Choice, Dwell, Outcome, Smdp, StateId};

/// The N×N robot of docs/semantics.md.
pub fn robot(n: u32) -> Smdp {
    let m = n.div_ceil(2) as i64;
    let idx = |x: u32, y: u32| (y - 1) * n + (x - 1);
    let mut states = Vec::new();
    let mut labels = Vec::new();
    let mut choices = Vec::new();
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
            if (x, y) == (m as u32, n) || (x, y) == (n, m as u32) {
                l.push("c".to_string());
            }
            labels.push(l);
            let mean = 1.0 + 10.0 * ((x as i64 - m).abs().max((y as i64 - m).abs())) as f64;
            let mut cs = Vec::new();
            // (dy, dx) pairs: UL = up/left, UR = up/right, DL = down/left, DR = down/right.
            for (ai, (vy, hx)) in [(-1i64, -1i64), (-1, 1), (1, -1), (1, 1)]
                .iter()
                .enumerate()
            {
                let vert = {
                    let ny = y as i64 + vy;
                    (1..=n as i64).contains(&ny).then(|| idx(x, ny as u32))
                };
                let horiz = {
                    let nx = x as i64 + hx;
                    (1..=n as i64).contains(&nx).then(|| idx(nx as u32, y))
                };
                let mut outs: Vec<(u32, f64)> = match (vert, horiz) {
                    (Some(a), Some(b)) => vec![(a, 0.5), (b, 0.5)],
                    (Some(a), None) | (None, Some(a)) => vec![(a, 1.0)],
                    (None, None) => vec![(idx(x, y), 1.0)],
                };
                outs.sort_by_key(|o| o.0);
                cs.push(Choice {
                    action: ActionId(ai as u32),
                    outcomes: outs
                        .into_iter()
                        .map(|(t, p)| Outcome {
                            target: StateId(t),
                            prob: p,
                            dwell: Dwell::Exponential { mean },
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
        grid: Some(crate::smdp::GridInfo {
            width: n,
            height: n,
        }),
    }
}

/// det(B,K) of φ_ex by its meaning: state (i, j) = letters since the last `a` / `b`
/// (both ≤ K), a `c` or a counter above K goes to the sink. Initial: before any letter.
pub fn counting_dkcba(k: u32) -> Dkcba {
    let side = k + 1;
    let id = |i: u32, j: u32| i * side + j;
    let sink = side * side;
    let mut edges = Vec::new();
    let mut names = Vec::new();
    for i in 0..side {
        for j in 0..side {
            names.push(format!("({i},{j})"));
            let mut e = Vec::new();
            for letter in 0u64..8 {
                let cube = Cube {
                    pos: letter,
                    neg: !letter & 7,
                };
                let (a, b, c) = (letter & 1 != 0, letter & 2 != 0, letter & 4 != 0);
                let ni = if a { 0 } else { i + 1 };
                let nj = if b { 0 } else { j + 1 };
                let t = if c || ni > k || nj > k {
                    sink
                } else {
                    id(ni, nj)
                };
                e.push((Guard::cube(cube), t));
            }
            edges.push(e);
        }
    }
    names.push("sink".into());
    edges.push(
        (0u64..8)
            .map(|l| {
                (
                    Guard::cube(Cube {
                        pos: l,
                        neg: !l & 7,
                    }),
                    sink,
                )
            })
            .collect(),
    );
    Dkcba {
        aps: ["a", "b", "c"].map(String::from).to_vec(),
        k,
        initial: AutState(id(0, 0)),
        sink: AutState(sink),
        edges: Dkcba::typed_edges(edges),
        names,
    }
}

/// W_p of the full product S × F by the greatest fixpoint, as `wp[mp][q]` with model
/// pairs in the order of `smdp.choices`.
pub fn exact_wp(smdp: &Smdp, aut: &Dkcba) -> Vec<Vec<bool>> {
    let aps = &aut.aps;
    let letter: Vec<u64> = smdp
        .labels
        .iter()
        .map(|l| crate::learn::space::letter_of_labels(aps, l))
        .collect();
    let nq = aut.num_states();
    let ns = smdp.num_states();
    let mut win = vec![vec![true; nq]; ns];
    for w in win.iter_mut() {
        w[aut.sink.index()] = false;
    }
    let pair_ok = |win: &Vec<Vec<bool>>, c: &Choice, q: usize| {
        c.outcomes.iter().all(|o| {
            let t = o.target.0 as usize;
            win[t][aut.step(AutState::new(q), letter[t]).index()]
        })
    };
    loop {
        let mut changed = false;
        for s in 0..ns {
            for q in 0..nq {
                if win[s][q] && !smdp.choices[s].iter().any(|c| pair_ok(&win, c, q)) {
                    win[s][q] = false;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut wp = Vec::new();
    for s in 0..ns {
        for c in &smdp.choices[s] {
            wp.push((0..nq).map(|q| win[s][q] && pair_ok(&win, c, q)).collect());
        }
    }
    wp
}
