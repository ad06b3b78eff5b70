//! `kobuchi.Problem`: one synthesis problem (model, φ, K, settings) loaded by the
//! library's one loader, with its exact analysis built once on first use.

use crate::errors::{bad_input, lift};
use crate::results::{CheckResult, Report};
use kobuchi::compare::validation::{Selection, ValidateConfig};
use kobuchi::exact::analysis::Analysis;
use kobuchi::problem::{InputFormat, Request};
use kobuchi::product::ProductKind;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

/// How a problem was made, to rebuild it when unpickled.
enum Origin {
    /// `Problem.load(path, **kwargs)`.
    Load(PathBuf, Py<PyDict>),
    /// `Problem.from_arrays(*args, **kwargs)`.
    Arrays(Py<PyTuple>, Py<PyDict>),
}

/// A loaded problem: the model, φ, K, the initial state and the product kind.
#[pyclass(module = "kobuchi._native", frozen)]
pub struct Problem {
    pub inner: Arc<kobuchi::problem::Problem>,
    origin: Origin,
    analysis: OnceLock<Arc<Analysis>>,
}

fn product_kind(py: Python<'_>, name: &str) -> PyResult<ProductKind> {
    match name {
        "full" => Ok(ProductKind::Full),
        "reachable" => Ok(ProductKind::Reachable),
        _ => Err(bad_input(
            py,
            format!("product=`{name}`: expected \"full\" or \"reachable\""),
        )),
    }
}

/// `constants=` as `{"N": 2}` or `"N=2,K=4"`.
fn constants(py: Python<'_>, c: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, String)>> {
    let Some(c) = c else { return Ok(Vec::new()) };
    if let Ok(text) = c.extract::<String>() {
        return lift(py, kobuchi::problem::parse_consts(&text));
    }
    let d = c.cast::<PyDict>().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "constants: a dict {name: value} or a string \"N=2,K=4\"",
        )
    })?;
    let mut out = Vec::new();
    for (k, v) in d.iter() {
        let v = match v.extract::<bool>() {
            Ok(b) if v.is_instance_of::<pyo3::types::PyBool>() => b.to_string(),
            _ => v.str()?.to_string(),
        };
        out.push((k.str()?.to_string(), v));
    }
    Ok(out)
}

impl Problem {
    pub fn new_from(
        p: kobuchi::problem::Problem,
        origin_args: Py<PyTuple>,
        kwargs: Py<PyDict>,
    ) -> Self {
        Problem {
            inner: Arc::new(p),
            origin: Origin::Arrays(origin_args, kwargs),
            analysis: OnceLock::new(),
        }
    }

    /// The exact analysis, computed once (without the GIL).
    pub fn analysis(&self, py: Python<'_>) -> Arc<Analysis> {
        if let Some(a) = self.analysis.get() {
            return a.clone();
        }
        let p = self.inner.clone();
        let a = Arc::new(py.detach(move || Analysis::of(&p)));
        self.analysis.get_or_init(|| a).clone()
    }

    fn model_state(&self, py: Python<'_>, name: &str) -> PyResult<u32> {
        let m = &self.inner.smdp;
        m.state_by_name(name).map(|s| s.0).ok_or_else(|| {
            bad_input(
                py,
                format!(
                    "unknown state `{name}` ({} has {} states)",
                    self.inner.source,
                    m.num_states()
                ),
            )
        })
    }

    fn memory_state(&self, py: Python<'_>, name: &str) -> PyResult<u32> {
        let d = self.inner.dkcba();
        d.names
            .iter()
            .position(|n| n == name)
            .map(|q| q as u32)
            .ok_or_else(|| {
                bad_input(
                    py,
                    format!(
                        "unknown memory (automaton state) `{name}`; det(B,K) has {} states",
                        d.names.len()
                    ),
                )
            })
    }
}

#[allow(clippy::too_many_arguments)]
fn load_impl(
    py: Python<'_>,
    path: PathBuf,
    spec: Option<String>,
    k: Option<u32>,
    initial: Option<String>,
    automaton: Option<PathBuf>,
    phi_automaton: Option<PathBuf>,
    constants_arg: Option<&Bound<'_, PyAny>>,
    dwell_reward: Option<String>,
    dwell_dist: &str,
    input_format: Option<String>,
    product: &str,
) -> PyResult<Problem> {
    let kwargs = PyDict::new(py);
    kwargs.set_item("spec", &spec)?;
    kwargs.set_item("k", k)?;
    kwargs.set_item("initial", &initial)?;
    kwargs.set_item("automaton", &automaton)?;
    kwargs.set_item("phi_automaton", &phi_automaton)?;
    kwargs.set_item("constants", constants_arg)?;
    kwargs.set_item("dwell_reward", &dwell_reward)?;
    kwargs.set_item("dwell_dist", dwell_dist)?;
    kwargs.set_item("input_format", &input_format)?;
    kwargs.set_item("product", product)?;
    let dwell_exponential = match dwell_dist {
        "deterministic" => false,
        "exponential" => true,
        _ => {
            return Err(bad_input(
                py,
                format!("dwell_dist=`{dwell_dist}`: expected \"deterministic\" or \"exponential\""),
            ));
        }
    };
    let input_format = match &input_format {
        None => None,
        Some(name) => Some(InputFormat::from_name(name).ok_or_else(|| {
            let names: Vec<&str> = InputFormat::ALL.iter().map(|(n, _)| *n).collect();
            bad_input(
                py,
                format!(
                    "input_format=`{name}`: expected one of {}",
                    names.join(", ")
                ),
            )
        })?),
    };
    let req = Request {
        spec,
        k,
        initial,
        product: product_kind(py, product)?,
        automaton,
        phi_automaton,
        consts: constants(py, constants_arg)?,
        dwell_reward,
        dwell_exponential,
        input_format,
    };
    let p = {
        let path = path.clone();
        py.detach(move || kobuchi::problem::Problem::load(&path, &req))
    };
    let p = lift(py, p)?;
    if !p.warnings.is_empty() {
        let warnings = py.import("warnings")?;
        for w in &p.warnings {
            warnings.call_method1("warn", (format!("{}: {w}", path.display()),))?;
        }
    }
    Ok(Problem {
        inner: Arc::new(p),
        origin: Origin::Load(path, kwargs.unbind()),
        analysis: OnceLock::new(),
    })
}

/// Rebuilds a loaded problem (what `Problem.__reduce__` names).
#[pyfunction]
pub fn _load_problem(
    py: Python<'_>,
    path: PathBuf,
    kwargs: &Bound<'_, PyDict>,
) -> PyResult<Problem> {
    let get = |k: &str| kwargs.get_item(k).ok().flatten().filter(|v| !v.is_none());
    let s = |k: &str| -> PyResult<Option<String>> { get(k).map(|v| v.extract()).transpose() };
    load_impl(
        py,
        path,
        s("spec")?,
        get("k").map(|v| v.extract()).transpose()?,
        s("initial")?,
        get("automaton").map(|v| v.extract()).transpose()?,
        get("phi_automaton").map(|v| v.extract()).transpose()?,
        get("constants").as_ref(),
        s("dwell_reward")?,
        &s("dwell_dist")?.unwrap_or_else(|| "deterministic".into()),
        s("input_format")?,
        &s("product")?.unwrap_or_else(|| "full".into()),
    )
}

/// Rebuilds a problem made from arrays (what `Problem.__reduce__` names).
#[pyfunction]
#[pyo3(signature = (*args, **kwargs))]
pub fn _arrays_problem(
    py: Python<'_>,
    args: &Bound<'_, PyTuple>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let cls = py.get_type::<Problem>();
    Ok(cls.call_method("from_arrays", args, kwargs)?.unbind())
}

#[pymethods]
impl Problem {
    /// Loads a model file of any format kobuchi reads; the keywords are the CLI's model
    /// options (`--spec`, `-k`, `--initial`, `--automaton`, `--phi-automaton`, `--const`,
    /// `--dwell-reward`, `--dwell-dist`, `--input-format`, `--product`).
    #[staticmethod]
    #[pyo3(signature = (path, *, spec=None, k=None, initial=None, automaton=None,
        phi_automaton=None, constants=None, dwell_reward=None, dwell_dist="deterministic",
        input_format=None, product="full"))]
    #[allow(clippy::too_many_arguments)]
    fn load(
        py: Python<'_>,
        path: PathBuf,
        spec: Option<String>,
        k: Option<u32>,
        initial: Option<String>,
        automaton: Option<PathBuf>,
        phi_automaton: Option<PathBuf>,
        constants: Option<&Bound<'_, PyAny>>,
        dwell_reward: Option<String>,
        dwell_dist: &str,
        input_format: Option<String>,
        product: &str,
    ) -> PyResult<Problem> {
        load_impl(
            py,
            path,
            spec,
            k,
            initial,
            automaton,
            phi_automaton,
            constants,
            dwell_reward,
            dwell_dist,
            input_format,
            product,
        )
    }

    /// A model from CSR arrays (validated like a model file; errors name the state and
    /// choice): `state_start` (choices per state), `choice_start` (outcomes per
    /// choice), `target`, `prob` (per outcome), `action` (action index per choice),
    /// `actions` (names), `labels` ({proposition: bool array per state}); `dwell` per
    /// outcome (default 1; the mean with `dwell_dist="exponential"`).
    #[staticmethod]
    #[pyo3(signature = (state_start, choice_start, target, prob, action, actions, labels, *, spec, k,
        initial=0, dwell=None, dwell_dist="deterministic", state_names=None, name="arrays", product="full"))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        py: Python<'_>,
        state_start: &Bound<'_, PyAny>,
        choice_start: &Bound<'_, PyAny>,
        target: &Bound<'_, PyAny>,
        prob: &Bound<'_, PyAny>,
        action: &Bound<'_, PyAny>,
        actions: Vec<String>,
        labels: &Bound<'_, PyDict>,
        spec: String,
        k: u32,
        initial: u32,
        dwell: Option<&Bound<'_, PyAny>>,
        dwell_dist: &str,
        state_names: Option<Vec<String>>,
        name: &str,
        product: &str,
    ) -> PyResult<Problem> {
        let args = PyTuple::new(
            py,
            [
                state_start,
                choice_start,
                target,
                prob,
                action,
                &actions.clone().into_pyobject(py)?.into_any(),
                labels.as_any(),
            ],
        )?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("spec", &spec)?;
        kwargs.set_item("k", k)?;
        kwargs.set_item("initial", initial)?;
        kwargs.set_item("dwell", dwell)?;
        kwargs.set_item("dwell_dist", dwell_dist)?;
        kwargs.set_item("state_names", &state_names)?;
        kwargs.set_item("name", name)?;
        kwargs.set_item("product", product)?;
        let exponential = match dwell_dist {
            "deterministic" => false,
            "exponential" => true,
            _ => {
                return Err(bad_input(
                    py,
                    format!(
                        "dwell_dist=`{dwell_dist}`: expected \"deterministic\" or \"exponential\""
                    ),
                ));
            }
        };
        let ss = crate::arrays::indices(py, state_start, "state_start")?;
        let cs = crate::arrays::indices(py, choice_start, "choice_start")?;
        let tg: Vec<u32> = crate::arrays::indices32(py, target, "target")?;
        let ac: Vec<u32> = crate::arrays::indices32(py, action, "action")?;
        let pr = crate::arrays::floats(py, prob, "prob")?;
        let dw = dwell
            .map(|d| crate::arrays::floats(py, d, "dwell"))
            .transpose()?;
        let mut labs: Vec<(String, Vec<bool>)> = Vec::new();
        for (key, v) in labels.iter() {
            let key: String = key.extract()?;
            labs.push((
                key.clone(),
                crate::arrays::bools(py, &v, &format!("labels[{key:?}]"))?,
            ));
        }
        let req = Request {
            spec: Some(spec),
            k: Some(k),
            product: product_kind(py, product)?,
            ..Request::default()
        };
        let name = name.to_string();
        let r = py.detach(move || -> kobuchi::Result<kobuchi::problem::Problem> {
            let csr = kobuchi::smdp::csr::Csr {
                name: name.clone(),
                state_start: &ss,
                choice_start: &cs,
                choice_action: &ac,
                target: &tg,
                prob: &pr,
                dwell: dw.as_deref(),
                dwell_exponential: exponential,
                actions,
                state_names,
                labels: labs
                    .iter()
                    .map(|(n, v)| (n.clone(), v.as_slice()))
                    .collect(),
                initial,
            };
            let smdp = kobuchi::smdp::csr::from_csr(&csr)
                .map_err(|m| kobuchi::Error::Input(format!("from_arrays: {m}")))?;
            kobuchi::problem::Problem::from_smdp(smdp, &name, &req)
        });
        let p = lift(py, r)?;
        Ok(Problem::new_from(p, args.unbind(), kwargs.unbind()))
    }

    /// Where the model came from.
    #[getter]
    fn source(&self) -> String {
        self.inner.source.clone()
    }
    /// The model's name.
    #[getter]
    fn model(&self) -> String {
        self.inner.smdp.name.clone()
    }
    /// φ as written; `None` when an automaton file alone is the specification.
    #[getter]
    fn formula(&self) -> Option<String> {
        self.inner.formula_text.clone()
    }
    /// K.
    #[getter]
    fn k(&self) -> u32 {
        self.inner.k
    }
    /// `"full"` or `"reachable"`.
    #[getter]
    fn product(&self) -> &'static str {
        self.inner.product.name()
    }
    /// The reader's warnings (e.g. deadlocks fixed by self-loops).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }
    /// Model states.
    #[getter]
    fn num_model_states(&self) -> usize {
        self.inner.smdp.num_states()
    }
    /// Actions of the model.
    #[getter]
    fn num_actions(&self) -> usize {
        self.inner.smdp.actions.len()
    }
    /// States of det(B,K) (the policy's memory), the sink included.
    #[getter]
    fn num_memory_states(&self) -> usize {
        self.inner.dkcba().num_states()
    }
    /// Product states (builds the product and its analysis on first use).
    #[getter]
    fn num_states(&self, py: Python<'_>) -> usize {
        self.analysis(py).product.num_states()
    }
    /// The first initial product state (that of the model's first initial state).
    #[getter]
    fn initial(&self, py: Python<'_>) -> u32 {
        self.analysis(py).product.initial().0
    }
    /// Every initial product state, one per model initial state, in the model's order.
    #[getter]
    fn initial_states(&self, py: Python<'_>) -> Vec<u32> {
        let p = &self.analysis(py).product;
        p.initial_states.iter().map(|s| s.0).collect()
    }
    /// Model state names, by model state index.
    fn state_names(&self) -> Vec<String> {
        self.inner.smdp.states.clone()
    }
    /// Memory names (det(B,K)'s states), by automaton state index.
    fn memory_names(&self) -> Vec<String> {
        self.inner.dkcba().names.clone()
    }
    /// Action names, by action index (the indices policies use).
    fn action_names(&self) -> Vec<String> {
        self.inner.smdp.actions.clone()
    }
    /// The propositions labelling each model state.
    fn labels(&self) -> Vec<Vec<String>> {
        self.inner.smdp.labels.clone()
    }
    /// The product state of (model state, memory), by names or indices; None when the
    /// pair is not a product state (reachable product).
    fn product_state(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        memory: &Bound<'_, PyAny>,
    ) -> PyResult<Option<u32>> {
        let s = match state.extract::<u32>() {
            Ok(i) if (i as usize) < self.inner.smdp.num_states() => i,
            Ok(i) => return Err(bad_input(py, format!("model state {i} out of range"))),
            Err(_) => self.model_state(py, &state.extract::<String>()?)?,
        };
        let q = match memory.extract::<u32>() {
            Ok(i) if (i as usize) < self.inner.dkcba().num_states() => i,
            Ok(i) => return Err(bad_input(py, format!("memory {i} out of range"))),
            Err(_) => self.memory_state(py, &memory.extract::<String>()?)?,
        };
        Ok(self
            .analysis(py)
            .state_of(kobuchi::smdp::StateId(s), kobuchi::automata::AutState(q))
            .map(|x| x.0))
    }
    /// (model state name, memory name) of a product state.
    fn state_memory(&self, py: Python<'_>, index: i64) -> PyResult<(String, String)> {
        let a = self.analysis(py);
        let p = &a.product;
        if index < 0 || index as usize >= p.num_states() {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "product state {index} out of range (0..{})",
                p.num_states()
            )));
        }
        let i = index as usize;
        Ok((
            self.inner.smdp.states[p.model_state[kobuchi::product::ProdState::new(i)] as usize]
                .clone(),
            self.inner.dkcba().names[p.aut_state[kobuchi::product::ProdState::new(i)] as usize]
                .clone(),
        ))
    }

    /// The exact analysis (`kobuchi check`): W, W_p, Pr_max, the minimal risk, π*.
    fn check(&self, py: Python<'_>) -> PyResult<CheckResult> {
        let a = self.analysis(py);
        let (p, a2) = (self.inner.clone(), a.clone());
        let json =
            py.detach(move || kobuchi::report::json(&kobuchi::report::check::report(&p, &a2)));
        Ok(CheckResult::new(self.inner.clone(), a, json))
    }

    /// Evaluates a policy exactly (`kobuchi evaluate`); see docs/python.md for the
    /// forms `policy` may take.
    #[pyo3(signature = (policy, *, undefined="error", top=10, policy_format=None, states=true))]
    fn evaluate(
        &self,
        py: Python<'_>,
        policy: &Bound<'_, PyAny>,
        undefined: &str,
        top: usize,
        policy_format: Option<&str>,
        states: bool,
    ) -> PyResult<crate::evaluate::EvaluationResult> {
        let a = self.analysis(py);
        crate::evaluate::evaluate(
            py,
            &self.inner,
            a,
            policy,
            undefined,
            top,
            policy_format,
            states,
        )
    }

    /// The shield (`kobuchi check --save-shield`): per product state A_φ on W, or with
    /// `threshold` λ the actions whose probability of φ_B is within λ of the best.
    #[pyo3(signature = (threshold=None))]
    fn shield(&self, py: Python<'_>, threshold: Option<f64>) -> PyResult<crate::gym::Shield> {
        let a = self.analysis(py);
        crate::gym::shield(py, &self.inner, a, threshold)
    }

    /// The per-state tables of `kobuchi.gym` (masks, valuations, counters, sojourns).
    fn _env_tables<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = self.analysis(py);
        crate::gym::env_tables(py, &self.inner, &a)
    }

    /// Learns W_p, T, D and π̃* from simulation (`kobuchi learn`).
    #[pyo3(signature = (*, seed=0, learner="shared", episodes=None, confidence=None, pmin=None, epsilon=None, bound="union"))]
    #[allow(clippy::too_many_arguments)]
    fn learn(
        &self,
        py: Python<'_>,
        seed: u64,
        learner: &str,
        episodes: Option<u32>,
        confidence: Option<f64>,
        pmin: Option<f64>,
        epsilon: Option<f64>,
        bound: &str,
    ) -> PyResult<Report> {
        let kind = learner_kind(py, learner)?;
        let bound = bound_kind(py, bound)?;
        let p = self.inner.clone();
        let r = py.detach(move || -> kobuchi::Result<(String, String)> {
            use kobuchi::compare;
            use kobuchi::report::Render;
            let cfg = compare::config(&p, kind, episodes);
            let mut cfg = compare::with_pac(cfg, confidence, pmin, epsilon)?;
            cfg.bound = bound;
            let (r, guarantee) = compare::learn_problem_certified(&p, &cfg, seed);
            let rep = kobuchi::report::learn::report(&p, kind, seed, &r)
                .with_guarantee(guarantee, cfg.epsilon);
            Ok((rep.json(), rep.text()))
        });
        let (json, text) = lift(py, r)?;
        Ok(Report::new(json, text))
    }

    /// Learning runs compared with the exact analysis (`kobuchi validate`).
    #[pyo3(signature = (*, runs=10, seed=0, learner="shared", episodes=None, confidence=None, pmin=None, epsilon=None, bound="union"))]
    #[allow(clippy::too_many_arguments)]
    fn validate(
        &self,
        py: Python<'_>,
        runs: u32,
        seed: u64,
        learner: &str,
        episodes: Option<u32>,
        confidence: Option<f64>,
        pmin: Option<f64>,
        epsilon: Option<f64>,
        bound: &str,
    ) -> PyResult<Report> {
        if runs == 0 {
            return Err(bad_input(py, "runs must be at least 1"));
        }
        let kind = learner_kind(py, learner)?;
        let bound = bound_kind(py, bound)?;
        let p = self.inner.clone();
        let config = validate_config(kind, runs, seed, episodes, bound, Selection::All);
        let config = ValidateConfig {
            confidence,
            pmin,
            epsilon,
            ..config
        };
        let r = py.detach(move || -> kobuchi::Result<(String, String)> {
            use kobuchi::report::Render;
            let v = kobuchi::compare::validation::run(&p, config)?;
            let rep = kobuchi::report::validate::report(&p, v);
            Ok((rep.json(), rep.text()))
        });
        let (json, text) = lift(py, r)?;
        Ok(Report::new(json, text))
    }

    /// Run `run` of a validation with `seed` (the seeds `kobuchi validate` derives for
    /// it), compared with the exact analysis: its part-file record as JSON
    /// (`kobuchi.run`).
    #[pyo3(signature = (*, seed=0, run=0, learner="shared", episodes=None, bound="union"))]
    fn _run(
        &self,
        py: Python<'_>,
        seed: u64,
        run: u32,
        learner: &str,
        episodes: Option<u32>,
        bound: &str,
    ) -> PyResult<String> {
        let kind = learner_kind(py, learner)?;
        let bound = bound_kind(py, bound)?;
        let (p, a) = (self.inner.clone(), self.analysis(py));
        let config = validate_config(
            kind,
            run.saturating_add(1),
            seed,
            episodes,
            bound,
            Selection::Run(run),
        );
        let r = py.detach(move || -> kobuchi::Result<String> {
            use kobuchi::report::Render;
            let outcome = kobuchi::compare::validation::run_with(&p, &a, &config)?;
            Ok(kobuchi::report::validate::outcome_report(&p, &a, outcome).json())
        });
        lift(py, r)
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let m = py.import("kobuchi._native")?;
        match &self.origin {
            Origin::Load(path, kwargs) => PyTuple::new(
                py,
                [
                    m.getattr("_load_problem")?,
                    PyTuple::new(
                        py,
                        [
                            path.clone().into_pyobject(py)?.into_any(),
                            kwargs.bind(py).clone().into_any(),
                        ],
                    )?
                    .into_any(),
                ],
            ),
            Origin::Arrays(args, kwargs) => {
                let f = m.getattr("_arrays_problem")?;
                let partial = py.import("functools")?.getattr("partial")?;
                let g = partial.call((f,), Some(kwargs.bind(py)))?;
                PyTuple::new(py, [g, args.bind(py).clone().into_any()])
            }
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem({:?}, formula={:?}, k={}, product={:?})",
            self.inner.source,
            self.inner.formula_text,
            self.inner.k,
            self.inner.product.name()
        )
    }
}

/// The validation of `runs` runs with `seed` and the confidence bounds `bound`
/// selecting `select`: no PAC options, no external policies, no plots.
fn validate_config(
    learner: kobuchi::learn::LearnerKind,
    runs: u32,
    seed: u64,
    episodes: Option<u32>,
    bound: kobuchi::compare::BoundKind,
    select: Selection,
) -> ValidateConfig {
    ValidateConfig {
        learner,
        runs,
        seed,
        episodes,
        confidence: None,
        pmin: None,
        epsilon: None,
        bound,
        select,
        policies: Vec::new(),
        plots: false,
    }
}

/// `bound=`: the values of the CLI's `--bound`.
fn bound_kind(py: Python<'_>, name: &str) -> PyResult<kobuchi::compare::BoundKind> {
    use kobuchi::compare::BoundKind;
    [BoundKind::Union, BoundKind::Mixture]
        .into_iter()
        .find(|b| b.name() == name)
        .ok_or_else(|| {
            bad_input(
                py,
                format!("bound=`{name}`: expected \"union\" or \"mixture\""),
            )
        })
}

fn learner_kind(py: Python<'_>, name: &str) -> PyResult<kobuchi::learn::LearnerKind> {
    match name {
        "shared" => Ok(kobuchi::learn::LearnerKind::Shared),
        "paper" => Ok(kobuchi::learn::LearnerKind::Paper),
        _ => Err(bad_input(
            py,
            format!("learner=`{name}`: expected \"shared\" or \"paper\""),
        )),
    }
}
