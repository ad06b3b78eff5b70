//! Recursive-descent parser of the supported PRISM-language subset into an untyped AST
//! with byte spans. Unsupported constructs are located errors naming the feature.

use super::lexer::{Tok, Token, lex};
use crate::diag::{Diagnostic, Span};
use crate::smdp::explicit::ModelType;

/// What may start a top-level item of a PRISM file.
const TOP_LEVEL: &[&str] = &[
    "a model type",
    "`const`",
    "`formula`",
    "`label`",
    "`global`",
    "`module`",
    "`init`",
    "`rewards`",
];

/// Binary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/` (real division, as PRISM)
    Div,
    /// `=`
    Eq,
    /// `!=`
    Ne,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `&`
    And,
    /// `|`
    Or,
    /// `=>`
    Implies,
    /// `<=>`
    Iff,
}

/// Built-in functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    /// `min(a, b, …)`
    Min,
    /// `max(a, b, …)`
    Max,
    /// `floor(x)`
    Floor,
    /// `ceil(x)`
    Ceil,
    /// `pow(x, y)`
    Pow,
    /// `mod(i, n)`
    Mod,
    /// `log(x, b)`
    Log,
}

/// An expression node.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum ExprKind {
    /// Integer literal.
    Int(i64),
    /// Real literal.
    Real(f64),
    /// `true` / `false`.
    Bool(bool),
    /// A variable, constant or formula name.
    Ident(String),
    /// Unary minus.
    Neg(Box<Expr>),
    /// `!`
    Not(Box<Expr>),
    /// A binary operator.
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// `c ? a : b`
    Ite(Box<Expr>, Box<Expr>, Box<Expr>),
    /// A function call.
    Call(Func, Vec<Expr>),
}

/// An expression with its span.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where it is.
    pub span: Span,
}

/// Declared type of a constant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ConstType {
    /// `int`
    Int,
    /// `double` (also `rate`, `prob`, or no type)
    Double,
    /// `bool`
    Bool,
}

/// `const [type] name [= value];`
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ConstDecl {
    /// Name.
    pub name: String,
    /// Declared type.
    pub ty: ConstType,
    /// Defining expression, if any.
    pub value: Option<Expr>,
    /// Span of the name.
    pub span: Span,
}

/// Type of a state variable.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum VarType {
    /// `bool`
    Bool,
    /// `[lo..hi]`
    Int(Expr, Expr),
}

/// `name : type [init e];`
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct VarDecl {
    /// Name.
    pub name: String,
    /// Type.
    pub ty: VarType,
    /// Initial value.
    pub init: Option<Expr>,
    /// Span of the name.
    pub span: Span,
}

/// `(x'=e)`
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Assign {
    /// Assigned variable.
    pub var: String,
    /// New value.
    pub value: Expr,
    /// Span of the variable name.
    pub span: Span,
}

/// `p : (x'=…) & …`
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Update {
    /// Probability or rate (`None`: 1).
    pub prob: Option<Expr>,
    /// Assignments.
    pub assigns: Vec<Assign>,
}

/// A command `[a] g -> updates;` (or `<> g -> rates;` in an MA).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Command {
    /// Action label (`None`: unlabelled).
    pub action: Option<String>,
    /// A Markovian command `<>` of an MA.
    pub markovian: bool,
    /// Guard.
    pub guard: Expr,
    /// Updates.
    pub updates: Vec<Update>,
    /// Span of the command head.
    pub span: Span,
}

/// A module (renamed modules are expanded by the resolver).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Module {
    /// Name.
    pub name: String,
    /// Local variables.
    pub vars: Vec<VarDecl>,
    /// Commands.
    pub commands: Vec<Command>,
    /// Span of the name.
    pub span: Span,
}

/// `module B = A [x=y, …] endmodule`
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Renamed {
    /// New module's name.
    pub name: String,
    /// Module copied.
    pub base: String,
    /// Span of the base name.
    pub base_span: Span,
    /// Renamings `old=new` with the span of `old`.
    pub pairs: Vec<(String, String, Span)>,
    /// Span of the name.
    pub span: Span,
}

/// A module definition as written.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum ModuleDef {
    /// Written out.
    Plain(Module),
    /// Copy of another with renaming.
    Renamed(Renamed),
}

/// One reward item.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RewardItem {
    /// `None`: state reward; `Some(None)`: `[]` action reward; `Some(Some(a))`: `[a]`.
    pub action: Option<Option<String>>,
    /// Guard.
    pub guard: Expr,
    /// Reward value.
    pub value: Expr,
    /// Span of the item start.
    pub span: Span,
}

/// `rewards "name" … endrewards`
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RewardDecl {
    /// Name (`""` if unnamed).
    pub name: String,
    /// Items.
    pub items: Vec<RewardItem>,
    /// Span of the keyword.
    pub span: Span,
}

/// The program as parsed.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Ast {
    /// Model type (`None` if no keyword: PRISM then defaults to mdp).
    pub model_type: Option<ModelType>,
    /// Constants in order.
    pub constants: Vec<ConstDecl>,
    /// Formulas `(name, body, span of name)`.
    pub formulas: Vec<(String, Expr, Span)>,
    /// Labels `(name, body, span of name)`.
    pub labels: Vec<(String, Expr, Span)>,
    /// Global variables.
    pub globals: Vec<VarDecl>,
    /// Modules.
    pub modules: Vec<ModuleDef>,
    /// `init … endinit`.
    pub init: Option<Expr>,
    /// Reward structures.
    pub rewards: Vec<RewardDecl>,
}

/// Words that cannot be identifiers.
pub(crate) const KEYWORDS: &[&str] = &[
    "bool",
    "ceil",
    "const",
    "ctmc",
    "double",
    "dtmc",
    "endinit",
    "endmodule",
    "endrewards",
    "endsystem",
    "false",
    "floor",
    "formula",
    "global",
    "init",
    "int",
    "label",
    "log",
    "ma",
    "markov_automaton",
    "max",
    "mdp",
    "min",
    "mod",
    "module",
    "nondeterministic",
    "pow",
    "probabilistic",
    "rate",
    "prob",
    "rewards",
    "stochastic",
    "system",
    "true",
];

/// Constructs outside the subset, named in the error.
const UNSUPPORTED: &[(&str, &str)] = &[
    ("system", "`system … endsystem` process-algebra composition"),
    ("pta", "probabilistic timed automata (`pta`)"),
    ("clock", "clock variables (PTA)"),
    ("invariant", "module invariants (PTA)"),
    ("player", "`player` declarations (games)"),
    ("smg", "stochastic multi-player games (`smg`)"),
    ("csg", "concurrent stochastic games (`csg`)"),
    ("pomdp", "partially observable MDPs (`pomdp`)"),
    ("popta", "partially observable PTAs (`popta`)"),
    ("observables", "`observables` (POMDP)"),
    ("observable", "`observable` (POMDP)"),
    ("lts", "labelled transition systems (`lts`)"),
    ("ipomdp", "interval POMDPs"),
    ("imdp", "interval MDPs"),
    ("idtmc", "interval DTMCs"),
];

struct Parser<'a> {
    name: &'a str,
    src: &'a str,
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
    ops: usize,
}

/// Deepest expression nesting the parser accepts (it recurses once per level).
pub(crate) const MAX_DEPTH: usize = 200;

/// Most binary operators one expression may chain (its syntax tree is that deep).
pub(crate) const MAX_OPERATORS: usize = 1000;

impl<'a> Parser<'a> {
    /// A parser at the first token of `src` (named `name` in diagnostics).
    fn new(name: &'a str, src: &'a str) -> Result<Self, Diagnostic> {
        Ok(Parser {
            name,
            src,
            toks: lex(name, src)?,
            pos: 0,
            depth: 0,
            ops: 0,
        })
    }
}

/// Parses `src` (named `name` in diagnostics).
pub(crate) fn parse(name: &str, src: &str) -> Result<Ast, Diagnostic> {
    let mut p = Parser::new(name, src)?;
    p.program()
}

/// Parses a single expression (a quoted proposition), spans relative to `src`.
pub(crate) fn parse_expression(name: &str, src: &str) -> Result<Expr, Diagnostic> {
    let mut p = Parser::new(name, src)?;
    let e = p.expr()?;
    if p.peek() != &Tok::Eof {
        return Err(p.unexpected(&["an operator", "end of expression"]));
    }
    Ok(e)
}

impl<'a> Parser<'a> {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].tok
    }
    fn peek_at(&self, k: usize) -> &Tok {
        &self.toks[(self.pos + k).min(self.toks.len() - 1)].tok
    }
    fn span(&self) -> Span {
        self.toks[self.pos].span
    }
    fn prev_end(&self) -> usize {
        if self.pos == 0 {
            0
        } else {
            self.toks[self.pos - 1].span.end
        }
    }
    fn bump(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }
    fn err(&self, span: Span, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::new(self.name, self.src, span, msg)
    }
    fn unexpected(&self, expected: &[&str]) -> Diagnostic {
        let t = &self.toks[self.pos];
        let msg = match &t.tok {
            Tok::Eof => "unexpected end of file".to_string(),
            _ => "syntax error".to_string(),
        };
        self.err(t.span, msg)
            .expected(expected.iter().copied())
            .found(t.tok.describe())
    }
    fn is_sym(&self, s: &str) -> bool {
        matches!(self.peek(), Tok::Sym(x) if *x == s)
    }
    fn is_kw(&self, s: &str) -> bool {
        matches!(self.peek(), Tok::Ident(x) if x == s)
    }
    fn eat_sym(&mut self, s: &str) -> bool {
        if self.is_sym(s) {
            self.bump();
            true
        } else {
            false
        }
    }
    fn expect_sym(&mut self, s: &str) -> Result<Span, Diagnostic> {
        if self.is_sym(s) {
            Ok(self.bump().span)
        } else {
            Err(self.unexpected(&[&format!("`{s}`")]))
        }
    }
    fn expect_kw(&mut self, s: &str) -> Result<Span, Diagnostic> {
        if self.is_kw(s) {
            Ok(self.bump().span)
        } else {
            Err(self.unexpected(&[&format!("`{s}`")]))
        }
    }
    /// An unsupported feature at the current token, if it is one.
    fn check_unsupported(&self) -> Result<(), Diagnostic> {
        if let Tok::Ident(w) = self.peek()
            && let Some((_, what)) = UNSUPPORTED.iter().find(|(k, _)| k == w)
        {
            return Err(self
                .err(self.span(), format!("unsupported PRISM feature: {what}"))
                .hint("kobuchi reads mdp, dtmc, ctmc and ma models composed in parallel by shared actions"));
        }
        Ok(())
    }
    fn ident(&mut self, what: &str) -> Result<(String, Span), Diagnostic> {
        self.check_unsupported()?;
        match self.peek().clone() {
            Tok::Ident(s) if !KEYWORDS.contains(&s.as_str()) => {
                let sp = self.bump().span;
                Ok((s, sp))
            }
            _ => Err(self.unexpected(&[what])),
        }
    }

    fn program(&mut self) -> Result<Ast, Diagnostic> {
        let mut ast = Ast {
            model_type: None,
            constants: Vec::new(),
            formulas: Vec::new(),
            labels: Vec::new(),
            globals: Vec::new(),
            modules: Vec::new(),
            init: None,
            rewards: Vec::new(),
        };
        loop {
            self.check_unsupported()?;
            let t = self.peek().clone();
            let sp = self.span();
            let kw = match &t {
                Tok::Eof => break,
                Tok::Ident(s) => s.as_str(),
                _ => {
                    return Err(self.unexpected(TOP_LEVEL));
                }
            };
            let mt = match kw {
                "mdp" | "nondeterministic" => Some(ModelType::Mdp),
                "dtmc" | "probabilistic" => Some(ModelType::Dtmc),
                "ctmc" | "stochastic" => Some(ModelType::Ctmc),
                "ma" | "markov_automaton" => Some(ModelType::Ma),
                _ => None,
            };
            if let Some(mt) = mt {
                if ast.model_type.is_some() {
                    return Err(self.err(sp, "a second model type"));
                }
                self.bump();
                ast.model_type = Some(mt);
                continue;
            }
            match kw {
                "const" => {
                    self.bump();
                    let ty = if self.is_kw("int") {
                        self.bump();
                        ConstType::Int
                    } else if self.is_kw("double") || self.is_kw("rate") || self.is_kw("prob") {
                        self.bump();
                        ConstType::Double
                    } else if self.is_kw("bool") {
                        self.bump();
                        ConstType::Bool
                    } else {
                        ConstType::Int
                    };
                    let (name, span) = self.ident("a constant name")?;
                    let value = if self.eat_sym("=") {
                        Some(self.expr()?)
                    } else {
                        None
                    };
                    self.expect_sym(";")?;
                    ast.constants.push(ConstDecl {
                        name,
                        ty,
                        value,
                        span,
                    });
                }
                "rate" | "prob" => {
                    // PRISM's old `rate x = …;` / `prob x = …;` double constants.
                    self.bump();
                    let (name, span) = self.ident("a constant name")?;
                    self.expect_sym("=")?;
                    let value = Some(self.expr()?);
                    self.expect_sym(";")?;
                    ast.constants.push(ConstDecl {
                        name,
                        ty: ConstType::Double,
                        value,
                        span,
                    });
                }
                "formula" => {
                    self.bump();
                    let (name, span) = self.ident("a formula name")?;
                    self.expect_sym("=")?;
                    let e = self.expr()?;
                    self.expect_sym(";")?;
                    ast.formulas.push((name, e, span));
                }
                "label" => {
                    self.bump();
                    let (name, span) = match self.peek().clone() {
                        Tok::Str(s) => (s, self.bump().span),
                        _ => return Err(self.unexpected(&["a quoted label name"])),
                    };
                    self.expect_sym("=")?;
                    let e = self.expr()?;
                    self.expect_sym(";")?;
                    ast.labels.push((name, e, span));
                }
                "global" => {
                    self.bump();
                    let v = self.var_decl()?;
                    ast.globals.push(v);
                }
                "module" => {
                    self.bump();
                    ast.modules.push(self.module()?);
                }
                "init" => {
                    self.bump();
                    if ast.init.is_some() {
                        return Err(self.err(sp, "a second `init … endinit` block"));
                    }
                    let e = self.expr()?;
                    self.expect_kw("endinit")?;
                    ast.init = Some(e);
                }
                "rewards" => {
                    self.bump();
                    ast.rewards.push(self.rewards(sp)?);
                }
                _ => {
                    return Err(self.unexpected(TOP_LEVEL));
                }
            }
        }
        Ok(ast)
    }

    fn var_decl(&mut self) -> Result<VarDecl, Diagnostic> {
        let (name, span) = self.ident("a variable name")?;
        self.expect_sym(":")?;
        self.check_unsupported()?;
        let ty = if self.is_kw("bool") {
            self.bump();
            VarType::Bool
        } else if self.eat_sym("[") {
            let lo = self.expr()?;
            self.expect_sym("..")?;
            let hi = self.expr()?;
            self.expect_sym("]")?;
            VarType::Int(lo, hi)
        } else if self.is_kw("int") || self.is_kw("double") {
            return Err(self
                .err(
                    self.span(),
                    "unsupported PRISM feature: unbounded variables",
                )
                .hint("give a range `[lo..hi]`"));
        } else {
            return Err(self.unexpected(&["`bool`", "a range `[lo..hi]`"]));
        };
        let init = if self.is_kw("init") {
            self.bump();
            Some(self.expr()?)
        } else {
            None
        };
        self.expect_sym(";")?;
        Ok(VarDecl {
            name,
            ty,
            init,
            span,
        })
    }

    fn module(&mut self) -> Result<ModuleDef, Diagnostic> {
        let (name, span) = self.ident("a module name")?;
        if self.eat_sym("=") {
            let (base, base_span) = self.ident("the name of the module to copy")?;
            self.expect_sym("[")?;
            let mut pairs = Vec::new();
            loop {
                let (old, osp) = self.ident("a name to rename")?;
                self.expect_sym("=")?;
                let (new, _) = self.ident("its new name")?;
                pairs.push((old, new, osp));
                if !self.eat_sym(",") {
                    break;
                }
            }
            self.expect_sym("]")?;
            self.expect_kw("endmodule")?;
            return Ok(ModuleDef::Renamed(Renamed {
                name,
                base,
                base_span,
                pairs,
                span,
            }));
        }
        let mut m = Module {
            name,
            vars: Vec::new(),
            commands: Vec::new(),
            span,
        };
        loop {
            self.check_unsupported()?;
            if self.is_kw("endmodule") {
                self.bump();
                break;
            }
            if self.is_sym("[") || self.is_sym("<>") {
                m.commands.push(self.command()?);
            } else if matches!(self.peek(), Tok::Ident(s) if !KEYWORDS.contains(&s.as_str()))
                && matches!(self.peek_at(1), Tok::Sym(":"))
            {
                if !m.commands.is_empty() {
                    return Err(self
                        .err(self.span(), "variable declared after the module's commands")
                        .expected(["a command", "`endmodule`"]));
                }
                m.vars.push(self.var_decl()?);
            } else {
                return Err(self.unexpected(&[
                    "a variable declaration",
                    "a command",
                    "`endmodule`",
                ]));
            }
        }
        Ok(ModuleDef::Plain(m))
    }

    fn command(&mut self) -> Result<Command, Diagnostic> {
        let start = self.span().start;
        let (action, markovian) = if self.eat_sym("<>") {
            (None, true)
        } else {
            self.expect_sym("[")?;
            let a = if self.is_sym("]") {
                None
            } else {
                Some(self.ident("an action name")?.0)
            };
            self.expect_sym("]")?;
            (a, false)
        };
        let span = Span::new(start, self.prev_end());
        let guard = self.expr()?;
        self.expect_sym("->")?;
        let mut updates = vec![self.update()?];
        while self.eat_sym("+") {
            updates.push(self.update()?);
        }
        self.expect_sym(";")?;
        Ok(Command {
            action,
            markovian,
            guard,
            updates,
            span,
        })
    }

    fn starts_assignments(&self) -> bool {
        (self.is_sym("(")
            && matches!(self.peek_at(1), Tok::Ident(_))
            && matches!(self.peek_at(2), Tok::Sym("'")))
            || (self.is_kw("true") && matches!(self.peek_at(1), Tok::Sym(";") | Tok::Sym("+")))
    }

    fn update(&mut self) -> Result<Update, Diagnostic> {
        let prob = if self.starts_assignments() {
            None
        } else {
            let e = self.expr()?;
            self.expect_sym(":")?;
            Some(e)
        };
        let mut assigns = Vec::new();
        if self.is_kw("true") {
            self.bump();
        } else {
            loop {
                self.expect_sym("(")?;
                let (var, span) = self.ident("a variable name")?;
                self.expect_sym("'")?;
                self.expect_sym("=")?;
                let value = self.expr()?;
                self.expect_sym(")")?;
                assigns.push(Assign { var, value, span });
                if !self.eat_sym("&") {
                    break;
                }
            }
        }
        Ok(Update { prob, assigns })
    }

    fn rewards(&mut self, span: Span) -> Result<RewardDecl, Diagnostic> {
        let name = match self.peek().clone() {
            Tok::Str(s) => {
                self.bump();
                s
            }
            _ => String::new(),
        };
        let mut items = Vec::new();
        loop {
            if self.is_kw("endrewards") {
                self.bump();
                break;
            }
            let start = self.span();
            let action = if self.eat_sym("[") {
                let a = if self.is_sym("]") {
                    None
                } else {
                    Some(self.ident("an action name")?.0)
                };
                self.expect_sym("]")?;
                Some(a)
            } else {
                None
            };
            let guard = self.expr()?;
            if self.is_sym("->") {
                return Err(self
                    .err(
                        self.span(),
                        "unsupported PRISM feature: transition rewards `[a] g -> …`",
                    )
                    .hint("use a state-action reward `[a] g : r;`"));
            }
            self.expect_sym(":")?;
            let value = self.expr()?;
            self.expect_sym(";")?;
            items.push(RewardItem {
                action,
                guard,
                value,
                span: start,
            });
        }
        Ok(RewardDecl { name, items, span })
    }

    // ---- expressions, lowest precedence first

    /// An expression.
    fn expr(&mut self) -> Result<Expr, Diagnostic> {
        if self.depth == 0 {
            self.ops = 0;
        }
        self.expr_depth(Self::expr_inner)
    }
    fn expr_inner(&mut self) -> Result<Expr, Diagnostic> {
        let c = self.implies()?;
        if self.eat_sym("?") {
            let a = self.expr()?;
            self.expect_sym(":")?;
            let b = self.expr()?;
            let span = Span::new(c.span.start, b.span.end);
            return Ok(Expr {
                kind: ExprKind::Ite(Box::new(c), Box::new(a), Box::new(b)),
                span,
            });
        }
        Ok(c)
    }
    /// Runs `f` one nesting level deeper (bounded by [`MAX_DEPTH`]).
    fn expr_depth(
        &mut self,
        f: fn(&mut Self) -> Result<Expr, Diagnostic>,
    ) -> Result<Expr, Diagnostic> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.err(
                self.span(),
                format!("expression nested more than {MAX_DEPTH} levels deep"),
            ));
        }
        let r = f(self);
        self.depth -= 1;
        r
    }
    fn bin(&mut self, op: BinOp, a: Expr, b: Expr) -> Result<Expr, Diagnostic> {
        self.ops += 1;
        if self.ops > MAX_OPERATORS {
            return Err(self.err(
                b.span,
                format!("expression with more than {MAX_OPERATORS} operators"),
            ));
        }
        let span = Span::new(a.span.start, b.span.end);
        Ok(Expr {
            kind: ExprKind::Bin(op, Box::new(a), Box::new(b)),
            span,
        })
    }
    /// One left-associative precedence level: operands parsed by `next`, joined by the
    /// first of `ops` whose symbol follows (tried in order).
    fn left_assoc(
        &mut self,
        ops: &[(&str, BinOp)],
        next: fn(&mut Self) -> Result<Expr, Diagnostic>,
    ) -> Result<Expr, Diagnostic> {
        let mut a = next(self)?;
        while let Some(&(_, op)) = ops.iter().find(|(sym, _)| self.eat_sym(sym)) {
            let b = next(self)?;
            a = self.bin(op, a, b)?;
        }
        Ok(a)
    }
    /// A prefix operator `sym` applied by `kind`, else `otherwise`.
    fn prefix(
        &mut self,
        sym: &str,
        kind: fn(Box<Expr>) -> ExprKind,
        this: fn(&mut Self) -> Result<Expr, Diagnostic>,
        otherwise: fn(&mut Self) -> Result<Expr, Diagnostic>,
    ) -> Result<Expr, Diagnostic> {
        if !self.is_sym(sym) {
            return otherwise(self);
        }
        let start = self.bump().span.start;
        let e = self.expr_depth(this)?;
        let span = Span::new(start, e.span.end);
        Ok(Expr {
            kind: kind(Box::new(e)),
            span,
        })
    }
    fn implies(&mut self) -> Result<Expr, Diagnostic> {
        let a = self.iff()?;
        if self.eat_sym("=>") {
            let b = self.expr_depth(Self::implies)?;
            return self.bin(BinOp::Implies, a, b);
        }
        Ok(a)
    }
    fn iff(&mut self) -> Result<Expr, Diagnostic> {
        self.left_assoc(&[("<=>", BinOp::Iff)], Self::or)
    }
    fn or(&mut self) -> Result<Expr, Diagnostic> {
        self.left_assoc(&[("|", BinOp::Or)], Self::and)
    }
    fn and(&mut self) -> Result<Expr, Diagnostic> {
        self.left_assoc(&[("&", BinOp::And)], Self::not)
    }
    fn not(&mut self) -> Result<Expr, Diagnostic> {
        self.prefix("!", ExprKind::Not, Self::not, Self::equality)
    }
    fn equality(&mut self) -> Result<Expr, Diagnostic> {
        self.left_assoc(&[("=", BinOp::Eq), ("!=", BinOp::Ne)], Self::relational)
    }
    fn relational(&mut self) -> Result<Expr, Diagnostic> {
        let ops = [
            ("<", BinOp::Lt),
            ("<=", BinOp::Le),
            (">", BinOp::Gt),
            (">=", BinOp::Ge),
        ];
        self.left_assoc(&ops, Self::additive)
    }
    fn additive(&mut self) -> Result<Expr, Diagnostic> {
        // `+` between updates is not addition: `… & (x'=1) + 0.5 : …` never reaches
        // here because assignment lists are not parsed as expressions.
        let ops = [("+", BinOp::Add), ("-", BinOp::Sub)];
        self.left_assoc(&ops, Self::multiplicative)
    }
    fn multiplicative(&mut self) -> Result<Expr, Diagnostic> {
        let ops = [("*", BinOp::Mul), ("/", BinOp::Div)];
        self.left_assoc(&ops, Self::unary)
    }
    fn unary(&mut self) -> Result<Expr, Diagnostic> {
        self.prefix("-", ExprKind::Neg, Self::unary, Self::atom)
    }
    fn atom(&mut self) -> Result<Expr, Diagnostic> {
        self.check_unsupported()?;
        let t = self.toks[self.pos].clone();
        let lit = |kind| Expr { kind, span: t.span };
        match &t.tok {
            Tok::Int(i) => {
                self.bump();
                Ok(lit(ExprKind::Int(*i)))
            }
            Tok::Real(r) => {
                self.bump();
                Ok(lit(ExprKind::Real(*r)))
            }
            Tok::Sym("(") => {
                self.bump();
                let mut e = self.expr()?;
                let end = self.expect_sym(")")?.end;
                e.span = Span::new(t.span.start, end);
                Ok(e)
            }
            Tok::Ident(s) => {
                let func = match s.as_str() {
                    "true" => {
                        self.bump();
                        return Ok(lit(ExprKind::Bool(true)));
                    }
                    "false" => {
                        self.bump();
                        return Ok(lit(ExprKind::Bool(false)));
                    }
                    "min" => Some(Func::Min),
                    "max" => Some(Func::Max),
                    "floor" => Some(Func::Floor),
                    "ceil" => Some(Func::Ceil),
                    "pow" => Some(Func::Pow),
                    "mod" => Some(Func::Mod),
                    "log" => Some(Func::Log),
                    "func" => {
                        return Err(self
                            .err(
                                t.span,
                                "unsupported PRISM feature: the old `func(f, …)` syntax",
                            )
                            .hint("write `f(…)`"));
                    }
                    _ => None,
                };
                if let Some(f) = func {
                    self.bump();
                    self.expect_sym("(")?;
                    let mut args = vec![self.expr()?];
                    while self.eat_sym(",") {
                        args.push(self.expr()?);
                    }
                    let end = self.expect_sym(")")?.end;
                    let arity_ok = match f {
                        Func::Min | Func::Max => args.len() >= 2,
                        Func::Floor | Func::Ceil => args.len() == 1,
                        Func::Pow | Func::Mod | Func::Log => args.len() == 2,
                    };
                    let span = Span::new(t.span.start, end);
                    if !arity_ok {
                        return Err(self
                            .err(span, format!("wrong number of arguments to `{s}`"))
                            .found(format!("{} argument(s)", args.len())));
                    }
                    return Ok(Expr {
                        kind: ExprKind::Call(f, args),
                        span,
                    });
                }
                let (name, span) = self.ident("an expression")?;
                Ok(Expr {
                    kind: ExprKind::Ident(name),
                    span,
                })
            }
            Tok::Str(s) => Err(self
                .err(t.span, format!("a label \"{s}\" inside a model expression"))
                .hint("labels may be used in properties only")),
            _ => Err(self.unexpected(&["an expression"])),
        }
    }
}
