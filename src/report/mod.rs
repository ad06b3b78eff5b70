//! REPORT stage: the results of every subcommand as library data (serde types with
//! stable field names) and their renderings behind one trait, [`Render`]: text for
//! people, JSON (numbers at full precision, the shortest form that reads back to the
//! same `f64`) for programs. The CLI only chooses a [`Format`] and writes the result
//! of [`render`].

pub mod check;
pub mod crosscheck;
pub(crate) mod demo;
pub mod evaluate;
pub mod explain;
pub mod learn;
pub mod policy;
pub mod round;
pub mod shield;
pub mod sweep;
pub mod validate;

use serde::Serialize;

/// A report with its two renderings.
pub trait Render {
    /// Readable text (numbers may be rounded for reading).
    fn text(&self) -> String;
    /// Pretty JSON with a final newline, numbers at full precision.
    fn json(&self) -> String;
}

/// The renderings a report has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// [`Render::text`].
    Text,
    /// [`Render::json`].
    Json,
}

/// `report` rendered in `format`.
pub fn render(report: &dyn Render, format: Format) -> String {
    match format {
        Format::Text => report.text(),
        Format::Json => report.json(),
    }
}

/// `value` as pretty JSON with a final newline: the one JSON writer of the reports.
/// Numbers keep serde_json's shortest round-trip form (full precision).
pub fn json<T: Serialize + ?Sized>(value: &T) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("reports serialise");
    s.push('\n');
    s
}
