//! `problem.evaluate(policy)`: a policy from Python (action indices, a probability
//! matrix, a dict by names, a policy file, a `Policy`, or a callable asked frontier by
//! frontier through `policy::batch::explore`) turned into kobuchi's `ProductPolicy`,
//! validated, and evaluated by `exact::evaluate` into the `kobuchi evaluate` report.

use crate::arrays::{json_to_py, owned, report_attr};
use crate::errors::{bad_input, lift};
use crate::results::Policy;
use kobuchi::exact::analysis::Analysis;
use kobuchi::policy::batch::{Answer, choice_of_action, explore};
use kobuchi::policy::{Coverage, ProductPolicy, SUM_TOLERANCE, UndefinedPolicy};
use kobuchi::problem::Problem;
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use std::sync::Arc;

/// Names a product state in messages.
struct Namer<'a> {
    problem: &'a Problem,
    a: &'a Analysis,
}

impl Namer<'_> {
    fn state(&self, s: usize) -> String {
        let p = &self.a.product;
        format!(
            "product state {s} (state `{}`, memory `{}`)",
            self.problem.smdp.states[p.model_state[kobuchi::product::ProdState::new(s)] as usize],
            self.problem.dkcba().names[p.aut_state[kobuchi::product::ProdState::new(s)] as usize]
        )
    }
    fn enabled(&self, s: usize) -> String {
        let p = &self.a.product;
        let names: Vec<String> = p
            .choices(kobuchi::product::ProdState(s as u32))
            .map(|c| {
                let a = p.choice_action[c].0;
                format!("{a} (`{}`)", self.problem.smdp.actions[a as usize])
            })
            .collect();
        names.join(", ")
    }
    /// The choice of action index `a` at `s` (`a` < 0: undefined).
    fn action(&self, s: usize, a: i64) -> Result<Answer, String> {
        if a < 0 {
            return Ok(None);
        }
        let na = self.problem.smdp.actions.len();
        if a as usize >= na {
            return Err(format!(
                "{}: action index {a} out of range (the model has {na} actions)",
                self.state(s)
            ));
        }
        match choice_of_action(&self.a.product, s as u32, a as u32) {
            Some(c) => Ok(Some(vec![(c, 1.0)])),
            None => Err(format!(
                "{}: action {a} (`{}`) is not enabled; enabled: {}",
                self.state(s),
                self.problem.smdp.actions[a as usize],
                self.enabled(s)
            )),
        }
    }
    /// The distribution of a row π(·|s) over action indices (all zeros: undefined).
    fn row(&self, s: usize, row: &[f64]) -> Result<Answer, String> {
        let mut d = Vec::new();
        let mut sum = 0.0;
        for (a, &x) in row.iter().enumerate() {
            if !x.is_finite() || !(0.0..=1.0 + SUM_TOLERANCE).contains(&x) {
                return Err(format!(
                    "{}: probability of action {a} is {x} (must be in [0, 1])",
                    self.state(s)
                ));
            }
            if x == 0.0 {
                continue;
            }
            let Some(c) = choice_of_action(&self.a.product, s as u32, a as u32) else {
                return Err(format!(
                    "{}: probability {x} on action {a} (`{}`), which is not enabled; enabled: {}",
                    self.state(s),
                    self.problem.smdp.actions[a],
                    self.enabled(s)
                ));
            };
            d.push((c, x));
            sum += x;
        }
        if d.is_empty() {
            return Ok(None);
        }
        if (sum - 1.0).abs() > SUM_TOLERANCE {
            return Err(format!(
                "{}: the probabilities sum to {sum}, not 1 (within {SUM_TOLERANCE:e})",
                self.state(s)
            ));
        }
        d.sort_by_key(|x| x.0);
        Ok(Some(d))
    }
}

fn undefined_rule(py: Python<'_>, name: &str) -> PyResult<UndefinedPolicy> {
    match name {
        "error" => Ok(UndefinedPolicy::Error),
        "uniform" => Ok(UndefinedPolicy::Uniform),
        "absorbing" => Ok(UndefinedPolicy::Absorbing),
        _ => Err(bad_input(
            py,
            format!("undefined=`{name}`: expected \"error\", \"uniform\" or \"absorbing\""),
        )),
    }
}

fn dtype_kind(arr: &Bound<'_, PyAny>) -> PyResult<String> {
    arr.getattr("dtype")?.getattr("kind")?.extract()
}

/// Answers for `states` from an array the user gave (a whole policy, or a callable's
/// output for a frontier): 1-D integer action indices, or 2-D (states × actions)
/// probabilities.
fn answers_from_array(
    py: Python<'_>,
    nm: &Namer<'_>,
    obj: &Bound<'_, PyAny>,
    states: &[u32],
    what: &str,
) -> PyResult<Vec<Answer>> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let kind = dtype_kind(&arr)?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let n = states.len();
    let na = nm.problem.smdp.actions.len();
    let err = |m: String| bad_input(py, format!("{what}: {m}"));
    match (ndim, kind.as_str()) {
        (1, "i" | "u") => {
            if shape[0] != n {
                return Err(err(format!("{} action indices for {n} states", shape[0])));
            }
            let a64 = np.call_method1("ascontiguousarray", (&arr, "int64"))?;
            let a: PyReadonlyArray1<i64> = a64.extract()?;
            let a = a.as_slice().map_err(|e| err(e.to_string()))?;
            states
                .iter()
                .zip(a)
                .map(|(&s, &x)| nm.action(s as usize, x).map_err(&err))
                .collect()
        }
        (2, "f" | "i" | "u") => {
            if shape[0] != n || shape[1] != na {
                return Err(err(format!(
                    "a probability matrix of shape ({}, {}) for {n} states and {na} actions (expected ({n}, {na}))",
                    shape[0], shape[1]
                )));
            }
            let m64 = np.call_method1("ascontiguousarray", (&arr, "float64"))?;
            let m: PyReadonlyArray2<f64> = m64.extract()?;
            let m = m.as_slice().map_err(|e| err(e.to_string()))?;
            states
                .iter()
                .enumerate()
                .map(|(i, &s)| nm.row(s as usize, &m[i * na..(i + 1) * na]).map_err(&err))
                .collect()
        }
        _ => Err(err(format!(
            "expected a 1-D integer array of action indices or a 2-D float array (states × actions); got a {ndim}-D array of dtype kind `{kind}`"
        ))),
    }
}

/// A dict {(state, memory): action or {action: probability}} (or {state: …} for every
/// memory) resolved on the product.
fn from_dict(py: Python<'_>, nm: &Namer<'_>, d: &Bound<'_, PyDict>) -> PyResult<ProductPolicy> {
    let (problem, p) = (nm.problem, &nm.a.product);
    let smdp = &problem.smdp;
    let names = &problem.dkcba().names;
    let nq = names.len();
    let mut specific: Vec<Option<Vec<(u32, f64)>>> = vec![None; smdp.num_states() * nq];
    let mut general: Vec<Option<Vec<(u32, f64)>>> = vec![None; smdp.num_states()];
    for (key, value) in d.iter() {
        let ctx = |m: String| {
            bad_input(
                py,
                format!(
                    "policy[{}]: {m}",
                    key.repr().map(|r| r.to_string()).unwrap_or_default()
                ),
            )
        };
        let (sname, mname): (String, Option<String>) = if let Ok(t) = key.cast::<PyTuple>() {
            let (s, m): (String, String) = t
                .extract()
                .map_err(|_| ctx("a key is (state name, memory name) or a state name".into()))?;
            (s, Some(m))
        } else {
            (
                key.extract().map_err(|_| {
                    ctx("a key is (state name, memory name) or a state name".into())
                })?,
                None,
            )
        };
        let s = smdp
            .state_by_name(&sname)
            .ok_or_else(|| ctx(format!("unknown state `{sname}`")))?
            .0 as usize;
        let mut dist: Vec<(u32, f64)> = Vec::new();
        let mut add = |aname: String, pr: f64| -> PyResult<()> {
            let a = smdp
                .action_by_name(&aname)
                .ok_or_else(|| ctx(format!("unknown action `{aname}`")))?;
            if smdp.choice(kobuchi::smdp::StateId(s as u32), a).is_none() {
                return Err(ctx(format!(
                    "action `{aname}` is not enabled in state `{sname}`"
                )));
            }
            if !(pr > 0.0 && pr <= 1.0 + SUM_TOLERANCE) {
                return Err(ctx(format!(
                    "probability {pr} of `{aname}` is not in (0, 1]"
                )));
            }
            dist.push((a.0, pr));
            Ok(())
        };
        if let Ok(sub) = value.cast::<PyDict>() {
            for (a, pr) in sub.iter() {
                add(a.extract()?, pr.extract()?)?;
            }
        } else {
            add(
                value.extract().map_err(|_| {
                    ctx("a value is an action name or {action name: probability}".into())
                })?,
                1.0,
            )?;
        }
        let sum: f64 = dist.iter().map(|x| x.1).sum();
        if (sum - 1.0).abs() > SUM_TOLERANCE {
            return Err(ctx(format!("the probabilities sum to {sum}, not 1")));
        }
        let slot = match &mname {
            Some(m) => {
                let q = names.iter().position(|n| n == m).ok_or_else(|| {
                    ctx(format!("unknown memory `{m}` (det(B,K) has {nq} states)"))
                })?;
                &mut specific[s * nq + q]
            }
            None => &mut general[s],
        };
        *slot = Some(dist);
    }
    let dists = (0..p.num_states()).map(|i| {
        let (ms, q) = (
            p.model_state[kobuchi::product::ProdState::new(i)] as usize,
            p.aut_state[kobuchi::product::ProdState::new(i)] as usize,
        );
        specific[ms * nq + q]
            .as_ref()
            .or(general[ms].as_ref())
            .map(|d| {
                d.iter()
                    .map(|&(a, pr)| (choice_of_action(p, i as u32, a).expect("enabled"), pr))
                    .collect()
            })
    });
    Ok(ProductPolicy::from_dists(dists))
}

/// The callable asked per BFS frontier: `f(product_state, model_state, memory)`, each an
/// int64 array, returning action indices or a probability matrix for those states.
fn from_callable(py: Python<'_>, nm: &Namer<'_>, f: &Bound<'_, PyAny>) -> PyResult<ProductPolicy> {
    let p = &nm.a.product;
    let mut depth = 0usize;
    explore(
        p,
        |frontier: &[u32]| -> PyResult<Vec<Answer>> {
            depth += 1;
            let ps: Vec<i64> = frontier.iter().map(|&s| s as i64).collect();
            let ms: Vec<i64> = frontier
                .iter()
                .map(|&s| p.model_state[kobuchi::product::ProdState::new(s as usize)] as i64)
                .collect();
            let qs: Vec<i64> = frontier
                .iter()
                .map(|&s| p.aut_state[kobuchi::product::ProdState::new(s as usize)] as i64)
                .collect();
            let args = (owned(py, ps)?, owned(py, ms)?, owned(py, qs)?);
            let out = f.call1(args).inspect_err(|e| {
                let note = format!(
                    "while kobuchi asked the policy callable for {} states (BFS frontier {depth})",
                    frontier.len()
                );
                let v = e.value(py);
                if v.hasattr("add_note").unwrap_or(false) {
                    let _ = v.call_method1("add_note", (note,));
                }
            })?;
            answers_from_array(
                py,
                nm,
                &out,
                frontier,
                &format!("the policy callable (BFS frontier {depth})"),
            )
        },
        |got, expected| {
            bad_input(
                py,
                format!(
                    "the policy callable returned {got} answers for a frontier of {expected} states"
                ),
            )
        },
    )
}

/// The policy `obj` stands for, resolved on the product, with how it covered it.
fn to_policy(
    py: Python<'_>,
    problem: &Problem,
    a: &Analysis,
    obj: &Bound<'_, PyAny>,
    undefined: UndefinedPolicy,
    policy_format: Option<&str>,
) -> PyResult<(ProductPolicy, Coverage)> {
    let nm = Namer { problem, a };
    let p = &a.product;
    let is_path = obj.is_instance_of::<PyString>()
        || obj.is_instance(&py.import("os")?.getattr("PathLike")?)?;
    if is_path {
        let path: std::path::PathBuf = obj.extract()?;
        use kobuchi::policy::read::PolicyFormat;
        let format = match policy_format {
            None => None,
            Some("kobuchi") => Some(PolicyFormat::Kobuchi),
            Some("csv") => Some(PolicyFormat::Csv),
            Some("storm") => Some(PolicyFormat::Storm),
            Some("prism") => Some(PolicyFormat::Prism),
            Some(f) => {
                return Err(bad_input(
                    py,
                    format!("policy_format=`{f}`: expected kobuchi, csv, storm or prism"),
                ));
            }
        };
        return lift(
            py,
            kobuchi::policy::load(&path, format, problem, p, undefined),
        );
    }
    let mut pol = if let Ok(given) = obj.cast::<Policy>() {
        let g = given.get();
        if g.policy.num_states() != p.num_states() {
            return Err(bad_input(
                py,
                format!(
                    "the Policy has {} states; this product has {}",
                    g.policy.num_states(),
                    p.num_states()
                ),
            ));
        }
        g.policy.clone()
    } else if let Ok(d) = obj.cast::<PyDict>() {
        from_dict(py, &nm, d)?
    } else if obj.is_callable() {
        from_callable(py, &nm, obj)?
    } else {
        let all: Vec<u32> = (0..p.num_states() as u32).collect();
        ProductPolicy::from_dists(answers_from_array(py, &nm, obj, &all, "policy")?)
    };
    pol.check(p)
        .map_err(|m| bad_input(py, format!("policy: {m}")))?;
    let defined = pol.defined();
    let filled = kobuchi::policy::complete(&mut pol, p, undefined).map_err(|s| {
        bad_input(
            py,
            format!(
                "the policy does not define {}, which the run can reach from the initial state; pass undefined=\"uniform\" or \"absorbing\"",
                nm.state(s.index())
            ),
        )
    })?;
    let coverage = Coverage {
        rules: defined,
        defined,
        filled_uniform: filled,
        undefined: pol.num_states() - pol.defined(),
    };
    Ok((pol, coverage))
}

/// The evaluation of a policy: the `kobuchi evaluate` report and the per-state numbers.
#[pyclass(module = "kobuchi._native", frozen)]
pub struct EvaluationResult {
    problem: Arc<Problem>,
    analysis: Arc<Analysis>,
    policy: ProductPolicy,
    json: String,
    text: String,
    arrays: Vec<(&'static str, Py<PyAny>)>,
}

#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    problem: &Arc<Problem>,
    a: Arc<Analysis>,
    obj: &Bound<'_, PyAny>,
    undefined: &str,
    top: usize,
    policy_format: Option<&str>,
    states: bool,
) -> PyResult<EvaluationResult> {
    let rule = undefined_rule(py, undefined)?;
    let (pol, cov) = to_policy(py, problem, &a, obj, rule, policy_format)?;
    let (pr, a2, pol2) = (problem.clone(), a.clone(), pol.clone());
    let (report, ev) = py.detach(move || {
        let inp = kobuchi::report::evaluate::ReportInputs {
            smdp: &pr.smdp,
            dkcba: pr.dkcba(),
            formula: &pr.spec_text(),
            gamma_r: pr.settings.gamma_r,
            top,
            all_states: states,
        };
        kobuchi::report::evaluate::report(&inp, &a2, &pol2, cov)
    });
    use kobuchi::report::Render;
    let (json, text) = (report.json(), report.text());
    let n = ev.sat.len();
    let stays: Vec<bool> = (0..n).map(|s| ev.stays_in_w.contains(s)).collect();
    let arrays: Vec<(&'static str, Py<PyAny>)> = vec![
        ("sat", owned(py, ev.sat)?.into_any()),
        ("sat_lower", owned(py, ev.sat_lower)?.into_any()),
        ("sat_upper", owned(py, ev.sat_upper)?.into_any()),
        ("risk", owned(py, ev.risk)?.into_any()),
        ("visits", owned(py, ev.visits)?.into_any()),
        ("loss", owned(py, ev.loss)?.into_any()),
        ("stays_in_w", owned(py, stays)?.into_any()),
    ];
    Ok(EvaluationResult {
        problem: problem.clone(),
        analysis: a,
        policy: pol,
        json,
        text,
        arrays,
    })
}

#[pymethods]
impl EvaluationResult {
    /// The `kobuchi evaluate --format json` report as Python objects.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.json)
    }
    /// The report as JSON text.
    fn to_json(&self) -> String {
        self.json.clone()
    }
    /// The policy evaluated (after the undefined rule), as a `Policy`.
    #[getter]
    fn policy(&self) -> Policy {
        Policy::new(
            self.analysis.clone(),
            self.problem.smdp.actions.len(),
            self.policy.clone(),
        )
    }
    /// Writes the Markov chain the policy induces (states reachable from the initial
    /// one) as `format` = "drn", "umb" or "explicit" (PRISM's .tra/.lab/.sta… beside
    /// `path` without its extension), through the library's writers.
    #[pyo3(signature = (path, format="drn"))]
    fn export_chain(&self, py: Python<'_>, path: std::path::PathBuf, format: &str) -> PyResult<()> {
        use kobuchi::export::file::Format;
        let format = match format {
            "drn" => Format::Drn,
            "umb" => Format::Umb,
            "explicit" => Format::Explicit,
            _ => {
                return Err(bad_input(
                    py,
                    format!("format=`{format}`: expected \"drn\", \"umb\" or \"explicit\""),
                ));
            }
        };
        let m = kobuchi::export::build::policy_chain(
            &self.problem,
            &self.analysis,
            &self.policy,
            false,
        );
        let title = &self.problem.smdp.name;
        lift(
            py,
            kobuchi::export::file::write(&m, title, format, Some(&path)),
        )
    }
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        if let Some((_, a)) = self.arrays.iter().find(|(n, _)| *n == name) {
            return Ok(a.bind(py).clone());
        }
        report_attr(py, &self.json, name)
    }
    fn __str__(&self) -> String {
        self.text.clone()
    }
}
