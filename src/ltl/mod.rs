//! FORMULA stage: the LTL syntax tree, its printer (Spot syntax), negation normal form,
//! simplification, a parser with located diagnostics, and a direct evaluator on
//! ultimately periodic words. Depends on nothing but `diag`.

pub mod eval;
pub mod nnf;
pub mod parse;
pub mod print;
pub mod props;
pub mod random;
pub mod simplify;

/// The most atomic propositions a formula may have: a letter
/// ([`eval::Letter`]) is a `u64` bitmask.
pub const MAX_APS: usize = eval::Letter::BITS as usize;

/// Index of an atomic proposition in a [`Formula`]'s `aps` list.
pub(crate) type ApIndex = u32;

/// An LTL syntax tree over propositions numbered by [`ApIndex`].
///
/// Binary operators keep the order they were written in; `Implies(a, b)` is `a -> b`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Ltl {
    /// `true`
    True,
    /// `false`
    False,
    /// An atomic proposition.
    Ap(ApIndex),
    /// `! f`
    Not(Box<Ltl>),
    /// `f & g`
    And(Box<Ltl>, Box<Ltl>),
    /// `f | g`
    Or(Box<Ltl>, Box<Ltl>),
    /// `f -> g`
    Implies(Box<Ltl>, Box<Ltl>),
    /// `f <-> g`
    Equiv(Box<Ltl>, Box<Ltl>),
    /// `f xor g`
    Xor(Box<Ltl>, Box<Ltl>),
    /// `X f`
    Next(Box<Ltl>),
    /// `F f`
    Finally(Box<Ltl>),
    /// `G f`
    Globally(Box<Ltl>),
    /// `f U g` (strong until)
    Until(Box<Ltl>, Box<Ltl>),
    /// `f R g` (weak release: `g` holds until and including the first `f`, or forever)
    Release(Box<Ltl>, Box<Ltl>),
    /// `f W g` (weak until)
    WeakUntil(Box<Ltl>, Box<Ltl>),
    /// `f M g` (strong release)
    StrongRelease(Box<Ltl>, Box<Ltl>),
}

#[allow(missing_docs)]
impl Ltl {
    pub fn lnot(f: Ltl) -> Ltl {
        Ltl::Not(Box::new(f))
    }
    pub fn and(a: Ltl, b: Ltl) -> Ltl {
        Ltl::And(Box::new(a), Box::new(b))
    }
    pub fn or(a: Ltl, b: Ltl) -> Ltl {
        Ltl::Or(Box::new(a), Box::new(b))
    }
    pub fn implies(a: Ltl, b: Ltl) -> Ltl {
        Ltl::Implies(Box::new(a), Box::new(b))
    }
    pub fn equiv(a: Ltl, b: Ltl) -> Ltl {
        Ltl::Equiv(Box::new(a), Box::new(b))
    }
    pub fn xor(a: Ltl, b: Ltl) -> Ltl {
        Ltl::Xor(Box::new(a), Box::new(b))
    }
    pub fn next(f: Ltl) -> Ltl {
        Ltl::Next(Box::new(f))
    }
    pub fn finally(f: Ltl) -> Ltl {
        Ltl::Finally(Box::new(f))
    }
    pub fn globally(f: Ltl) -> Ltl {
        Ltl::Globally(Box::new(f))
    }
    pub fn until(a: Ltl, b: Ltl) -> Ltl {
        Ltl::Until(Box::new(a), Box::new(b))
    }
    pub fn release(a: Ltl, b: Ltl) -> Ltl {
        Ltl::Release(Box::new(a), Box::new(b))
    }
    pub fn weak_until(a: Ltl, b: Ltl) -> Ltl {
        Ltl::WeakUntil(Box::new(a), Box::new(b))
    }
    pub fn strong_release(a: Ltl, b: Ltl) -> Ltl {
        Ltl::StrongRelease(Box::new(a), Box::new(b))
    }

    /// Number of nodes of the tree.
    pub fn size(&self) -> usize {
        1 + self.children().iter().map(|c| c.size()).sum::<usize>()
    }

    /// The direct subformulas, left to right.
    pub(crate) fn children(&self) -> Vec<&Ltl> {
        use Ltl::*;
        match self {
            True | False | Ap(_) => vec![],
            Not(a) | Next(a) | Finally(a) | Globally(a) => vec![a],
            And(a, b)
            | Or(a, b)
            | Implies(a, b)
            | Equiv(a, b)
            | Xor(a, b)
            | Until(a, b)
            | Release(a, b)
            | WeakUntil(a, b)
            | StrongRelease(a, b) => vec![a, b],
        }
    }
}

/// A parsed formula: its syntax tree and the names of its atomic propositions, in order
/// of first appearance (so `Ltl::Ap(i)` is named `aps[i]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Formula {
    /// Proposition names; index = [`ApIndex`].
    pub aps: Vec<String>,
    /// The syntax tree.
    pub ltl: Ltl,
}

impl Formula {
    /// The same propositions with another tree (e.g. the negation or the NNF).
    pub fn with_ltl(&self, ltl: Ltl) -> Formula {
        Formula {
            aps: self.aps.clone(),
            ltl,
        }
    }
    /// `¬φ`, not normalised.
    pub fn negated(&self) -> Formula {
        self.with_ltl(Ltl::lnot(self.ltl.clone()))
    }
}
