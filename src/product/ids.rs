//! Typed indices of the product: a product state ([`ProdState`]), a product choice
//! ([`ProdChoice`]), vectors indexed by them ([`StateVec`], [`ChoiceVec`]) and a set of
//! product states ([`StateSet`]). A model state is `smdp::StateId`, an automaton state
//! `automata::AutState`: the three cannot be swapped without the compiler noticing.

use crate::ids::id_type;
pub use crate::ids::{IdSet, IdVec, Idx};

id_type!(
    /// A product state: the pair (`model_state[i]`, `aut_state[i]`) of a [`super::Product`].
    ProdState
);
id_type!(
    /// A product choice (a state-action pair of a [`super::Product`]).
    ProdChoice
);

/// A value per product state.
pub type StateVec<T> = IdVec<ProdState, T>;
/// A value per product choice.
pub type ChoiceVec<T> = IdVec<ProdChoice, T>;

/// The choices of one product state: a range of [`ProdChoice`]s.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChoiceRange {
    start: u32,
    end: u32,
}

impl ChoiceRange {
    /// The choices `start..end`.
    #[inline]
    pub(crate) fn new(start: u32, end: u32) -> Self {
        ChoiceRange { start, end }
    }
    /// Whether `c` is one of these choices.
    #[inline]
    pub(crate) fn contains(&self, c: ProdChoice) -> bool {
        (self.start..self.end).contains(&c.0)
    }
    /// The first choice (whether or not the range is empty).
    #[inline]
    pub fn first(&self) -> ProdChoice {
        ProdChoice(self.start)
    }
    /// The choice numbers `start..end` as integers.
    #[inline]
    pub fn raw(&self) -> std::ops::Range<u32> {
        self.start..self.end
    }
}

impl Iterator for ChoiceRange {
    type Item = ProdChoice;
    #[inline]
    fn next(&mut self) -> Option<ProdChoice> {
        (self.start < self.end).then(|| {
            self.start += 1;
            ProdChoice(self.start - 1)
        })
    }
    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = (self.end - self.start) as usize;
        (n, Some(n))
    }
}

impl DoubleEndedIterator for ChoiceRange {
    #[inline]
    fn next_back(&mut self) -> Option<ProdChoice> {
        (self.start < self.end).then(|| {
            self.end -= 1;
            ProdChoice(self.end)
        })
    }
}

impl ExactSizeIterator for ChoiceRange {}

/// A set of product states.
pub type StateSet = IdSet<ProdState>;
/// A set of product choices.
pub type ChoiceSet = IdSet<ProdChoice>;
