//! kobuchi: learning-based bounded synthesis for semi-Markov decision processes with
//! LTL specifications (Oura & Ushio, arXiv:2204.04383), with an exact ground truth to
//! check the learned controller against.
//!
//! The data flow is one way; in its order:
//! formula (`ltl`) → automaton (`automata`) → product (`product`, joined by the model
//! `smdp`, which the PRISM-language front end `prism` and the exchange `formats` read
//! and write) → `problem` (model, φ, K, settings: one loader) → `policy` (policies on
//! the product, their files, the chains they induce) → `exact` | `learn` → `compare` →
//! `crosscheck` (kobuchi's translation against other translators: it runs them) →
//! `report` → `export`, with
//! `graph` (CSR graphs, the one SCC routine) and `progress` (the stages' progress
//! events, drawn by the CLI only) below them all. A module uses only modules
//! before it in this list; `cli` parses, calls and renders.

#![warn(missing_docs)]
// Parsers return `Diagnostic` by value (a few strings); boxing it everywhere costs more
// readability than the extra bytes on the error path.
#![allow(clippy::result_large_err)]

pub mod automata;
pub mod compare;
pub mod crosscheck;
pub mod diag;
pub mod exact;
pub mod export;
pub mod formats;
pub mod graph;
pub mod ids;
pub mod learn;
pub mod ltl;
pub mod policy;
pub mod prism;
pub mod problem;
pub mod product;
pub mod progress;
pub mod report;
pub mod smdp;

pub mod cli;

pub use diag::{Diagnostic, Span};

/// Errors of the library and the CLI; the variant decides the exit code. Messages carry
/// no `error:` prefix: the CLI adds it when it renders them.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input with a location (formula, model file): exit code 2.
    #[error("{0}")]
    Diagnostic(Box<Diagnostic>),
    /// Bad input without a location (e.g. an unknown state name on the command line): exit 2.
    #[error("{0}")]
    Input(String),
    /// A file could not be read (an input: exit 2, bad input) or written (exit 1).
    #[error("{path}: cannot {op} the file: {source}")]
    Io {
        /// The file, with the option that gave it (`--policy p.json`).
        path: String,
        /// Reading or writing.
        op: IoOp,
        /// What the OS said.
        source: std::io::Error,
    },
    /// Any other failure: exit 1.
    #[error("{0}")]
    Failed(String),
}

/// What an [`Error::Io`] was doing with its file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IoOp {
    /// Reading an input (model, automaton, policy, formula file): a missing or
    /// unreadable input is bad input, exit 2.
    Read,
    /// Writing an output: exit 1.
    Write,
}

impl std::fmt::Display for IoOp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            IoOp::Read => "read",
            IoOp::Write => "write",
        })
    }
}

impl Error {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Diagnostic(_) | Error::Input(_) => 2,
            Error::Io { op: IoOp::Read, .. } => 2,
            Error::Io {
                op: IoOp::Write, ..
            }
            | Error::Failed(_) => 1,
        }
    }
    /// The same error with `context` (a file, `--spec`, `[spec]`) in front of an
    /// unlocated message; a located diagnostic already names its source.
    pub fn context(self, context: &str) -> Self {
        match self {
            Error::Input(m) => Error::Input(format!("{context}: {m}")),
            Error::Failed(m) => Error::Failed(format!("{context}: {m}")),
            e => e,
        }
    }
    /// The same error naming the command-line option that gave the file (`--policy`),
    /// when it is an I/O error.
    pub fn for_option(self, option: &str) -> Self {
        match self {
            Error::Io { path, op, source } => Error::Io {
                path: format!("{option} {path}"),
                op,
                source,
            },
            e => e,
        }
    }
    /// `path` could not be read.
    pub fn read(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.as_ref().display().to_string(),
            op: IoOp::Read,
            source,
        }
    }
    /// `path` could not be written.
    pub fn write(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.as_ref().display().to_string(),
            op: IoOp::Write,
            source,
        }
    }
}

impl From<Diagnostic> for Error {
    fn from(d: Diagnostic) -> Self {
        Error::Diagnostic(Box::new(d))
    }
}

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
