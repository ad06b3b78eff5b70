//! The resolved program: formulas expanded, renamed modules copied, constants valued,
//! variables laid out (globals, then module order), every expression typed.

use super::expr::{CExpr, Resolved, Scope, Ty, Val, compile};
use super::parse::{
    Ast, Command, ConstType, Expr, ExprKind, Module, ModuleDef, VarDecl, VarType, parse_expression,
};
use crate::diag::{Diagnostic, Span};
use crate::smdp::explicit::ModelType;
use std::collections::{HashMap, HashSet};

/// A state variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Var {
    /// Name.
    pub name: String,
    /// Lower bound (0 for a Boolean).
    pub lo: i64,
    /// Upper bound (1 for a Boolean).
    pub hi: i64,
    /// Whether it is a Boolean.
    pub is_bool: bool,
    /// Initial value.
    pub init: i64,
    /// Owning module (`None`: global).
    pub module: Option<usize>,
}

/// A compiled update: probability/rate and assignments `(variable, value)`.
#[derive(Clone, Debug, PartialEq)]
pub struct CUpdate {
    /// Probability or rate.
    pub prob: CExpr,
    /// Assignments.
    pub assigns: Vec<(u32, CExpr)>,
}

/// A compiled command.
#[derive(Clone, Debug, PartialEq)]
pub struct CCommand {
    /// Action index into [`Program::actions`] (`None`: unlabelled).
    pub action: Option<u32>,
    /// A Markovian `<>` command.
    pub markovian: bool,
    /// Guard.
    pub guard: CExpr,
    /// Updates.
    pub updates: Vec<CUpdate>,
    /// 1-based source line of the command.
    pub line: usize,
}

/// A compiled module.
#[derive(Clone, Debug, PartialEq)]
pub struct CModule {
    /// Name.
    pub name: String,
    /// Commands.
    pub commands: Vec<CCommand>,
    /// Actions the module has commands for.
    pub alphabet: Vec<u32>,
}

/// A compiled reward item.
#[derive(Clone, Debug, PartialEq)]
pub struct CRewardItem {
    /// `None`: state reward; `Some(None)`: `[]`; `Some(Some(a))`: action `a`.
    pub action: Option<Option<u32>>,
    /// Guard.
    pub guard: CExpr,
    /// Value.
    pub value: CExpr,
}

/// A compiled reward structure.
#[derive(Clone, Debug, PartialEq)]
pub struct CReward {
    /// Name.
    pub name: String,
    /// Items.
    pub items: Vec<CRewardItem>,
}

/// A resolved PRISM program, ready to build.
#[derive(Clone, Debug)]
pub struct Program {
    /// Source name (for diagnostics).
    pub source_name: String,
    /// Source text.
    pub source: String,
    /// Model type (`mdp` if the file names none, as PRISM).
    pub model_type: ModelType,
    /// Constants with their values.
    pub constants: Vec<(String, Val)>,
    /// Variables: globals, then each module's in module order.
    pub vars: Vec<Var>,
    /// Modules in order.
    pub modules: Vec<CModule>,
    /// Action names, by index (first appearance in module order).
    pub actions: Vec<String>,
    /// Labels.
    pub labels: Vec<(String, CExpr)>,
    /// Reward structures.
    pub rewards: Vec<CReward>,
    /// The `init … endinit` predicate.
    pub init: Option<CExpr>,
    /// Formulas (expanded), for expressions given later.
    pub formulas: Formulas,
}

fn line_of(src: &str, pos: usize) -> usize {
    crate::diag::line_col(src, pos).0
}

/// The most syntax-tree nodes the expansions of formulas may create in one program,
/// all expressions together (a formula used twice counts twice): 2^21 nodes of 48
/// bytes, about 100 MB, far beyond real models, whose formulas are small. Expanding a
/// formula inside another one doubles its size, so without a budget a few hundred
/// bytes exhaust memory.
pub(crate) const MAX_EXPANDED_NODES: u64 = 1 << 21;

/// The deepest an expression may be once formulas are expanded: the deepest one
/// expression the parser accepts ([`super::parse::MAX_OPERATORS`] chained operators
/// inside [`super::parse::MAX_DEPTH`] levels). Nesting adds up across formulas, and
/// everything after (compile, evaluate) recurses along it.
pub(crate) const MAX_EXPANDED_DEPTH: usize = super::parse::MAX_OPERATORS + super::parse::MAX_DEPTH;

/// The formulas of a program, each body with the formulas it uses expanded, and the
/// budget ([`MAX_EXPANDED_NODES`], [`MAX_EXPANDED_DEPTH`]) every expansion of the
/// program draws from, those of formula bodies included.
#[derive(Clone, Debug)]
pub struct Formulas {
    /// Name → (expanded body, its nodes, its depth).
    bodies: HashMap<String, (Expr, u64, usize)>,
    /// Nodes the expansions may still create.
    left: std::cell::Cell<u64>,
}

impl Default for Formulas {
    fn default() -> Self {
        Formulas {
            bodies: HashMap::new(),
            left: std::cell::Cell::new(MAX_EXPANDED_NODES),
        }
    }
}

impl Formulas {
    /// Whether `name` is a formula.
    pub(crate) fn contains_key(&self, name: &str) -> bool {
        self.bodies.contains_key(name)
    }

    /// Nodes and depth of `e` with its formula references expanded (saturating).
    fn measure(&self, e: &Expr) -> (u64, usize) {
        let sub = |xs: &[&Expr]| {
            xs.iter().fold((1u64, 0usize), |(n, d), x| {
                let (m, e) = self.measure(x);
                (n.saturating_add(m), d.max(e))
            })
        };
        let (n, d) = match &e.kind {
            ExprKind::Ident(name) => match self.bodies.get(name) {
                Some(&(_, n, d)) => return (n, d),
                None => (1, 0),
            },
            ExprKind::Neg(a) | ExprKind::Not(a) => sub(&[a]),
            ExprKind::Bin(_, a, b) => sub(&[a, b]),
            ExprKind::Ite(c, a, b) => sub(&[c, a, b]),
            ExprKind::Call(_, args) => sub(&args.iter().collect::<Vec<_>>()),
            _ => (1, 0),
        };
        (n, d + 1)
    }

    /// `e` with its formula references expanded, within the budget; `name`/`src`
    /// locate the diagnostic.
    fn expand(&self, e: &Expr, name: &str, src: &str) -> Result<Expr, Diagnostic> {
        let (nodes, depth) = self.measure(e);
        let too_large = |what: String| {
            Diagnostic::new(name, src, e.span, format!("expression too large: {what}"))
                .hint("formulas are expanded where they are used")
        };
        if depth > MAX_EXPANDED_DEPTH {
            return Err(too_large(format!(
                "nested {depth} levels deep with its formulas expanded, more than {MAX_EXPANDED_DEPTH}"
            )));
        }
        let left = self.left.get();
        if nodes > left {
            return Err(too_large(format!(
                "the program's formulas expand to more than {MAX_EXPANDED_NODES} syntax-tree nodes"
            )));
        }
        self.left.set(left - nodes);
        Ok(self.copy(e))
    }

    /// The copy of `e` with formula references replaced by their bodies.
    fn copy(&self, e: &Expr) -> Expr {
        let go = |x: &Expr| Box::new(self.copy(x));
        let kind = match &e.kind {
            ExprKind::Ident(n) => match self.bodies.get(n) {
                Some((body, _, _)) => return body.clone(),
                None => ExprKind::Ident(n.clone()),
            },
            ExprKind::Neg(a) => ExprKind::Neg(go(a)),
            ExprKind::Not(a) => ExprKind::Not(go(a)),
            ExprKind::Bin(op, a, b) => ExprKind::Bin(*op, go(a), go(b)),
            ExprKind::Ite(c, a, b) => ExprKind::Ite(go(c), go(a), go(b)),
            ExprKind::Call(f, args) => {
                ExprKind::Call(*f, args.iter().map(|a| self.copy(a)).collect())
            }
            k => k.clone(),
        };
        Expr { kind, span: e.span }
    }
}

fn idents(e: &Expr, out: &mut Vec<(String, Span)>) {
    match &e.kind {
        ExprKind::Ident(n) => out.push((n.clone(), e.span)),
        ExprKind::Neg(a) | ExprKind::Not(a) => idents(a, out),
        ExprKind::Bin(_, a, b) => {
            idents(a, out);
            idents(b, out);
        }
        ExprKind::Ite(c, a, b) => {
            idents(c, out);
            idents(a, out);
            idents(b, out);
        }
        ExprKind::Call(_, args) => args.iter().for_each(|a| idents(a, out)),
        _ => {}
    }
}

fn rename_expr(e: &Expr, map: &HashMap<String, String>) -> Expr {
    let go = |x: &Expr| Box::new(rename_expr(x, map));
    let kind = match &e.kind {
        ExprKind::Ident(n) => ExprKind::Ident(map.get(n).cloned().unwrap_or_else(|| n.clone())),
        ExprKind::Neg(a) => ExprKind::Neg(go(a)),
        ExprKind::Not(a) => ExprKind::Not(go(a)),
        ExprKind::Bin(op, a, b) => ExprKind::Bin(*op, go(a), go(b)),
        ExprKind::Ite(c, a, b) => ExprKind::Ite(go(c), go(a), go(b)),
        ExprKind::Call(f, args) => {
            ExprKind::Call(*f, args.iter().map(|a| rename_expr(a, map)).collect())
        }
        k => k.clone(),
    };
    Expr { kind, span: e.span }
}

struct ConstScope<'a> {
    values: &'a HashMap<String, Val>,
    vars: Option<&'a HashMap<String, (u32, Ty)>>,
}

impl Scope for ConstScope<'_> {
    fn resolve(&self, name: &str) -> Result<Resolved, String> {
        if let Some(v) = self.values.get(name) {
            return Ok(Resolved::Const(*v));
        }
        match self.vars {
            Some(vars) => match vars.get(name) {
                Some((i, t)) => Ok(Resolved::Var(*i, *t)),
                None => Err(format!("undefined identifier `{name}`")),
            },
            None => {
                if name.is_empty() {
                    Err("empty name".into())
                } else {
                    Err(format!(
                        "`{name}` is not a constant (a constant expression is needed here)"
                    ))
                }
            }
        }
    }
}

/// The source text of the program being resolved, for its diagnostics.
#[derive(Clone, Copy)]
struct Src<'a> {
    name: &'a str,
    src: &'a str,
}

impl Src<'_> {
    fn d(&self, span: Span, msg: String) -> Diagnostic {
        Diagnostic::new(self.name, self.src, span, msg)
    }
}

/// Resolves a parsed program with the constant definitions `consts` (`name`, value text).
pub(crate) fn resolve(
    ast: Ast,
    consts: &[(String, String)],
    name: &str,
    src: &str,
) -> Result<Program, Diagnostic> {
    let s = Src { name, src };
    let model_type = ast.model_type.unwrap_or(ModelType::Mdp);
    let formulas = expand_formulas(&ast, s)?;
    let values = constant_values(&ast, consts, &formulas, s)?;
    let constants: Vec<(String, Val)> = ast
        .constants
        .iter()
        .map(|c| (c.name.clone(), values[&c.name]))
        .collect();
    let modules = instantiate_modules(&ast, &formulas, s)?;
    let (vars, var_index) = declare_vars(&ast, &modules, &values, &formulas, s)?;
    let typer = Typer {
        s,
        formulas: &formulas,
        scope: ConstScope {
            values: &values,
            vars: Some(&var_index),
        },
    };
    let mut mc = ModuleCompiler {
        t: &typer,
        model_type,
        modules: &modules,
        vars: &vars,
        var_index: &var_index,
        actions: Vec::new(),
        global_writes: HashMap::new(),
    };
    let mut cmodules = Vec::new();
    for (mi, m) in modules.iter().enumerate() {
        cmodules.push(mc.module(mi, m)?);
    }
    let actions = mc.actions;
    let mut labels = Vec::new();
    for (n, e, sp) in &ast.labels {
        if labels.iter().any(|(x, _): &(String, CExpr)| x == n) {
            return Err(s.d(*sp, format!("label \"{n}\" is defined twice")));
        }
        labels.push((n.clone(), typer.typed(e, "bool")?));
    }
    let rewards = compile_rewards(&ast, &actions, &typer)?;
    let init = match &ast.init {
        Some(e) => Some(typer.typed(e, "bool")?),
        None => None,
    };
    Ok(Program {
        source_name: name.to_string(),
        source: src.to_string(),
        model_type,
        constants,
        vars,
        modules: cmodules,
        actions,
        labels,
        rewards,
        init,
        formulas,
    })
}

/// Formulas, expanded in dependency order (cycles are errors).
fn expand_formulas(ast: &Ast, s: Src<'_>) -> Result<Formulas, Diagnostic> {
    let raw: HashMap<String, (Expr, Span)> = ast
        .formulas
        .iter()
        .map(|(n, e, s)| (n.clone(), (e.clone(), *s)))
        .collect();
    let mut formulas = Formulas::default();
    let mut seen_names: HashSet<String> = HashSet::new();
    for (n, _, sp) in &ast.formulas {
        if !seen_names.insert(n.clone()) {
            return Err(s.d(*sp, format!("formula `{n}` is defined twice")));
        }
        expand_formula(n, &raw, &mut formulas, &mut Vec::new(), s)?;
    }
    Ok(formulas)
}

/// Expands formula `n` into `done`, the formulas it uses first (`stack`: the ones
/// being expanded).
fn expand_formula(
    n: &str,
    raw: &HashMap<String, (Expr, Span)>,
    done: &mut Formulas,
    stack: &mut Vec<String>,
    s: Src<'_>,
) -> Result<(), Diagnostic> {
    if done.contains_key(n) {
        return Ok(());
    }
    let (body, span) = &raw[n];
    if stack.iter().any(|x| x == n) {
        return Err(s.d(
            *span,
            format!("formula `{n}` is defined in terms of itself"),
        ));
    }
    stack.push(n.to_string());
    let mut ids = Vec::new();
    idents(body, &mut ids);
    for (id, _) in ids {
        if raw.contains_key(&id) {
            expand_formula(&id, raw, done, stack, s)?;
        }
    }
    stack.pop();
    let (nodes, depth) = done.measure(body);
    let e = done.expand(body, s.name, s.src)?;
    done.bodies.insert(n.to_string(), (e, nodes, depth));
    Ok(())
}

/// Constants: given values first, then definitions in dependency order.
fn constant_values(
    ast: &Ast,
    consts: &[(String, String)],
    formulas: &Formulas,
    s: Src<'_>,
) -> Result<HashMap<String, Val>, Diagnostic> {
    let mut decls: HashMap<String, usize> = HashMap::new();
    for (i, c) in ast.constants.iter().enumerate() {
        if decls.insert(c.name.clone(), i).is_some() || formulas.contains_key(&c.name) {
            return Err(s.d(c.span, format!("`{}` is defined twice", c.name)));
        }
    }
    let mut values: HashMap<String, Val> = HashMap::new();
    for (cname, text) in consts {
        let v = given_constant(ast, &decls, cname, text, s)?;
        values.insert(cname.clone(), v);
    }
    check_all_defined(ast, &values, s)?;
    let mut cv = ConstValues {
        ast,
        decls: &decls,
        formulas,
        values,
        s,
    };
    for i in 0..ast.constants.len() {
        cv.value_of(i, &mut Vec::new())?;
    }
    Ok(cv.values)
}

/// The value of `--const cname=text`.
fn given_constant(
    ast: &Ast,
    decls: &HashMap<String, usize>,
    cname: &str,
    text: &str,
    s: Src<'_>,
) -> Result<Val, Diagnostic> {
    let Some(&i) = decls.get(cname) else {
        return Err(s.d(
            Span::point(0),
            format!("--const {cname}={text}: the model has no constant `{cname}`"),
        ));
    };
    let c = &ast.constants[i];
    if c.value.is_some() {
        return Err(s.d(
            c.span,
            format!("--const {cname}={text}: constant `{cname}` is already defined in the model"),
        ));
    }
    let e = parse_expression("<--const>", text)
        .map_err(|e| s.d(c.span, format!("--const {cname}={text}: {}", e.message)))?;
    let empty = HashMap::new();
    let ce = compile(
        &e,
        &ConstScope {
            values: &empty,
            vars: None,
        },
        "<--const>",
        text,
    )
    .map_err(|e| s.d(c.span, format!("--const {cname}={text}: {}", e.message)))?;
    let v = ce
        .eval(&[])
        .map_err(|e| s.d(c.span, format!("--const {cname}={text}: {}", e.message)))?;
    coerce(v, c.ty).ok_or_else(|| {
        s.d(
            c.span,
            format!(
                "--const {cname}={text}: constant `{cname}` has type {}, the value is of type {}",
                ty_name(c.ty),
                v.ty().name()
            ),
        )
    })
}

/// Refuses constants that are neither defined in the model nor given with `--const`.
fn check_all_defined(
    ast: &Ast,
    values: &HashMap<String, Val>,
    s: Src<'_>,
) -> Result<(), Diagnostic> {
    let undefined: Vec<&str> = ast
        .constants
        .iter()
        .filter(|c| c.value.is_none() && !values.contains_key(&c.name))
        .map(|c| c.name.as_str())
        .collect();
    if undefined.is_empty() {
        return Ok(());
    }
    let first = ast
        .constants
        .iter()
        .find(|c| c.name == undefined[0])
        .map(|c| c.span)
        .unwrap_or(Span::point(0));
    Err(s
        .d(
            first,
            format!(
                "undefined constant{} {}",
                if undefined.len() > 1 { "s" } else { "" },
                undefined
                    .iter()
                    .map(|u| format!("`{u}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
        .hint(format!(
            "give {} with --const {}",
            if undefined.len() > 1 { "them" } else { "it" },
            undefined
                .iter()
                .map(|u| format!("{u}=…"))
                .collect::<Vec<_>>()
                .join(",")
        )))
}

/// The values of the model's constant definitions, computed in dependency order.
struct ConstValues<'a> {
    ast: &'a Ast,
    decls: &'a HashMap<String, usize>,
    formulas: &'a Formulas,
    values: HashMap<String, Val>,
    s: Src<'a>,
}

impl ConstValues<'_> {
    /// Values constant `i`, the constants it uses first (`stack`: the ones being valued).
    fn value_of(&mut self, i: usize, stack: &mut Vec<usize>) -> Result<(), Diagnostic> {
        let (name, src) = (self.s.name, self.s.src);
        let c = &self.ast.constants[i];
        if self.values.contains_key(&c.name) {
            return Ok(());
        }
        if stack.contains(&i) {
            return Err(Diagnostic::new(
                name,
                src,
                c.span,
                format!("constant `{}` is defined in terms of itself", c.name),
            ));
        }
        stack.push(i);
        let body = self.formulas.expand(
            c.value.as_ref().expect("undefined constants were rejected"),
            name,
            src,
        )?;
        let mut ids = Vec::new();
        idents(&body, &mut ids);
        for (id, _) in ids {
            if let Some(&j) = self.decls.get(&id) {
                self.value_of(j, stack)?;
            }
        }
        stack.pop();
        let ce = compile(
            &body,
            &ConstScope {
                values: &self.values,
                vars: None,
            },
            name,
            src,
        )?;
        let v = ce
            .eval(&[])
            .map_err(|e| Diagnostic::new(name, src, e.span, e.message))?;
        let v = coerce(v, c.ty).ok_or_else(|| {
            Diagnostic::new(name, src, body.span, "type error")
                .expected([format!("a value of type {}", ty_name(c.ty))])
                .found(found_value(v, c.ty))
        })?;
        self.values.insert(c.name.clone(), v);
        Ok(())
    }
}

/// Modules: the plain ones, and copies of renamed ones.
fn instantiate_modules(
    ast: &Ast,
    formulas: &Formulas,
    s: Src<'_>,
) -> Result<Vec<Module>, Diagnostic> {
    let plain: HashMap<String, Module> = ast
        .modules
        .iter()
        .filter_map(|m| match m {
            ModuleDef::Plain(m) => Some((m.name.clone(), m.clone())),
            _ => None,
        })
        .collect();
    let mut modules: Vec<Module> = Vec::new();
    for m in &ast.modules {
        let m = match m {
            ModuleDef::Plain(m) => m.clone(),
            ModuleDef::Renamed(r) => renamed_module(r, &plain, formulas, s)?,
        };
        if modules.iter().any(|x| x.name == m.name) {
            return Err(s.d(m.span, format!("module `{}` is defined twice", m.name)));
        }
        modules.push(m);
    }
    Ok(modules)
}

/// The copy of a module under a renaming.
fn renamed_module(
    r: &super::parse::Renamed,
    plain: &HashMap<String, Module>,
    formulas: &Formulas,
    s: Src<'_>,
) -> Result<Module, Diagnostic> {
    let Some(base) = plain.get(&r.base) else {
        return Err(s.d(r.base_span, format!("no module `{}` to copy", r.base)));
    };
    let mut map: HashMap<String, String> = HashMap::new();
    for (old, new, sp) in &r.pairs {
        if map.insert(old.clone(), new.clone()).is_some() {
            return Err(s.d(*sp, format!("`{old}` is renamed twice")));
        }
    }
    for v in &base.vars {
        if !map.contains_key(&v.name) {
            return Err(s.d(
                r.span,
                format!(
                    "module `{}` copies `{}` but does not rename its variable `{}`",
                    r.name, r.base, v.name
                ),
            ));
        }
    }
    // Formulas are expanded before renaming, as PRISM does.
    let ex = |e: &Expr| Ok(rename_expr(&formulas.expand(e, s.name, s.src)?, &map));
    let renamed = |n: &String| map.get(n).cloned().unwrap_or_else(|| n.clone());
    let mut vars = Vec::new();
    for v in &base.vars {
        vars.push(VarDecl {
            name: map[&v.name].clone(),
            ty: match &v.ty {
                VarType::Bool => VarType::Bool,
                VarType::Int(lo, hi) => VarType::Int(ex(lo)?, ex(hi)?),
            },
            init: v.init.as_ref().map(ex).transpose()?,
            span: r.span,
        });
    }
    let mut commands = Vec::new();
    for c in &base.commands {
        let mut updates = Vec::new();
        for u in &c.updates {
            let mut assigns = Vec::new();
            for a in &u.assigns {
                assigns.push(super::parse::Assign {
                    var: renamed(&a.var),
                    value: ex(&a.value)?,
                    span: a.span,
                });
            }
            updates.push(super::parse::Update {
                prob: u.prob.as_ref().map(ex).transpose()?,
                assigns,
            });
        }
        commands.push(Command {
            action: c.action.as_ref().map(renamed),
            markovian: c.markovian,
            guard: ex(&c.guard)?,
            updates,
            span: c.span,
        });
    }
    Ok(Module {
        name: r.name.clone(),
        vars,
        commands,
        span: r.span,
    })
}

/// Variables: globals, then each module's, with their ranges and initial values; the
/// index of each by name.
#[allow(clippy::type_complexity)]
fn declare_vars(
    ast: &Ast,
    modules: &[Module],
    values: &HashMap<String, Val>,
    formulas: &Formulas,
    s: Src<'_>,
) -> Result<(Vec<Var>, HashMap<String, (u32, Ty)>), Diagnostic> {
    let mut vars: Vec<Var> = Vec::new();
    let mut var_index: HashMap<String, (u32, Ty)> = HashMap::new();
    let cscope = ConstScope { values, vars: None };
    let mut declare = |v: &VarDecl, module: Option<usize>| -> Result<(), Diagnostic> {
        if var_index.contains_key(&v.name)
            || values.contains_key(&v.name)
            || formulas.contains_key(&v.name)
        {
            return Err(s.d(v.span, format!("`{}` is declared twice", v.name)));
        }
        let var = declare_var(v, module, &cscope, formulas, s)?;
        var_index.insert(
            v.name.clone(),
            (
                vars.len() as u32,
                if var.is_bool { Ty::Bool } else { Ty::Int },
            ),
        );
        vars.push(var);
        Ok(())
    };
    for g in &ast.globals {
        declare(g, None)?;
    }
    for (mi, m) in modules.iter().enumerate() {
        for v in &m.vars {
            declare(v, Some(mi))?;
        }
    }
    if ast.init.is_some()
        && let Some(v) = ast
            .globals
            .iter()
            .chain(modules.iter().flat_map(|m| m.vars.iter()))
            .find(|v| v.init.is_some())
    {
        return Err(s.d(
            v.span,
            format!(
                "variable `{}` has an initial value and the model has an `init … endinit` block",
                v.name
            ),
        ));
    }
    Ok((vars, var_index))
}

/// One variable: its range and initial value from constant expressions.
fn declare_var(
    v: &VarDecl,
    module: Option<usize>,
    cscope: &ConstScope<'_>,
    formulas: &Formulas,
    s: Src<'_>,
) -> Result<Var, Diagnostic> {
    let (name, src) = (s.name, s.src);
    let cint = |e: &Expr| -> Result<i64, Diagnostic> {
        let ce = compile(&formulas.expand(e, name, src)?, cscope, name, src)?;
        match ce.eval(&[]).map_err(|x| s.d(x.span, x.message))? {
            Val::Int(i) => Ok(i),
            other => Err(s
                .d(e.span, "type error".into())
                .expected(["an int"])
                .found(format!("a value of type {}", other.ty().name()))),
        }
    };
    let (lo, hi, is_bool) = match &v.ty {
        VarType::Bool => (0, 1, true),
        VarType::Int(lo, hi) => {
            let (l, h) = (cint(lo)?, cint(hi)?);
            if l > h {
                return Err(s.d(lo.span, format!("empty range [{l}..{h}] of `{}`", v.name)));
            }
            if h.checked_sub(l).is_none_or(|d| d > (1i64 << 40)) {
                return Err(s.d(
                    lo.span,
                    format!("range [{l}..{h}] of `{}` is too large", v.name),
                ));
            }
            (l, h, false)
        }
    };
    let init = match &v.init {
        None => lo,
        Some(e) => {
            let ce = compile(&formulas.expand(e, name, src)?, cscope, name, src)?;
            let x = ce.eval(&[]).map_err(|x| s.d(x.span, x.message))?;
            let i = match (x, is_bool) {
                (Val::Bool(b), true) => b as i64,
                (Val::Int(i), false) => i,
                _ => {
                    return Err(s
                        .d(e.span, "type error".into())
                        .expected([if is_bool { "a Boolean" } else { "an int" }])
                        .found(format!("a value of type {}", x.ty().name())));
                }
            };
            if i < lo || i > hi {
                return Err(s.d(
                    e.span,
                    format!(
                        "initial value {i} of `{}` is outside its range [{lo}..{hi}]",
                        v.name
                    ),
                ));
            }
            i
        }
    };
    Ok(Var {
        name: v.name.clone(),
        lo,
        hi,
        is_bool,
        init,
        module,
    })
}

/// Compiles expressions over the constants and variables, with formulas expanded.
struct Typer<'a> {
    s: Src<'a>,
    formulas: &'a Formulas,
    scope: ConstScope<'a>,
}

impl Typer<'_> {
    fn cexpr(&self, e: &Expr) -> Result<CExpr, Diagnostic> {
        compile(
            &self.formulas.expand(e, self.s.name, self.s.src)?,
            &self.scope,
            self.s.name,
            self.s.src,
        )
    }

    /// `e` if it has type `ty` (`"bool"` or a number).
    fn want(&self, e: CExpr, ty: &str) -> Result<CExpr, Diagnostic> {
        let ok = match ty {
            "bool" => e.ty == Ty::Bool,
            _ => e.ty != Ty::Bool,
        };
        if ok {
            Ok(e)
        } else {
            Err(self
                .s
                .d(e.span, "type error".into())
                .expected([if ty == "bool" {
                    "a Boolean"
                } else {
                    "a number"
                }])
                .found(format!("an expression of type {}", e.ty.name())))
        }
    }

    /// `e` compiled, of type `ty`.
    fn typed(&self, e: &Expr, ty: &str) -> Result<CExpr, Diagnostic> {
        self.want(self.cexpr(e)?, ty)
    }
}

/// Compiles the modules' commands; collects the actions in order of first appearance.
struct ModuleCompiler<'a> {
    t: &'a Typer<'a>,
    model_type: ModelType,
    modules: &'a [Module],
    vars: &'a [Var],
    var_index: &'a HashMap<String, (u32, Ty)>,
    actions: Vec<String>,
    /// For Storm's rule: a global written by synchronised commands of two modules.
    global_writes: HashMap<(u32, u32), (usize, usize)>,
}

impl ModuleCompiler<'_> {
    fn action_of(&mut self, a: &str) -> u32 {
        let actions = &mut self.actions;
        match actions.iter().position(|x| x == a) {
            Some(i) => i as u32,
            None => {
                actions.push(a.to_string());
                (actions.len() - 1) as u32
            }
        }
    }

    /// Module `mi`, compiled.
    fn module(&mut self, mi: usize, m: &Module) -> Result<CModule, Diagnostic> {
        let (s, model_type) = (self.t.s, self.model_type);
        let mut commands = Vec::new();
        let mut alphabet = Vec::new();
        for c in &m.commands {
            if c.markovian && model_type != ModelType::Ma {
                return Err(s.d(
                    c.span,
                    format!(
                        "a Markovian command `<>` in this `{}` model (only Markov automata, `ma`, have them)",
                        model_type.storm_name().to_lowercase()
                    ),
                ));
            }
            let action = c.action.as_ref().map(|a| self.action_of(a));
            if let Some(a) = action
                && !alphabet.contains(&a)
            {
                alphabet.push(a);
            }
            let guard = self.t.typed(&c.guard, "bool")?;
            let mut updates = Vec::new();
            for u in &c.updates {
                let prob = match &u.prob {
                    Some(p) => self.t.typed(p, "number")?,
                    None => CExpr {
                        node: super::expr::Node::Const(Val::Real(1.0)),
                        ty: Ty::Real,
                        span: c.span,
                    },
                };
                let mut assigns: Vec<(u32, CExpr)> = Vec::new();
                for a in &u.assigns {
                    let value = self.assign(mi, m, action, a, &assigns)?;
                    assigns.push(value);
                }
                updates.push(CUpdate { prob, assigns });
            }
            commands.push(CCommand {
                action,
                markovian: c.markovian,
                guard,
                updates,
                line: line_of(s.src, c.span.start),
            });
        }
        Ok(CModule {
            name: m.name.clone(),
            commands,
            alphabet,
        })
    }

    /// The assignment `a` of a command with `action` in module `mi`, after `assigns`
    /// of the same update.
    fn assign(
        &mut self,
        mi: usize,
        m: &Module,
        action: Option<u32>,
        a: &super::parse::Assign,
        assigns: &[(u32, CExpr)],
    ) -> Result<(u32, CExpr), Diagnostic> {
        let s = self.t.s;
        let Some(&(vi, vty)) = self.var_index.get(&a.var) else {
            return Err(s.d(
                a.span,
                format!("assignment to undefined variable `{}`", a.var),
            ));
        };
        let var = &self.vars[vi as usize];
        if let Some(owner) = var.module
            && owner != mi
        {
            return Err(s.d(
                a.span,
                format!(
                    "module `{}` assigns `{}`, a variable of module `{}`",
                    m.name, a.var, self.modules[owner].name
                ),
            ));
        }
        if assigns.iter().any(|(x, _)| *x == vi) {
            return Err(s.d(
                a.span,
                format!("`{}` is assigned twice in one update", a.var),
            ));
        }
        if var.module.is_none()
            && let Some(ai) = action
        {
            let line = line_of(s.src, a.span.start);
            if let Some(&(other, oline)) = self.global_writes.get(&(ai, vi))
                && other != mi
            {
                let actions = &self.actions;
                return Err(s.d(
                    a.span,
                    format!(
                        "synchronising command [{}] assigns global variable `{}`, which module `{}` also assigns in a command [{}] (line {oline})",
                        actions[ai as usize],
                        a.var,
                        self.modules[other].name,
                        actions[ai as usize]
                    ),
                ));
            }
            self.global_writes.insert((ai, vi), (mi, line));
        }
        let value = self.t.cexpr(&a.value)?;
        let value = if vty == Ty::Bool {
            self.t.want(value, "bool")?
        } else if value.ty == Ty::Int {
            value
        } else {
            return Err(s
                .d(value.span, "type error".into())
                .expected([format!("an int for `{}`", a.var)])
                .found(format!("an expression of type {}", value.ty.name())));
        };
        Ok((vi, value))
    }
}

/// The reward structures, compiled (an action reward names an action some command has).
fn compile_rewards(
    ast: &Ast,
    actions: &[String],
    t: &Typer<'_>,
) -> Result<Vec<CReward>, Diagnostic> {
    let mut rewards = Vec::new();
    for r in &ast.rewards {
        let mut items = Vec::new();
        for it in &r.items {
            let action = match &it.action {
                None => None,
                Some(None) => Some(None),
                Some(Some(a)) => match actions.iter().position(|x| x == a) {
                    Some(i) => Some(Some(i as u32)),
                    None => {
                        return Err(t.s.d(
                            it.span,
                            format!("reward for action `{a}`, which no command has"),
                        ));
                    }
                },
            };
            items.push(CRewardItem {
                action,
                guard: t.typed(&it.guard, "bool")?,
                value: t.typed(&it.value, "number")?,
            });
        }
        rewards.push(CReward {
            name: r.name.clone(),
            items,
        });
    }
    Ok(rewards)
}

fn ty_name(t: ConstType) -> &'static str {
    match t {
        ConstType::Int => "int",
        ConstType::Double => "double",
        ConstType::Bool => "bool",
    }
}

/// `v` as a value of type `t`: an int is a double too, and a whole double (`G/2` with
/// `G` even) is an int, as Storm reads it; a double that is not whole is no int (Storm
/// truncates it: docs/models.md).
fn coerce(v: Val, t: ConstType) -> Option<Val> {
    match (t, v) {
        (ConstType::Int, Val::Int(_))
        | (ConstType::Bool, Val::Bool(_))
        | (ConstType::Double, Val::Real(_)) => Some(v),
        (ConstType::Double, Val::Int(i)) => Some(Val::Real(i as f64)),
        (ConstType::Int, Val::Real(x)) if x.fract() == 0.0 && x.abs() < 9.0e15 => {
            Some(Val::Int(x as i64))
        }
        _ => None,
    }
}

/// What `v` is, for the type error of a constant of type `t`.
fn found_value(v: Val, t: ConstType) -> String {
    match v {
        Val::Real(x) if t == ConstType::Int && x.is_finite() => {
            format!("an expression of type double ({x}, not a whole number)")
        }
        _ => format!("an expression of type {}", v.ty().name()),
    }
}

impl Program {
    /// Compiles a Boolean expression over the program's variables, constants and
    /// formulas (a quoted proposition); spans are relative to `text`.
    pub(crate) fn compile_expression(&self, text: &str) -> Result<CExpr, Diagnostic> {
        let e = parse_expression("<proposition>", text)?;
        let values: HashMap<String, Val> = self.constants.iter().cloned().collect();
        let var_index: HashMap<String, (u32, Ty)> = self
            .vars
            .iter()
            .enumerate()
            .map(|(i, v)| {
                (
                    v.name.clone(),
                    (i as u32, if v.is_bool { Ty::Bool } else { Ty::Int }),
                )
            })
            .collect();
        let scope = ConstScope {
            values: &values,
            vars: Some(&var_index),
        };
        let ce = compile(
            &self.formulas.expand(&e, "<proposition>", text)?,
            &scope,
            "<proposition>",
            text,
        )?;
        if ce.ty != Ty::Bool {
            return Err(Diagnostic::new("<proposition>", text, e.span, "type error")
                .expected(["a Boolean expression"])
                .found(format!("an expression of type {}", ce.ty.name())));
        }
        Ok(ce)
    }
}
