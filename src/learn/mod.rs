//! LEARNING stage: the paper's Algorithm 1 and the shared-support learner, seeing the
//! model only through a simulator. Depends on `product`, `automata`, `smdp::sim`.
//! Owner: learning.

pub mod bayes;
