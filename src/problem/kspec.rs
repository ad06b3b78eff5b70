//! `-k`: the one grammar of the counter bound on the command line, parsed here for every
//! subcommand (`cli` uses it as clap's value parser).

/// `-k`: one counter bound K, a list `1,5,9` or a range `A..B` (inclusive; `A..=B`
/// too); the one grammar of every subcommand's `-k`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum KSpec {
    /// One K.
    One(u32),
    /// `K1,K2,…`.
    List(Vec<u32>),
    /// `A..B`, inclusive.
    Range(u32, u32),
}

impl KSpec {
    /// Parses `-k`'s text.
    pub fn parse(text: &str) -> Result<KSpec, String> {
        let bad = || format!("`{text}`: expected K, K1,K2,… or A..B (non-negative integers)");
        let num = |s: &str| s.trim().parse::<u32>().map_err(|_| bad());
        if let Some((a, b)) = text.split_once("..") {
            let (a, b) = (num(a)?, num(b.strip_prefix('=').unwrap_or(b))?);
            if a > b {
                return Err(bad());
            }
            Ok(KSpec::Range(a, b))
        } else if text.contains(',') {
            Ok(KSpec::List(
                text.split(',').map(num).collect::<Result<_, _>>()?,
            ))
        } else {
            Ok(KSpec::One(num(text)?))
        }
    }
    /// The one K of a subcommand that analyses a single det(B,K); a list or a range is
    /// an input error.
    pub fn one(&self) -> crate::Result<u32> {
        match self {
            KSpec::One(k) => Ok(*k),
            _ => Err(crate::Error::Input(
                "-k: this subcommand takes one K, not a list or a range (those are for `sweep` and `crosscheck`)".into(),
            )),
        }
    }
    /// The Ks, every `step`-th of a range (its last one always), each at most
    /// [`MAX_K`](crate::automata::counting::MAX_K).
    pub fn values(&self, step: u32) -> crate::Result<Vec<u32>> {
        if step == 0 {
            return Err(crate::Error::Input("--step must be at least 1".into()));
        }
        let ks = match self {
            KSpec::One(k) => vec![*k],
            KSpec::List(ks) => ks.clone(),
            KSpec::Range(a, b) => {
                let mut v: Vec<u32> = (*a..=*b).step_by(step as usize).collect();
                if v.last() != Some(b) {
                    v.push(*b);
                }
                v
            }
        };
        let max = crate::automata::counting::MAX_K;
        if let Some(&k) = ks.iter().find(|&&k| k > max) {
            return Err(crate::Error::Input(format!(
                "-k {k} is too large (at most {max})"
            )));
        }
        Ok(ks)
    }
}
