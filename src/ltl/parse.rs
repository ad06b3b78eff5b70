//! LTL parser for Spot's syntax, with located diagnostics. Owner: LTL front end.
//!
//! Lexemes are recognised with nom; the grammar is a precedence-climbing recursive
//! descent over them, because the lexer is context sensitive in the way Spot's is:
//! `GFp0` in operand position is `G F p0`, and `a Ub` in operator position is `a U b`.
//! Precedence, lowest first (see docs/ltl.md):
//! `-> <->` (right) < `|` (left) < `xor` (left) < `&` (left) < `U R W M` (right) <
//! prefix `! X F G` (tightest).

use super::{ApIndex, Formula, Ltl};
use crate::diag::{Diagnostic, Span};
use nom::branch::alt;
use nom::bytes::complete::{tag, take_while, take_while1};
use nom::combinator::value;
use nom::{IResult, Parser as _};
use std::collections::HashMap;

/// The deepest syntactic nesting accepted (parentheses, prefix operators,
/// right-associative chains), which bounds this parser's recursion.
pub(crate) const MAX_NESTING: u32 = 256;

/// The deepest syntax tree accepted (a leaf has depth 0; long `&`/`|` chains count
/// one level per operator), so that adversarial input cannot exhaust the stack of
/// later recursive passes (NNF, simplification, translation, printing, drop).
pub(crate) const MAX_DEPTH: u32 = 1000;

/// The most distinct atomic propositions a formula may have; the 65th is a located
/// error.
pub use super::MAX_APS;

/// Parses one formula; errors name the source `<formula>`.
pub fn parse(text: &str) -> Result<Formula, Diagnostic> {
    parse_named("<formula>", text)
}

/// Parses one formula; `source_name` is used in diagnostics.
pub fn parse_named(source_name: &str, text: &str) -> Result<Formula, Diagnostic> {
    let mut p = Parser::new(text);
    p.formula()
        .map_err(|e| e.into_diagnostic(source_name, text))
}

/// [`parse_named`] with where each proposition of the result first occurs in `text`
/// (index = [`ApIndex`]), for errors about a proposition.
pub fn parse_with_spans(source_name: &str, text: &str) -> Result<(Formula, Vec<Span>), Diagnostic> {
    let mut p = Parser::new(text);
    let f = p
        .formula()
        .map_err(|e| e.into_diagnostic(source_name, text))?;
    Ok((f, std::mem::take(&mut p.ap_spans)))
}

/// Parses a file holding one formula a line; blank lines and lines whose first
/// non-blank character is `#` are skipped. Each result carries its 1-based line
/// number, and each diagnostic points into the whole `text`.
pub fn parse_lines(source_name: &str, text: &str) -> Vec<(usize, Result<Formula, Diagnostic>)> {
    let mut out = Vec::new();
    let mut offset = 0;
    for (i, raw) in text.split('\n').enumerate() {
        let line_offset = offset;
        offset += raw.len() + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        let trimmed = line.trim_start();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let result =
            parse_named(source_name, line).map_err(|d| d.relocate(source_name, text, line_offset));
        out.push((i + 1, result));
    }
    out
}

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Bin {
    And,
    Or,
    Xor,
    Implies,
    Equiv,
    Until,
    Release,
    WeakUntil,
    StrongRelease,
}

impl Bin {
    fn build(self, a: Ltl, b: Ltl) -> Ltl {
        match self {
            Bin::And => Ltl::and(a, b),
            Bin::Or => Ltl::or(a, b),
            Bin::Xor => Ltl::xor(a, b),
            Bin::Implies => Ltl::implies(a, b),
            Bin::Equiv => Ltl::equiv(a, b),
            Bin::Until => Ltl::until(a, b),
            Bin::Release => Ltl::release(a, b),
            Bin::WeakUntil => Ltl::weak_until(a, b),
            Bin::StrongRelease => Ltl::strong_release(a, b),
        }
    }
    fn is_temporal(self) -> bool {
        matches!(
            self,
            Bin::Until | Bin::Release | Bin::WeakUntil | Bin::StrongRelease
        )
    }
}

/// A prefix operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Un {
    Not,
    Next,
    Finally,
    Globally,
}

impl Un {
    fn build(self, a: Ltl) -> Ltl {
        match self {
            Un::Not => Ltl::lnot(a),
            Un::Next => Ltl::next(a),
            Un::Finally => Ltl::finally(a),
            Un::Globally => Ltl::globally(a),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Tok {
    Const(bool),
    Ap(String),
    Un(Un),
    Bin(Bin),
    LParen,
    RParen,
    End,
    /// A word that is no proposition name (uppercase or digit start), whole word.
    BadName,
    /// A double-quoted name without its closing quote.
    Unterminated,
    /// A character that starts no lexeme.
    BadChar,
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    span: Span,
}

/// Where the lexer is: at the start of an operand, or after a complete operand.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Operand,
    Operator,
}

/// A parse error before it is attached to its source.
struct PErr {
    span: Span,
    message: String,
    expected: Vec<String>,
    found: Option<String>,
    hint: Option<String>,
}

impl PErr {
    fn new(span: Span, message: impl Into<String>) -> Self {
        PErr {
            span,
            message: message.into(),
            expected: Vec::new(),
            found: None,
            hint: None,
        }
    }
    fn expected(mut self, e: &[&str]) -> Self {
        self.expected = e.iter().map(|s| s.to_string()).collect();
        self
    }
    fn found(mut self, f: impl Into<String>) -> Self {
        self.found = Some(f.into());
        self
    }
    fn hint(mut self, h: impl Into<String>) -> Self {
        self.hint = Some(h.into());
        self
    }
    fn into_diagnostic(self, source_name: &str, text: &str) -> Diagnostic {
        let mut d = Diagnostic::new(source_name, text, self.span, self.message);
        d.expected = self.expected;
        d.found = self.found;
        d.hint = self.hint;
        d
    }
}

type R<T> = Result<T, PErr>;
type NomRes<'a, T> = IResult<&'a str, T, nom::error::Error<&'a str>>;

fn is_word_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Symbolic lexemes, longest first where one is a prefix of another.
fn symbol(input: &str) -> NomRes<'_, Tok> {
    alt((
        value(Tok::Bin(Bin::Equiv), alt((tag("<->"), tag("<=>")))),
        value(Tok::Bin(Bin::Implies), alt((tag("->"), tag("=>")))),
        value(Tok::Un(Un::Finally), tag("<>")),
        value(Tok::Un(Un::Globally), tag("[]")),
        value(Tok::Bin(Bin::And), alt((tag("&&"), tag("/\\"), tag("&")))),
        value(Tok::Bin(Bin::Or), alt((tag("||"), tag("\\/"), tag("|")))),
        value(Tok::Bin(Bin::Xor), tag("^")),
        value(Tok::Un(Un::Not), alt((tag("!"), tag("~")))),
        value(Tok::LParen, tag("(")),
        value(Tok::RParen, tag(")")),
    ))
    .parse(input)
}

fn word(input: &str) -> NomRes<'_, &str> {
    take_while1(is_word_char).parse(input)
}

fn whitespace(input: &str) -> NomRes<'_, &str> {
    take_while(char::is_whitespace).parse(input)
}

/// The body of a double-quoted name after the opening quote: the unescaped name and
/// the input after the closing quote, or `None` when the quote is never closed.
/// `\"` and `\\` are escapes; any other backslash is kept literally.
fn quoted_body(input: &str) -> Option<(String, &str)> {
    let mut name = String::new();
    let mut chars = input.char_indices();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' => return Some((name, &input[i + 1..])),
            '\\' => match chars.clone().next() {
                Some((_, e @ ('"' | '\\'))) => {
                    chars.next();
                    name.push(e);
                }
                _ => name.push('\\'),
            },
            _ => name.push(c),
        }
    }
    None
}

fn unary_letter(c: char) -> Option<Un> {
    match c {
        'X' => Some(Un::Next),
        'F' => Some(Un::Finally),
        'G' => Some(Un::Globally),
        _ => None,
    }
}

fn binary_letter(c: char) -> Option<Bin> {
    match c {
        'U' => Some(Bin::Until),
        'R' => Some(Bin::Release),
        'W' => Some(Bin::WeakUntil),
        'M' => Some(Bin::StrongRelease),
        _ => None,
    }
}

fn describe(text: &str) -> String {
    if text.is_empty() {
        "end of input".to_string()
    } else {
        format!("`{text}`")
    }
}

struct Parser<'a> {
    src: &'a str,
    pos: usize,
    aps: Vec<String>,
    /// Where each of `aps` first occurs.
    ap_spans: Vec<Span>,
    index: HashMap<String, ApIndex>,
    /// Byte offsets of the parentheses currently open.
    open: Vec<usize>,
    /// The last token consumed (for "operator used as a proposition" messages).
    prev: Option<Token>,
    nesting: u32,
}

impl<'a> Parser<'a> {
    fn new(src: &'a str) -> Self {
        Parser {
            src,
            pos: 0,
            aps: Vec::new(),
            ap_spans: Vec::new(),
            index: HashMap::new(),
            open: Vec::new(),
            prev: None,
            nesting: 0,
        }
    }

    fn text(&self, span: Span) -> &'a str {
        &self.src[span.start..span.end]
    }

    /// The next token in `mode`, without consuming it.
    fn peek(&self, mode: Mode) -> Token {
        let rest = &self.src[self.pos..];
        let start = match whitespace(rest) {
            Ok((r, _)) => self.src.len() - r.len(),
            Err(_) => self.pos,
        };
        let rest = &self.src[start..];
        let tok = |tok, len: usize| Token {
            tok,
            span: Span::new(start, start + len),
        };
        let Some(first) = rest.chars().next() else {
            // Point just after the last lexeme, not after trailing blank lines.
            return Token {
                tok: Tok::End,
                span: Span::point(self.pos),
            };
        };
        if let Ok((r, t)) = symbol(rest) {
            return tok(t, rest.len() - r.len());
        }
        if first == '"' {
            return match quoted_body(&rest[1..]) {
                Some((name, r)) => tok(Tok::Ap(name), rest.len() - r.len()),
                None => tok(Tok::Unterminated, 1),
            };
        }
        let Ok((_, w)) = word(rest) else {
            return tok(Tok::BadChar, first.len_utf8());
        };
        let second = w[1..].chars().next();
        if first.is_ascii_lowercase() || first == '_' {
            return tok(
                match w {
                    "true" => Tok::Const(true),
                    "false" => Tok::Const(false),
                    "xor" => Tok::Bin(Bin::Xor),
                    _ => Tok::Ap(w.to_string()),
                },
                w.len(),
            );
        }
        if first.is_ascii_digit() {
            return tok(
                match w {
                    "1" => Tok::Const(true),
                    "0" => Tok::Const(false),
                    _ => Tok::BadName,
                },
                w.len(),
            );
        }
        // An uppercase start: operator letters, split off one at a time.
        let splittable = |c: Option<char>| c.is_none_or(|c| c.is_ascii_alphabetic() || c == '_');
        if mode == Mode::Operator
            && let Some(b) = binary_letter(first)
            && splittable(second)
        {
            return tok(Tok::Bin(b), 1);
        }
        if w.len() == 1 {
            if let Some(u) = unary_letter(first) {
                return tok(Tok::Un(u), 1);
            }
            if let Some(b) = binary_letter(first) {
                return tok(Tok::Bin(b), 1);
            }
            return tok(Tok::BadName, 1);
        }
        // `X`, `F` or `G` followed by a letter or `_` splits off the operator, as in
        // Spot (`GFp0`, `FG a`, `GF!a`); followed by a digit it is a name Spot would
        // accept but we do not (`F1`, `X1`), since propositions start in lowercase.
        match (unary_letter(first), second) {
            (Some(u), Some(c)) if c.is_ascii_alphabetic() || c == '_' => tok(Tok::Un(u), 1),
            _ => tok(Tok::BadName, w.len()),
        }
    }

    fn bump(&mut self, t: Token) {
        self.pos = t.span.end;
        self.prev = Some(t);
    }

    fn enter(&mut self, span: Span) -> R<()> {
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            return Err(PErr::new(
                span,
                format!("formula nested too deeply (more than {MAX_NESTING} levels)"),
            )
            .hint("split the formula or remove redundant parentheses"));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.nesting -= 1;
    }

    fn formula(&mut self) -> R<Formula> {
        let (ltl, _) = self.expr()?;
        let t = self.peek(Mode::Operator);
        match t.tok {
            Tok::End => Ok(Formula {
                aps: std::mem::take(&mut self.aps),
                ltl,
            }),
            Tok::RParen => Err(PErr::new(t.span, "unmatched closing parenthesis")
                .expected(&["a binary operator or end of input"])
                .found("`)`")),
            _ => Err(self.after_operand_error(&t)),
        }
    }

    /// Checks that a node of depth `d` at `at` keeps the tree within [`MAX_DEPTH`].
    fn check_depth(d: u32, at: Span) -> R<()> {
        if d > MAX_DEPTH {
            return Err(PErr::new(
                at,
                format!("formula too large: syntax tree deeper than {MAX_DEPTH} levels"),
            )
            .hint("split the formula into smaller ones"));
        }
        Ok(())
    }

    /// Builds a binary node, keeping the tree within [`MAX_DEPTH`].
    fn node2(&self, op: Bin, at: Span, a: (Ltl, u32), b: (Ltl, u32)) -> R<(Ltl, u32)> {
        let d = 1 + a.1.max(b.1);
        Self::check_depth(d, at)?;
        Ok((op.build(a.0, b.0), d))
    }

    /// `->` and `<->`, right associative, the loosest level.
    fn expr(&mut self) -> R<(Ltl, u32)> {
        let lhs = self.or()?;
        let t = self.peek(Mode::Operator);
        match t.tok {
            Tok::Bin(op @ (Bin::Implies | Bin::Equiv)) => {
                let span = t.span;
                self.bump(t);
                self.enter(span)?;
                let rhs = self.expr()?;
                self.leave();
                self.node2(op, span, lhs, rhs)
            }
            _ => Ok(lhs),
        }
    }

    /// One left-associative level: `next` operands joined by `op`.
    fn left_assoc(&mut self, op: Bin, next: fn(&mut Self) -> R<(Ltl, u32)>) -> R<(Ltl, u32)> {
        let mut lhs = next(self)?;
        loop {
            let t = self.peek(Mode::Operator);
            if t.tok != Tok::Bin(op) {
                return Ok(lhs);
            }
            let span = t.span;
            self.bump(t);
            let rhs = next(self)?;
            lhs = self.node2(op, span, lhs, rhs)?;
        }
    }

    fn or(&mut self) -> R<(Ltl, u32)> {
        self.left_assoc(Bin::Or, Self::xor)
    }

    fn xor(&mut self) -> R<(Ltl, u32)> {
        self.left_assoc(Bin::Xor, Self::and)
    }

    fn and(&mut self) -> R<(Ltl, u32)> {
        self.left_assoc(Bin::And, Self::temporal)
    }

    /// `U R W M`, right associative, binding tighter than the boolean operators.
    fn temporal(&mut self) -> R<(Ltl, u32)> {
        let lhs = self.unary()?;
        let t = self.peek(Mode::Operator);
        match t.tok {
            Tok::Bin(op) if op.is_temporal() => {
                let span = t.span;
                self.bump(t);
                self.enter(span)?;
                let rhs = self.temporal()?;
                self.leave();
                self.node2(op, span, lhs, rhs)
            }
            _ => Ok(lhs),
        }
    }

    fn unary(&mut self) -> R<(Ltl, u32)> {
        let t = self.peek(Mode::Operand);
        if let Tok::Un(op) = t.tok {
            let span = t.span;
            self.bump(t);
            self.enter(span)?;
            let (a, d) = self.unary()?;
            self.leave();
            Self::check_depth(d + 1, span)?;
            return Ok((op.build(a), d + 1));
        }
        self.atom()
    }

    fn atom(&mut self) -> R<(Ltl, u32)> {
        let t = self.peek(Mode::Operand);
        match &t.tok {
            Tok::Const(b) => {
                let f = if *b { Ltl::True } else { Ltl::False };
                self.bump(t);
                Ok((f, 0))
            }
            Tok::Ap(name) => {
                if name.is_empty() {
                    return Err(PErr::new(t.span, "empty proposition name")
                        .expected(&["a name between the quotes"])
                        .found("`\"\"`"));
                }
                let i = self.intern(name, t.span)?;
                self.bump(t);
                Ok((Ltl::Ap(i), 0))
            }
            Tok::LParen => {
                let open = t.span;
                self.bump(t);
                self.enter(open)?;
                self.open.push(open.start);
                let inner = self.expr()?;
                self.leave();
                let close = self.peek(Mode::Operator);
                match close.tok {
                    Tok::RParen => {
                        self.open.pop();
                        self.bump(close);
                        Ok(inner)
                    }
                    Tok::End => Err(PErr::new(open, "unclosed parenthesis")
                        .expected(&["`)`"])
                        .found("end of input")
                        .hint("this `(` is never closed")),
                    _ => Err(self.after_operand_error(&close)),
                }
            }
            _ => Err(self.operand_error(&t)),
        }
    }

    /// The index of proposition `name`, new ones numbered in order of appearance; an
    /// error at the 65th distinct one (a letter is a `u64` bitmask).
    fn intern(&mut self, name: &str, at: Span) -> R<ApIndex> {
        if let Some(&i) = self.index.get(name) {
            return Ok(i);
        }
        if self.aps.len() >= MAX_APS {
            return Err(
                PErr::new(at, format!("at most {MAX_APS} atomic propositions"))
                    .expected(&["one of the 64 propositions already used"])
                    .found(format!("a 65th proposition `{name}`"))
                    .hint(
                        "letters are 64-bit masks: split the specification or encode propositions",
                    ),
            );
        }
        let i = self.aps.len() as ApIndex;
        self.aps.push(name.to_string());
        self.ap_spans.push(at);
        self.index.insert(name.to_string(), i);
        Ok(i)
    }

    /// The previous token, if it was an operator written as a single letter.
    fn prev_letter_operator(&self) -> Option<(Span, &'a str)> {
        let p = self.prev.as_ref()?;
        let text = self.text(p.span);
        let is_letter = text.len() == 1
            && text
                .chars()
                .all(|c| unary_letter(c).is_some() || binary_letter(c).is_some());
        is_letter.then_some((p.span, text))
    }

    fn operator_as_name(span: Span, letter: &str) -> PErr {
        PErr::new(
            span,
            format!(
                "`{letter}` is an LTL operator and cannot name a proposition; quote it as \"{letter}\""
            ),
        )
    }

    /// An error for a token where an operand was expected.
    fn operand_error(&self, t: &Token) -> PErr {
        let text = self.text(t.span);
        let after = match &self.prev {
            Some(p) => format!("expected a formula after `{}`", self.text(p.span)),
            None => "expected a formula".to_string(),
        };
        const OPERAND: &[&str] = &["a proposition, a constant, `(` or a prefix operator"];
        match &t.tok {
            Tok::End | Tok::RParen | Tok::Bin(_) => {
                if let Tok::Bin(_) = t.tok
                    && text.len() == 1
                    && text.chars().all(|c| binary_letter(c).is_some())
                {
                    return Self::operator_as_name(t.span, text);
                }
                if let Some((span, letter)) = self.prev_letter_operator() {
                    return Self::operator_as_name(span, letter);
                }
                if t.tok == Tok::End && self.prev.is_none() {
                    return PErr::new(t.span, "empty formula")
                        .expected(&["a formula"])
                        .found("end of input");
                }
                if t.tok == Tok::RParen && matches!(&self.prev, Some(p) if p.tok == Tok::LParen) {
                    return PErr::new(t.span, "empty parentheses")
                        .expected(&["a formula inside `(` `)`"])
                        .found("`)`");
                }
                let message = match (&self.prev, &t.tok) {
                    (None, Tok::Bin(_)) => format!("`{text}` needs a left operand"),
                    _ => after,
                };
                PErr::new(t.span, message)
                    .expected(OPERAND)
                    .found(describe(text))
            }
            Tok::BadName => Self::bad_name(t.span, text),
            Tok::Unterminated => Self::unterminated(t.span),
            Tok::BadChar => Self::bad_char(t.span, text, OPERAND),
            // Operand starts are handled by the caller; keep a sensible fallback.
            _ => PErr::new(t.span, after)
                .expected(OPERAND)
                .found(describe(text)),
        }
    }

    /// An error for a token after a complete operand that continues nothing.
    fn after_operand_error(&self, t: &Token) -> PErr {
        let text = self.text(t.span);
        let expected: &[&str] = if self.open.is_empty() {
            &["a binary operator or end of input"]
        } else {
            &["a binary operator or `)`"]
        };
        match &t.tok {
            Tok::BadChar => Self::bad_char(t.span, text, expected),
            Tok::Unterminated => Self::unterminated(t.span),
            Tok::RParen => PErr::new(t.span, "unmatched closing parenthesis")
                .expected(expected)
                .found("`)`"),
            _ => {
                let mut e = PErr::new(t.span, format!("unexpected {}", describe(text)))
                    .expected(expected)
                    .found(describe(text));
                if matches!(t.tok, Tok::Ap(_) | Tok::Const(_) | Tok::LParen | Tok::Un(_)) {
                    e = e.hint("two formulas in a row need an operator between them, e.g. `&`");
                }
                e
            }
        }
    }

    fn bad_name(span: Span, text: &str) -> PErr {
        PErr::new(span, format!("`{text}` is not a proposition name"))
            .expected(&["a name starting with a lowercase letter or `_`"])
            .found(format!("`{text}`"))
            .hint(format!(
                "quote it as \"{text}\", or separate operators with spaces"
            ))
    }

    fn unterminated(span: Span) -> PErr {
        PErr::new(span, "unterminated quoted proposition name")
            .expected(&["a closing `\"`"])
            .found("end of input")
    }

    fn bad_char(span: Span, text: &str, expected: &[&str]) -> PErr {
        let hint = match text {
            "-" => Some("`->` is implication"),
            "=" => Some("`=>` is implication, `<=>` equivalence"),
            "<" => Some("`<->` is equivalence, `<>` is F"),
            "[" | "]" => Some("`[]` is G"),
            "/" | "\\" => Some("`/\\` is and, `\\/` is or"),
            "#" => Some("comments must be on a line of their own"),
            _ => None,
        };
        let mut e = PErr::new(span, format!("unexpected character `{text}`"))
            .expected(expected)
            .found(format!("`{text}`"));
        if let Some(h) = hint {
            e = e.hint(h);
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::Ltl::*;

    fn p(s: &str) -> Ltl {
        match parse(s) {
            Ok(f) => f.ltl,
            Err(d) => panic!("{s:?} failed:\n{d}"),
        }
    }
    fn aps(s: &str) -> Vec<String> {
        parse(s).map(|f| f.aps).unwrap_or_default()
    }
    fn err(s: &str) -> Diagnostic {
        match parse(s) {
            Ok(f) => panic!("{s:?} parsed as {f}"),
            Err(d) => d,
        }
    }
    fn a() -> Ltl {
        Ap(0)
    }
    fn b() -> Ltl {
        Ap(1)
    }
    fn c() -> Ltl {
        Ap(2)
    }

    #[test]
    fn atoms_and_constants() {
        assert_eq!(p("a"), a());
        assert_eq!(p("true"), True);
        assert_eq!(p("1"), True);
        assert_eq!(p("false"), False);
        assert_eq!(p("0"), False);
        assert_eq!(p(" _x1_B "), a());
        assert_eq!(aps("_x1_B"), vec!["_x1_B"]);
        assert_eq!(p("\"U\""), a());
        assert_eq!(aps("\"a b\" & \"U\""), vec!["a b", "U"]);
        assert_eq!(aps(r#""q\"uote\\d""#), vec![r#"q"uote\d"#]);
        assert_eq!(aps("b & a & b & c"), vec!["b", "a", "c"]);
    }

    #[test]
    fn operator_spellings() {
        for s in ["!a", "~a"] {
            assert_eq!(p(s), Ltl::lnot(a()), "{s}");
        }
        for s in ["a & b", "a && b", "a /\\ b", "a&b"] {
            assert_eq!(p(s), Ltl::and(a(), b()), "{s}");
        }
        for s in ["a | b", "a || b", "a \\/ b"] {
            assert_eq!(p(s), Ltl::or(a(), b()), "{s}");
        }
        for s in ["a -> b", "a => b", "a->b"] {
            assert_eq!(p(s), Ltl::implies(a(), b()), "{s}");
        }
        for s in ["a <-> b", "a <=> b"] {
            assert_eq!(p(s), Ltl::equiv(a(), b()), "{s}");
        }
        for s in ["a xor b", "a ^ b"] {
            assert_eq!(p(s), Ltl::xor(a(), b()), "{s}");
        }
        assert_eq!(p("F a"), Ltl::finally(a()));
        assert_eq!(p("<> a"), Ltl::finally(a()));
        assert_eq!(p("G a"), Ltl::globally(a()));
        assert_eq!(p("[]a"), Ltl::globally(a()));
        assert_eq!(p("X a"), Ltl::next(a()));
        assert_eq!(p("a U b"), Ltl::until(a(), b()));
        assert_eq!(p("a R b"), Ltl::release(a(), b()));
        assert_eq!(p("a W b"), Ltl::weak_until(a(), b()));
        assert_eq!(p("a M b"), Ltl::strong_release(a(), b()));
    }

    /// Expected trees are Spot 2.13's own reading (`spot.formula(s)` printed with
    /// `parenth=True`), checked by hand when this table was written.
    #[test]
    fn precedence_and_associativity_as_spot() {
        assert_eq!(p("a U b U c"), Ltl::until(a(), Ltl::until(b(), c())));
        assert_eq!(p("a -> b -> c"), Ltl::implies(a(), Ltl::implies(b(), c())));
        assert_eq!(p("a <-> b -> c"), Ltl::equiv(a(), Ltl::implies(b(), c())));
        assert_eq!(p("a -> b <-> c"), Ltl::implies(a(), Ltl::equiv(b(), c())));
        assert_eq!(p("a | b & c"), Ltl::or(a(), Ltl::and(b(), c())));
        assert_eq!(p("a xor b | c"), Ltl::or(Ltl::xor(a(), b()), c()));
        assert_eq!(p("a xor b & c"), Ltl::xor(a(), Ltl::and(b(), c())));
        assert_eq!(p("a & b U c"), Ltl::and(a(), Ltl::until(b(), c())));
        assert_eq!(p("F a U b"), Ltl::until(Ltl::finally(a()), b()));
        assert_eq!(p("!a U b"), Ltl::until(Ltl::lnot(a()), b()));
        assert_eq!(p("a R b W c"), Ltl::release(a(), Ltl::weak_until(b(), c())));
        assert_eq!(
            p("a M b U c"),
            Ltl::strong_release(a(), Ltl::until(b(), c()))
        );
        assert_eq!(p("a & b & c"), Ltl::and(Ltl::and(a(), b()), c()));
        assert_eq!(p("a | b | c"), Ltl::or(Ltl::or(a(), b()), c()));
        assert_eq!(
            p("a & b -> c | d <-> e"),
            Ltl::implies(Ltl::and(a(), b()), Ltl::equiv(Ltl::or(c(), Ap(3)), Ap(4)))
        );
        assert_eq!(
            p("G F a & G !c"),
            Ltl::and(
                Ltl::globally(Ltl::finally(a())),
                Ltl::globally(Ltl::lnot(b()))
            )
        );
        assert_eq!(p("(a | b) & c"), Ltl::and(Ltl::or(a(), b()), c()));
    }

    #[test]
    fn glued_operator_letters_as_spot() {
        assert_eq!(p("GFp0"), Ltl::globally(Ltl::finally(a())));
        assert_eq!(aps("GFp0"), vec!["p0"]);
        assert_eq!(p("XFp2"), Ltl::next(Ltl::finally(a())));
        assert_eq!(p("FGXa"), Ltl::finally(Ltl::globally(Ltl::next(a()))));
        assert_eq!(p("Foo_Bar"), Ltl::finally(a()));
        assert_eq!(aps("Foo_Bar"), vec!["oo_Bar"]);
        assert_eq!(p("Xtrue"), Ltl::next(True));
        assert_eq!(p("F_a"), Ltl::finally(a()));
        assert_eq!(p("a Ub"), Ltl::until(a(), b()));
        assert_eq!(p("a UXb"), Ltl::until(a(), Ltl::next(b())));
        assert_eq!(p("Fp0 -> (!p1 U p0)"), {
            Ltl::implies(Ltl::finally(a()), Ltl::until(Ltl::lnot(b()), a()))
        });
        // lowercase start: one proposition, as in Spot
        assert_eq!(aps("aUb"), vec!["aUb"]);
        assert_eq!(aps("p0Up1"), vec!["p0Up1"]);
        assert_eq!(aps("xorb"), vec!["xorb"]);
    }

    fn msg(s: &str) -> String {
        err(s).message
    }

    #[test]
    fn operator_letters_as_names_get_their_own_message() {
        for (s, letter, col) in [
            ("a U", "U", 3),
            ("X", "X", 1),
            ("G U b", "U", 3),
            ("(a W)", "W", 4),
            ("F G", "G", 3),
            ("X & a", "X", 1),
            ("R", "R", 1),
        ] {
            let d = err(s);
            assert_eq!(
                d.message,
                format!(
                    "`{letter}` is an LTL operator and cannot name a proposition; quote it as \"{letter}\""
                ),
                "{s}"
            );
            assert_eq!(d.line_col(), (1, col), "{s}");
        }
    }

    #[test]
    fn error_kinds() {
        assert_eq!(msg(""), "empty formula");
        assert_eq!(msg("   "), "empty formula");
        let d = err("a & (b | c");
        assert_eq!(d.message, "unclosed parenthesis");
        assert_eq!(d.span, Span::new(4, 5));
        let d = err("((a) & (b)");
        assert_eq!(d.span, Span::new(0, 1));
        assert_eq!(msg("a)"), "unmatched closing parenthesis");
        assert_eq!(msg("a b"), "unexpected `b`");
        assert_eq!(err("(a b)").expected, vec!["a binary operator or `)`"]);
        assert_eq!(
            err("(a) b").expected,
            vec!["a binary operator or end of input"]
        );
        assert_eq!(err("a b").span, Span::new(2, 3));
        assert_eq!(msg("a &"), "expected a formula after `&`");
        assert_eq!(msg("& a"), "`&` needs a left operand");
        assert_eq!(msg("()"), "empty parentheses");
        assert_eq!(msg("\"abc"), "unterminated quoted proposition name");
        assert_eq!(msg("\"\""), "empty proposition name");
        assert_eq!(msg("a - b"), "unexpected character `-`");
        assert_eq!(msg("a é b"), "unexpected character `é`");
        assert_eq!(msg("Abc"), "`Abc` is not a proposition name");
        assert_eq!(msg("F1"), "`F1` is not a proposition name");
        assert_eq!(
            msg("FG"),
            "`G` is an LTL operator and cannot name a proposition; quote it as \"G\""
        );
        assert_eq!(p("FG a"), Ltl::finally(Ltl::globally(a())));
        assert_eq!(p("GF!a"), Ltl::globally(Ltl::finally(Ltl::lnot(a()))));
        assert_eq!(msg("GF1"), "`F1` is not a proposition name");
        assert_eq!(msg("FG1a"), "`G1a` is not a proposition name");
        assert_eq!(msg("FA"), "`A` is not a proposition name");
        assert_eq!(msg("12"), "`12` is not a proposition name");
        assert!(msg(&"(".repeat(1000)).contains("nested too deeply"));
        assert!(msg(&"!".repeat(1000)).contains("nested too deeply"));
        assert!(msg(&"a U ".repeat(1000)).contains("nested too deeply"));
        let chain = vec!["a"; 1002].join(" & ");
        assert!(msg(&chain).contains("deeper than 1000 levels"));
        let chain = vec!["a"; 1001].join(" | ");
        let f = parse(&chain).expect("a chain of 1000 operators is within the limit");
        assert_eq!(parse(&f.to_spot()).as_ref(), Ok(&f));
        let g = crate::ltl::simplify::simplify(&crate::ltl::nnf::negate(&f.ltl));
        assert_eq!(g, Ltl::lnot(a()));
        let w = crate::ltl::eval::Lasso::new(vec![], vec![1]);
        assert!(crate::ltl::eval::eval(&f.ltl, &w));
        let deep = format!("{}({chain})", "!".repeat(200));
        assert!(msg(&deep).contains("deeper than 1000 levels"));
        // Within the limit, deep formulas parse.
        assert!(parse(&format!("{}a{}", "(".repeat(200), ")".repeat(200))).is_ok());
    }

    #[test]
    fn rendered_caret_points_at_the_span() {
        let d = err("G F a & (b U");
        let s = d.to_string();
        assert!(
            s.starts_with("<formula>:1:12: error: `U` is an LTL operator"),
            "{s}"
        );
        let d = err("G F a & (b U c");
        assert_eq!(
            d.to_string(),
            "<formula>:1:9: error: unclosed parenthesis\nG F a & (b U c\n        ^ expected `)`; found end of input\n= hint: this `(` is never closed"
        );
    }

    #[test]
    fn lines_skip_comments_and_relocate() {
        let text = "# header\n\nG a\n  # indented comment\na &\r\nF b\n";
        let res = parse_lines("f.ltl", text);
        let lines: Vec<usize> = res.iter().map(|(l, _)| *l).collect();
        assert_eq!(lines, vec![3, 5, 6]);
        assert!(res[0].1.is_ok() && res[2].1.is_ok());
        let d = res[1].1.clone().unwrap_err();
        assert_eq!(d.source_name, "f.ltl");
        assert_eq!(d.line_col(), (5, 4));
        assert!(
            d.to_string()
                .starts_with("f.ltl:5:4: error: expected a formula after `&`\na &")
        );
    }
}

/// Property tests: no input makes the parser panic, and printing then parsing gives
/// the same tree back.
#[cfg(test)]
mod props {
    use super::*;
    use crate::ltl::random::strategies::arb_ltl;
    use proptest::prelude::*;

    /// Renumbers propositions in order of first appearance (left to right, as the
    /// printer writes them) and names them, so the tree is what parsing would build.
    fn normalise(f: &Ltl, names: &[String]) -> Formula {
        fn go(f: &Ltl, map: &mut Vec<u32>) -> Ltl {
            use Ltl::*;
            let mut rec = |g: &Ltl| go(g, map);
            match f {
                True => True,
                False => False,
                Ap(i) => {
                    let j = match map.iter().position(|x| x == i) {
                        Some(j) => j,
                        None => {
                            map.push(*i);
                            map.len() - 1
                        }
                    };
                    Ap(j as u32)
                }
                Not(a) => Ltl::lnot(rec(a)),
                Next(a) => Ltl::next(rec(a)),
                Finally(a) => Ltl::finally(rec(a)),
                Globally(a) => Ltl::globally(rec(a)),
                And(a, b) => {
                    let x = rec(a);
                    Ltl::and(x, rec(b))
                }
                Or(a, b) => {
                    let x = rec(a);
                    Ltl::or(x, rec(b))
                }
                Implies(a, b) => {
                    let x = rec(a);
                    Ltl::implies(x, rec(b))
                }
                Equiv(a, b) => {
                    let x = rec(a);
                    Ltl::equiv(x, rec(b))
                }
                Xor(a, b) => {
                    let x = rec(a);
                    Ltl::xor(x, rec(b))
                }
                Until(a, b) => {
                    let x = rec(a);
                    Ltl::until(x, rec(b))
                }
                Release(a, b) => {
                    let x = rec(a);
                    Ltl::release(x, rec(b))
                }
                WeakUntil(a, b) => {
                    let x = rec(a);
                    Ltl::weak_until(x, rec(b))
                }
                StrongRelease(a, b) => {
                    let x = rec(a);
                    Ltl::strong_release(x, rec(b))
                }
            }
        }
        let mut map = Vec::new();
        let ltl = go(f, &mut map);
        Formula {
            aps: map.iter().map(|&i| names[i as usize].clone()).collect(),
            ltl,
        }
    }

    fn soup() -> impl Strategy<Value = String> {
        let piece = prop_oneof![
            Just("a".to_string()),
            Just("b".to_string()),
            Just("p0".to_string()),
            Just("U".to_string()),
            Just("R".to_string()),
            Just("W".to_string()),
            Just("M".to_string()),
            Just("X".to_string()),
            Just("F".to_string()),
            Just("G".to_string()),
            Just("GF".to_string()),
            Just("!".to_string()),
            Just("~".to_string()),
            Just("&".to_string()),
            Just("&&".to_string()),
            Just("|".to_string()),
            Just("->".to_string()),
            Just("<->".to_string()),
            Just("<=>".to_string()),
            Just("<>".to_string()),
            Just("[]".to_string()),
            Just("<".to_string()),
            Just("-".to_string()),
            Just("/\\".to_string()),
            Just("\\".to_string()),
            Just("xor".to_string()),
            Just("^".to_string()),
            Just("(".to_string()),
            Just(")".to_string()),
            Just("\"".to_string()),
            Just("\"q\"".to_string()),
            Just("true".to_string()),
            Just("0".to_string()),
            Just(" ".to_string()),
            Just("\n".to_string()),
            Just("é".to_string()),
            "\\PC{0,3}",
        ];
        proptest::collection::vec(piece, 0..24).prop_map(|v| v.concat())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]

        #[test]
        fn never_panics_on_unicode(s in "\\PC{0,40}") {
            let _ = parse(&s);
            let _ = parse_lines("x.ltl", &s);
        }

        #[test]
        fn never_panics_on_operator_soup(s in soup()) {
            match parse(&s) {
                Ok(f) => {
                    // Whatever parses must print back to the same tree.
                    let again = parse(&f.to_spot());
                    prop_assert_eq!(again.as_ref().ok(), Some(&f), "{}", f.to_spot());
                }
                Err(d) => {
                    prop_assert!(d.span.start <= s.len() && d.span.end <= s.len());
                    let _ = d.to_string();
                }
            }
        }

        #[test]
        fn print_parse_round_trip(f in arb_ltl(4, 6), quoted in any::<bool>()) {
            let names: Vec<String> = if quoted {
                vec!["U".into(), "a b".into(), "q\"\\".into(), "true".into()]
            } else {
                vec!["p0".into(), "b".into(), "_c".into(), "xorb".into()]
            };
            let f = normalise(&f, &names);
            let text = f.to_spot();
            match parse(&text) {
                Ok(g) => prop_assert_eq!(g, f, "{}", text),
                Err(d) => prop_assert!(false, "{} failed:\n{}", text, d),
            }
        }
    }
}
