//! Building the product, full (S × F) or reachable from the initial state. Owner: exact analysis.
