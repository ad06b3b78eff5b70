//! Model files (TOML, explicit or `grid`) → [`Smdp`](super::Smdp), with diagnostics
//! naming file, line and column. Owner: models.
