//! The `grid` generator: the paper's robot world of any size. Owner: models.
//!
//! Cells are `(x,y)`, x = column (1 = left), y = row (1 = top); state index
//! `(y-1)*width + (x-1)`. Actions UL, UR, DL, DR move in one of two directions with
//! probability ½ each; if one direction is blocked by the wall the robot moves in the
//! other with probability 1, if both are blocked it stays (docs/semantics.md).

use super::{ActionId, Choice, Dwell, GridInfo, Outcome, RiskMeasure, Smdp, Spec, StateId};

/// The running example's formula φ_ex (docs/semantics.md).
pub const PHI_EX: &str = "G F a & G F b & G !c";

/// The four actions and their two directions (dx, dy), in [`ActionId`] order.
pub const MOVES: [(&str, [(i64, i64); 2]); 4] = [
    ("UL", [(0, -1), (-1, 0)]),
    ("UR", [(0, -1), (1, 0)]),
    ("DL", [(0, 1), (-1, 0)]),
    ("DR", [(0, 1), (1, 0)]),
];

/// Largest number of cells a grid may have (keeps a typo from allocating gigabytes).
pub const MAX_CELLS: u64 = 1_000_000;

/// How the dwell time of a move depends on the cell it leaves.
#[derive(Clone, Debug, PartialEq)]
pub enum GridDwell {
    /// Exponential with mean `base + slope·d(x,y)`.
    Exponential {
        /// Mean at the centre.
        base: f64,
        /// Growth of the mean per step of Chebyshev distance from the centre.
        slope: f64,
    },
    /// A point mass at `base + slope·d(x,y)`.
    Deterministic {
        /// Value at the centre.
        base: f64,
        /// Growth per step of Chebyshev distance from the centre.
        slope: f64,
    },
    /// The same law in every cell.
    Fixed(Dwell),
}

/// Everything that defines a grid world.
#[derive(Clone, Debug, PartialEq)]
pub struct GridSpec {
    /// Number of columns.
    pub width: u32,
    /// Number of rows.
    pub height: u32,
    /// Initial cell (x, y).
    pub initial: (u32, u32),
    /// Propositions and the cells carrying them.
    pub labels: Vec<(String, Vec<(u32, u32)>)>,
    /// Dwell law of a move as a function of the cell left.
    pub dwell: GridDwell,
}

/// The name of cell (x, y): `(x,y)`.
pub fn cell_name(x: u32, y: u32) -> String {
    format!("({x},{y})")
}

/// Reads `(x,y)` (spaces allowed around the numbers); None if malformed.
pub fn parse_cell(text: &str) -> Option<(u32, u32)> {
    let inner = text.trim().strip_prefix('(')?.strip_suffix(')')?;
    let (x, y) = inner.split_once(',')?;
    let num = |s: &str| -> Option<u32> {
        let s = s.trim();
        if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        s.parse().ok()
    };
    Some((num(x)?, num(y)?))
}

/// The centre coordinate m = ceil(n/2) of a side of length n.
pub fn centre(n: u32) -> u32 {
    n.div_ceil(2)
}

impl GridSpec {
    /// Chebyshev distance max(|x−mx|, |y−my|) of (x, y) from the centre (mx, my).
    pub fn distance(&self, x: u32, y: u32) -> u32 {
        let (mx, my) = (centre(self.width), centre(self.height));
        x.abs_diff(mx).max(y.abs_diff(my))
    }

    /// The dwell law of every move out of (x, y).
    pub fn dwell_at(&self, x: u32, y: u32) -> Dwell {
        let d = f64::from(self.distance(x, y));
        match &self.dwell {
            GridDwell::Exponential { base, slope } => Dwell::Exponential {
                mean: base + slope * d,
            },
            GridDwell::Deterministic { base, slope } => Dwell::Deterministic {
                value: base + slope * d,
            },
            GridDwell::Fixed(law) => law.clone(),
        }
    }

    /// True when (x, y) lies on the grid.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        (1..=self.width).contains(&x) && (1..=self.height).contains(&y)
    }

    /// State index of (x, y) (which must lie on the grid).
    pub fn index(&self, x: u32, y: u32) -> StateId {
        StateId((y - 1) * self.width + (x - 1))
    }

    /// The successors of (x, y) under move `dirs`, with probabilities, sorted by index.
    pub fn successors(&self, x: u32, y: u32, dirs: [(i64, i64); 2]) -> Vec<(StateId, f64)> {
        let open: Vec<(u32, u32)> = dirs
            .iter()
            .filter_map(|&(dx, dy)| {
                let (nx, ny) = (i64::from(x) + dx, i64::from(y) + dy);
                let (nx, ny) = (u32::try_from(nx).ok()?, u32::try_from(ny).ok()?);
                self.contains(nx, ny).then_some((nx, ny))
            })
            .collect();
        let mut out: Vec<(StateId, f64)> = match open.len() {
            0 => vec![(self.index(x, y), 1.0)],
            1 => vec![(self.index(open[0].0, open[0].1), 1.0)],
            _ => open
                .iter()
                .map(|&(nx, ny)| (self.index(nx, ny), 0.5))
                .collect(),
        };
        out.sort_by_key(|&(s, _)| s);
        out
    }

    /// Builds the SMDP; the caller has checked the geometry (cells on the grid,
    /// width·height ≤ [`MAX_CELLS`]) and the dwell parameters.
    pub fn build(&self, name: &str, spec: Option<Spec>) -> Smdp {
        let (w, h) = (self.width, self.height);
        let n = (w as usize) * (h as usize);
        let mut states = Vec::with_capacity(n);
        let mut labels: Vec<Vec<String>> = vec![Vec::new(); n];
        let mut choices = Vec::with_capacity(n);
        for (prop, cells) in &self.labels {
            for &(x, y) in cells {
                labels[self.index(x, y).0 as usize].push(prop.clone());
            }
        }
        for l in &mut labels {
            l.sort();
            l.dedup();
        }
        for y in 1..=h {
            for x in 1..=w {
                states.push(cell_name(x, y));
                let dwell = self.dwell_at(x, y);
                let cs: Vec<Choice> = MOVES
                    .iter()
                    .enumerate()
                    .map(|(a, (_, dirs))| Choice {
                        action: ActionId(a as u32),
                        outcomes: self
                            .successors(x, y, *dirs)
                            .into_iter()
                            .map(|(target, prob)| Outcome {
                                target,
                                prob,
                                dwell: dwell.clone(),
                            })
                            .collect(),
                    })
                    .collect();
                choices.push(cs);
            }
        }
        Smdp {
            name: name.to_string(),
            states,
            actions: MOVES.iter().map(|(a, _)| a.to_string()).collect(),
            labels,
            choices,
            initial_states: vec![self.index(self.initial.0, self.initial.1)],
            empty_labels: Vec::new(),
            spec,
            grid: Some(GridInfo {
                width: w,
                height: h,
            }),
        }
    }

    /// The running example scaled to n×n (docs/semantics.md): initial (n,n); a at (1,1);
    /// b at (n,1); c at (m,n) and (n,m), m = ceil(n/2); exponential dwell with mean
    /// 1 + 10·max(|x−m|, |y−m|).
    pub fn robot(n: u32) -> GridSpec {
        let m = centre(n);
        GridSpec {
            width: n,
            height: n,
            initial: (n, n),
            labels: vec![
                ("a".to_string(), vec![(1, 1)]),
                ("b".to_string(), vec![(n, 1)]),
                ("c".to_string(), vec![(m, n), (n, m)]),
            ],
            dwell: GridDwell::Exponential {
                base: 1.0,
                slope: 10.0,
            },
        }
    }
}

/// The running example's specification: φ_ex, K = 20, μ + σ, γ_r = 0.9.
pub fn robot_spec() -> Spec {
    Spec {
        formula: PHI_EX.to_string(),
        k: 20,
        risk: RiskMeasure::PAPER,
        gamma_r: super::risk::PAPER_GAMMA_R,
    }
}

/// The running example on an n×n grid (n ≥ 1), named `robot{n}`, with its spec; the
/// same model `models/robot{n}.toml` loads to.
pub fn robot(n: u32) -> Smdp {
    GridSpec::robot(n.max(1)).build(&format!("robot{}", n.max(1)), Some(robot_spec()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The outcome distribution of `action` at `(x,y)` as (cell name, prob), sorted.
    fn moves(m: &Smdp, x: u32, y: u32, action: &str) -> Vec<(String, f64)> {
        let s = m.state_by_name(&cell_name(x, y)).unwrap();
        let a = ActionId(m.actions.iter().position(|n| n == action).unwrap() as u32);
        let mut v: Vec<(String, f64)> = m
            .choice(s, a)
            .unwrap()
            .outcomes
            .iter()
            .map(|o| (m.states[o.target.0 as usize].clone(), o.prob))
            .collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    fn dist(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
        let mut v: Vec<(String, f64)> = pairs.iter().map(|(s, p)| (s.to_string(), *p)).collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    #[test]
    fn robot5_corners() {
        let m = robot(5);
        // (1,1) top-left: up and left blocked.
        assert_eq!(moves(&m, 1, 1, "UL"), dist(&[("(1,1)", 1.0)]));
        assert_eq!(moves(&m, 1, 1, "UR"), dist(&[("(2,1)", 1.0)]));
        assert_eq!(moves(&m, 1, 1, "DL"), dist(&[("(1,2)", 1.0)]));
        assert_eq!(
            moves(&m, 1, 1, "DR"),
            dist(&[("(1,2)", 0.5), ("(2,1)", 0.5)])
        );
        // (5,1) top-right.
        assert_eq!(moves(&m, 5, 1, "UL"), dist(&[("(4,1)", 1.0)]));
        assert_eq!(moves(&m, 5, 1, "UR"), dist(&[("(5,1)", 1.0)]));
        assert_eq!(
            moves(&m, 5, 1, "DL"),
            dist(&[("(5,2)", 0.5), ("(4,1)", 0.5)])
        );
        assert_eq!(moves(&m, 5, 1, "DR"), dist(&[("(5,2)", 1.0)]));
        // (1,5) bottom-left.
        assert_eq!(moves(&m, 1, 5, "UL"), dist(&[("(1,4)", 1.0)]));
        assert_eq!(
            moves(&m, 1, 5, "UR"),
            dist(&[("(1,4)", 0.5), ("(2,5)", 0.5)])
        );
        assert_eq!(moves(&m, 1, 5, "DL"), dist(&[("(1,5)", 1.0)]));
        assert_eq!(moves(&m, 1, 5, "DR"), dist(&[("(2,5)", 1.0)]));
        // (5,5) bottom-right, the initial state.
        assert_eq!(
            moves(&m, 5, 5, "UL"),
            dist(&[("(5,4)", 0.5), ("(4,5)", 0.5)])
        );
        assert_eq!(moves(&m, 5, 5, "UR"), dist(&[("(5,4)", 1.0)]));
        assert_eq!(moves(&m, 5, 5, "DL"), dist(&[("(4,5)", 1.0)]));
        assert_eq!(moves(&m, 5, 5, "DR"), dist(&[("(5,5)", 1.0)]));
    }

    #[test]
    fn robot5_walls_and_centre() {
        let m = robot(5);
        // Top wall (3,1): up blocked.
        assert_eq!(moves(&m, 3, 1, "UL"), dist(&[("(2,1)", 1.0)]));
        assert_eq!(moves(&m, 3, 1, "UR"), dist(&[("(4,1)", 1.0)]));
        assert_eq!(
            moves(&m, 3, 1, "DL"),
            dist(&[("(3,2)", 0.5), ("(2,1)", 0.5)])
        );
        // Left wall (1,3): left blocked.
        assert_eq!(moves(&m, 1, 3, "UL"), dist(&[("(1,2)", 1.0)]));
        assert_eq!(moves(&m, 1, 3, "DL"), dist(&[("(1,4)", 1.0)]));
        assert_eq!(
            moves(&m, 1, 3, "UR"),
            dist(&[("(1,2)", 0.5), ("(2,3)", 0.5)])
        );
        // Right wall (5,3), bottom wall (3,5).
        assert_eq!(moves(&m, 5, 3, "DR"), dist(&[("(5,4)", 1.0)]));
        assert_eq!(moves(&m, 3, 5, "DR"), dist(&[("(4,5)", 1.0)]));
        assert_eq!(moves(&m, 3, 5, "DL"), dist(&[("(2,5)", 1.0)]));
        // Centre: both directions open for every action.
        assert_eq!(
            moves(&m, 3, 3, "UL"),
            dist(&[("(3,2)", 0.5), ("(2,3)", 0.5)])
        );
        assert_eq!(
            moves(&m, 3, 3, "UR"),
            dist(&[("(3,2)", 0.5), ("(4,3)", 0.5)])
        );
        assert_eq!(
            moves(&m, 3, 3, "DL"),
            dist(&[("(3,4)", 0.5), ("(2,3)", 0.5)])
        );
        assert_eq!(
            moves(&m, 3, 3, "DR"),
            dist(&[("(3,4)", 0.5), ("(4,3)", 0.5)])
        );
    }

    #[test]
    fn robot5_labels_dwell_and_layout() {
        let m = robot(5);
        assert_eq!(m.num_states(), 25);
        assert_eq!(m.actions, ["UL", "UR", "DL", "DR"]);
        assert_eq!(m.states[m.initial().0 as usize], "(5,5)");
        for y in 1..=5u32 {
            for x in 1..=5u32 {
                let s = m.state_by_name(&cell_name(x, y)).unwrap();
                assert_eq!(s.0, (y - 1) * 5 + (x - 1));
                let want: Vec<&str> = match (x, y) {
                    (1, 1) => vec!["a"],
                    (5, 1) => vec!["b"],
                    (3, 5) | (5, 3) => vec!["c"],
                    _ => vec![],
                };
                assert_eq!(m.labels[s.0 as usize], want);
                let mean =
                    1.0 + 10.0 * f64::from((x as i32 - 3).abs().max((y as i32 - 3).abs()) as u32);
                for c in &m.choices[s.0 as usize] {
                    let total: f64 = c.outcomes.iter().map(|o| o.prob).sum();
                    assert_eq!(total, 1.0);
                    assert!(c.outcomes.windows(2).all(|w| w[0].target < w[1].target));
                    for o in &c.outcomes {
                        assert_eq!(o.dwell, Dwell::Exponential { mean });
                    }
                }
            }
        }
        let sp = m.spec.as_ref().unwrap();
        assert_eq!((sp.formula.as_str(), sp.k, sp.gamma_r), (PHI_EX, 20, 0.9));
        assert_eq!(sp.risk, RiskMeasure::MeanStd { lambda: 1.0 });
    }

    #[test]
    fn scaled_robot_positions() {
        for n in [1u32, 2, 4, 20, 21] {
            let m = robot(n);
            let m_c = n.div_ceil(2);
            assert_eq!(m.num_states(), (n * n) as usize);
            assert_eq!(m.states[m.initial().0 as usize], cell_name(n, n));
            let has = |x, y, p: &str| {
                let s = m.state_by_name(&cell_name(x, y)).unwrap();
                m.labels[s.0 as usize].iter().any(|l| l == p)
            };
            assert!(has(1, 1, "a") && has(n, 1, "b") && has(m_c, n, "c") && has(n, m_c, "c"));
            let s = m.state_by_name(&cell_name(m_c, m_c)).unwrap();
            assert_eq!(
                m.choices[s.0 as usize][0].outcomes[0].dwell,
                Dwell::Exponential { mean: 1.0 }
            );
        }
        // A 1×1 world: every action stays.
        let one = robot(1);
        for c in &one.choices[0] {
            assert_eq!(c.outcomes.len(), 1);
            assert_eq!(
                (c.outcomes[0].target, c.outcomes[0].prob),
                (StateId(0), 1.0)
            );
        }
    }

    #[test]
    fn cell_names_round_trip() {
        assert_eq!(parse_cell("(3,5)"), Some((3, 5)));
        assert_eq!(parse_cell(" ( 12 , 7 ) "), Some((12, 7)));
        for bad in ["3,5", "(3;5)", "(a,1)", "(-1,2)", "(1,)", "(1,2,3)", ""] {
            assert_eq!(parse_cell(bad), None, "{bad}");
        }
        assert_eq!(parse_cell(&cell_name(100, 1)), Some((100, 1)));
    }
}
