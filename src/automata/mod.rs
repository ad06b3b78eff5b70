//! AUTOMATON stage: ω-automata over the alphabet 2^AP, the LTL → NBA translation of ¬φ,
//! and the K-bounded counting determinisation det(B,K) with its minimisation.
//! Depends on `ltl` only.
//!
//! Letters are `u64` bitmasks (bit i = proposition i), so at most 64 propositions;
//! edge guards are boolean functions in disjunctive normal form ([`Guard`]), never
//! enumerated letter by letter.

pub mod alphabet;
pub mod counting;
pub mod dkcba;
pub mod hoa;
pub mod ltl2nba;
pub mod minimise;
pub mod nba;
pub mod pipeline;
pub mod source;
pub mod witness;

crate::ids::id_type!(
    /// An automaton state (of a [`dkcba::Dkcba`]), typed apart from model and product states.
    AutState
);

pub use crate::ltl::eval::Letter;

/// A conjunction of literals: every bit of `pos` true and every bit of `neg` false.
/// `pos & neg == 0` for a satisfiable cube; `Cube::TRUE` has no literals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cube {
    /// Propositions that must hold.
    pub pos: u64,
    /// Propositions that must not hold.
    pub neg: u64,
}

impl Cube {
    /// The cube with no literals (matches every letter).
    pub(crate) const TRUE: Cube = Cube { pos: 0, neg: 0 };

    /// Whether `letter` satisfies the cube.
    #[inline]
    pub fn matches(self, letter: Letter) -> bool {
        letter & self.pos == self.pos && letter & self.neg == 0
    }
    /// The conjunction of two cubes, or `None` when it is unsatisfiable.
    pub fn and(self, other: Cube) -> Option<Cube> {
        let c = Cube {
            pos: self.pos | other.pos,
            neg: self.neg | other.neg,
        };
        (c.pos & c.neg == 0).then_some(c)
    }
    /// Whether every letter of `self` is a letter of `other`.
    pub fn implies(self, other: Cube) -> bool {
        self.pos & other.pos == other.pos && self.neg & other.neg == other.neg
    }
}

/// A boolean function over the propositions, as a disjunction of cubes
/// (empty = false). Not necessarily minimal.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Guard {
    /// The disjuncts.
    pub cubes: Vec<Cube>,
}

impl Guard {
    /// The constant true guard.
    pub fn tt() -> Guard {
        Guard {
            cubes: vec![Cube::TRUE],
        }
    }
    /// The constant false guard.
    pub fn ff() -> Guard {
        Guard { cubes: Vec::new() }
    }
    /// A guard of one cube.
    pub fn cube(c: Cube) -> Guard {
        Guard { cubes: vec![c] }
    }
    /// Whether `letter` satisfies the guard.
    #[inline]
    pub fn matches(&self, letter: Letter) -> bool {
        self.cubes.iter().any(|c| c.matches(letter))
    }
    /// Syntactically false (no cube).
    pub(crate) fn is_false(&self) -> bool {
        self.cubes.is_empty()
    }
    /// Contains the empty cube, hence true.
    pub(crate) fn is_true(&self) -> bool {
        self.cubes.contains(&Cube::TRUE)
    }
}
