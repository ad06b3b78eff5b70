//! A value per successor entry (or per choice) stored as a code into a table of its
//! distinct values (docs/exact.md, "Memory layout"): the products of the field repeat
//! a handful of probabilities (robotN has 2), dwell risks, actions and model choice
//! numbers, so one byte or two per entry replace four or eight. The values are the same `f64`s, bit for bit (the table holds each
//! distinct bit pattern once); beyond 65 536 distinct values the entries are kept as
//! plain `f64`. No rounding, so no error bound: every computation reads what it read
//! before.

use std::collections::HashMap;

/// A value that can be interned: its identity for the table (an `f64` by its bits).
pub trait Key: Copy + std::fmt::Debug {
    /// The identity.
    type Id: Copy + Eq + std::hash::Hash + std::fmt::Debug;
    /// The identity of `self`.
    fn id(self) -> Self::Id;
}

impl Key for f64 {
    type Id = u64;
    fn id(self) -> u64 {
        self.to_bits()
    }
}

impl Key for u32 {
    type Id = u32;
    fn id(self) -> u32 {
        self
    }
}

impl Key for crate::smdp::ActionId {
    type Id = u32;
    fn id(self) -> u32 {
        self.0
    }
}

/// How the entries are stored.
#[derive(Clone, Debug)]
enum Codes<T> {
    /// At most 256 distinct values: one byte per entry.
    U8(Vec<u8>),
    /// At most 65 536 distinct values: two bytes per entry.
    U16(Vec<u16>),
    /// More: the values themselves.
    Plain(Vec<T>),
}

/// Values per entry, interned (see the module documentation).
#[derive(Clone, Debug)]
pub struct Interned<T: Key> {
    /// The distinct values, in order of first appearance.
    table: Vec<T>,
    /// The position in `table` of each identity.
    lookup: HashMap<T::Id, u32>,
    codes: Codes<T>,
}

/// A probability or risk per successor entry.
pub type EntryValues = Interned<f64>;

impl<T: Key> Default for Interned<T> {
    fn default() -> Self {
        Interned {
            table: Vec::new(),
            lookup: HashMap::new(),
            codes: Codes::U8(Vec::new()),
        }
    }
}

/// A table of distinct values and the code of each value of a source list (the
/// model's outcome probabilities or risks), so that entries copied from the source
/// are pushed as codes without hashing ([`Interned::push_code`]).
#[derive(Clone, Debug)]
pub struct Interner<T: Key = f64> {
    table: Vec<T>,
    lookup: HashMap<T::Id, u32>,
}

impl<T: Key> Default for Interner<T> {
    fn default() -> Self {
        Interner {
            table: Vec::new(),
            lookup: HashMap::new(),
        }
    }
}

impl<T: Key> Interner<T> {
    /// The code of `x`, added to the table if new.
    pub fn code(&mut self, x: T) -> u32 {
        let next = self.table.len() as u32;
        let c = *self.lookup.entry(x.id()).or_insert(next);
        if c == next {
            self.table.push(x);
        }
        c
    }
    /// The codes of `xs`, in order.
    pub fn codes(&mut self, xs: &[T]) -> Vec<u32> {
        xs.iter().map(|&x| self.code(x)).collect()
    }
    /// An empty list of entries over this table, with room for `capacity` entries.
    pub fn entries(self, capacity: usize) -> Interned<T> {
        let n = self.table.len();
        let codes = if n <= 1 << 8 {
            Codes::U8(Vec::with_capacity(capacity))
        } else if n <= 1 << 16 {
            Codes::U16(Vec::with_capacity(capacity))
        } else {
            Codes::Plain(Vec::with_capacity(capacity))
        };
        // Plain entries keep the table for `push_code` only.
        Interned {
            table: self.table,
            lookup: self.lookup,
            codes,
        }
    }
}

impl<T: Key> Interned<T> {
    /// Number of entries.
    #[inline]
    pub fn len(&self) -> usize {
        match &self.codes {
            Codes::U8(v) => v.len(),
            Codes::U16(v) => v.len(),
            Codes::Plain(v) => v.len(),
        }
    }
    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The value of entry `e`.
    #[inline]
    pub fn get(&self, e: usize) -> T {
        match &self.codes {
            Codes::U8(v) => self.table[usize::from(v[e])],
            Codes::U16(v) => self.table[usize::from(v[e])],
            Codes::Plain(v) => v[e],
        }
    }
    /// The values in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = T> + '_ {
        (0..self.len()).map(|e| self.get(e))
    }
    /// The values as a plain vector.
    pub fn to_vec(&self) -> Vec<T> {
        self.iter().collect()
    }
    /// Distinct values in the table (0 when stored plain).
    pub fn distinct(&self) -> usize {
        match self.codes {
            Codes::Plain(_) => 0,
            _ => self.table.len(),
        }
    }
    /// Bytes per entry (1, 2 or 8).
    pub fn entry_bytes(&self) -> usize {
        match self.codes {
            Codes::U8(_) => 1,
            Codes::U16(_) => 2,
            Codes::Plain(_) => 8,
        }
    }
    /// Appends entry `table[code]` of the [`Interner`] this list was made from.
    #[inline]
    pub fn push_code(&mut self, code: u32) {
        match &mut self.codes {
            Codes::U8(v) => v.push(code as u8),
            Codes::U16(v) => v.push(code as u16),
            Codes::Plain(v) => v.push(self.table[code as usize]),
        }
    }
    /// Appends `x`, widening the codes when the table outgrows them.
    pub fn push(&mut self, x: T) {
        if let Codes::Plain(v) = &mut self.codes {
            v.push(x);
            return;
        }
        let next = self.table.len() as u32;
        let code = *self.lookup.entry(x.id()).or_insert(next);
        if code == next {
            self.table.push(x);
            self.widen();
        }
        self.push_code(code);
    }
    /// Switches to wider codes once the table no longer fits the current ones.
    fn widen(&mut self) {
        let n = self.table.len();
        let codes = std::mem::replace(&mut self.codes, Codes::U8(Vec::new()));
        self.codes = match codes {
            Codes::U8(v) if n > 1 << 8 => Codes::U16(v.into_iter().map(u16::from).collect()),
            Codes::U16(v) if n > 1 << 16 => {
                let plain = v.iter().map(|&c| self.table[usize::from(c)]).collect();
                self.lookup = HashMap::new();
                Codes::Plain(plain)
            }
            c => c,
        };
    }
    /// Removes every entry (the table stays).
    pub fn clear(&mut self) {
        match &mut self.codes {
            Codes::U8(v) => v.clear(),
            Codes::U16(v) => v.clear(),
            Codes::Plain(v) => v.clear(),
        }
    }
    /// Releases the capacity beyond the entries, and the lookup (a list that is only
    /// read from now on).
    pub fn shrink_to_fit(&mut self) {
        self.lookup = HashMap::new();
        match &mut self.codes {
            Codes::U8(v) => v.shrink_to_fit(),
            Codes::U16(v) => v.shrink_to_fit(),
            Codes::Plain(v) => v.shrink_to_fit(),
        }
    }
}

impl<T: Key> std::ops::Index<usize> for Interned<T> {
    type Output = T;
    #[inline]
    fn index(&self, e: usize) -> &T {
        match &self.codes {
            Codes::U8(v) => &self.table[usize::from(v[e])],
            Codes::U16(v) => &self.table[usize::from(v[e])],
            Codes::Plain(v) => &v[e],
        }
    }
}

impl<T: Key> std::ops::Index<super::ProdChoice> for Interned<T> {
    type Output = T;
    #[inline]
    fn index(&self, c: super::ProdChoice) -> &T {
        &self[c.index()]
    }
}

impl<T: Key> FromIterator<T> for Interned<T> {
    fn from_iter<I: IntoIterator<Item = T>>(it: I) -> Self {
        let mut out = Interned::default();
        for x in it {
            out.push(x);
        }
        out.shrink_to_fit();
        out
    }
}

impl<T: Key> From<Vec<T>> for Interned<T> {
    fn from(v: Vec<T>) -> Self {
        v.into_iter().collect()
    }
}

impl<T: Key> PartialEq for Interned<T> {
    /// Equal values entry by entry (by identity: an `f64` bit for bit), however
    /// they are stored.
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.iter().zip(other.iter()).all(|(a, b)| a.id() == b.id())
    }
}

/// Read access to a value per successor entry: a plain slice or [`EntryValues`].
pub trait PerEntry {
    /// The value of entry `e`.
    fn at(&self, e: usize) -> f64;
    /// `Some(x)` when every entry is known to be `x` without reading them (an interned
    /// list whose table has the one value `x`); `None` says nothing.
    fn constant(&self) -> Option<f64> {
        None
    }
}

impl PerEntry for [f64] {
    #[inline]
    fn at(&self, e: usize) -> f64 {
        self[e]
    }
}

impl PerEntry for Vec<f64> {
    #[inline]
    fn at(&self, e: usize) -> f64 {
        self[e]
    }
}

impl PerEntry for Interned<f64> {
    #[inline]
    fn at(&self, e: usize) -> f64 {
        self.get(e)
    }
    fn constant(&self) -> Option<f64> {
        (self.distinct() == 1).then(|| self.table[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pushing values one by one keeps them bit for bit through every widening
    /// (U8 → U16 → plain), and -0.0 stays distinct from 0.0.
    #[test]
    fn values_survive_every_widening() {
        let xs: Vec<f64> = (0..70_000)
            .map(|i| {
                if i == 5 {
                    -0.0
                } else {
                    (i % 69_000) as f64 / 7.0
                }
            })
            .collect();
        let mut v = EntryValues::default();
        for (i, &x) in xs.iter().enumerate() {
            v.push(x);
            if i == 255 {
                assert_eq!(v.entry_bytes(), 1);
            }
            if i == 300 {
                assert_eq!(v.entry_bytes(), 2);
            }
        }
        assert_eq!(v.entry_bytes(), 8);
        assert_eq!(v.len(), xs.len());
        for (e, &x) in xs.iter().enumerate() {
            assert_eq!(v[e].to_bits(), x.to_bits(), "entry {e}");
        }
        assert_eq!(v, EntryValues::from(xs));
    }

    /// Codes from an interner read back the source values.
    #[test]
    fn interner_codes_read_back() {
        let src = [0.25, 0.5, 0.25, 1.0 / 3.0];
        let mut i = Interner::default();
        let codes = i.codes(&src);
        assert_eq!(codes, vec![0, 1, 0, 2]);
        let mut v = i.entries(4);
        for &c in codes.iter().rev() {
            v.push_code(c);
        }
        assert_eq!(v.to_vec(), vec![1.0 / 3.0, 0.25, 0.5, 0.25]);
        assert_eq!((v.distinct(), v.entry_bytes()), (3, 1));
    }
}
