//! Typed PRISM expressions: identifiers resolved to variables (an index into the
//! valuation) or constant values, types checked, constants folded, evaluation over a
//! valuation (`&[i64]`, Booleans as 0/1).

use super::parse::{BinOp, Expr, ExprKind, Func};
use crate::diag::{Diagnostic, Span};

/// A value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Val {
    /// Integer.
    Int(i64),
    /// Real (double).
    Real(f64),
    /// Boolean.
    Bool(bool),
}

impl Val {
    /// Its type.
    pub(crate) fn ty(self) -> Ty {
        match self {
            Val::Int(_) => Ty::Int,
            Val::Real(_) => Ty::Real,
            Val::Bool(_) => Ty::Bool,
        }
    }
}

impl std::fmt::Display for Val {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Val::Int(i) => write!(f, "{i}"),
            Val::Real(r) => write!(f, "{r}"),
            Val::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// A type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    /// `int`
    Int,
    /// `double`
    Real,
    /// `bool`
    Bool,
}

impl Ty {
    /// The PRISM name.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Ty::Int => "int",
            Ty::Real => "double",
            Ty::Bool => "bool",
        }
    }
    fn numeric(self) -> bool {
        self != Ty::Bool
    }
}

/// A compiled node.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// A constant.
    Const(Val),
    /// Variable `i` of the valuation.
    Var(u32),
    /// Unary minus.
    Neg(Box<CExpr>),
    /// Negation.
    Not(Box<CExpr>),
    /// Binary operator.
    Bin(BinOp, Box<CExpr>, Box<CExpr>),
    /// Conditional.
    Ite(Box<CExpr>, Box<CExpr>, Box<CExpr>),
    /// Function call.
    Call(Func, Vec<CExpr>),
}

/// A typed expression.
#[derive(Clone, Debug, PartialEq)]
pub struct CExpr {
    /// The node.
    pub node: Node,
    /// Its type.
    pub ty: Ty,
    /// Where it came from.
    pub span: Span,
}

/// What an evaluation failed on.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct EvalError {
    /// Where.
    pub span: Span,
    /// What.
    pub message: String,
}

/// What an identifier means.
pub(crate) enum Resolved {
    /// A state variable of the given type.
    Var(u32, Ty),
    /// A constant's value.
    Const(Val),
}

/// Resolves identifiers while compiling.
pub(crate) trait Scope {
    /// The meaning of `name`, or an error message.
    fn resolve(&self, name: &str) -> Result<Resolved, String>;
}

/// Compiles `e` in `scope`; `name`/`src` locate diagnostics.
pub(crate) fn compile(
    e: &Expr,
    scope: &dyn Scope,
    name: &str,
    src: &str,
) -> Result<CExpr, Diagnostic> {
    let c = Compiler { scope, name, src };
    c.go(e)
}

struct Compiler<'a> {
    scope: &'a dyn Scope,
    name: &'a str,
    src: &'a str,
}

impl Compiler<'_> {
    fn type_err(&self, e: &CExpr, want: &str) -> Diagnostic {
        Diagnostic::new(self.name, self.src, e.span, "type error")
            .expected([want.to_string()])
            .found(format!("an expression of type {}", e.ty.name()))
    }
    fn go(&self, e: &Expr) -> Result<CExpr, Diagnostic> {
        let span = e.span;
        let mk = |node, ty| CExpr { node, ty, span };
        let out = match &e.kind {
            ExprKind::Int(i) => mk(Node::Const(Val::Int(*i)), Ty::Int),
            ExprKind::Real(r) => mk(Node::Const(Val::Real(*r)), Ty::Real),
            ExprKind::Bool(b) => mk(Node::Const(Val::Bool(*b)), Ty::Bool),
            ExprKind::Ident(n) => match self.scope.resolve(n) {
                Ok(Resolved::Var(i, t)) => mk(Node::Var(i), t),
                Ok(Resolved::Const(v)) => mk(Node::Const(v), v.ty()),
                Err(msg) => {
                    return Err(
                        Diagnostic::new(self.name, self.src, span, msg).found(format!("`{n}`"))
                    );
                }
            },
            ExprKind::Neg(a) => {
                let a = self.go(a)?;
                if !a.ty.numeric() {
                    return Err(self.type_err(&a, "a number"));
                }
                let t = a.ty;
                mk(Node::Neg(Box::new(a)), t)
            }
            ExprKind::Not(a) => {
                let a = self.go(a)?;
                if a.ty != Ty::Bool {
                    return Err(self.type_err(&a, "a Boolean"));
                }
                mk(Node::Not(Box::new(a)), Ty::Bool)
            }
            ExprKind::Bin(op, a, b) => {
                let a = self.go(a)?;
                let b = self.go(b)?;
                let ty = match op {
                    BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div => {
                        for x in [&a, &b] {
                            if !x.ty.numeric() {
                                return Err(self.type_err(x, "a number"));
                            }
                        }
                        if *op != BinOp::Div && a.ty == Ty::Int && b.ty == Ty::Int {
                            Ty::Int
                        } else {
                            Ty::Real
                        }
                    }
                    BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => {
                        for x in [&a, &b] {
                            if !x.ty.numeric() {
                                return Err(self.type_err(x, "a number"));
                            }
                        }
                        Ty::Bool
                    }
                    BinOp::Eq | BinOp::Ne => {
                        if (a.ty == Ty::Bool) != (b.ty == Ty::Bool) {
                            let want = if a.ty == Ty::Bool {
                                "a Boolean"
                            } else {
                                "a number"
                            };
                            return Err(self.type_err(&b, want));
                        }
                        Ty::Bool
                    }
                    BinOp::And | BinOp::Or | BinOp::Implies | BinOp::Iff => {
                        for x in [&a, &b] {
                            if x.ty != Ty::Bool {
                                return Err(self.type_err(x, "a Boolean"));
                            }
                        }
                        Ty::Bool
                    }
                };
                mk(Node::Bin(*op, Box::new(a), Box::new(b)), ty)
            }
            ExprKind::Ite(c, a, b) => {
                let c = self.go(c)?;
                if c.ty != Ty::Bool {
                    return Err(self.type_err(&c, "a Boolean condition"));
                }
                let a = self.go(a)?;
                let b = self.go(b)?;
                let ty = if a.ty == b.ty {
                    a.ty
                } else if a.ty.numeric() && b.ty.numeric() {
                    Ty::Real
                } else {
                    let want = if a.ty == Ty::Bool {
                        "a Boolean"
                    } else {
                        "a number"
                    };
                    return Err(self.type_err(&b, want));
                };
                mk(Node::Ite(Box::new(c), Box::new(a), Box::new(b)), ty)
            }
            ExprKind::Call(f, args) => {
                let args: Vec<CExpr> = args.iter().map(|a| self.go(a)).collect::<Result<_, _>>()?;
                for x in &args {
                    if !x.ty.numeric() {
                        return Err(self.type_err(x, "a number"));
                    }
                }
                let all_int = args.iter().all(|a| a.ty == Ty::Int);
                let ty = match f {
                    Func::Min | Func::Max | Func::Pow => {
                        if all_int {
                            Ty::Int
                        } else {
                            Ty::Real
                        }
                    }
                    Func::Floor | Func::Ceil => Ty::Int,
                    Func::Mod => {
                        for x in &args {
                            if x.ty != Ty::Int {
                                return Err(self.type_err(x, "an int"));
                            }
                        }
                        Ty::Int
                    }
                    Func::Log => Ty::Real,
                };
                mk(Node::Call(*f, args), ty)
            }
        };
        Ok(fold(out))
    }
}

/// Folds a node whose operands are all constants into a constant (errors are left to
/// evaluation, where they are reported with the state).
fn fold(e: CExpr) -> CExpr {
    let constant = match &e.node {
        Node::Const(_) | Node::Var(_) => false,
        Node::Neg(a) | Node::Not(a) => matches!(a.node, Node::Const(_)),
        Node::Bin(_, a, b) => matches!(a.node, Node::Const(_)) && matches!(b.node, Node::Const(_)),
        Node::Ite(c, a, b) => {
            if let Node::Const(Val::Bool(cv)) = c.node {
                let pick = if cv { a } else { b };
                if pick.ty == e.ty {
                    return (**pick).clone();
                }
            }
            [c, a, b].iter().all(|x| matches!(x.node, Node::Const(_)))
        }
        Node::Call(_, args) => args.iter().all(|x| matches!(x.node, Node::Const(_))),
    };
    if constant && let Ok(v) = e.eval(&[]) {
        return CExpr {
            node: Node::Const(v),
            ty: e.ty,
            span: e.span,
        };
    }
    e
}

impl CExpr {
    /// The constant value, if the expression is one.
    pub fn constant(&self) -> Option<Val> {
        match self.node {
            Node::Const(v) => Some(v),
            _ => None,
        }
    }

    /// Evaluates over the valuation `s` (Booleans as 0/1); ints widen to reals where
    /// the type says real. Compiles the expression for one evaluation (constants);
    /// what is evaluated per state is compiled once into a [`Code`].
    pub(crate) fn eval(&self, s: &[i64]) -> Result<Val, EvalError> {
        Code::new(self).eval(s)
    }
}

/// A comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cmp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

impl Cmp {
    fn of(op: BinOp) -> Option<Cmp> {
        Some(match op {
            BinOp::Eq | BinOp::Iff => Cmp::Eq,
            BinOp::Ne => Cmp::Ne,
            BinOp::Lt => Cmp::Lt,
            BinOp::Le => Cmp::Le,
            BinOp::Gt => Cmp::Gt,
            BinOp::Ge => Cmp::Ge,
            _ => return None,
        })
    }
    #[inline]
    fn test<T: PartialOrd>(self, x: T, y: T) -> bool {
        match self {
            Cmp::Eq => x == y,
            Cmp::Ne => x != y,
            Cmp::Lt => x < y,
            Cmp::Le => x <= y,
            Cmp::Gt => x > y,
            Cmp::Ge => x >= y,
        }
    }
}

/// The index of a failing operation's span in [`Code::spans`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct SpanId(u32);

/// A jump target: an index into [`Code::ops`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Label(u32);

/// One instruction of the stack machine. Slots are `i64`: ints as themselves,
/// Booleans as 0/1, reals as their bits (`f64::to_bits`); the types are static, so
/// every instruction knows what its operands are.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    /// Push a constant slot.
    Push(i64),
    /// Push int variable `i`.
    Var(u32, SpanId),
    /// Push Boolean variable `i` (normalised to 0/1).
    BoolVar(u32, SpanId),
    /// Int variable `i` compared with a constant (`x = 3`: the commonest guard atom).
    VarCmpConst(u32, Cmp, i64, SpanId),
    /// Widen the top int to a real.
    Widen,
    /// Widen the int below the top to a real.
    WidenUnder,
    NegI(SpanId),
    NegR,
    Not,
    AddI(SpanId),
    SubI(SpanId),
    MulI(SpanId),
    AddR,
    SubR,
    MulR,
    DivR,
    CmpI(Cmp),
    CmpR(Cmp),
    /// `&`: if the top is false, jump keeping it; else pop it.
    AndThen(Label),
    /// `x = c & …` fused: if int variable `i` compared with the constant fails, push
    /// false and jump; else go on (`VarCmpConst` then `AndThen`).
    VarCmpConstAnd(u32, Cmp, i64, SpanId, Label),
    /// `|`: if the top is true, jump keeping it; else pop it.
    OrElse(Label),
    /// Pop the condition; jump if false.
    JumpIfNot(Label),
    Jump(Label),
    /// min/max of the top `n` slots.
    MinI(u32),
    MaxI(u32),
    MinR(u32),
    MaxR(u32),
    Floor(SpanId),
    Ceil(SpanId),
    PowI(SpanId),
    PowR,
    Mod(SpanId),
    Log,
}

/// An expression compiled once into a flat instruction sequence evaluated without a
/// tree walk or allocation (an explicit stack of known depth). Same semantics as the
/// typed tree it comes from: checked int arithmetic, PRISM's `mod`, `floor`/`ceil`
/// range checks, short-circuit `&`, `|`, `=>` and `? :`, errors at the failing
/// node's span.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Code {
    ops: Vec<Op>,
    spans: Vec<Span>,
    depth: usize,
    ty: Ty,
    span: Span,
}

const fn real(x: f64) -> i64 {
    x.to_bits() as i64
}

#[inline]
fn as_f(x: i64) -> f64 {
    f64::from_bits(x as u64)
}

/// The stack depth beyond which an evaluation allocates its stack.
const SMALL_STACK: usize = 16;

impl Code {
    /// Compiles `e`.
    pub(crate) fn new(e: &CExpr) -> Code {
        let mut c = Code {
            ops: Vec::new(),
            spans: Vec::new(),
            depth: 0,
            ty: e.ty,
            span: e.span,
        };
        let mut depth = Depth::default();
        c.emit(e, &mut depth);
        c.depth = depth.max.max(1);
        c
    }

    fn span_id(&mut self, s: Span) -> SpanId {
        self.spans.push(s);
        SpanId(self.spans.len() as u32 - 1)
    }

    fn here(&self) -> Label {
        Label(self.ops.len() as u32)
    }

    fn patch(&mut self, at: usize) {
        let to = self.here();
        match &mut self.ops[at] {
            Op::AndThen(l)
            | Op::OrElse(l)
            | Op::JumpIfNot(l)
            | Op::Jump(l)
            | Op::VarCmpConstAnd(.., l) => *l = to,
            _ => unreachable!("patching a jump"),
        }
    }

    /// Emits `e` leaving one slot of type `e.ty` (an int widened when the type says
    /// real, as the tree's evaluation does after every node).
    fn emit(&mut self, e: &CExpr, d: &mut Depth) {
        let value_real = self.emit_node(e, d);
        if e.ty == Ty::Real && !value_real {
            self.ops.push(Op::Widen);
        }
    }

    /// Emits `e` as a real.
    fn emit_real(&mut self, e: &CExpr, d: &mut Depth) {
        self.emit(e, d);
        if e.ty != Ty::Real {
            self.ops.push(Op::Widen);
        }
    }

    /// Emits the node of `e`; `true` when the slot it leaves is a real.
    fn emit_node(&mut self, e: &CExpr, d: &mut Depth) -> bool {
        match &e.node {
            Node::Const(v) => {
                d.push(1);
                let (slot, is_real) = match *v {
                    Val::Int(i) => (i, false),
                    Val::Bool(b) => (b as i64, false),
                    Val::Real(r) => (real(r), true),
                };
                self.ops.push(Op::Push(slot));
                is_real
            }
            Node::Var(i) => {
                d.push(1);
                let sp = self.span_id(e.span);
                self.ops.push(if e.ty == Ty::Bool {
                    Op::BoolVar(*i, sp)
                } else {
                    Op::Var(*i, sp)
                });
                false
            }
            Node::Neg(a) => {
                self.emit(a, d);
                if a.ty == Ty::Real {
                    self.ops.push(Op::NegR);
                    true
                } else {
                    let sp = self.span_id(e.span);
                    self.ops.push(Op::NegI(sp));
                    false
                }
            }
            Node::Not(a) => {
                self.emit(a, d);
                self.ops.push(Op::Not);
                false
            }
            Node::Bin(op, a, b) => self.emit_bin(e, *op, a, b, d),
            Node::Ite(c, a, b) => {
                self.emit(c, d);
                let jf = self.ops.len();
                self.ops.push(Op::JumpIfNot(Label(0)));
                d.pop(1);
                let base = d.now;
                self.emit(a, d);
                let a_real = a.ty == Ty::Real;
                if e.ty == Ty::Real && !a_real {
                    self.ops.push(Op::Widen);
                }
                let j = self.ops.len();
                self.ops.push(Op::Jump(Label(0)));
                self.patch(jf);
                d.now = base;
                self.emit(b, d);
                if e.ty == Ty::Real && b.ty != Ty::Real {
                    self.ops.push(Op::Widen);
                }
                self.patch(j);
                e.ty == Ty::Real
            }
            Node::Call(f, args) => self.emit_call(e, *f, args, d),
        }
    }

    fn emit_bin(&mut self, e: &CExpr, op: BinOp, a: &CExpr, b: &CExpr, d: &mut Depth) -> bool {
        match op {
            BinOp::And | BinOp::Or | BinOp::Implies => {
                let before = self.ops.len();
                self.emit(a, d);
                if op == BinOp::Implies {
                    self.ops.push(Op::Not);
                }
                let j = self.ops.len();
                // An operand that is one `x = c` instruction (no jump into it) fuses
                // with the `&`.
                if let [Op::VarCmpConst(i, c, k, sp)] = self.ops[before..]
                    && op == BinOp::And
                {
                    self.ops[before] = Op::VarCmpConstAnd(i, c, k, sp, Label(0));
                    d.pop(1);
                    self.emit(b, d);
                    self.patch(before);
                    return false;
                }
                self.ops.push(if op == BinOp::And {
                    Op::AndThen(Label(0))
                } else {
                    Op::OrElse(Label(0))
                });
                d.pop(1);
                self.emit(b, d);
                self.patch(j);
                return false;
            }
            BinOp::Iff => {
                self.emit(a, d);
                self.emit(b, d);
                d.pop(1);
                self.ops.push(Op::CmpI(Cmp::Eq));
                return false;
            }
            _ => {}
        }
        let ints = a.ty != Ty::Real && b.ty != Ty::Real && op != BinOp::Div;
        if let (true, Node::Var(i), Some(Val::Int(k)), Some(cmp)) =
            (ints, &a.node, b.constant(), Cmp::of(op))
            && a.ty == Ty::Int
        {
            d.push(1);
            let sp = self.span_id(a.span);
            self.ops.push(Op::VarCmpConst(*i, cmp, k, sp));
            return false;
        }
        self.emit(a, d);
        self.emit(b, d);
        d.pop(1);
        if !ints {
            if a.ty != Ty::Real {
                self.ops.push(Op::WidenUnder);
            }
            if b.ty != Ty::Real {
                self.ops.push(Op::Widen);
            }
        }
        if let Some(cmp) = Cmp::of(op) {
            self.ops
                .push(if ints { Op::CmpI(cmp) } else { Op::CmpR(cmp) });
            return false;
        }
        let sp = if ints {
            Some(self.span_id(e.span))
        } else {
            None
        };
        self.ops.push(match (op, sp) {
            (BinOp::Add, Some(s)) => Op::AddI(s),
            (BinOp::Sub, Some(s)) => Op::SubI(s),
            (BinOp::Mul, Some(s)) => Op::MulI(s),
            (BinOp::Add, None) => Op::AddR,
            (BinOp::Sub, None) => Op::SubR,
            (BinOp::Mul, None) => Op::MulR,
            _ => Op::DivR,
        });
        !ints
    }

    fn emit_call(&mut self, e: &CExpr, f: Func, args: &[CExpr], d: &mut Depth) -> bool {
        let all_int = args.iter().all(|a| a.ty == Ty::Int);
        let as_reals = match f {
            Func::Min | Func::Max | Func::Pow => !all_int,
            Func::Floor | Func::Ceil | Func::Log => true,
            Func::Mod => false,
        };
        for a in args {
            if as_reals {
                self.emit_real(a, d);
            } else {
                self.emit(a, d);
            }
        }
        let n = args.len() as u32;
        d.pop(args.len());
        d.push(1);
        let sp = self.span_id(e.span);
        self.ops.push(match (f, as_reals) {
            (Func::Min, false) => Op::MinI(n),
            (Func::Max, false) => Op::MaxI(n),
            (Func::Min, true) => Op::MinR(n),
            (Func::Max, true) => Op::MaxR(n),
            (Func::Floor, _) => Op::Floor(sp),
            (Func::Ceil, _) => Op::Ceil(sp),
            (Func::Pow, false) => Op::PowI(sp),
            (Func::Pow, true) => Op::PowR,
            (Func::Mod, _) => Op::Mod(sp),
            (Func::Log, _) => Op::Log,
        });
        as_reals && !matches!(f, Func::Floor | Func::Ceil)
    }

    fn fail(&self, at: SpanId, message: impl Into<String>) -> EvalError {
        EvalError {
            span: self.spans[at.0 as usize],
            message: message.into(),
        }
    }

    /// Where the expression came from.
    pub(crate) fn span(&self) -> Span {
        self.span
    }

    fn val_of(&self, x: i64) -> Val {
        match self.ty {
            Ty::Int => Val::Int(x),
            Ty::Bool => Val::Bool(x != 0),
            Ty::Real => Val::Real(as_f(x)),
        }
    }

    /// Runs the code over `s`, returning the result slot.
    #[inline]
    fn slot(&self, s: &[i64]) -> Result<i64, EvalError> {
        if self.depth <= SMALL_STACK {
            let mut stack = [0i64; SMALL_STACK];
            self.run(s, &mut stack)
        } else {
            let mut stack = vec![0i64; self.depth];
            self.run(s, &mut stack)
        }
    }

    /// Evaluates over the valuation `s` (Booleans as 0/1).
    pub(crate) fn eval(&self, s: &[i64]) -> Result<Val, EvalError> {
        Ok(self.val_of(self.slot(s)?))
    }

    /// Evaluates a Boolean expression.
    #[inline]
    pub(crate) fn eval_bool(&self, s: &[i64]) -> Result<bool, EvalError> {
        if self.ty != Ty::Bool {
            return Err(EvalError {
                span: self.span,
                message: "type error: expected a Boolean".into(),
            });
        }
        Ok(self.slot(s)? != 0)
    }

    /// Evaluates an int or Boolean expression as an int (Booleans as 0/1).
    #[inline]
    pub(crate) fn eval_int(&self, s: &[i64]) -> Result<i64, EvalError> {
        if self.ty == Ty::Real {
            return Err(EvalError {
                span: self.span,
                message: "type error: expected an int".into(),
            });
        }
        self.slot(s)
    }

    /// Evaluates a numeric expression as a real.
    #[inline]
    pub(crate) fn eval_real(&self, s: &[i64]) -> Result<f64, EvalError> {
        let x = self.slot(s)?;
        match self.ty {
            Ty::Real => Ok(as_f(x)),
            Ty::Int => Ok(x as f64),
            Ty::Bool => Err(EvalError {
                span: self.span,
                message: "type error: expected a number".into(),
            }),
        }
    }

    /// The machine: `st[..sp]` is the stack.
    fn run(&self, s: &[i64], st: &mut [i64]) -> Result<i64, EvalError> {
        let var = |i: u32, at: SpanId| {
            s.get(i as usize)
                .copied()
                .ok_or_else(|| self.fail(at, "a variable in a constant expression"))
        };
        let overflow = |at| self.fail(at, "integer overflow");
        let mut sp = 0usize;
        let mut pc = 0usize;
        while let Some(&op) = self.ops.get(pc) {
            pc += 1;
            match op {
                Op::Push(x) => {
                    st[sp] = x;
                    sp += 1;
                }
                Op::Var(i, at) => {
                    st[sp] = var(i, at)?;
                    sp += 1;
                }
                Op::BoolVar(i, at) => {
                    st[sp] = (var(i, at)? != 0) as i64;
                    sp += 1;
                }
                Op::VarCmpConst(i, cmp, k, at) => {
                    st[sp] = cmp.test(var(i, at)?, k) as i64;
                    sp += 1;
                }
                Op::Widen => st[sp - 1] = real(st[sp - 1] as f64),
                Op::WidenUnder => st[sp - 2] = real(st[sp - 2] as f64),
                Op::NegI(at) => {
                    st[sp - 1] = st[sp - 1].checked_neg().ok_or_else(|| overflow(at))?
                }
                Op::NegR => st[sp - 1] = real(-as_f(st[sp - 1])),
                Op::Not => st[sp - 1] = (st[sp - 1] == 0) as i64,
                Op::AndThen(l) | Op::OrElse(l) => {
                    let keep = if matches!(op, Op::AndThen(_)) {
                        st[sp - 1] == 0
                    } else {
                        st[sp - 1] != 0
                    };
                    if keep {
                        pc = l.0 as usize;
                    } else {
                        sp -= 1;
                    }
                }
                Op::VarCmpConstAnd(i, cmp, k, at, l) => {
                    if !cmp.test(var(i, at)?, k) {
                        st[sp] = 0;
                        sp += 1;
                        pc = l.0 as usize;
                    }
                }
                Op::JumpIfNot(l) => {
                    sp -= 1;
                    if st[sp] == 0 {
                        pc = l.0 as usize;
                    }
                }
                Op::Jump(l) => pc = l.0 as usize,
                Op::MinI(n) | Op::MaxI(n) | Op::MinR(n) | Op::MaxR(n) => {
                    let n = n as usize;
                    let args = &st[sp - n..sp];
                    let out = match op {
                        Op::MinI(_) => args.iter().copied().min().unwrap_or(0),
                        Op::MaxI(_) => args.iter().copied().max().unwrap_or(0),
                        Op::MinR(_) => real(
                            args.iter()
                                .map(|x| as_f(*x))
                                .reduce(f64::min)
                                .unwrap_or(f64::NAN),
                        ),
                        _ => real(
                            args.iter()
                                .map(|x| as_f(*x))
                                .reduce(f64::max)
                                .unwrap_or(f64::NAN),
                        ),
                    };
                    sp -= n;
                    st[sp] = out;
                    sp += 1;
                }
                Op::Floor(at) | Op::Ceil(at) => {
                    let x = as_f(st[sp - 1]);
                    let floor = matches!(op, Op::Floor(_));
                    let r = if floor { x.floor() } else { x.ceil() };
                    if !r.is_finite() || r.abs() > 9.0e15 {
                        let f = if floor { "floor" } else { "ceil" };
                        return Err(self.fail(at, format!("{f} of {x} is not an int")));
                    }
                    st[sp - 1] = r as i64;
                }
                _ => {
                    sp -= 1;
                    let (x, y) = (st[sp - 1], st[sp]);
                    st[sp - 1] = self.binary(op, x, y)?;
                }
            }
        }
        Ok(st[0])
    }

    /// A binary instruction on the slots `x`, `y`.
    #[inline]
    fn binary(&self, op: Op, x: i64, y: i64) -> Result<i64, EvalError> {
        let overflow = |at| self.fail(at, "integer overflow");
        Ok(match op {
            Op::AddI(at) => x.checked_add(y).ok_or_else(|| overflow(at))?,
            Op::SubI(at) => x.checked_sub(y).ok_or_else(|| overflow(at))?,
            Op::MulI(at) => x.checked_mul(y).ok_or_else(|| overflow(at))?,
            Op::AddR => real(as_f(x) + as_f(y)),
            Op::SubR => real(as_f(x) - as_f(y)),
            Op::MulR => real(as_f(x) * as_f(y)),
            Op::DivR => real(as_f(x) / as_f(y)),
            Op::CmpI(c) => c.test(x, y) as i64,
            Op::CmpR(c) => c.test(as_f(x), as_f(y)) as i64,
            Op::PowI(at) => {
                if y < 0 {
                    return Err(
                        self.fail(at, format!("pow({x}, {y}) with a negative int exponent"))
                    );
                }
                let e = u32::try_from(y).map_err(|_| overflow(at))?;
                x.checked_pow(e).ok_or_else(|| overflow(at))?
            }
            Op::PowR => real(as_f(x).powf(as_f(y))),
            Op::Mod(at) => {
                if y == 0 {
                    return Err(self.fail(at, "mod by zero"));
                }
                // PRISM's mod is non-negative for a positive modulus.
                // Only i64::MIN mod -1 overflows (its remainder, 0, does not).
                x.checked_rem_euclid(y).unwrap_or(0)
            }
            Op::Log => real(as_f(x).ln() / as_f(y).ln()),
            _ => unreachable!("not a binary instruction: {op:?}"),
        })
    }
}

/// The stack depth while emitting: now and at most.
#[derive(Default)]
struct Depth {
    now: usize,
    max: usize,
}

impl Depth {
    fn push(&mut self, n: usize) {
        self.now += n;
        self.max = self.max.max(self.now);
    }
    fn pop(&mut self, n: usize) {
        self.now -= n;
    }
}

#[cfg(test)]
mod tests {
    use super::Code;

    /// Evaluates the Boolean `text` over x, y (ints in [-20..20]) and b (a Boolean).
    fn eval(text: &str, x: i64, y: i64, b: bool) -> Result<bool, (String, String)> {
        let src = "mdp\nconst int BIG = 9223372036854775807;\nmodule m\n x : [-20..20];\n y : [-20..20];\n b : bool;\n [] true -> true;\nendmodule\n";
        let p = super::super::program_from_str("t.prism", src, &[]).expect("program");
        let e = p.compile_expression(text).expect("compiles");
        Code::new(&e)
            .eval_bool(&[x, y, b as i64])
            .map_err(|err| (text[err.span.start..err.span.end].to_string(), err.message))
    }

    /// Each value by the semantics (PRISM's manual and Rust's checked arithmetic) in
    /// the state x = -7, y = 3, b = true.
    #[test]
    fn compiled_expressions_follow_the_semantics() {
        let (x, y, b) = (-7, 3, true);
        for (text, want) in [
            // PRISM's mod: non-negative for a positive modulus (-7 = -3·3 + 2).
            ("mod(x, y) = 2", true),
            ("mod(-x, y) = 1", true),
            // Real division of ints; comparisons of an int with a real widen the int.
            ("x / 2 = -3.5", true),
            ("x < -6.5", true),
            ("floor(x / 2) = -4 & ceil(x / 2) = -3", true),
            ("pow(y, 4) = 81 & pow(2.0, -1) = 0.5", true),
            ("min(x, y, 0) = -7 & max(x, 2.5) = 2.5", true),
            // ? : with an int and a real branch is real.
            ("(b ? x : 0.5) / 2 = -3.5", true),
            ("(!b ? 1 : x) = -7", true),
            ("b => x < 0", true),
            ("!b => mod(1, 0) = 0", true),
            ("(x = -7) <=> b", true),
            ("b = (y > 2)", true),
            ("-x * y = 21 & x - y = -10 & x + y = -4", true),
            ("log(8, 2) = 3", true),
            // Short circuits: the right operand (an error if evaluated) is not.
            ("x > 0 & mod(y, 0) = 0", false),
            ("x = -7 & y = 3 & b", true),
            ("x = -7 & y = 2 | x != -7 & y = 3", false),
            ("(x = -7 & y >= 3) & (y = 3 & !(x > -7))", true),
            ("x < 0 | mod(y, 0) = 0", true),
            ("(x < 0 ? 1 : mod(y, 0)) = 1", true),
        ] {
            assert_eq!(eval(text, x, y, b), Ok(want), "{text}");
        }
    }

    /// Each error at the operation that fails, with its message.
    #[test]
    fn compiled_expressions_fail_where_the_semantics_does() {
        for (text, at, message) in [
            (
                "mod(y, x + 7) = 0",
                "mod(y, x + 7)",
                "mod by zero".to_string(),
            ),
            ("BIG + y > 0", "BIG + y", "integer overflow".to_string()),
            ("-BIG - y < 0", "-BIG - y", "integer overflow".to_string()),
            ("BIG * x < 0", "BIG * x", "integer overflow".to_string()),
            (
                "pow(y, 40) > 0",
                "pow(y, 40)",
                "integer overflow".to_string(),
            ),
            (
                "pow(y, x) > 0",
                "pow(y, x)",
                "pow(3, -7) with a negative int exponent".to_string(),
            ),
            (
                "floor(BIG / 1) > 0",
                "floor(BIG / 1)",
                format!("floor of {} is not an int", i64::MAX as f64),
            ),
            ("b & mod(1, 0) = 0", "mod(1, 0)", "mod by zero".to_string()),
        ] {
            assert_eq!(
                eval(text, -7, 3, true),
                Err((at.to_string(), message)),
                "{text}"
            );
        }
    }
}
