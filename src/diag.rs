//! Diagnostics shared by every parser: a byte span into the original input, what was
//! expected and what was found, rendered at the CLI edge as `file:line:col: error: …`
//! followed by the source line and a caret line under the offending span.

use std::fmt;

/// A half-open byte range `[start, end)` into a source text.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Span {
    /// First byte of the span.
    pub start: usize,
    /// One past the last byte of the span (equal to `start` for a point).
    pub end: usize,
}

impl Span {
    /// A span covering `start..end`.
    pub fn new(start: usize, end: usize) -> Self {
        Span {
            start,
            end: end.max(start),
        }
    }
    /// A zero-width span at `pos`.
    pub fn point(pos: usize) -> Self {
        Span {
            start: pos,
            end: pos,
        }
    }
}

/// A structured error pointing into a named source text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Name of the source (a file path, or `<formula>` / `<stdin>`).
    pub source_name: String,
    /// The whole source text the span indexes into.
    pub source: String,
    /// Where the problem is.
    pub span: Span,
    /// One-line statement of the problem.
    pub message: String,
    /// What the reader expected at `span` (may be empty).
    pub expected: Vec<String>,
    /// What was found at `span`, if it helps.
    pub found: Option<String>,
    /// An extra hint shown after the caret line.
    pub hint: Option<String>,
}

impl Diagnostic {
    /// A diagnostic with only a message; add details with the builder methods.
    pub fn new(source_name: &str, source: &str, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            source_name: source_name.to_string(),
            source: source.to_string(),
            span,
            message: message.into(),
            expected: Vec::new(),
            found: None,
            hint: None,
        }
    }
    /// Sets what was expected.
    pub fn expected<I: IntoIterator<Item = S>, S: Into<String>>(mut self, what: I) -> Self {
        self.expected = what.into_iter().map(Into::into).collect();
        self
    }
    /// Sets what was found.
    pub fn found(mut self, what: impl Into<String>) -> Self {
        self.found = Some(what.into());
        self
    }
    /// Sets a hint.
    pub fn hint(mut self, what: impl Into<String>) -> Self {
        self.hint = Some(what.into());
        self
    }
    /// Replaces the source name and shifts the span by `offset` bytes into `source`
    /// (used when a formula parsed on its own sits inside a larger file).
    pub fn relocate(mut self, source_name: &str, source: &str, offset: usize) -> Self {
        self.source_name = source_name.to_string();
        self.source = source.to_string();
        self.span = Span::new(self.span.start + offset, self.span.end + offset);
        self
    }
    /// 1-based line and column (in characters) of the span start.
    pub fn line_col(&self) -> (usize, usize) {
        line_col(&self.source, self.span.start)
    }
}

/// 1-based (line, column) of byte offset `pos` in `text`; columns count characters.
pub fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let pos = floor_char_boundary(text, pos.min(text.len()));
    let before = &text[..pos];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let col = text[line_start..pos].chars().count() + 1;
    (line, col)
}

fn floor_char_boundary(text: &str, mut pos: usize) -> usize {
    while pos > 0 && !text.is_char_boundary(pos) {
        pos -= 1;
    }
    pos
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (line, col) = self.line_col();
        writeln!(
            f,
            "{}:{}:{}: error: {}",
            self.source_name, line, col, self.message
        )?;
        let start = floor_char_boundary(&self.source, self.span.start.min(self.source.len()));
        let line_start = self.source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.source[line_start..]
            .find('\n')
            .map_or(self.source.len(), |i| line_start + i);
        let text = &self.source[line_start..line_end];
        let end = floor_char_boundary(&self.source, self.span.end.min(line_end).max(start));
        let pad = self.source[line_start..start].chars().count();
        let width = self.source[start..end].chars().count().max(1);
        let shown = Excerpt::of(text, pad, width);
        writeln!(f, "{}", shown.text)?;
        write!(f, "{}{}", " ".repeat(shown.pad), "^".repeat(shown.width))?;
        let mut tail = Vec::new();
        if !self.expected.is_empty() {
            tail.push(format!("expected {}", self.expected.join(", ")));
        }
        if let Some(found) = &self.found {
            tail.push(format!("found {found}"));
        }
        if !tail.is_empty() {
            write!(f, " {}", tail.join("; "))?;
        }
        if let Some(hint) = &self.hint {
            write!(f, "\n= hint: {hint}")?;
        }
        if let Some(note) = shown.note {
            write!(f, "\n= note: {note}")?;
        }
        Ok(())
    }
}

/// Characters of a source line shown around the error's column when the line is
/// longer (a binary file read as text has "lines" of megabytes).
const SHOWN_CHARS: usize = 120;

/// The part of a source line a diagnostic shows, with the caret's place in it.
struct Excerpt {
    text: String,
    pad: usize,
    width: usize,
    /// Why the line is not shown as it is (long, control characters).
    note: Option<String>,
}

impl Excerpt {
    /// `line` with the span at chars `pad..pad + width`: as it is when short and
    /// printable; else at most [`SHOWN_CHARS`] around the span, cut ends marked `…`,
    /// control characters shown as `�`, and a note with the line's length in bytes.
    fn of(line: &str, pad: usize, width: usize) -> Excerpt {
        let odd = |c: char| c.is_control() && c != '\t';
        let len = line.chars().count();
        if len <= SHOWN_CHARS && !line.chars().any(odd) {
            return Excerpt {
                text: line.to_string(),
                pad,
                width,
                note: None,
            };
        }
        let from = if len > SHOWN_CHARS {
            pad.saturating_sub(SHOWN_CHARS / 4).min(len - SHOWN_CHARS)
        } else {
            0
        };
        let to = (from + SHOWN_CHARS).min(len);
        let body: String = line
            .chars()
            .skip(from)
            .take(to - from)
            .map(|c| if odd(c) { '\u{fffd}' } else { c })
            .collect();
        let lead = if from > 0 { "…" } else { "" };
        let trail = if to < len { "…" } else { "" };
        Excerpt {
            text: format!("{lead}{body}{trail}"),
            pad: pad - from + lead.chars().count(),
            width: width.min(to.saturating_sub(pad)).max(1),
            note: Some(format!(
                "the line has {} bytes; shown: characters {}..{}{}",
                line.len(),
                from + 1,
                to,
                if line.chars().any(odd) {
                    ", control characters as �"
                } else {
                    ""
                }
            )),
        }
    }
}

impl std::error::Error for Diagnostic {}

#[cfg(test)]
mod tests {
    use super::*;

    /// A binary "line" of 100 000 bytes is shown as 120 characters around the error,
    /// control characters as �, with the line's size in bytes; the caret stays under
    /// the offending character. A short printable line is shown whole.
    #[test]
    fn long_or_binary_lines_are_cut_around_the_error() {
        let mut src = "x".repeat(50_000);
        src.push('\u{1}');
        src.push_str(&"y".repeat(49_999));
        let d = Diagnostic::new("bin", &src, Span::new(50_000, 50_001), "bad byte");
        let shown = d.to_string();
        let lines: Vec<&str> = shown.lines().collect();
        assert_eq!(lines[0], "bin:1:50001: error: bad byte");
        assert_eq!(lines[1].chars().count(), SHOWN_CHARS + 2, "{shown}");
        let caret = lines[2].find('^').expect("a caret");
        let under: String = lines[1]
            .chars()
            .skip(lines[2][..caret].chars().count())
            .take(1)
            .collect();
        assert_eq!(under, "\u{fffd}");
        assert_eq!(
            lines[3],
            "= note: the line has 100000 bytes; shown: characters 49971..50090, control characters as �"
        );
        let d = Diagnostic::new("t", "ab cd\nef", Span::new(3, 5), "here");
        assert_eq!(d.to_string(), "t:1:4: error: here\nab cd\n   ^^");
    }
}
