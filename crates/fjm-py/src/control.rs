//! `fjm.Controller`: RAFSMC and the baselines (fjm-control) from a scenario-style spec.

use std::sync::Mutex;

use fjm_control::{build_controller, ControllerSpec, ReferenceSample};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::arrays::{rows, vec1, ArrayArg};
use crate::errors::{line, value, ControllerError};
use crate::plant::Plant;

/// A Python value (dict, list, tuple, str, bool, int, float, numpy array) as TOML.
pub fn to_toml(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, val) in d.iter() {
            let k: String = k.extract().map_err(|_| PyTypeError::new_err(format!("`{key}`: table keys must be str")))?;
            let sub = if key.is_empty() { k.clone() } else { format!("{key}.{k}") };
            t.insert(k, to_toml(&sub, &val)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v.try_iter()?.enumerate().map(|(i, x)| to_toml(&format!("{key}[{i}]"), &x?)).collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    if v.hasattr("tolist")? {
        // numpy arrays and scalars
        return to_toml(key, &v.call_method0("tolist")?);
    }
    Err(PyTypeError::new_err(format!("`{key}`: cannot be written as TOML ({})", v.get_type().name()?)))
}

/// A `[controller]` table from a dict, or TOML text (the table itself or a document with a
/// `[controller]` table).
fn spec_of(spec: &Bound<'_, PyAny>) -> PyResult<ControllerSpec> {
    let table = if let Ok(s) = spec.cast::<PyString>() {
        let text = s.to_cow()?;
        let mut t: toml::Table =
            toml::from_str(&text).map_err(|e| ControllerError::new_err(format!("controller: TOML syntax error: {}", line(e))))?;
        match t.remove("controller") {
            Some(toml::Value::Table(c)) => c,
            Some(_) => return Err(ControllerError::new_err("controller: `controller` is not a table")),
            None => t,
        }
    } else {
        match to_toml("controller", spec)? {
            toml::Value::Table(t) => t,
            _ => return Err(PyTypeError::new_err("controller: expected a dict or TOML text")),
        }
    };
    toml::Value::Table(table).try_into::<ControllerSpec>().map_err(|e| ControllerError::new_err(format!("controller: {}", line(e))))
}

/// A controller on a nominal plant: `compute(t, x, reference) -> u`, with its internal states
/// (adaptive estimates, integrals) held here and advanced by `ts · ż` after each sample.
#[pyclass(module = "fjm", name = "Controller")]
pub struct Controller {
    // `Controller` is Send, not Sync: a pyclass must be both (the mutex is uncontended: every
    // method holds the object's borrow).
    inner: Mutex<Box<dyn fjm_control::Controller>>,
    spec: ControllerSpec,
    ts: Option<f64>,
    z: Vec<f64>,
    zdot: Vec<f64>,
    u: Vec<f64>,
    xdot_zero: Vec<f64>,
}

/// `reference`: `x_des` (4n) or a pair `(x_des, xdot_des)`.
fn reference_of<'py>(r: &Bound<'py, PyAny>) -> PyResult<(ArrayArg<'py>, Option<ArrayArg<'py>>)> {
    if (r.is_instance_of::<PyTuple>() || r.is_instance_of::<PyList>()) && r.len()? == 2 {
        return Ok((r.get_item(0)?.extract()?, Some(r.get_item(1)?.extract()?)));
    }
    Ok((r.extract()?, None))
}

impl Controller {
    fn ctrl(&self) -> std::sync::MutexGuard<'_, Box<dyn fjm_control::Controller>> {
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }
}

#[pymethods]
impl Controller {
    /// Builds a controller from `spec` (a dict or TOML text with the keys of a scenario's
    /// `[controller]` table, `kind` among `rafsmc`, `bl_smc`, `pd`, `composite`) on the
    /// nominal `plant`. Model-based gains are designed at `q_design` (default zeros) for a
    /// digital loop of period `ts` (None: a design that ignores the sampling, and `compute`
    /// does not advance the internal states). Raises `fjm.ControllerError`.
    #[new]
    #[pyo3(signature = (spec, plant, *, ts = None, q_design = None))]
    fn new(
        spec: &Bound<'_, PyAny>,
        plant: PyRef<'_, Plant>,
        ts: Option<f64>,
        q_design: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    ) -> PyResult<Self> {
        let spec = spec_of(spec)?;
        let model = plant.model();
        let n = model.n();
        if let Some(ts) = ts {
            if !(ts.is_finite() && ts > 0.0) {
                return Err(value(format!("ts: must be a finite period > 0, got {ts}")));
            }
        }
        let q = match q_design {
            Some(q) => {
                let q = q.as_array().to_vec();
                if q.len() != n {
                    return Err(value(format!("q_design: expected {n} values, got {}", q.len())));
                }
                q
            }
            None => vec![0.0; n],
        };
        let inner =
            build_controller(&spec, model, &q, ts, &[]).map_err(|e| ControllerError::new_err(format!("controller: {}", line(e))))?;
        let nz = inner.n_internal();
        Ok(Self { inner: Mutex::new(inner), spec, ts, z: vec![0.0; nz], zdot: vec![0.0; nz], u: vec![0.0; n], xdot_zero: vec![0.0; 4 * n] })
    }

    /// `rafsmc`, `bl_smc`, `pd` or `composite`.
    #[getter]
    fn name(&self) -> String {
        self.ctrl().name().to_string()
    }

    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        self.ctrl().n()
    }

    /// The control period it was designed for (None: continuous design).
    #[getter]
    fn ts(&self) -> Option<f64> {
        self.ts
    }

    /// The spec with every default filled in, as a dict.
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.spec).map_err(|e| ControllerError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// Names of the internal states (`z`).
    #[getter]
    fn internal_names(&self) -> Vec<String> {
        self.ctrl().internal_names()
    }

    /// Names of the diagnostics (sliding variables `s_i`, adapted gain, …).
    #[getter]
    fn diagnostic_names(&self) -> Vec<String> {
        self.ctrl().diagnostic_names()
    }

    /// The internal states z (a copy); settable.
    #[getter]
    fn get_z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, &self.z)
    }

    #[setter]
    fn set_z(&mut self, z: PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<()> {
        let z = z.as_array().to_vec();
        if z.len() != self.z.len() {
            return Err(value(format!("z: expected {} values, got {}", self.z.len(), z.len())));
        }
        self.z = z;
        Ok(())
    }

    /// ż of the last `compute`.
    #[getter]
    fn zdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, &self.zdot)
    }

    /// The diagnostics of the last `compute` (`diagnostic_names` order; empty before).
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, self.ctrl().diagnostics())
    }

    /// Resets the internal states: zeros, then the controller's own initialisation for the
    /// initial state `x0` and `reference` (as `compute`) at `t0` when `x0` is given.
    #[pyo3(signature = (t0 = 0.0, x0 = None, reference = None))]
    fn reset(&mut self, t0: f64, x0: Option<ArrayArg<'_>>, reference: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        self.z.iter_mut().for_each(|v| *v = 0.0);
        self.zdot.iter_mut().for_each(|v| *v = 0.0);
        let Some(x0) = x0 else { return Ok(()) };
        let nx = 4 * self.u.len();
        let x0 = rows("x0", &x0, nx)?;
        let (xd, xdd) = match reference {
            Some(r) => reference_of(r)?,
            None => return Err(value("reset: x0 needs a reference (x_des or (x_des, xdot_des))")),
        };
        let xd = rows("x_des", &xd, nx)?;
        let xdd = xdd.as_ref().map(|a| rows("xdot_des", a, nx)).transpose()?;
        if x0.batch.is_some() || xd.batch.is_some() || xdd.as_ref().is_some_and(|r| r.batch.is_some()) {
            return Err(value("reset: one state, not a batch"));
        }
        let xdot = xdd.as_ref().map_or(&self.xdot_zero[..], |r| r.all());
        self.inner.get_mut().unwrap_or_else(|p| p.into_inner()).init_internal(
            t0,
            x0.all(),
            &ReferenceSample { x_des: xd.all(), xdot_des: xdot },
            &mut self.z,
        );
        Ok(())
    }

    /// The input u (n) at time t for the measured state x (4n) and `reference`: `x_des` (4n,
    /// ẋ_des = 0) or `(x_des, xdot_des)`. With a period `ts` and `advance=True` the internal
    /// states then advance by `ts · ż` (the loop `fjm.run` simulates).
    #[pyo3(signature = (t, x, reference, *, advance = true))]
    fn compute<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: ArrayArg<'py>,
        reference: &Bound<'py, PyAny>,
        advance: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let nx = 4 * self.u.len();
        let x = rows("x", &x, nx)?;
        let (xd, xdd) = reference_of(reference)?;
        let xd = rows("x_des", &xd, nx)?;
        let xdd = xdd.as_ref().map(|a| rows("xdot_des", a, nx)).transpose()?;
        if x.batch.is_some() || xd.batch.is_some() || xdd.as_ref().is_some_and(|r| r.batch.is_some()) {
            return Err(value("compute: one state, not a batch (a controller has internal states)"));
        }
        if !t.is_finite() {
            return Err(value(format!("t: not finite ({t})")));
        }
        let xdot = xdd.as_ref().map_or(&self.xdot_zero[..], |r| r.all());
        let r = ReferenceSample { x_des: xd.all(), xdot_des: xdot };
        self.inner.get_mut().unwrap_or_else(|p| p.into_inner()).compute(t, x.all(), &r, &self.z, &mut self.u, &mut self.zdot);
        if let (Some(ts), true) = (self.ts, advance) {
            for (z, zd) in self.z.iter_mut().zip(&self.zdot) {
                *z += ts * zd;
            }
        }
        Ok(vec1(py, &self.u))
    }

    fn __repr__(&self) -> String {
        format!("fjm.Controller('{}', n={}, ts={:?})", self.ctrl().name(), self.ctrl().n(), self.ts)
    }
}
