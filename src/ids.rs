//! Typed `u32` indices ([`Idx`], made by [`id_type!`]) and the vectors and sets they
//! index ([`IdVec`], [`IdSet`]): the one home of the index newtypes every stage uses
//! (product states and choices, automaton states, the learner's pairs, graph nodes).

use fixedbitset::FixedBitSet;
use std::marker::PhantomData;
use std::ops::{Index, IndexMut};

/// A typed `u32` index: converts to and from the position it names.
pub trait Idx: Copy {
    /// The index of position `i`.
    fn new(i: usize) -> Self;
    /// The position this index names.
    fn index(self) -> usize;
}

/// Declares a typed `u32` index `$name` (serde-transparent, `repr(transparent)`).
macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[repr(transparent)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
        #[derive(serde::Serialize, serde::Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub u32);

        impl $crate::ids::Idx for $name {
            #[inline]
            fn new(i: usize) -> Self {
                $name(i as u32)
            }
            #[inline]
            fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl $name {
            /// A slice of these indices as the raw `u32`s they wrap (no copy), e.g. for a
            /// zero-copy array handed to another language.
            #[inline]
            pub fn raw_slice(ids: &[$name]) -> &[u32] {
                // SAFETY: the type is `repr(transparent)` over `u32`, so a slice of it has
                // the layout of a slice of `u32` of the same length.
                unsafe { std::slice::from_raw_parts(ids.as_ptr().cast::<u32>(), ids.len()) }
            }
            /// The index of position `i`.
            #[inline]
            pub fn new(i: usize) -> Self {
                $name(i as u32)
            }
            /// The position this index names.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

pub(crate) use id_type;

/// A vector indexed by a typed index `I`; it derefs to its slice, so positions and
/// iteration stay available.
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct IdVec<I, T> {
    raw: Vec<T>,
    _index: PhantomData<fn(I) -> I>,
}

impl<I: Idx, T> IdVec<I, T> {
    /// `n` copies of `value`.
    pub fn filled(value: T, n: usize) -> Self
    where
        T: Clone,
    {
        vec![value; n].into()
    }
    /// An empty vector with room for `n` values.
    pub fn with_capacity(n: usize) -> Self {
        Vec::with_capacity(n).into()
    }
    /// Appends the value of the next index and returns that index.
    pub fn push(&mut self, value: T) -> I {
        self.raw.push(value);
        I::new(self.raw.len() - 1)
    }
    /// The indices in order.
    pub fn indices(&self) -> impl DoubleEndedIterator<Item = I> + ExactSizeIterator + use<I, T> {
        (0..self.raw.len()).map(I::new)
    }
    /// (index, value) pairs in order.
    pub fn iter_enumerated(&self) -> impl Iterator<Item = (I, &T)> {
        self.raw.iter().enumerate().map(|(i, v)| (I::new(i), v))
    }
    /// The value at `i`, if in range.
    pub fn get_at(&self, i: I) -> Option<&T> {
        self.raw.get(i.index())
    }
    /// The underlying vector.
    pub fn into_raw(self) -> Vec<T> {
        self.raw
    }
    /// The underlying vector, mutably (for in-place sorts and truncations).
    pub fn raw_mut(&mut self) -> &mut Vec<T> {
        &mut self.raw
    }
}

impl<I, T> From<Vec<T>> for IdVec<I, T> {
    fn from(raw: Vec<T>) -> Self {
        IdVec {
            raw,
            _index: PhantomData,
        }
    }
}

impl<I: Idx, T> FromIterator<T> for IdVec<I, T> {
    fn from_iter<It: IntoIterator<Item = T>>(iter: It) -> Self {
        iter.into_iter().collect::<Vec<T>>().into()
    }
}

impl<I, T> Default for IdVec<I, T> {
    fn default() -> Self {
        Vec::new().into()
    }
}

impl<I, T: std::fmt::Debug> std::fmt::Debug for IdVec<I, T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.raw.fmt(f)
    }
}

impl<I, T> std::ops::Deref for IdVec<I, T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        &self.raw
    }
}

impl<I, T> std::ops::DerefMut for IdVec<I, T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.raw
    }
}

impl<I: Idx, T> Index<I> for IdVec<I, T> {
    type Output = T;
    #[inline]
    fn index(&self, i: I) -> &T {
        &self.raw[i.index()]
    }
}

impl<I: Idx, T> IndexMut<I> for IdVec<I, T> {
    #[inline]
    fn index_mut(&mut self, i: I) -> &mut T {
        &mut self.raw[i.index()]
    }
}

impl<'a, I, T> IntoIterator for &'a IdVec<I, T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.raw.iter()
    }
}

impl<I, T> IntoIterator for IdVec<I, T> {
    type Item = T;
    type IntoIter = std::vec::IntoIter<T>;
    fn into_iter(self) -> Self::IntoIter {
        self.raw.into_iter()
    }
}

/// The typed indices `start..end`, in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IdRange<I> {
    start: usize,
    end: usize,
    _index: PhantomData<fn(I) -> I>,
}

impl<I: Idx> IdRange<I> {
    /// The indices `start..end`.
    #[inline]
    pub fn new(start: I, end: I) -> Self {
        IdRange {
            start: start.index(),
            end: end.index(),
            _index: PhantomData,
        }
    }
    /// The first index (whether or not the range is empty).
    #[inline]
    pub fn first(&self) -> I {
        I::new(self.start)
    }
    /// The `k`-th index of the range (`k` below its length).
    #[inline]
    pub fn nth_index(&self, k: u32) -> I {
        I::new(self.start + k as usize)
    }
}

impl<I: Idx> Iterator for IdRange<I> {
    type Item = I;
    #[inline]
    fn next(&mut self) -> Option<I> {
        (self.start < self.end).then(|| {
            self.start += 1;
            I::new(self.start - 1)
        })
    }
    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.end - self.start;
        (n, Some(n))
    }
}

impl<I: Idx> ExactSizeIterator for IdRange<I> {}

/// The indices `0..n` of a typed index.
pub fn indices<I: Idx>(n: usize) -> IdRange<I> {
    IdRange::new(I::new(0), I::new(n))
}

/// CSR offsets indexed by a typed index: the positions of group `i` are `range(i)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Offsets<I> {
    start: Vec<u32>,
    _index: PhantomData<fn(I) -> I>,
}

impl<I: Idx> Default for Offsets<I> {
    fn default() -> Self {
        Offsets::with_capacity(0)
    }
}

impl<I: Idx> Offsets<I> {
    /// No group yet, room for `n`.
    pub fn with_capacity(n: usize) -> Self {
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        Offsets {
            start,
            _index: PhantomData,
        }
    }
    /// Ends the next group at position `end` and returns its index.
    #[inline]
    pub fn close(&mut self, end: usize) -> I {
        self.start.push(end as u32);
        I::new(self.start.len() - 2)
    }
    /// The positions of group `i`.
    #[inline]
    pub fn range(&self, i: I) -> std::ops::Range<usize> {
        let i = i.index();
        self.start[i] as usize..self.start[i + 1] as usize
    }
    /// Number of groups.
    #[inline]
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }
    /// Whether there is no group.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The group indices in order.
    pub fn indices(&self) -> IdRange<I> {
        indices(self.len())
    }
    /// The end of the last group (the number of positions).
    pub fn range_end(&self) -> usize {
        self.start.last().map_or(0, |&e| e as usize)
    }
    /// The offsets of the `n` groups with `count(i)` positions each, in order.
    pub fn of_counts(counts: &[u32]) -> Self {
        let mut o = Offsets::with_capacity(counts.len());
        let mut end = 0u32;
        for &c in counts {
            end += c;
            o.start.push(end);
        }
        o
    }
}

/// Values grouped by a typed index in CSR form: the values of group `i` are `groups[i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct IdGroups<I, T> {
    offsets: Offsets<I>,
    values: Vec<T>,
}

impl<I: Idx, T> Default for IdGroups<I, T> {
    fn default() -> Self {
        IdGroups {
            offsets: Offsets::default(),
            values: Vec::new(),
        }
    }
}

impl<I: Idx, T> IdGroups<I, T> {
    /// Appends a value to the group being built (the one [`Self::close`] ends).
    #[inline]
    pub fn push(&mut self, value: T) {
        self.values.push(value);
    }
    /// Ends the group being built and returns its index.
    pub fn close(&mut self) -> I {
        self.offsets.close(self.values.len())
    }
    /// Number of groups.
    pub fn len(&self) -> usize {
        self.offsets.len()
    }
    /// Whether there is no group.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The group indices in order.
    pub fn indices(&self) -> IdRange<I> {
        self.offsets.indices()
    }
    /// The values of all groups, in group order.
    pub fn values(&self) -> &[T] {
        &self.values
    }
    /// The values of group `i`, if there is one.
    pub fn get(&self, i: I) -> Option<&[T]> {
        (i.index() < self.len()).then(|| &self[i])
    }
    /// The raw CSR: offsets (length groups + 1) and values.
    pub fn into_raw(self) -> (Vec<u32>, Vec<T>) {
        (self.offsets.start, self.values)
    }
    /// The `n` groups of the (key, value) pairs that `pairs()` yields, each group's
    /// values in the order yielded (a counting sort: `pairs` is called twice).
    pub fn from_keyed<It: Iterator<Item = (I, T)>>(n: usize, pairs: impl Fn() -> It) -> Self
    where
        T: Copy + Default,
    {
        let mut counts: IdVec<I, u32> = IdVec::filled(0, n);
        for (k, _) in pairs() {
            counts[k] += 1;
        }
        let offsets = Offsets::of_counts(&counts);
        let mut fill: IdVec<I, usize> = offsets.indices().map(|i| offsets.range(i).start).collect();
        let mut values = vec![T::default(); offsets.range_end()];
        for (k, v) in pairs() {
            values[fill[k]] = v;
            fill[k] += 1;
        }
        IdGroups { offsets, values }
    }
}

impl<I: Idx, T> Index<I> for IdGroups<I, T> {
    type Output = [T];
    #[inline]
    fn index(&self, i: I) -> &[T] {
        &self.values[self.offsets.range(i)]
    }
}

impl<I: Idx, T> IndexMut<I> for IdGroups<I, T> {
    #[inline]
    fn index_mut(&mut self, i: I) -> &mut [T] {
        let r = self.offsets.range(i);
        &mut self.values[r]
    }
}

/// A set of typed indices over a bit set.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IdSet<I> {
    bits: FixedBitSet,
    _index: PhantomData<fn(I) -> I>,
}

impl<I: Idx> IdSet<I> {
    /// The empty set over positions `0..n`.
    pub fn with_capacity(n: usize) -> Self {
        FixedBitSet::with_capacity(n).into()
    }
    /// The set of all positions `0..n`.
    pub fn full(n: usize) -> Self {
        let mut bits = FixedBitSet::with_capacity(n);
        bits.insert_range(..);
        bits.into()
    }
    /// Whether `i` is in the set.
    #[inline]
    pub fn contains(&self, i: I) -> bool {
        self.bits.contains(i.index())
    }
    /// Adds `i`.
    #[inline]
    pub fn insert(&mut self, i: I) {
        self.bits.insert(i.index());
    }
    /// Adds `i`; returns whether it was already there.
    #[inline]
    pub fn put(&mut self, i: I) -> bool {
        self.bits.put(i.index())
    }
    /// Sets whether `i` is in the set.
    #[inline]
    pub fn set(&mut self, i: I, member: bool) {
        self.bits.set(i.index(), member);
    }
    /// Removes the members of `other`.
    pub fn difference_with(&mut self, other: &IdSet<I>) {
        self.bits.difference_with(&other.bits);
    }
    /// The members in increasing order.
    pub fn iter(&self) -> impl Iterator<Item = I> + '_ {
        self.bits.ones().map(I::new)
    }
    /// Number of members.
    pub fn count(&self) -> usize {
        self.bits.count_ones(..)
    }
    /// The bits (position `i` is index `i`).
    pub fn bits(&self) -> &FixedBitSet {
        &self.bits
    }
    /// The bits, owned.
    pub fn into_bits(self) -> FixedBitSet {
        self.bits
    }
}

impl<I> From<FixedBitSet> for IdSet<I> {
    fn from(bits: FixedBitSet) -> Self {
        IdSet {
            bits,
            _index: PhantomData,
        }
    }
}

impl<I: Idx> FromIterator<I> for IdSet<I> {
    fn from_iter<It: IntoIterator<Item = I>>(iter: It) -> Self {
        let mut bits = FixedBitSet::new();
        for i in iter {
            bits.grow(i.index() + 1);
            bits.insert(i.index());
        }
        bits.into()
    }
}
