//! GRAPH stage (below every other): directed graphs in CSR form with the one SCC
//! routine and the one transpose of the project. Tarjan's algorithm here is iterative
//! (petgraph's `tarjan_scc` recurses once per node, which overflows the stack on
//! product-sized chains) over flat `u32` arrays; the automata use it on their small
//! graphs too, so that there is one implementation to trust.

use crate::ids::{IdGroups, IdSet, IdVec, id_type};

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
    /// The graph on `n` nodes with the edges of `succ(v)` for each node `v` in order.
    pub fn from_fn<I: IntoIterator<Item = u32>>(n: usize, mut succ: impl FnMut(usize) -> I) -> Csr {
        let mut g = Csr {
            start: Vec::with_capacity(n + 1),
            adj: Vec::new(),
        };
        g.start.push(0);
        for v in 0..n {
            g.adj.extend(succ(v));
            g.start.push(g.adj.len() as u32);
        }
        g
    }
    /// The reverse graph (predecessor lists, each in increasing node order).
    pub fn reverse(&self) -> Csr {
        let n = self.len();
        let (start, adj) = group_by_key(n, || {
            (0..n as u32).flat_map(move |s| self.succ(s).iter().map(move |&t| (t, s)))
        });
        Csr { start, adj }
    }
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
        &self.adj[self.first_edge(Node(v))..self.first_edge(Node(v + 1))]
    }
    /// The position in `adj` of `v`'s first successor (of the end for `v` = n).
    #[inline]
    fn first_edge(&self, v: Node) -> usize {
        self.start[v.index()] as usize
    }
}

id_type!(
    /// A node of a [`Csr`].
    Node
);

/// Groups the (key, value) pairs that `pairs()` yields by key in linear time (counting
/// sort): values of key `k` are `values[start[k]..start[k+1]]`, in the order yielded.
/// `pairs` is called twice (count, then fill); keys must be below `n`.
pub fn group_by_key<I: Iterator<Item = (u32, u32)>>(
    n: usize,
    pairs: impl Fn() -> I,
) -> (Vec<u32>, Vec<u32>) {
    IdGroups::<Node, u32>::from_keyed(n, || pairs().map(|(k, v)| (Node(k), v))).into_raw()
}

/// The SCCs: `comp[v]` is the component of `v`; components are numbered in the order
/// Tarjan completes them, so every edge goes from a component to one with a smaller or
/// equal number (number 0 is a bottom component). Returns (`comp`, number of components).
pub fn tarjan(g: &Csr) -> (Vec<u32>, u32) {
    const UNSEEN: u32 = u32::MAX;
    let n = g.len();
    let mut index: IdVec<Node, u32> = IdVec::filled(UNSEEN, n);
    let mut low: IdVec<Node, u32> = IdVec::filled(0, n);
    let mut comp: IdVec<Node, u32> = IdVec::filled(UNSEEN, n);
    let mut on_stack: IdSet<Node> = IdSet::with_capacity(n);
    let mut stack: Vec<Node> = Vec::new();
    // (node, position of its next successor in `adj`)
    let mut call: Vec<(Node, usize)> = Vec::new();
    let mut next_index = 0u32;
    let mut count = 0u32;
    for root in index.indices() {
        if index[root] != UNSEEN {
            continue;
        }
        index[root] = next_index;
        low[root] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack.insert(root);
        call.push((root, g.first_edge(root)));
        while let Some(top) = call.last_mut() {
            let v = top.0;
            if top.1 < g.first_edge(Node(v.0 + 1)) {
                let w = Node(g.adj[top.1]);
                top.1 += 1;
                if index[w] == UNSEEN {
                    index[w] = next_index;
                    low[w] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack.insert(w);
                    call.push((w, g.first_edge(w)));
                } else if on_stack.contains(w) {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                call.pop();
                if low[v] == index[v] {
                    loop {
                        let w = stack.pop().expect("Tarjan stack holds v");
                        on_stack.set(w, false);
                        comp[w] = count;
                        if w == v {
                            break;
                        }
                    }
                    count += 1;
                }
                if let Some(&(u, _)) = call.last() {
                    low[u] = low[u].min(low[v]);
                }
            }
        }
    }
    (comp.into_raw(), count)
}

/// The SCCs as member lists (each in increasing node order), numbered as [`tarjan`]
/// numbers them (reverse topological order), with the component of each node.
pub fn components(g: &Csr) -> (Vec<u32>, Vec<Vec<u32>>) {
    let (comp, count) = tarjan(g);
    let mut members = vec![Vec::new(); count as usize];
    for (v, &c) in comp.iter().enumerate() {
        members[c as usize].push(v as u32);
    }
    (comp, members)
}

/// Whether the component `members` (of [`components`]) has a cycle: more than one node,
/// or a self-loop.
pub fn is_cyclic(g: &Csr, members: &[u32]) -> bool {
    members.len() > 1 || g.succ(members[0]).contains(&members[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn reach(g: &Csr, from: u32) -> Vec<bool> {
        let mut seen: IdVec<Node, bool> = IdVec::filled(false, g.len());
        let mut stack = vec![from];
        seen[Node(from)] = true;
        while let Some(v) = stack.pop() {
            for &w in g.succ(v) {
                if !seen[Node(w)] {
                    seen[Node(w)] = true;
                    stack.push(w);
                }
            }
        }
        seen.into_raw()
    }

    proptest! {
        /// Same component iff mutually reachable; edges never go to a later component.
        #[test]
        fn tarjan_matches_mutual_reachability(
            n in 1usize..12,
            edges in proptest::collection::vec((0usize..12, 0u32..12), 0..40),
        ) {
            let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n];
            for (a, b) in edges {
                if a < n && b < n as u32 {
                    adj[a].push(b);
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
