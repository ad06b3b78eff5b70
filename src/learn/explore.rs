//! The exploration policies as concrete probabilities. π_ent: softmax of the posterior
//! entropy score with inverse temperature β_ent (a higher score gets a higher
//! probability, as the paper's ordering condition asks). π_W⊥: softmax of the estimated
//! mass leaving W^k with inverse temperature β_out (more mass leaving, higher
//! probability). Both are strictly monotone in their score, so they meet the paper's
//! conditions, and give every alive action positive probability.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Draws an index with probability ∝ exp(β·(score_i − max score)).
pub fn softmax_pick(scores: &[f64], beta: f64, rng: &mut ChaCha8Rng) -> usize {
    debug_assert!(!scores.is_empty());
    let max = scores.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = scores.iter().map(|&s| (beta * (s - max)).exp()).collect();
    pick_weighted(&w, rng)
}

/// Draws an index with probability ∝ `w` (uniformly if all are zero).
pub fn pick_weighted(w: &[f64], rng: &mut ChaCha8Rng) -> usize {
    let total: f64 = w.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return rng.random_range(0..w.len());
    }
    let u = rng.random::<f64>() * total;
    let mut acc = 0.0;
    for (i, &x) in w.iter().enumerate() {
        acc += x;
        if u < acc {
            return i;
        }
    }
    w.len() - 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn softmax_frequencies_follow_the_closed_form() {
        let scores: [f64; 3] = [0.0, 1.0, -0.5];
        let beta: f64 = 1.5;
        let z: f64 = scores.iter().map(|s| (beta * *s).exp()).sum();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut hits = [0u32; 3];
        let n = 60_000;
        for _ in 0..n {
            hits[softmax_pick(&scores, beta, &mut rng)] += 1;
        }
        for i in 0..3 {
            let p = (beta * scores[i]).exp() / z;
            let f = hits[i] as f64 / n as f64;
            assert!((f - p).abs() < 0.01, "{i}: {f} vs {p}");
        }
    }
}
