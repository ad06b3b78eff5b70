//! The `grid` generator: the paper's robot world of any size. Owner: models.
