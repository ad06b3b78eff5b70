//! Tokens of the PRISM language with byte spans; `//` comments and whitespace skipped.

use crate::diag::{Diagnostic, Span};

/// A token kind.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    /// An identifier or keyword.
    Ident(String),
    /// An integer literal.
    Int(i64),
    /// A real literal (has a `.` or an exponent).
    Real(f64),
    /// A double-quoted string.
    Str(String),
    /// A punctuation or operator symbol.
    Sym(&'static str),
    /// End of input.
    Eof,
}

impl Tok {
    /// How the token is shown in "found …".
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Int(i) => format!("`{i}`"),
            Tok::Real(r) => format!("`{r}`"),
            Tok::Str(s) => format!("\"{s}\""),
            Tok::Sym(s) => format!("`{s}`"),
            Tok::Eof => "end of file".into(),
        }
    }
}

/// A token and where it is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    /// What it is.
    pub tok: Tok,
    /// Where it is.
    pub span: Span,
}

/// Symbols, longest first so that `<=>` wins over `<=` and `<`.
const SYMBOLS: &[&str] = &[
    "<=>", "->", "<=", ">=", "!=", "=>", "<>", "..", "||", "|||", "[", "]", "(", ")", "{", "}",
    ";", ":", ",", "+", "-", "*", "/", "=", "<", ">", "&", "|", "!", "?", "'",
];

/// Splits `src` into tokens, ending with [`Tok::Eof`].
pub(crate) fn lex(name: &str, src: &str) -> Result<Vec<Token>, Diagnostic> {
    let b = src.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    let mut symbols: Vec<&'static str> = SYMBOLS.to_vec();
    symbols.sort_by_key(|s| std::cmp::Reverse(s.len()));
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let start = i;
            i += 2;
            loop {
                if i + 1 >= b.len() {
                    return Err(Diagnostic::new(
                        name,
                        src,
                        Span::new(start, start + 2),
                        "unterminated comment",
                    )
                    .expected(["`*/`"]));
                }
                if b[i] == b'*' && b[i + 1] == b'/' {
                    i += 2;
                    break;
                }
                i += 1;
            }
            continue;
        }
        let start = i;
        if c.is_ascii_alphabetic() || c == b'_' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Ident(src[start..i].to_string()),
                span: Span::new(start, i),
            });
            continue;
        }
        if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let mut real = false;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            if i < b.len() && b[i] == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit) {
                real = true;
                i += 1;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    real = true;
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text = &src[start..i];
            let span = Span::new(start, i);
            let tok = if real {
                Tok::Real(text.parse().map_err(|_| {
                    Diagnostic::new(name, src, span, "malformed number").found(format!("`{text}`"))
                })?)
            } else {
                Tok::Int(text.parse().map_err(|_| {
                    Diagnostic::new(name, src, span, "integer literal out of range")
                        .found(format!("`{text}`"))
                })?)
            };
            out.push(Token { tok, span });
            continue;
        }
        if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                i += 1;
            }
            if i >= b.len() || b[i] != b'"' {
                return Err(
                    Diagnostic::new(name, src, Span::new(start, i), "unterminated string")
                        .expected(["`\"`"]),
                );
            }
            out.push(Token {
                tok: Tok::Str(src[start + 1..i].to_string()),
                span: Span::new(start, i + 1),
            });
            i += 1;
            continue;
        }
        if let Some(s) = symbols.iter().find(|s| src[i..].starts_with(**s)) {
            i += s.len();
            out.push(Token {
                tok: Tok::Sym(s),
                span: Span::new(start, i),
            });
            continue;
        }
        let ch = src[i..].chars().next().unwrap_or('?');
        return Err(Diagnostic::new(
            name,
            src,
            Span::new(i, i + ch.len_utf8()),
            "unexpected character",
        )
        .found(format!("`{ch}`")));
    }
    out.push(Token {
        tok: Tok::Eof,
        span: Span::point(b.len()),
    });
    Ok(out)
}
