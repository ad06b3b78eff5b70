//! Results: `CheckResult` (the exact analysis as numpy arrays by product state, the
//! product's CSR borrowed without copies, the `check` report), `Policy` (the one
//! policy type, `policy::ProductPolicy`, on a product) and `Report` (any other report).

use crate::arrays::{borrowed, json_to_py, owned, report_attr};
use kobuchi::exact::analysis::Analysis;
use kobuchi::policy::ProductPolicy;
use kobuchi::product::ProdState;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::sync::Arc;

/// The exact analysis of a problem (`problem.check()`).
#[pyclass(module = "kobuchi._native", frozen)]
pub struct CheckResult {
    problem: Arc<kobuchi::problem::Problem>,
    analysis: Arc<Analysis>,
    json: String,
}

impl CheckResult {
    pub fn new(
        problem: Arc<kobuchi::problem::Problem>,
        analysis: Arc<Analysis>,
        json: String,
    ) -> Self {
        CheckResult {
            problem,
            analysis,
            json,
        }
    }
}

/// The bits of `set` over `n` items as a bool array.
fn bits(py: Python<'_>, set: &fixedbitset::FixedBitSet, n: usize) -> PyResult<Py<PyArray1<bool>>> {
    owned(py, (0..n).map(|i| set.contains(i)).collect())
}

#[pymethods]
impl CheckResult {
    /// W: bool per product state.
    #[getter]
    fn winning(&self, py: Python<'_>) -> PyResult<Py<PyArray1<bool>>> {
        bits(
            py,
            &self.analysis.winning.states,
            self.analysis.product.num_states(),
        )
    }
    /// W_p: bool per product choice (see `choice_start`, `choice_action`).
    #[getter]
    fn winning_pairs(&self, py: Python<'_>) -> PyResult<Py<PyArray1<bool>>> {
        bits(
            py,
            &self.analysis.winning.pairs,
            self.analysis.product.num_choices(),
        )
    }
    /// Rejecting product states (Acc⊗: the automaton's sink).
    #[getter]
    fn rejecting(&self, py: Python<'_>) -> PyResult<Py<PyArray1<bool>>> {
        let p = &self.analysis.product;
        owned(py, p.states().map(|s| p.is_rejecting(s)).collect())
    }
    /// Pr_max(φ) per product state (midpoint of sound bounds `p_max_lower`, `p_max_upper`).
    #[getter]
    fn p_max<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: the analysis is behind an Arc this object holds and is never mutated.
        unsafe { borrowed(&a.reach.values, slf.into_any()) }
    }
    #[getter]
    fn p_max_lower<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: as above.
        unsafe { borrowed(&a.reach.lower, slf.into_any()) }
    }
    #[getter]
    fn p_max_upper<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: as above.
        unsafe { borrowed(&a.reach.upper, slf.into_any()) }
    }
    /// The minimal discounted risk V* per product state (NaN outside W).
    #[getter]
    fn risk<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: as above.
        unsafe { borrowed(&a.risk.values, slf.into_any()) }
    }
    /// π*: the optimal action index per product state (-1 where undefined).
    #[getter]
    fn policy(&self, py: Python<'_>) -> PyResult<Py<PyArray1<i64>>> {
        owned(py, action_array(&self.analysis, &self.analysis.policy))
    }
    /// π* as a `Policy` object (pass it to `evaluate`).
    #[getter]
    fn optimal_policy(&self) -> Policy {
        Policy::new(
            self.analysis.clone(),
            self.problem.smdp.actions.len(),
            self.analysis.policy.clone(),
        )
    }
    /// Model state of each product state.
    #[getter]
    fn model_state<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: as above.
        unsafe { borrowed(&a.product.model_state, slf.into_any()) }
    }
    /// Automaton state (memory) of each product state.
    #[getter]
    fn memory<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: as above.
        unsafe { borrowed(&a.product.aut_state, slf.into_any()) }
    }
    /// CSR: choices of state s are `choice_start[s]:choice_start[s+1]`.
    #[getter]
    fn choice_start<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: as above.
        unsafe { borrowed(&a.product.choice_start, slf.into_any()) }
    }
    /// CSR: the action index of each choice.
    #[getter]
    fn choice_action(&self, py: Python<'_>) -> PyResult<Py<PyArray1<u32>>> {
        owned(
            py,
            self.analysis
                .product
                .choice_action
                .iter()
                .map(|a| a.0)
                .collect(),
        )
    }
    /// CSR: successors of choice c are `succ_start[c]:succ_start[c+1]`.
    #[getter]
    fn succ_start<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: as above.
        unsafe { borrowed(&a.product.succ_start, slf.into_any()) }
    }
    /// CSR: the target product state of each successor entry.
    #[getter]
    fn succ_target<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        let a = slf.get().analysis.clone();
        // SAFETY: as above.
        unsafe { borrowed(ProdState::raw_slice(&a.product.succ_target), slf.into_any()) }
    }
    /// CSR: the probability of each successor entry.
    #[getter]
    fn succ_prob<'py>(slf: Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        // Interned in the product (one code per entry): decoded into a new array.
        let py = slf.py();
        Ok(owned(py, slf.get().analysis.product.succ_prob.to_vec())?.into_bound(py))
    }
    /// The first initial product state (that of the model's first initial state).
    #[getter]
    fn initial(&self) -> u32 {
        self.analysis.product.initial().0
    }
    /// Every initial product state, one per model initial state, in the model's order.
    #[getter]
    fn initial_states(&self) -> Vec<u32> {
        let p = &self.analysis.product;
        p.initial_states.iter().map(|s| s.0).collect()
    }
    /// Product states.
    #[getter]
    fn num_states(&self) -> usize {
        self.analysis.product.num_states()
    }
    /// The `kobuchi check --format json` report as Python objects.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.json)
    }
    /// The report as JSON text (what the CLI writes).
    fn to_json(&self) -> String {
        self.json.clone()
    }
    /// π* as a kobuchi policy file's text (`kobuchi check --save-policy`).
    fn policy_json(&self) -> String {
        kobuchi::report::policy::save_optimal(&self.problem, &self.analysis)
    }
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        report_attr(py, &self.json, name)
    }
    fn __str__(&self) -> String {
        use kobuchi::report::Render;
        kobuchi::report::check::report(&self.problem, &self.analysis).text()
    }
}

/// The action index per product state of `pol` where deterministic, -1 elsewhere.
pub fn action_array(a: &Analysis, pol: &ProductPolicy) -> Vec<i64> {
    (0..pol.num_states())
        .map(|s| {
            pol.choice(s).map_or(-1, |c| {
                a.product.choice_action[kobuchi::product::ProdChoice::new(c as usize)].0 as i64
            })
        })
        .collect()
}

/// A policy on a problem's product (kobuchi's one policy type).
#[pyclass(module = "kobuchi._native", frozen)]
pub struct Policy {
    pub analysis: Arc<Analysis>,
    num_actions: usize,
    pub policy: ProductPolicy,
}

impl Policy {
    pub fn new(analysis: Arc<Analysis>, num_actions: usize, policy: ProductPolicy) -> Self {
        Policy {
            analysis,
            num_actions,
            policy,
        }
    }
}

#[pymethods]
impl Policy {
    /// Product states.
    #[getter]
    fn num_states(&self) -> usize {
        self.policy.num_states()
    }
    /// States with a distribution.
    #[getter]
    fn defined(&self) -> usize {
        self.policy.defined()
    }
    /// The action index per product state where the policy is deterministic, -1 where
    /// it is undefined or randomised.
    fn to_array(&self, py: Python<'_>) -> PyResult<Py<PyArray1<i64>>> {
        owned(py, action_array(&self.analysis, &self.policy))
    }
    /// π(a | s) as a (states × actions) matrix; undefined states have a zero row.
    fn to_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.policy.num_states();
        let mut m = vec![0.0; n * self.num_actions];
        for s in 0..n {
            for &(c, pr) in self.policy.entries(s) {
                let a = self.analysis.product.choice_action
                    [kobuchi::product::ProdChoice::new(c as usize)]
                .0 as usize;
                m[s * self.num_actions + a] += pr;
            }
        }
        let arr = numpy::ndarray::Array2::from_shape_vec((n, self.num_actions), m)
            .map_err(|e| crate::errors::KobuchiError::new_err(e.to_string()))?;
        let arr = numpy::IntoPyArray::into_pyarray(arr, py);
        let kw = pyo3::types::PyDict::new(py);
        kw.set_item("write", false)?;
        arr.call_method("setflags", (), Some(&kw))?;
        Ok(arr)
    }
    fn __repr__(&self) -> String {
        format!(
            "Policy({} states, {} defined)",
            self.policy.num_states(),
            self.policy.defined()
        )
    }
}

/// A report (`learn`, `validate`): its JSON as attributes and `to_dict()`, its text as `str()`.
#[pyclass(module = "kobuchi._native", frozen)]
pub struct Report {
    json: String,
    text: String,
}

impl Report {
    pub fn new(json: String, text: String) -> Self {
        Report { json, text }
    }
}

#[pymethods]
impl Report {
    /// The CLI's `--format json` report as Python objects.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.json)
    }
    /// The report as JSON text.
    fn to_json(&self) -> String {
        self.json.clone()
    }
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        report_attr(py, &self.json, name)
    }
    fn __str__(&self) -> String {
        self.text.clone()
    }
}
