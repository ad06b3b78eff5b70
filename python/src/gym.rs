//! What `kobuchi.gym` stands on: the shield (`exact::shield`) as a Python object, the
//! product's per-state tables an environment needs (masks, valuations, counters, the
//! sojourn means), and the batched product simulator (`product::sim::BatchSim`) behind
//! `ProductEnv` and `ProductVectorEnv`.

use crate::arrays::{json_to_py, owned};
use crate::errors::{bad_input, lift, value_error};
use crate::problem::Problem;
use kobuchi::exact::analysis::Analysis;
use kobuchi::exact::shield::Shield as CoreShield;
use kobuchi::product::sim::{BatchSim as CoreSim, BatchStep};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// `v` (row-major, `cols` columns) as a read-only 2-D array.
fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let rows = v.len().checked_div(cols).unwrap_or(0);
    let a = PyArray1::from_vec(py, v).reshape([rows, cols])?;
    let kw = PyDict::new(py);
    kw.set_item("write", false)?;
    a.call_method("setflags", (), Some(&kw))?;
    Ok(a)
}

/// A shield (`problem.shield(threshold)`): per product state the allowed actions.
#[pyclass(module = "kobuchi._native", frozen)]
pub struct Shield {
    analysis: Arc<Analysis>,
    num_actions: usize,
    shield: CoreShield,
    json: String,
}

pub fn shield(
    py: Python<'_>,
    problem: &Arc<kobuchi::problem::Problem>,
    analysis: Arc<Analysis>,
    threshold: Option<f64>,
) -> PyResult<Shield> {
    let (p, a) = (problem.clone(), analysis.clone());
    let r = py.detach(move || -> kobuchi::Result<(CoreShield, String)> {
        let sh = kobuchi::exact::shield::shield(&a, threshold)?;
        let json = kobuchi::report::json(&kobuchi::report::shield::report(&p, &a, &sh));
        Ok((sh, json))
    });
    let (shield, json) = lift(py, r)?;
    Ok(Shield {
        analysis,
        num_actions: problem.smdp.actions.len(),
        shield,
        json,
    })
}

#[pymethods]
impl Shield {
    /// λ, or None for the winning shield.
    #[getter]
    fn threshold(&self) -> Option<f64> {
        self.shield.threshold
    }
    /// int8 (product states × actions): 1 where allowed. With `fallback`, a state
    /// without allowed actions (outside W for the winning shield) gets its enabled ones.
    #[pyo3(signature = (fallback=false))]
    fn mask<'py>(&self, py: Python<'py>, fallback: bool) -> PyResult<Bound<'py, PyArray2<i8>>> {
        let m = self
            .shield
            .mask(&self.analysis.product, self.num_actions, fallback);
        matrix(py, m, self.num_actions)
    }
    /// float64 (product states × actions): Q(s, a) where allowed, NaN elsewhere.
    #[getter]
    fn value<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.num_actions;
        let mut v = vec![f64::NAN; self.shield.num_states() * n];
        for s in self.analysis.product.states() {
            for e in self.shield.entries(s) {
                v[s.index() * n + self.shield.action[e].0 as usize] = self.shield.value[e];
            }
        }
        matrix(py, v, n)
    }
    /// The allowed action indices of product state `index`.
    fn allowed(&self, index: usize) -> PyResult<Vec<u32>> {
        if index >= self.shield.num_states() {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "product state {index} out of range (0..{})",
                self.shield.num_states()
            )));
        }
        let s = kobuchi::product::ProdState(index as u32);
        Ok(self.shield.actions(s).iter().map(|a| a.0).collect())
    }
    /// The shield file (`kobuchi check --save-shield`) as Python objects.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.json)
    }
    /// The shield file's text.
    fn to_json(&self) -> String {
        self.json.clone()
    }
    fn __repr__(&self) -> String {
        format!(
            "Shield(threshold={:?}, allowed_pairs={})",
            self.shield.threshold,
            self.shield.choice.len()
        )
    }
}

/// The tables an environment over the product needs, as a dict of arrays.
pub fn env_tables<'py>(
    py: Python<'py>,
    problem: &kobuchi::problem::Problem,
    a: &Analysis,
) -> PyResult<Bound<'py, PyDict>> {
    let (m, p, d) = (&problem.smdp, &a.product, problem.dkcba());
    let na = m.actions.len();
    let out = PyDict::new(py);
    out.set_item("enabled", matrix(py, p.action_mask(na), na)?)?;
    let naming = kobuchi::policy::naming::Naming::of(m, p);
    let nv = naming.variables.len();
    out.set_item("variables", naming.variables.clone())?;
    out.set_item("valuations", matrix(py, naming.values, nv)?)?;
    let counters: Vec<Option<Bound<'py, PyDict>>> = d
        .names
        .iter()
        .map(|name| {
            kobuchi::automata::counting::counters_of_name(name)
                .map(|cs| {
                    let c = PyDict::new(py);
                    for (q, v) in cs {
                        c.set_item(format!("q{q}"), v)?;
                    }
                    Ok(c)
                })
                .transpose()
        })
        .collect::<PyResult<_>>()?;
    out.set_item("counters", counters)?;
    let dwell: Vec<f64> = p
        .states()
        .flat_map(|s| {
            let ms = p.model_state[s] as usize;
            p.choices(s).flat_map(move |c| {
                let ch = &m.choices[ms][p.choice_model[c] as usize];
                p.succs(c)
                    .map(move |e| ch.outcomes[p.outcome(c, e)].dwell.mean())
            })
        })
        .collect();
    out.set_item("succ_dwell_mean", owned(py, dwell)?)?;
    Ok(out)
}

/// The batched product simulator (`product::sim::BatchSim`) with the problem it runs.
#[pyclass(module = "kobuchi._native")]
pub struct BatchSim {
    problem: Arc<kobuchi::problem::Problem>,
    analysis: Arc<Analysis>,
    sim: CoreSim,
    out: BatchStep,
}

impl BatchSim {
    fn check_env(&self, i: usize) -> PyResult<()> {
        if i >= self.sim.len() {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "environment {i} out of range (0..{})",
                self.sim.len()
            )));
        }
        Ok(())
    }
    fn invalid(&self, e: kobuchi::product::sim::InvalidAction) -> PyErr {
        let p = &self.analysis.product;
        let m = &self.problem.smdp;
        let name = |a: u32| m.actions.get(a as usize).map_or("?", |s| s.as_str());
        let enabled: Vec<String> = p
            .choices(e.state)
            .map(|c| {
                let a = p.choice_action[c].0;
                format!("{a} ({})", name(a))
            })
            .collect();
        value_error(format!(
            "environment {}: action {} is not enabled at product state {} (model state {}, memory {}); enabled: {}",
            e.env,
            e.action,
            e.state.0,
            m.states[p.model_state[e.state] as usize],
            self.problem.dkcba().names[p.aut_state[e.state] as usize],
            enabled.join(", ")
        ))
    }
}

#[pymethods]
impl BatchSim {
    #[new]
    fn new(
        py: Python<'_>,
        problem: PyRef<'_, Problem>,
        num_envs: usize,
        seed: u64,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(bad_input(py, "num_envs must be at least 1"));
        }
        let analysis = problem.analysis(py);
        let sim = CoreSim::new(&analysis.product, num_envs, seed);
        Ok(BatchSim {
            problem: problem.inner.clone(),
            analysis,
            sim,
            out: BatchStep::default(),
        })
    }
    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.sim.len()
    }
    /// Model steps simulated so far.
    #[getter]
    fn steps(&self) -> u64 {
        self.sim.steps()
    }
    /// Restarts every stream: environment i draws from stream i of `seed`.
    fn seed(&mut self, seed: u64) {
        self.sim.seed(seed);
    }
    /// Restarts environment `i`'s stream from `seed`.
    fn seed_env(&mut self, i: usize, seed: u64) -> PyResult<()> {
        self.check_env(i)?;
        self.sim.seed_env(i, seed);
        Ok(())
    }
    /// Puts every environment into the initial product state.
    fn reset(&mut self) {
        self.sim.reset();
    }
    /// Puts environment `i` into the initial product state.
    fn reset_env(&mut self, i: usize) -> PyResult<()> {
        self.check_env(i)?;
        self.sim.reset_env(i);
        Ok(())
    }
    /// The current product states (int64).
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v: Vec<i64> = self.sim.states().iter().map(|s| s.0 as i64).collect();
        PyArray1::from_vec(py, v)
    }
    /// Steps environment 0 with `action`: (state, dwell, terminated, truncated).
    #[pyo3(signature = (action, max_steps=None))]
    fn step_one(
        &mut self,
        action: i64,
        max_steps: Option<u32>,
    ) -> PyResult<(u32, f64, bool, bool)> {
        let a = u32::try_from(action)
            .map_err(|_| value_error(format!("action {action} is negative or too large")))?;
        let r = self.sim.step(
            &self.problem.smdp,
            &self.analysis.product,
            &[a],
            max_steps,
            false,
            &mut self.out,
        );
        if let Err(e) = r {
            return Err(self.invalid(e));
        }
        let o = &self.out;
        Ok((o.state[0], o.dwell[0], o.terminated[0], o.truncated[0]))
    }
    /// Steps every environment (one action each): arrays (state int64, dwell float64,
    /// terminated, truncated, reset bool). With `autoreset`, an environment whose
    /// episode ended at its previous step is reset instead (its action ignored).
    #[pyo3(signature = (actions, max_steps=None, autoreset=true))]
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
        max_steps: Option<u32>,
        autoreset: bool,
    ) -> PyResult<(
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let acts = actions
            .as_slice()
            .map_err(|e| value_error(format!("actions: {e}")))?;
        if acts.len() != self.sim.len() {
            return Err(value_error(format!(
                "actions: expected {} entries (one per environment), got {}",
                self.sim.len(),
                acts.len()
            )));
        }
        let mut a32 = Vec::with_capacity(acts.len());
        for (i, &a) in acts.iter().enumerate() {
            a32.push(u32::try_from(a).map_err(|_| {
                value_error(format!("actions[{i}] = {a} is negative or too large"))
            })?);
        }
        let (m, p) = (&self.problem.smdp, &self.analysis.product);
        let (sim, out) = (&mut self.sim, &mut self.out);
        let r = py.detach(|| sim.step(m, p, &a32, max_steps, autoreset, out));
        if let Err(e) = r {
            return Err(self.invalid(e));
        }
        let o = &self.out;
        Ok((
            PyArray1::from_iter(py, o.state.iter().map(|&s| s as i64)),
            PyArray1::from_slice(py, &o.dwell),
            PyArray1::from_slice(py, &o.terminated),
            PyArray1::from_slice(py, &o.truncated),
            PyArray1::from_slice(py, &o.reset),
        ))
    }
}
