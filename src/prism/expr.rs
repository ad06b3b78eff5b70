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
    /// The value as a real (ints widen); `None` for a Boolean.
    pub(crate) fn as_real(self) -> Option<f64> {
        match self {
            Val::Int(i) => Some(i as f64),
            Val::Real(r) => Some(r),
            Val::Bool(_) => None,
        }
    }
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

    fn fail(&self, message: impl Into<String>) -> EvalError {
        EvalError {
            span: self.span,
            message: message.into(),
        }
    }

    /// Evaluates over the valuation `s` (Booleans as 0/1); ints widen to reals where
    /// the type says real.
    pub(crate) fn eval(&self, s: &[i64]) -> Result<Val, EvalError> {
        let v = match &self.node {
            Node::Const(v) => *v,
            Node::Var(i) => {
                let x = *s
                    .get(*i as usize)
                    .ok_or_else(|| self.fail("a variable in a constant expression"))?;
                match self.ty {
                    Ty::Bool => Val::Bool(x != 0),
                    _ => Val::Int(x),
                }
            }
            Node::Neg(a) => match a.eval(s)? {
                Val::Int(i) => Val::Int(
                    i.checked_neg()
                        .ok_or_else(|| self.fail("integer overflow"))?,
                ),
                Val::Real(r) => Val::Real(-r),
                Val::Bool(_) => return Err(self.fail("type error")),
            },
            Node::Not(a) => Val::Bool(!a.eval_bool(s)?),
            Node::Bin(op, a, b) => match op {
                BinOp::And => Val::Bool(a.eval_bool(s)? && b.eval_bool(s)?),
                BinOp::Or => Val::Bool(a.eval_bool(s)? || b.eval_bool(s)?),
                BinOp::Implies => Val::Bool(!a.eval_bool(s)? || b.eval_bool(s)?),
                BinOp::Iff => Val::Bool(a.eval_bool(s)? == b.eval_bool(s)?),
                _ => self.eval_arith(*op, a.eval(s)?, b.eval(s)?)?,
            },
            Node::Ite(c, a, b) => {
                if c.eval_bool(s)? {
                    a.eval(s)?
                } else {
                    b.eval(s)?
                }
            }
            Node::Call(f, args) => {
                let vals: Vec<Val> = args.iter().map(|a| a.eval(s)).collect::<Result<_, _>>()?;
                self.eval_call(*f, &vals)?
            }
        };
        Ok(match (self.ty, v) {
            (Ty::Real, Val::Int(i)) => Val::Real(i as f64),
            _ => v,
        })
    }

    /// A binary arithmetic or comparison operator `op` on the values `x`, `y` of its
    /// operands (ints stay ints where the operator allows, else both widen to reals).
    fn eval_arith(&self, op: BinOp, x: Val, y: Val) -> Result<Val, EvalError> {
        Ok(match (op, x, y) {
            (BinOp::Eq, Val::Bool(p), Val::Bool(q)) => Val::Bool(p == q),
            (BinOp::Ne, Val::Bool(p), Val::Bool(q)) => Val::Bool(p != q),
            (_, Val::Int(i), Val::Int(j)) => match op {
                BinOp::Add => Val::Int(
                    i.checked_add(j)
                        .ok_or_else(|| self.fail("integer overflow"))?,
                ),
                BinOp::Sub => Val::Int(
                    i.checked_sub(j)
                        .ok_or_else(|| self.fail("integer overflow"))?,
                ),
                BinOp::Mul => Val::Int(
                    i.checked_mul(j)
                        .ok_or_else(|| self.fail("integer overflow"))?,
                ),
                BinOp::Div => Val::Real(i as f64 / j as f64),
                BinOp::Eq => Val::Bool(i == j),
                BinOp::Ne => Val::Bool(i != j),
                BinOp::Lt => Val::Bool(i < j),
                BinOp::Le => Val::Bool(i <= j),
                BinOp::Gt => Val::Bool(i > j),
                BinOp::Ge => Val::Bool(i >= j),
                _ => return Err(self.fail("type error")),
            },
            _ => {
                let (Some(p), Some(q)) = (x.as_real(), y.as_real()) else {
                    return Err(self.fail("type error"));
                };
                match op {
                    BinOp::Add => Val::Real(p + q),
                    BinOp::Sub => Val::Real(p - q),
                    BinOp::Mul => Val::Real(p * q),
                    BinOp::Div => Val::Real(p / q),
                    BinOp::Eq => Val::Bool(p == q),
                    BinOp::Ne => Val::Bool(p != q),
                    BinOp::Lt => Val::Bool(p < q),
                    BinOp::Le => Val::Bool(p <= q),
                    BinOp::Gt => Val::Bool(p > q),
                    BinOp::Ge => Val::Bool(p >= q),
                    _ => return Err(self.fail("type error")),
                }
            }
        })
    }

    /// The built-in function `f` on the values `vals` of its arguments.
    fn eval_call(&self, f: Func, vals: &[Val]) -> Result<Val, EvalError> {
        let ints: Option<Vec<i64>> = vals
            .iter()
            .map(|v| match v {
                Val::Int(i) => Some(*i),
                _ => None,
            })
            .collect();
        let reals: Vec<f64> = vals
            .iter()
            .map(|v| v.as_real().unwrap_or(f64::NAN))
            .collect();
        Ok(match f {
            Func::Min | Func::Max => match ints {
                Some(is) => Val::Int(if f == Func::Min {
                    is.into_iter().min().unwrap_or(0)
                } else {
                    is.into_iter().max().unwrap_or(0)
                }),
                None => Val::Real(
                    reals
                        .into_iter()
                        .reduce(if f == Func::Min { f64::min } else { f64::max })
                        .unwrap_or(f64::NAN),
                ),
            },
            Func::Floor | Func::Ceil => {
                let r = if f == Func::Floor {
                    reals[0].floor()
                } else {
                    reals[0].ceil()
                };
                if !r.is_finite() || r.abs() > 9.0e15 {
                    return Err(self.fail(format!(
                        "{} of {} is not an int",
                        if f == Func::Floor { "floor" } else { "ceil" },
                        reals[0]
                    )));
                }
                Val::Int(r as i64)
            }
            Func::Pow => match ints {
                Some(is) => {
                    if is[1] < 0 {
                        return Err(self.fail(format!(
                            "pow({}, {}) with a negative int exponent",
                            is[0], is[1]
                        )));
                    }
                    let e = u32::try_from(is[1]).map_err(|_| self.fail("integer overflow"))?;
                    Val::Int(
                        is[0]
                            .checked_pow(e)
                            .ok_or_else(|| self.fail("integer overflow"))?,
                    )
                }
                None => Val::Real(reals[0].powf(reals[1])),
            },
            Func::Mod => {
                let is = ints.ok_or_else(|| self.fail("type error"))?;
                if is[1] == 0 {
                    return Err(self.fail("mod by zero"));
                }
                // PRISM's mod is non-negative for a positive modulus.
                // Only i64::MIN mod -1 overflows (its remainder, 0, does not).
                Val::Int(is[0].checked_rem_euclid(is[1]).unwrap_or(0))
            }
            Func::Log => Val::Real(reals[0].ln() / reals[1].ln()),
        })
    }

    /// Evaluates a Boolean expression (typed fast path: no intermediate values).
    pub(crate) fn eval_bool(&self, s: &[i64]) -> Result<bool, EvalError> {
        match &self.node {
            Node::Const(Val::Bool(b)) => Ok(*b),
            Node::Var(i) if self.ty == Ty::Bool => match s.get(*i as usize) {
                Some(x) => Ok(*x != 0),
                None => Err(self.fail("a variable in a constant expression")),
            },
            Node::Not(a) => Ok(!a.eval_bool(s)?),
            Node::Bin(op, a, b) => match op {
                BinOp::And => Ok(a.eval_bool(s)? && b.eval_bool(s)?),
                BinOp::Or => Ok(a.eval_bool(s)? || b.eval_bool(s)?),
                BinOp::Implies => Ok(!a.eval_bool(s)? || b.eval_bool(s)?),
                BinOp::Iff => Ok(a.eval_bool(s)? == b.eval_bool(s)?),
                BinOp::Eq | BinOp::Ne if a.ty == Ty::Bool => {
                    let eq = a.eval_bool(s)? == b.eval_bool(s)?;
                    Ok(if *op == BinOp::Eq { eq } else { !eq })
                }
                BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge
                    if a.ty == Ty::Int && b.ty == Ty::Int =>
                {
                    let (x, y) = (a.eval_int(s)?, b.eval_int(s)?);
                    Ok(match op {
                        BinOp::Eq => x == y,
                        BinOp::Ne => x != y,
                        BinOp::Lt => x < y,
                        BinOp::Le => x <= y,
                        BinOp::Gt => x > y,
                        _ => x >= y,
                    })
                }
                _ => match self.eval(s)? {
                    Val::Bool(b) => Ok(b),
                    _ => Err(self.fail("type error: expected a Boolean")),
                },
            },
            Node::Ite(c, a, b) => {
                if c.eval_bool(s)? {
                    a.eval_bool(s)
                } else {
                    b.eval_bool(s)
                }
            }
            _ => match self.eval(s)? {
                Val::Bool(b) => Ok(b),
                _ => Err(self.fail("type error: expected a Boolean")),
            },
        }
    }

    /// Evaluates an int expression (typed fast path for variables, constants, `+ - *`).
    pub(crate) fn eval_int(&self, s: &[i64]) -> Result<i64, EvalError> {
        match &self.node {
            Node::Const(Val::Int(i)) => Ok(*i),
            Node::Var(i) => s
                .get(*i as usize)
                .copied()
                .ok_or_else(|| self.fail("a variable in a constant expression")),
            Node::Bin(op @ (BinOp::Add | BinOp::Sub | BinOp::Mul), a, b) => {
                let (x, y) = (a.eval_int(s)?, b.eval_int(s)?);
                match op {
                    BinOp::Add => x.checked_add(y),
                    BinOp::Sub => x.checked_sub(y),
                    _ => x.checked_mul(y),
                }
                .ok_or_else(|| self.fail("integer overflow"))
            }
            _ => match self.eval(s)? {
                Val::Int(i) => Ok(i),
                Val::Bool(b) => Ok(b as i64),
                Val::Real(_) => Err(self.fail("type error: expected an int")),
            },
        }
    }

    /// Evaluates a numeric expression as a real.
    pub(crate) fn eval_real(&self, s: &[i64]) -> Result<f64, EvalError> {
        match &self.node {
            Node::Const(Val::Real(r)) => Ok(*r),
            Node::Const(Val::Int(i)) => Ok(*i as f64),
            _ => self
                .eval(s)?
                .as_real()
                .ok_or_else(|| self.fail("type error: expected a number")),
        }
    }
}
