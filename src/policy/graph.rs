//! A product under a policy as a petgraph graph, borrowed (no copy): nodes are product
//! states, edges the successor entries of the choices the policy gives positive
//! probability, weighted by the step probability π(c|s)·T⊗(t|c). petgraph's visit
//! traits are implemented on it, so its algorithms (A*/Dijkstra, DFS, BFS, …) run on the
//! product directly; `exact::evaluate::witness` uses A* with a zero estimate (Dijkstra)
//! on −ln p for the most probable path into the rejecting sink.
//!
//! Not for strongly connected components: petgraph's `tarjan_scc` recurses once per
//! node and overflows on product-sized chains; `graph::tarjan` is iterative.

use super::ProductPolicy;
use crate::product::{ProdChoice, Product};
use fixedbitset::FixedBitSet;
use petgraph::visit::{
    Data, EdgeRef, GraphBase, GraphRef, IntoEdgeReferences, IntoEdges, IntoNeighbors, NodeCount,
    NodeIndexable, Visitable,
};

/// The graph `pol` induces on `p`: edges only where the policy is defined.
#[derive(Clone, Copy)]
pub(crate) struct PolicyGraph<'a> {
    p: &'a Product,
    pol: &'a ProductPolicy,
}

impl<'a> PolicyGraph<'a> {
    /// The view of `p` under `pol`.
    pub(crate) fn new(p: &'a Product, pol: &'a ProductPolicy) -> Self {
        PolicyGraph { p, pol }
    }
    /// The edges out of `s`, in the order of the policy's entries and then of the
    /// choice's successor entries.
    fn out(self, s: u32) -> impl Iterator<Item = Step> + 'a {
        let p = self.p;
        self.pol
            .entries(s as usize)
            .iter()
            .flat_map(move |&(c, pc)| {
                p.succs(ProdChoice(c)).map(move |e| Step {
                    source: s,
                    target: p.succ_target[e].0,
                    choice: c,
                    entry: e,
                    prob: pc * p.succ_prob[e],
                })
            })
    }
}

/// One edge: a successor entry `entry` of the chosen choice `choice` out of `source`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Step {
    /// The state left.
    pub source: u32,
    /// The state entered.
    pub target: u32,
    /// The product choice taken at `source`.
    pub choice: u32,
    /// The product's successor entry (the edge's id).
    pub entry: usize,
    /// π(choice | source) · T⊗(target | choice).
    pub prob: f64,
}

impl EdgeRef for Step {
    type NodeId = u32;
    type EdgeId = usize;
    type Weight = f64;
    fn source(&self) -> u32 {
        self.source
    }
    fn target(&self) -> u32 {
        self.target
    }
    fn weight(&self) -> &f64 {
        &self.prob
    }
    fn id(&self) -> usize {
        self.entry
    }
}

impl GraphBase for PolicyGraph<'_> {
    type NodeId = u32;
    type EdgeId = usize;
}

impl GraphRef for PolicyGraph<'_> {}

impl Data for PolicyGraph<'_> {
    type NodeWeight = ();
    type EdgeWeight = f64;
}

impl NodeCount for PolicyGraph<'_> {
    fn node_count(&self) -> usize {
        self.p.num_states()
    }
}

impl NodeIndexable for PolicyGraph<'_> {
    fn node_bound(&self) -> usize {
        self.p.num_states()
    }
    fn to_index(&self, a: u32) -> usize {
        a as usize
    }
    fn from_index(&self, i: usize) -> u32 {
        i as u32
    }
}

impl Visitable for PolicyGraph<'_> {
    type Map = FixedBitSet;
    fn visit_map(&self) -> FixedBitSet {
        FixedBitSet::with_capacity(self.p.num_states())
    }
    fn reset_map(&self, map: &mut FixedBitSet) {
        map.clear();
        map.grow(self.p.num_states());
    }
}

impl<'a> IntoNeighbors for PolicyGraph<'a> {
    type Neighbors = Box<dyn Iterator<Item = u32> + 'a>;
    fn neighbors(self, s: u32) -> Self::Neighbors {
        Box::new(self.out(s).map(|e| e.target))
    }
}

impl<'a> IntoEdgeReferences for PolicyGraph<'a> {
    type EdgeRef = Step;
    type EdgeReferences = Box<dyn Iterator<Item = Step> + 'a>;
    fn edge_references(self) -> Self::EdgeReferences {
        Box::new((0..self.p.num_states() as u32).flat_map(move |s| self.out(s)))
    }
}

impl<'a> IntoEdges for PolicyGraph<'a> {
    type Edges = Box<dyn Iterator<Item = Step> + 'a>;
    fn edges(self, s: u32) -> Self::Edges {
        Box::new(self.out(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::{Rejecting, UndefinedPolicy, chain};
    use crate::problem::Problem;
    use crate::product::ProdState;
    use petgraph::visit::{Bfs, Walker};

    /// petgraph's BFS on the view reaches exactly the states the induced chain's own
    /// traversal reaches, and each state's neighbours are the chain's merged successors.
    #[test]
    fn the_view_is_the_induced_chain() {
        let prob = Problem::running_example().unwrap();
        let p = crate::product::build::full(&prob.smdp, prob.dkcba());
        let uniform = chain(
            &p,
            &ProductPolicy::undefined(p.num_states()),
            UndefinedPolicy::Uniform,
            Rejecting::Follow,
        )
        .unwrap();
        let g = PolicyGraph::new(&p, &uniform.policy);
        let mut bfs: Vec<u32> = Bfs::new(g, p.initial().0).iter(g).collect();
        bfs.sort_unstable();
        let reached: Vec<u32> = uniform
            .reachable_from(&[p.initial()])
            .iter()
            .map(|s| s.0)
            .collect();
        assert_eq!(bfs, reached);
        for s in p.states() {
            let mut t: Vec<ProdState> = g.neighbors(s.0).map(ProdState).collect();
            t.sort_unstable();
            t.dedup();
            assert_eq!(t, uniform.target[uniform.succ(s)]);
        }
    }
}
