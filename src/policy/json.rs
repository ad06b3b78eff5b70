//! A small JSON reader that keeps the byte span of every value and key, so that policy
//! errors (an unknown state, an action not enabled) point at the offending text.
//! serde_json locates syntax errors only; the policy readers need spans of values.

use crate::diag::{Diagnostic, Span};

/// A JSON value with its span.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Json {
    /// Where the value is in the source.
    pub span: Span,
    /// The value.
    pub value: Value,
}

/// The JSON value kinds; objects keep their key order and key spans.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value {
    /// `null`.
    Null,
    /// `true` / `false`.
    Bool(bool),
    /// A number.
    Number(f64),
    /// A string (escapes decoded).
    String(String),
    /// An array.
    Array(Vec<Json>),
    /// An object: (key, key span, value), in source order.
    Object(Vec<(String, Span, Json)>),
}

impl Json {
    /// A short description of the kind, for "found …" in diagnostics.
    pub(crate) fn kind(&self) -> &'static str {
        match self.value {
            Value::Null => "null",
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::String(_) => "a string",
            Value::Array(_) => "an array",
            Value::Object(_) => "an object",
        }
    }
}

/// Parses `text` as one JSON document; errors name `source_name`.
pub(crate) fn parse(source_name: &str, text: &str) -> Result<Json, Diagnostic> {
    let mut p = Parser {
        name: source_name,
        text,
        bytes: text.as_bytes(),
        pos: 0,
        depth: 0,
    };
    p.ws();
    let v = p.value()?;
    p.ws();
    if p.pos < p.bytes.len() {
        return Err(p
            .err(
                Span::new(p.pos, p.pos + 1),
                "trailing characters after the JSON document",
            )
            .expected(["end of file"])
            .found(p.found()));
    }
    Ok(v)
}

/// Nesting limit (a policy file is at most three levels deep; this guards the stack).
const MAX_DEPTH: usize = 64;

struct Parser<'a> {
    name: &'a str,
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
    depth: usize,
}

impl Parser<'_> {
    fn err(&self, span: Span, msg: impl Into<String>) -> Diagnostic {
        // A caret one past the end (e.g. at end of file) is clamped to the text.
        let n = self.text.len();
        let span = Span::new(span.start.min(n), span.end.min(n));
        Diagnostic::new(self.name, self.text, span, msg)
    }
    fn found(&self) -> String {
        match self.text[self.pos..].chars().next() {
            None => "end of file".into(),
            Some(c) => format!("`{c}`"),
        }
    }
    fn ws(&mut self) {
        while self.pos < self.bytes.len()
            && matches!(self.bytes[self.pos], b' ' | b'\t' | b'\n' | b'\r')
        {
            self.pos += 1;
        }
    }
    fn value(&mut self) -> Result<Json, Diagnostic> {
        let start = self.pos;
        let Some(&b) = self.bytes.get(self.pos) else {
            return Err(self
                .err(Span::point(self.pos), "unexpected end of the JSON document")
                .expected(["a JSON value"])
                .found("end of file"));
        };
        let value = match b {
            b'{' => self.nested(|p| p.object())?,
            b'[' => self.nested(|p| p.array())?,
            b'"' => Value::String(self.string()?),
            b't' => self.word("true", Value::Bool(true))?,
            b'f' => self.word("false", Value::Bool(false))?,
            b'n' => self.word("null", Value::Null)?,
            b'-' | b'0'..=b'9' => self.number()?,
            _ => {
                return Err(self
                    .err(Span::new(self.pos, self.pos + 1), "not a JSON value")
                    .expected(["a JSON value"])
                    .found(self.found()));
            }
        };
        Ok(Json {
            span: Span::new(start, self.pos),
            value,
        })
    }
    fn nested(
        &mut self,
        f: impl FnOnce(&mut Self) -> Result<Value, Diagnostic>,
    ) -> Result<Value, Diagnostic> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.err(
                Span::point(self.pos),
                format!("JSON nested deeper than {MAX_DEPTH} levels"),
            ));
        }
        let v = f(self);
        self.depth -= 1;
        v
    }
    fn word(&mut self, w: &str, v: Value) -> Result<Value, Diagnostic> {
        if self.text[self.pos..].starts_with(w) {
            self.pos += w.len();
            Ok(v)
        } else {
            let end = self.text[self.pos..]
                .find(|c: char| !c.is_alphanumeric())
                .map_or(self.text.len(), |i| self.pos + i);
            Err(self
                .err(
                    Span::new(self.pos, end.max(self.pos + 1)),
                    "not a JSON value",
                )
                .expected(["a JSON value"])
                .found(format!(
                    "`{}`",
                    &self.text[self.pos..end.max(self.pos + 1).min(self.text.len())]
                )))
        }
    }
    fn number(&mut self) -> Result<Value, Diagnostic> {
        let start = self.pos;
        while self.pos < self.bytes.len()
            && matches!(
                self.bytes[self.pos],
                b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9'
            )
        {
            self.pos += 1;
        }
        let s = &self.text[start..self.pos];
        match s.parse::<f64>() {
            Ok(x) if x.is_finite() && !s.starts_with("-.") && !s.starts_with('.') => {
                Ok(Value::Number(x))
            }
            _ => Err(self
                .err(Span::new(start, self.pos), "malformed number")
                .expected(["a JSON number"])
                .found(format!("`{s}`"))),
        }
    }
    fn string(&mut self) -> Result<String, Diagnostic> {
        let start = self.pos;
        self.pos += 1;
        let mut out = String::new();
        loop {
            let Some(c) = self.text[self.pos..].chars().next() else {
                return Err(self
                    .err(Span::new(start, self.pos), "unterminated string")
                    .expected(["`\"`"])
                    .found("end of file"));
            };
            match c {
                '"' => {
                    self.pos += 1;
                    return Ok(out);
                }
                '\\' => {
                    let esc = self.pos;
                    self.pos += 1;
                    let e = self.bytes.get(self.pos).copied();
                    self.pos += 1;
                    match e {
                        Some(b'"') => out.push('"'),
                        Some(b'\\') => out.push('\\'),
                        Some(b'/') => out.push('/'),
                        Some(b'b') => out.push('\u{8}'),
                        Some(b'f') => out.push('\u{c}'),
                        Some(b'n') => out.push('\n'),
                        Some(b'r') => out.push('\r'),
                        Some(b't') => out.push('\t'),
                        Some(b'u') => {
                            let hex = self
                                .text
                                .get(self.pos..self.pos + 4)
                                .and_then(|h| u32::from_str_radix(h, 16).ok());
                            match hex.and_then(char::from_u32) {
                                Some(ch) => {
                                    out.push(ch);
                                    self.pos += 4;
                                }
                                None => {
                                    return Err(self
                                        .err(Span::new(esc, (self.pos + 4).min(self.text.len())), "bad \\u escape")
                                        .hint("surrogate pairs are not supported; write the character itself"));
                                }
                            }
                        }
                        _ => {
                            return Err(self
                                .err(
                                    Span::new(esc, self.pos.min(self.text.len())),
                                    "bad escape in a string",
                                )
                                .expected(["\\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX"]));
                        }
                    }
                }
                '\n' => {
                    return Err(self
                        .err(Span::new(start, self.pos), "unterminated string")
                        .expected(["`\"`"])
                        .found("end of line"));
                }
                c => {
                    out.push(c);
                    self.pos += c.len_utf8();
                }
            }
        }
    }
    fn array(&mut self) -> Result<Value, Diagnostic> {
        self.pos += 1;
        let mut items = Vec::new();
        self.ws();
        if self.bytes.get(self.pos) == Some(&b']') {
            self.pos += 1;
            return Ok(Value::Array(items));
        }
        loop {
            self.ws();
            items.push(self.value()?);
            self.ws();
            match self.bytes.get(self.pos) {
                Some(b',') => self.pos += 1,
                Some(b']') => {
                    self.pos += 1;
                    return Ok(Value::Array(items));
                }
                _ => {
                    return Err(self
                        .err(
                            Span::new(self.pos, self.pos + 1),
                            "expected `,` or `]` in an array",
                        )
                        .expected(["`,`", "`]`"])
                        .found(self.found()));
                }
            }
        }
    }
    fn object(&mut self) -> Result<Value, Diagnostic> {
        self.pos += 1;
        let mut members = Vec::new();
        self.ws();
        if self.bytes.get(self.pos) == Some(&b'}') {
            self.pos += 1;
            return Ok(Value::Object(members));
        }
        loop {
            self.ws();
            if self.bytes.get(self.pos) != Some(&b'"') {
                return Err(self
                    .err(
                        Span::new(self.pos, self.pos + 1),
                        "expected a key (a string) in an object",
                    )
                    .expected(["`\"`"])
                    .found(self.found()));
            }
            let ks = self.pos;
            let key = self.string()?;
            let kspan = Span::new(ks, self.pos);
            self.ws();
            if self.bytes.get(self.pos) != Some(&b':') {
                return Err(self
                    .err(
                        Span::new(self.pos, self.pos + 1),
                        "expected `:` after a key",
                    )
                    .expected(["`:`"])
                    .found(self.found()));
            }
            self.pos += 1;
            self.ws();
            let v = self.value()?;
            if members
                .iter()
                .any(|(k, _, _): &(String, Span, Json)| *k == key)
            {
                return Err(self.err(kspan, format!("duplicate key `{key}`")));
            }
            members.push((key, kspan, v));
            self.ws();
            match self.bytes.get(self.pos) {
                Some(b',') => self.pos += 1,
                Some(b'}') => {
                    self.pos += 1;
                    return Ok(Value::Object(members));
                }
                _ => {
                    return Err(self
                        .err(
                            Span::new(self.pos, self.pos + 1),
                            "expected `,` or `}` in an object",
                        )
                        .expected(["`,`", "`}`"])
                        .found(self.found()));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_keep_their_spans_and_agree_with_serde_json() {
        let text = r#"{"a": [1, -2.5e1, "x\"y\u00e9"], "b": {"c": null, "d": true}}"#;
        let v = parse("t", text).unwrap();
        let Value::Object(m) = &v.value else { panic!() };
        assert_eq!(&text[m[0].1.start..m[0].1.end], "\"a\"");
        let Value::Array(items) = &m[0].2.value else {
            panic!()
        };
        assert_eq!(&text[items[1].span.start..items[1].span.end], "-2.5e1");
        assert_eq!(items[1].value, Value::Number(-25.0));
        assert_eq!(items[2].value, Value::String("x\"yé".into()));
        let reference: serde_json::Value = serde_json::from_str(text).unwrap();
        assert_eq!(reference["a"][2], "x\"yé");
        for bad in [
            "{",
            "[1,]",
            "{\"a\" 1}",
            "tru",
            "\"abc",
            "1 2",
            "{\"a\":1,\"a\":2}",
            "01x",
        ] {
            assert!(parse("t", bad).is_err(), "{bad}");
        }
    }
}
