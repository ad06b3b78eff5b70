//! Strongly connected components of a graph in CSR form (iterative Tarjan, no
//! recursion, flat `u32` arrays), for end components and bottom SCCs of product-sized
//! graphs where building a petgraph graph would double the memory.

/// A directed graph on nodes `0..n`: node `v`'s successors are
/// `adj[start[v]..start[v+1]]`.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    /// Offsets, length n + 1.
    pub start: Vec<u32>,
    /// Concatenated successor lists.
    pub adj: Vec<u32>,
}

impl Csr {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.start.len().saturating_sub(1)
    }
    /// Whether the graph has no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Successors of `v`.
    #[inline]
    pub fn succ(&self, v: u32) -> &[u32] {
        &self.adj[self.start[v as usize] as usize..self.start[v as usize + 1] as usize]
    }
}

/// The SCCs: `comp[v]` is the component of `v`; components are numbered in the order
/// Tarjan completes them, so every edge goes from a component to one with a smaller or
/// equal number (number 0 is a bottom component). Returns (`comp`, number of components).
pub fn tarjan(g: &Csr) -> (Vec<u32>, u32) {
    const UNSEEN: u32 = u32::MAX;
    let n = g.len();
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0u32; n];
    let mut comp = vec![UNSEEN; n];
    let mut on_stack = fixedbitset::FixedBitSet::with_capacity(n);
    let mut stack: Vec<u32> = Vec::new();
    let mut call: Vec<(u32, u32)> = Vec::new();
    let mut next_index = 0u32;
    let mut count = 0u32;
    for root in 0..n as u32 {
        if index[root as usize] != UNSEEN {
            continue;
        }
        index[root as usize] = next_index;
        low[root as usize] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack.insert(root as usize);
        call.push((root, g.start[root as usize]));
        while let Some(top) = call.last_mut() {
            let v = top.0;
            if top.1 < g.start[v as usize + 1] {
                let w = g.adj[top.1 as usize];
                top.1 += 1;
                if index[w as usize] == UNSEEN {
                    index[w as usize] = next_index;
                    low[w as usize] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack.insert(w as usize);
                    call.push((w, g.start[w as usize]));
                } else if on_stack.contains(w as usize) {
                    low[v as usize] = low[v as usize].min(index[w as usize]);
                }
            } else {
                call.pop();
                if low[v as usize] == index[v as usize] {
                    loop {
                        let w = stack.pop().expect("Tarjan stack holds v");
                        on_stack.set(w as usize, false);
                        comp[w as usize] = count;
                        if w == v {
                            break;
                        }
                    }
                    count += 1;
                }
                if let Some(&(u, _)) = call.last() {
                    low[u as usize] = low[u as usize].min(low[v as usize]);
                }
            }
        }
    }
    (comp, count)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn reach(g: &Csr, from: u32) -> Vec<bool> {
        let mut seen = vec![false; g.len()];
        let mut stack = vec![from];
        seen[from as usize] = true;
        while let Some(v) = stack.pop() {
            for &w in g.succ(v) {
                if !seen[w as usize] {
                    seen[w as usize] = true;
                    stack.push(w);
                }
            }
        }
        seen
    }

    proptest! {
        /// Same component iff mutually reachable; edges never go to a later component.
        #[test]
        fn tarjan_matches_mutual_reachability(
            n in 1usize..12,
            edges in proptest::collection::vec((0u32..12, 0u32..12), 0..40),
        ) {
            let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n];
            for (a, b) in edges {
                if (a as usize) < n && (b as usize) < n {
                    adj[a as usize].push(b);
                }
            }
            let mut g = Csr { start: vec![0], adj: Vec::new() };
            for a in &adj {
                g.adj.extend(a);
                g.start.push(g.adj.len() as u32);
            }
            let (comp, count) = tarjan(&g);
            let r: Vec<Vec<bool>> = (0..n as u32).map(|v| reach(&g, v)).collect();
            for u in 0..n {
                prop_assert!(comp[u] < count);
                for v in 0..n {
                    prop_assert_eq!(comp[u] == comp[v], r[u][v] && r[v][u]);
                }
                for &w in g.succ(u as u32) {
                    prop_assert!(comp[w as usize] <= comp[u]);
                }
            }
        }
    }
}
