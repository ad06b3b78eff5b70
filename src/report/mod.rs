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

/// The least and largest of some figures (e.g. over the initial states).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MinMax {
    /// The least.
    pub min: f64,
    /// The largest.
    pub max: f64,
}

impl MinMax {
    /// The range of `xs`; `None` when there are none.
    pub fn of(xs: impl IntoIterator<Item = f64>) -> Option<MinMax> {
        xs.into_iter().fold(None, |acc, x| {
            Some(match acc {
                None => MinMax { min: x, max: x },
                Some(m) => MinMax {
                    min: m.min.min(x),
                    max: m.max.max(x),
                },
            })
        })
    }
}

/// A report with its two renderings.
pub trait Render {
    /// Readable text (numbers may be rounded for reading).
    fn text(&self) -> String;
    /// Pretty JSON with a final newline, numbers at full precision.
    fn json(&self) -> String;
    /// [`Render::json`] written to `w`; a report with large tables streams them
    /// rather than building the whole text.
    fn write_json(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        w.write_all(self.json().as_bytes())
    }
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

/// [`json`] written to `w` as it is produced (the same bytes).
pub fn write_json<T: Serialize + ?Sized>(
    value: &T,
    w: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::from)?;
    w.write_all(b"\n")
}
