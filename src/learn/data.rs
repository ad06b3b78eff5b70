//! The observation store 𝒪: per pair key (a model pair for the shared learner, a product
//! pair for the paper's), the successors seen with their counts and dwell statistics,
//! and the cached exploration score H[h_T] + mean H[h_D] refreshed every ℓ episodes.

use super::bayes::{DirichletPrior, DwellEstimate, DwellPrior, DwellStats};
use crate::ids::{IdVec, Idx};
use crate::smdp::StateId;

/// One observed successor of a pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Succ {
    /// The model state entered.
    pub target: StateId,
    /// Times observed.
    pub count: u32,
    /// Dwell times observed on this (s, a, s').
    pub dwell: DwellStats,
}

/// Observations per key with cached posterior entropies.
#[derive(Clone, Debug)]
pub struct Observations<K> {
    succ: IdVec<K, Vec<Succ>>,
    total: IdVec<K, u32>,
    score: IdVec<K, f64>,
    dirty: Vec<K>,
    is_dirty: IdVec<K, bool>,
    /// Prior on T.
    pub t_prior: DirichletPrior,
    /// Prior on D.
    pub d_prior: DwellPrior,
}

impl<K: Idx> Observations<K> {
    /// An empty store over `n` keys.
    pub fn new(n: usize, t_prior: DirichletPrior, d_prior: DwellPrior) -> Self {
        let mut o = Observations {
            succ: IdVec::filled(Vec::new(), n),
            total: IdVec::filled(0, n),
            score: IdVec::filled(0.0, n),
            dirty: Vec::new(),
            is_dirty: IdVec::filled(false, n),
            t_prior,
            d_prior,
        };
        let empty = o.compute_score(K::new(0));
        o.score.iter_mut().for_each(|s| *s = empty);
        o
    }
    /// Records (key, s', τ); true if s' is a new successor of the key.
    pub fn record(&mut self, key: K, target: StateId, tau: f64) -> bool {
        let k = key;
        self.total[k] += 1;
        if !self.is_dirty[k] {
            self.is_dirty[k] = true;
            self.dirty.push(key);
        }
        let list = &mut self.succ[k];
        match list.binary_search_by_key(&target, |s| s.target) {
            Ok(i) => {
                list[i].count += 1;
                list[i].dwell.push(tau);
                false
            }
            Err(i) => {
                let mut d = DwellStats::default();
                d.push(tau);
                list.insert(
                    i,
                    Succ {
                        target,
                        count: 1,
                        dwell: d,
                    },
                );
                true
            }
        }
    }
    /// Drops everything observed on `key` (data leaving W_p^k).
    pub fn clear(&mut self, key: K) {
        self.succ[key].clear();
        self.total[key] = 0;
        if !self.is_dirty[key] {
            self.is_dirty[key] = true;
            self.dirty.push(key);
        }
    }
    /// The successors seen on `key`, sorted by target.
    pub fn succs(&self, key: K) -> &[Succ] {
        &self.succ[key]
    }
    /// Number of observations of `key`.
    pub fn total(&self, key: K) -> u32 {
        self.total[key]
    }
    /// The cached exploration score of `key` (as of the last posterior update).
    pub fn score(&self, key: K) -> f64 {
        self.score[key]
    }
    /// Posterior update: recomputes the scores of keys observed since the last one.
    pub fn update_posteriors(&mut self) {
        let dirty = std::mem::take(&mut self.dirty);
        for &k in &dirty {
            self.score[k] = self.compute_score(k);
            self.is_dirty[k] = false;
        }
        self.dirty = dirty;
        self.dirty.clear();
    }
    /// H[h_T(·|s,a)] + (1/n_sa) Σ_s' H[h_D(·|s,a,s')], with n_sa the number of
    /// successors seen (the dwell prior's entropy when none is).
    fn compute_score(&self, key: K) -> f64 {
        let list = self.succ.get_at(key).map_or(&[][..], |v| &v[..]);
        let counts: Vec<u32> = list.iter().map(|s| s.count).collect();
        let ht = self.t_prior.entropy(&counts);
        let hd = if list.is_empty() {
            self.d_prior.entropy(&DwellStats::default())
        } else {
            list.iter()
                .map(|s| self.d_prior.entropy(&s.dwell))
                .sum::<f64>()
                / list.len() as f64
        };
        ht + hd
    }
    /// T̃ over the seen successors of `key` (renormalised predictive).
    pub fn t_tilde(&self, key: K) -> Vec<(StateId, f64)> {
        let list = &self.succ[key];
        let counts: Vec<u32> = list.iter().map(|s| s.count).collect();
        let p = self.t_prior.predictive(&counts);
        list.iter().map(|s| s.target).zip(p).collect()
    }
    /// D̃ of (key, s').
    pub fn d_tilde(&self, key: K, target: StateId) -> Option<DwellEstimate> {
        let list = &self.succ[key];
        list.binary_search_by_key(&target, |s| s.target)
            .ok()
            .map(|i| self.d_prior.estimate(&list[i].dwell))
    }
}
