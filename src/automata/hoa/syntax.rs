//! HOA syntax: the recursive-descent parser from tokens to a raw automaton (header,
//! body, label and acceptance expressions), not yet checked against its own header.

use std::collections::HashMap;

use super::lexer::{Lexer, Tok};
use crate::diag::{Diagnostic, Span};

/// A label expression over AP indices and aliases.
#[derive(Clone, Debug)]
pub(super) enum Label {
    True,
    False,
    Ap(u64, Span),
    Alias(String, Span),
    Not(Box<Label>),
    And(Box<Label>, Box<Label>),
    Or(Box<Label>, Box<Label>),
}

/// An acceptance condition.
#[derive(Clone, Debug)]
pub(super) enum Acc {
    True,
    False,
    Inf(u64, bool, Span),
    Fin(u64, bool, Span),
    And(Box<Acc>, Box<Acc>),
    /// A disjunction, with the span of the whole `x | y | …` chain it belongs to.
    Or(Box<Acc>, Box<Acc>, Span),
}

pub(super) struct RawEdge {
    pub(super) label: Option<(Label, Span)>,
    pub(super) target: u64,
    pub(super) target_span: Span,
    pub(super) marks: Vec<(u64, Span)>,
}

pub(super) struct RawState {
    pub(super) id: u64,
    pub(super) span: Span,
    pub(super) label: Option<(Label, Span)>,
    pub(super) marks: Vec<(u64, Span)>,
    pub(super) edges: Vec<RawEdge>,
}

#[derive(Default)]
pub(super) struct RawAutomaton {
    pub(super) name: Option<String>,
    pub(super) tool: Option<String>,
    pub(super) states: Option<(u64, Span)>,
    pub(super) starts: Vec<(u64, Span)>,
    pub(super) aps: Option<(Vec<(String, Span)>, Span)>,
    pub(super) aliases: HashMap<String, Label>,
    pub(super) acceptance: Option<(u64, Acc, Span)>,
    pub(super) acc_name: Option<(String, Span)>,
    pub(super) body: Vec<RawState>,
    /// Where the header starts (the `HOA:` token).
    pub(super) start: usize,
}

pub(super) struct Parser<'a> {
    pub(super) lex: Lexer<'a>,
    pub(super) tok: Tok,
    pub(super) span: Span,
    /// Nesting depth of `(` and `!` in the expression being parsed.
    pub(super) depth: usize,
}

/// The deepest nesting of `(` and `!` an expression may have (the parser and the DNF
/// conversion recurse once per level).
pub const MAX_NESTING: usize = 256;

pub(super) type PResult<T> = Result<T, Diagnostic>;

impl<'a> Parser<'a> {
    pub(super) fn new(name: &'a str, text: &'a str) -> PResult<Self> {
        let mut lex = Lexer { name, text, pos: 0 };
        let (tok, span) = lex.next()?;
        Ok(Parser {
            lex,
            tok,
            span,
            depth: 0,
        })
    }

    pub(super) fn bump(&mut self) -> PResult<(Tok, Span)> {
        let (t, s) = self.lex.next()?;
        Ok((
            std::mem::replace(&mut self.tok, t),
            std::mem::replace(&mut self.span, s),
        ))
    }

    pub(super) fn err(&self, span: Span, msg: impl Into<String>) -> Diagnostic {
        self.lex.err(span, msg)
    }

    pub(super) fn unexpected<I: IntoIterator<Item = S>, S: Into<String>>(
        &self,
        msg: &str,
        expected: I,
    ) -> Diagnostic {
        self.err(self.span, msg)
            .expected(expected)
            .found(self.tok.describe())
    }

    pub(super) fn int(&mut self, what: &str) -> PResult<(u64, Span)> {
        match self.tok {
            Tok::Int(n) => {
                let (_, s) = self.bump()?;
                Ok((n, s))
            }
            _ => Err(self.unexpected(&format!("expected {what}"), [what])),
        }
    }

    pub(super) fn string(&mut self, what: &str) -> PResult<(String, Span)> {
        match &self.tok {
            Tok::Str(s) => {
                let s = s.clone();
                let (_, sp) = self.bump()?;
                Ok((s, sp))
            }
            _ => Err(self.unexpected(&format!("expected {what}"), [what])),
        }
    }

    pub(super) fn punct(&mut self, c: char) -> PResult<Span> {
        if self.tok == Tok::Punct(c) {
            Ok(self.bump()?.1)
        } else {
            Err(self.unexpected(&format!("expected `{c}`"), [format!("`{c}`")]))
        }
    }

    pub(super) fn at_punct(&self, c: char) -> bool {
        self.tok == Tok::Punct(c)
    }

    /// A state number, or a conjunction of them (universal branching, refused).
    pub(super) fn state_conj(&mut self, what: &str) -> PResult<(u64, Span)> {
        let (n, s) = self.int(what)?;
        if self.at_punct('&') {
            let amp = self.span;
            return Err(self
                .err(
                    Span::new(s.start, amp.end),
                    "universal branching (a conjunction of states) is not supported",
                )
                .hint("kobuchi reads nondeterministic Büchi automata, not alternating ones"));
        }
        Ok((n, s))
    }

    // label-expr := and ('|' and)* ; and := not ('&' not)* ; not := '!' not | atom
    pub(super) fn label(&mut self) -> PResult<Label> {
        let mut l = self.label_and()?;
        while self.at_punct('|') {
            self.bump()?;
            let r = self.label_and()?;
            l = Label::Or(Box::new(l), Box::new(r));
        }
        Ok(l)
    }
    pub(super) fn label_and(&mut self) -> PResult<Label> {
        let mut l = self.label_not()?;
        while self.at_punct('&') {
            self.bump()?;
            let r = self.label_not()?;
            l = Label::And(Box::new(l), Box::new(r));
        }
        Ok(l)
    }
    pub(super) fn nest(&mut self) -> PResult<()> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return Err(self
                .err(self.span, "expression nested too deeply")
                .expected([format!("at most {MAX_NESTING} levels of `(` and `!`")]));
        }
        Ok(())
    }
    pub(super) fn label_not(&mut self) -> PResult<Label> {
        if self.at_punct('!') {
            self.nest()?;
            self.bump()?;
            let inner = self.label_not()?;
            self.depth -= 1;
            return Ok(Label::Not(Box::new(inner)));
        }
        let expected = ["an AP number", "`t`", "`f`", "`@alias`", "`!`", "`(`"];
        match self.tok.clone() {
            Tok::Ident(w) if w == "t" => {
                self.bump()?;
                Ok(Label::True)
            }
            Tok::Ident(w) if w == "f" => {
                self.bump()?;
                Ok(Label::False)
            }
            Tok::Int(n) => {
                let (_, s) = self.bump()?;
                Ok(Label::Ap(n, s))
            }
            Tok::Alias(a) => {
                let (_, s) = self.bump()?;
                Ok(Label::Alias(a, s))
            }
            Tok::Punct('(') => {
                self.nest()?;
                self.bump()?;
                let l = self.label()?;
                self.punct(')')?;
                self.depth -= 1;
                Ok(l)
            }
            _ => Err(self.unexpected("bad label expression", expected)),
        }
    }

    // acc := and ('|' and)* ; and := atom ('&' atom)*
    pub(super) fn acc(&mut self) -> PResult<Acc> {
        let start = self.span.start;
        let mut l = self.acc_and()?;
        while self.at_punct('|') {
            self.bump()?;
            let r = self.acc_and()?;
            l = Acc::Or(Box::new(l), Box::new(r), Span::new(start, self.prev_end()));
        }
        Ok(l)
    }
    pub(super) fn acc_and(&mut self) -> PResult<Acc> {
        let mut l = self.acc_atom()?;
        while self.at_punct('&') {
            self.bump()?;
            let r = self.acc_atom()?;
            l = Acc::And(Box::new(l), Box::new(r));
        }
        Ok(l)
    }
    pub(super) fn acc_atom(&mut self) -> PResult<Acc> {
        let expected = ["`Inf(n)`", "`Fin(n)`", "`t`", "`f`", "`(`"];
        match self.tok.clone() {
            Tok::Ident(w) if w == "t" => {
                self.bump()?;
                Ok(Acc::True)
            }
            Tok::Ident(w) if w == "f" => {
                self.bump()?;
                Ok(Acc::False)
            }
            Tok::Ident(w) if w == "Inf" || w == "Fin" => {
                let (_, s) = self.bump()?;
                self.punct('(')?;
                let neg = if self.at_punct('!') {
                    self.bump()?;
                    true
                } else {
                    false
                };
                let (n, _) = self.int("an acceptance set number")?;
                let close = self.punct(')')?;
                let span = Span::new(s.start, close.end);
                Ok(if w == "Inf" {
                    Acc::Inf(n, neg, span)
                } else {
                    Acc::Fin(n, neg, span)
                })
            }
            Tok::Punct('(') => {
                self.nest()?;
                self.bump()?;
                let a = self.acc()?;
                self.punct(')')?;
                self.depth -= 1;
                Ok(a)
            }
            _ => Err(self.unexpected("bad acceptance condition", expected)),
        }
    }

    /// `{0 1 …}`, if present.
    pub(super) fn marks(&mut self) -> PResult<Vec<(u64, Span)>> {
        let mut out = Vec::new();
        if !self.at_punct('{') {
            return Ok(out);
        }
        self.bump()?;
        while !self.at_punct('}') {
            out.push(self.int("an acceptance set number or `}`")?);
        }
        self.bump()?;
        Ok(out)
    }

    /// Skips the values of a header this reader does not use.
    pub(super) fn skip_values(&mut self) -> PResult<()> {
        while matches!(
            self.tok,
            Tok::Ident(_) | Tok::Int(_) | Tok::Str(_) | Tok::Alias(_) | Tok::Punct(_)
        ) {
            self.bump()?;
        }
        Ok(())
    }

    /// One automaton from `HOA:` to `--END--`; `None` if it ended with `--ABORT--`.
    pub(super) fn automaton(&mut self) -> PResult<Option<RawAutomaton>> {
        let mut a = RawAutomaton {
            start: self.span.start,
            ..RawAutomaton::default()
        };
        match &self.tok {
            Tok::Header(h) if h == "HOA" => {
                self.bump()?;
            }
            _ => return Err(self.unexpected("expected a HOA automaton", ["`HOA: v1`"])),
        }
        match &self.tok {
            Tok::Ident(v) if v == "v1" || v.starts_with("v1.") => {
                self.bump()?;
            }
            _ => return Err(self.unexpected("unsupported HOA version", ["`v1`"])),
        }
        // Header.
        loop {
            let (tok, span) = (self.tok.clone(), self.span);
            match tok {
                Tok::Body => {
                    self.bump()?;
                    break;
                }
                Tok::Abort => {
                    self.bump()?;
                    return Ok(None);
                }
                Tok::Header(h) => {
                    self.bump()?;
                    self.header(&mut a, &h, span)?;
                }
                _ => {
                    return Err(self.unexpected(
                        "expected a header item or `--BODY--`",
                        ["a header such as `States:`", "`--BODY--`"],
                    ));
                }
            }
        }
        // Body.
        loop {
            match self.tok.clone() {
                Tok::End => {
                    self.bump()?;
                    return Ok(Some(a));
                }
                Tok::Abort => {
                    self.bump()?;
                    return Ok(None);
                }
                Tok::Header(h) if h == "State" => {
                    self.bump()?;
                    let st = self.state()?;
                    a.body.push(st);
                }
                Tok::Eof => {
                    return Err(self.unexpected(
                        "the automaton ends without `--END--`",
                        ["`State:`", "`--END--`"],
                    ));
                }
                _ => {
                    return Err(self
                        .unexpected("expected `State:` or `--END--`", ["`State:`", "`--END--`"]));
                }
            }
        }
    }

    pub(super) fn header(&mut self, a: &mut RawAutomaton, h: &str, span: Span) -> PResult<()> {
        let once = |seen: bool, p: &Self| {
            if seen {
                Err(p.err(span, format!("duplicate `{h}:` header")))
            } else {
                Ok(())
            }
        };
        match h {
            "States" => {
                once(a.states.is_some(), self)?;
                a.states = Some(self.int("a number of states")?);
            }
            "Start" => {
                let s = self.state_conj("a state number")?;
                a.starts.push(s);
            }
            "AP" => {
                once(a.aps.is_some(), self)?;
                let (n, nspan) = self.int("the number of atomic propositions")?;
                let mut names = Vec::new();
                while let Tok::Str(_) = self.tok {
                    names.push(self.string("an AP name")?);
                }
                if names.len() as u64 != n {
                    let at = names.last().map_or(nspan, |x| x.1);
                    return Err(self
                        .err(
                            Span::new(nspan.start, at.end),
                            format!("`AP: {n}` is followed by {} names", names.len()),
                        )
                        .expected([format!("{n} quoted names")])
                        .found(format!("{}", names.len())));
                }
                if n > 64 {
                    return Err(self
                        .err(nspan, "more than 64 atomic propositions")
                        .expected(["at most 64 (a letter is a 64-bit mask)"]));
                }
                for (i, (x, s)) in names.iter().enumerate() {
                    if names[..i].iter().any(|(y, _)| y == x) {
                        return Err(self.err(*s, format!("duplicate AP name \"{x}\"")));
                    }
                }
                a.aps = Some((names, Span::new(span.start, self.span.start)));
            }
            "Alias" => {
                let (name, aspan) = match &self.tok {
                    Tok::Alias(n) => {
                        let n = n.clone();
                        let (_, s) = self.bump()?;
                        (n, s)
                    }
                    _ => return Err(self.unexpected("expected an alias name", ["`@name`"])),
                };
                if a.aliases.contains_key(&name) {
                    return Err(self.err(aspan, format!("alias `@{name}` defined twice")));
                }
                let l = self.label()?;
                a.aliases.insert(name, l);
            }
            "Acceptance" => {
                once(a.acceptance.is_some(), self)?;
                let (n, nspan) = self.int("the number of acceptance sets")?;
                let start = self.span.start;
                let cond = self.acc()?;
                let end = self.prev_end();
                let _ = nspan;
                a.acceptance = Some((n, cond, Span::new(start, end)));
            }
            "acc-name" => {
                let (w, s) = match &self.tok {
                    Tok::Ident(w) => {
                        let w = w.clone();
                        let (_, s) = self.bump()?;
                        (w, s)
                    }
                    _ => return Err(self.unexpected("expected an acceptance name", ["a name"])),
                };
                let mut full = w;
                while let Tok::Ident(_) | Tok::Int(_) = self.tok {
                    let (t, _) = self.bump()?;
                    match t {
                        Tok::Ident(x) => full = format!("{full} {x}"),
                        Tok::Int(x) => full = format!("{full} {x}"),
                        _ => {}
                    }
                }
                a.acc_name = Some((full, Span::new(s.start, self.prev_end())));
            }
            "name" => {
                a.name = Some(self.string("a quoted name")?.0);
            }
            "tool" => {
                a.tool = Some(self.string("a quoted tool name")?.0);
                if let Tok::Str(_) = self.tok {
                    self.bump()?;
                }
            }
            "properties" => {
                // HOA v1.1 negates a property with `!`.
                let mut negated = false;
                while matches!(self.tok, Tok::Ident(_) | Tok::Punct('!')) {
                    let Tok::Ident(p) = &self.tok else {
                        self.bump()?;
                        negated = true;
                        continue;
                    };
                    if p == "univ-branch" && !std::mem::take(&mut negated) {
                        return Err(self
                            .err(self.span, "universal branching is not supported")
                            .hint("kobuchi reads nondeterministic Büchi automata"));
                    }
                    negated = false;
                    self.bump()?;
                }
            }
            _ if h.starts_with(|c: char| c.is_ascii_uppercase()) => {
                return Err(self
                    .err(span, format!("unknown header `{h}:`"))
                    .hint("HOA requires a reader to understand headers that start with an uppercase letter"));
            }
            _ => self.skip_values()?,
        }
        Ok(())
    }

    /// End of the last consumed token (approximated by the last non-space byte before
    /// the current token).
    pub(super) fn prev_end(&self) -> usize {
        let b = self.lex.text.as_bytes();
        let mut e = self.span.start;
        while e > 0 && b[e - 1].is_ascii_whitespace() {
            e -= 1;
        }
        e
    }

    pub(super) fn state(&mut self) -> PResult<RawState> {
        let label = if self.at_punct('[') {
            Some(self.bracket_label()?)
        } else {
            None
        };
        let (id, span) = self.int("a state number")?;
        if let Tok::Str(_) = self.tok {
            self.bump()?;
        }
        let marks = self.marks()?;
        let mut edges = Vec::new();
        loop {
            let elabel = if self.at_punct('[') {
                Some(self.bracket_label()?)
            } else if matches!(self.tok, Tok::Int(_)) {
                None
            } else {
                break;
            };
            let (target, target_span) = self.state_conj("a target state number")?;
            let marks = self.marks()?;
            edges.push(RawEdge {
                label: elabel,
                target,
                target_span,
                marks,
            });
        }
        Ok(RawState {
            id,
            span,
            label,
            marks,
            edges,
        })
    }

    pub(super) fn bracket_label(&mut self) -> PResult<(Label, Span)> {
        let open = self.punct('[')?;
        let l = self.label()?;
        let close = self.punct(']')?;
        Ok((l, Span::new(open.start, close.end)))
    }
}
