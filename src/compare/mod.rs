//! COMPARISON stage: learned versus exact (coincidence ratio, satisfaction probability
//! and risk of the learned policy evaluated exactly). Owner: learning.
