//! HOA tokens: the lexer over the text, with byte spans.

use crate::diag::{Diagnostic, Span};

#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Tok {
    /// `name:` (an identifier directly followed by a colon).
    Header(String),
    Ident(String),
    Alias(String),
    Int(u64),
    Str(String),
    Body,
    End,
    Abort,
    Punct(char),
    Eof,
}

impl Tok {
    pub(super) fn describe(&self) -> String {
        match self {
            Tok::Header(h) => format!("header `{h}:`"),
            Tok::Ident(i) => format!("`{i}`"),
            Tok::Alias(a) => format!("alias `@{a}`"),
            Tok::Int(n) => format!("integer `{n}`"),
            Tok::Str(s) => format!("string \"{s}\""),
            Tok::Body => "`--BODY--`".into(),
            Tok::End => "`--END--`".into(),
            Tok::Abort => "`--ABORT--`".into(),
            Tok::Punct(c) => format!("`{c}`"),
            Tok::Eof => "end of file".into(),
        }
    }
}

pub(super) struct Lexer<'a> {
    pub(super) name: &'a str,
    pub(super) text: &'a str,
    pub(super) pos: usize,
}

impl<'a> Lexer<'a> {
    pub(super) fn err(&self, span: Span, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::new(self.name, self.text, span, msg)
    }

    /// Skips white space and (nested) `/* */` comments.
    pub(super) fn skip(&mut self) -> Result<(), Diagnostic> {
        let b = self.text.as_bytes();
        loop {
            while self.pos < b.len() && b[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            if b[self.pos..].starts_with(b"/*") {
                let start = self.pos;
                let mut depth = 0usize;
                loop {
                    if self.pos >= b.len() {
                        return Err(self
                            .err(Span::new(start, start + 2), "unterminated comment")
                            .expected(["`*/`"])
                            .found("end of file"));
                    }
                    if b[self.pos..].starts_with(b"/*") {
                        depth += 1;
                        self.pos += 2;
                    } else if b[self.pos..].starts_with(b"*/") {
                        depth -= 1;
                        self.pos += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        self.pos += 1;
                    }
                }
            } else {
                return Ok(());
            }
        }
    }

    pub(super) fn next(&mut self) -> Result<(Tok, Span), Diagnostic> {
        self.skip()?;
        let b = self.text.as_bytes();
        let start = self.pos;
        let Some(&c) = b.get(start) else {
            return Ok((Tok::Eof, Span::point(start)));
        };
        let ident_end = |from: usize| {
            let mut i = from;
            // `.` too, for the version `v1.1` (HOA identifiers have none otherwise).
            while i < b.len()
                && (b[i].is_ascii_alphanumeric()
                    || b[i] == b'_'
                    || b[i] == b'-'
                    || (b[i] == b'.' && i > from))
            {
                i += 1;
            }
            i
        };
        let tok = if c.is_ascii_alphabetic() || c == b'_' {
            let end = ident_end(start);
            let word = self.text[start..end].to_string();
            if b.get(end) == Some(&b':') {
                self.pos = end + 1;
                Tok::Header(word)
            } else {
                self.pos = end;
                Tok::Ident(word)
            }
        } else if c.is_ascii_digit() {
            let mut end = start;
            while end < b.len() && b[end].is_ascii_digit() {
                end += 1;
            }
            self.pos = end;
            match self.text[start..end].parse::<u64>() {
                Ok(n) if n <= u32::MAX as u64 => Tok::Int(n),
                _ => {
                    return Err(self
                        .err(Span::new(start, end), "integer too large")
                        .expected([format!("at most {}", u32::MAX)]));
                }
            }
        } else if c == b'@' {
            let end = ident_end(start + 1);
            if end == start + 1 {
                return Err(self
                    .err(Span::new(start, start + 1), "alias without a name")
                    .expected(["`@name`"]));
            }
            self.pos = end;
            Tok::Alias(self.text[start + 1..end].to_string())
        } else if c == b'"' {
            let mut i = start + 1;
            let mut s = String::new();
            loop {
                let Some(ch) = self.text[i..].chars().next() else {
                    return Err(self
                        .err(Span::new(start, start + 1), "unterminated string")
                        .expected(["`\"`"])
                        .found("end of file"));
                };
                i += ch.len_utf8();
                match ch {
                    '"' => break,
                    '\\' => {
                        let Some(e) = self.text[i..].chars().next() else {
                            continue;
                        };
                        i += e.len_utf8();
                        s.push(e);
                    }
                    ch => s.push(ch),
                }
            }
            self.pos = i;
            Tok::Str(s)
        } else if b[start..].starts_with(b"--") {
            let end = ident_end(start + 2);
            let word = &self.text[start..end];
            let tok = match word {
                "--BODY--" => Tok::Body,
                "--END--" => Tok::End,
                "--ABORT--" => Tok::Abort,
                _ => {
                    return Err(self
                        .err(Span::new(start, end.max(start + 2)), "unknown `--` marker")
                        .expected(["`--BODY--`", "`--END--`", "`--ABORT--`"])
                        .found(format!("`{word}`")));
                }
            };
            self.pos = end;
            tok
        } else if b"!&|()[]{}".contains(&c) {
            self.pos = start + 1;
            Tok::Punct(c as char)
        } else {
            let ch = self.text[start..].chars().next().unwrap_or('?');
            return Err(self
                .err(
                    Span::new(start, start + ch.len_utf8()),
                    "unexpected character",
                )
                .found(format!("`{ch}`")));
        };
        Ok((tok, Span::new(start, self.pos)))
    }
}
