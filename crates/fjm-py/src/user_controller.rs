//! A Python object as a controller in fjm's loop (`fjm.run(scenario, controller=obj)`).
//!
//! `obj.compute(t, x, x_des, xdot_des)` returns `u` (n values). With internal states, `obj`
//! has `internal_names` (a list of names); `compute` then takes `z` as a fifth argument and
//! returns `(u, zdot)`, and an optional `obj.init_internal(t0, x0, x_des, xdot_des)` returns
//! `z(0)` (default zeros). `obj.name` (optional) names it in the results. The loop holds the
//! GIL for the run and calls `compute` once per control sample.

use std::sync::{Arc, Mutex};

use fjm_control::{Controller, ReferenceSample};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use crate::arrays::vec1;

/// The first Python exception raised by the controller, re-raised after the run.
pub type Failure = Arc<Mutex<Option<PyErr>>>;

/// The Python controller.
pub struct PyController {
    obj: Py<PyAny>,
    name: String,
    n: usize,
    internal_names: Vec<String>,
    has_init: bool,
    failure: Failure,
}

/// `u` (or `zdot`) from a Python return value: a sequence of `len` numbers.
fn numbers(v: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Vec<f64>> {
    let out: Vec<f64> = match v.cast::<PyArray1<f64>>() {
        Ok(a) => a.to_vec()?,
        Err(_) => v
            .extract()
            .map_err(|_| pyo3::exceptions::PyTypeError::new_err(format!("controller: {what} must be a sequence of {len} numbers")))?,
    };
    if out.len() != len {
        return Err(pyo3::exceptions::PyValueError::new_err(format!("controller: {what} has {} values, expected {len}", out.len())));
    }
    Ok(out)
}

impl PyController {
    /// Wraps `obj` for an `n`-joint robot; reads `name` and `internal_names`.
    ///
    /// # Errors
    /// `obj` without a callable `compute`, or a malformed `internal_names`.
    pub fn new(obj: &Bound<'_, PyAny>, n: usize, failure: Failure) -> PyResult<Self> {
        if !obj.getattr("compute").is_ok_and(|c| c.is_callable()) {
            return Err(pyo3::exceptions::PyTypeError::new_err("controller: needs a method compute(t, x, x_des, xdot_des) -> u"));
        }
        let name = match obj.getattr("name") {
            Ok(v) => v.extract::<String>().unwrap_or_else(|_| "python".into()),
            Err(_) => "python".into(),
        };
        let internal_names = match obj.getattr("internal_names") {
            Ok(v) => v
                .extract::<Vec<String>>()
                .map_err(|_| pyo3::exceptions::PyTypeError::new_err("controller: internal_names must be a list of str"))?,
            Err(_) => Vec::new(),
        };
        let has_init = obj.getattr("init_internal").is_ok_and(|c| c.is_callable());
        Ok(Self { obj: obj.clone().unbind(), name, n, internal_names, has_init, failure })
    }

    fn fail(&self, e: PyErr) {
        let mut f = self.failure.lock().unwrap_or_else(|p| p.into_inner());
        if f.is_none() {
            *f = Some(e);
        }
    }
}

impl Controller for PyController {
    fn name(&self) -> &str {
        &self.name
    }
    fn n(&self) -> usize {
        self.n
    }
    fn n_internal(&self) -> usize {
        self.internal_names.len()
    }
    fn internal_names(&self) -> Vec<String> {
        self.internal_names.clone()
    }
    fn init_internal(&mut self, t0: f64, x0: &[f64], reference: &ReferenceSample<'_>, z: &mut [f64]) {
        if !self.has_init {
            return;
        }
        let r = Python::attach(|py| -> PyResult<Vec<f64>> {
            let args = (t0, vec1(py, x0), vec1(py, reference.x_des), vec1(py, reference.xdot_des));
            let v = self.obj.bind(py).call_method1("init_internal", args)?;
            numbers(&v, "init_internal's z0", z.len())
        });
        match r {
            Ok(v) => z.copy_from_slice(&v),
            Err(e) => {
                z.fill(f64::NAN);
                self.fail(e);
            }
        }
    }
    fn compute(&mut self, t: f64, x: &[f64], reference: &ReferenceSample<'_>, z: &[f64], u: &mut [f64], zdot: &mut [f64]) {
        let nz = self.internal_names.len();
        let r = Python::attach(|py| -> PyResult<(Vec<f64>, Vec<f64>)> {
            let (xa, xd, xdd) = (vec1(py, x), vec1(py, reference.x_des), vec1(py, reference.xdot_des));
            let obj = self.obj.bind(py);
            if nz == 0 {
                let v = obj.call_method1("compute", (t, xa, xd, xdd))?;
                Ok((numbers(&v, "u", self.n)?, Vec::new()))
            } else {
                let v = obj.call_method1("compute", (t, xa, xd, xdd, vec1(py, z)))?;
                let (a, b): (Bound<'_, PyAny>, Bound<'_, PyAny>) = v
                    .extract()
                    .map_err(|_| pyo3::exceptions::PyTypeError::new_err("controller: with internal_names, compute returns (u, zdot)"))?;
                Ok((numbers(&a, "u", self.n)?, numbers(&b, "zdot", nz)?))
            }
        });
        match r {
            Ok((a, b)) => {
                u.copy_from_slice(&a);
                zdot.copy_from_slice(&b);
            }
            Err(e) => {
                // A non-finite input stops the run (a divergence); the exception is re-raised.
                u.fill(f64::NAN);
                zdot.fill(0.0);
                self.fail(e);
            }
        }
    }
}
