//! The simulator interface: the only view of a model the learner gets. Owner: learning.
