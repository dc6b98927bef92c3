//! `fjm.run`: one scenario end to end (fjm-sim's `execute`), its record as numpy arrays.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use fjm_sim::output::{trajectory_header, write_json, write_trajectory};
use fjm_sim::plot::plot_run;
use fjm_sim::sweep::{header, run_points, set_path, ParamValues, SweepMode, SweepParam, SweepPlan};
use fjm_sim::{execute, execute_with, ExecuteOptions, LoadedScenario, Record, Scenario, SimError, Status, Summary};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

use crate::arrays::{to_array, vec1};
use crate::control::to_toml;
use crate::errors::{line, Error, PrecheckError, ScenarioError};

/// Loads a scenario from a path, TOML text (a string with a newline) or a dict.
fn load(scenario: &Bound<'_, PyAny>, base_dir: Option<PathBuf>) -> PyResult<LoadedScenario> {
    let base = || base_dir.clone().map_or_else(std::env::current_dir, Ok).map_err(|e| Error::new_err(e.to_string()));
    let err = |e: fjm_sim::ScenarioError| ScenarioError::new_err(line(e));
    if let Ok(s) = scenario.cast::<PyString>() {
        let s = s.to_cow()?;
        if s.contains('\n') {
            return LoadedScenario::from_toml_str(&s, "<scenario text>", base()?).map_err(err);
        }
    }
    if scenario.is_instance_of::<PyDict>() {
        let toml::Value::Table(t) = to_toml("", scenario)? else { unreachable!("a dict is a table") };
        let text = toml::to_string(&t).map_err(|e| ScenarioError::new_err(format!("<scenario dict>: {e}")))?;
        return LoadedScenario::from_toml_str(&text, "<scenario dict>", base()?).map_err(err);
    }
    let path: PathBuf = scenario.extract()?;
    LoadedScenario::from_path(&path).map_err(err)
}

/// Applies `{dotted.path: value}` overrides (as `fjm sweep --param`).
fn apply(loaded: LoadedScenario, overrides: &Bound<'_, PyDict>) -> PyResult<LoadedScenario> {
    if overrides.is_empty() {
        return Ok(loaded);
    }
    let origin = format!("{} (overrides)", loaded.origin);
    let mut table = loaded.scenario.to_table();
    for (k, v) in overrides.iter() {
        let key: String = k.extract()?;
        let value = to_toml(&key, &v)?;
        set_path(&mut table, &key, value).map_err(|m| ScenarioError::new_err(format!("{origin}: {m}")))?;
    }
    let sc = Scenario::from_table(table, &origin).map_err(|e| ScenarioError::new_err(line(e)))?;
    Ok(loaded.with_scenario(sc))
}

static RUNS: AtomicUsize = AtomicUsize::new(0);

/// Removes a temporary output directory when dropped.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `work` on a worker thread without the GIL while this thread checks for Python signals
/// every 50 ms: on Ctrl-C (KeyboardInterrupt) it sets `stop`, which the run loop reads at each
/// sample (fjm-sim's `Simulation::run_into`), and waits for the run to end there, so the
/// partial result is kept (its status is `interrupted`; the wrapper `fjm.run` raises
/// KeyboardInterrupt carrying it). Another exception from a signal handler is returned as
/// such once the run has stopped.
fn run_interruptible<T: Send>(py: Python<'_>, stop: &AtomicBool, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    let (tx, rx) = mpsc::channel::<()>();
    std::thread::scope(|scope| {
        let handle = scope.spawn(move || {
            let out = work();
            let _ = tx.send(());
            out
        });
        let mut rx = Some(rx);
        let mut pending: Option<PyErr> = None;
        loop {
            let r = rx.take().expect("the receiver is put back after each wait");
            let (done, r) = py.detach(move || (r.recv_timeout(Duration::from_millis(50)), r));
            rx = Some(r);
            if !matches!(done, Err(mpsc::RecvTimeoutError::Timeout)) {
                break;
            }
            if pending.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    pending = Some(e);
                }
            }
        }
        let out = handle.join().map_err(|_| Error::new_err("internal error: the run panicked"))?;
        match pending {
            Some(e) if !e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => Err(e),
            _ => Ok(out),
        }
    })
}

/// Runs a scenario; the Python wrapper `fjm.run` documents the arguments.
#[pyfunction]
#[pyo3(name = "_run", signature = (scenario, overrides = None, *, out = None, plots = false, force = false, base_dir = None, controller = None))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of fjm.run
pub fn run_scenario(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    overrides: Option<&Bound<'_, PyDict>>,
    out: Option<PathBuf>,
    plots: bool,
    force: bool,
    base_dir: Option<PathBuf>,
    controller: Option<&Bound<'_, PyAny>>,
) -> PyResult<RunData> {
    let mut loaded = load(scenario, base_dir)?;
    if let Some(o) = overrides {
        loaded = apply(loaded, o)?;
    }
    let warnings = loaded.robot_warnings().unwrap_or_default();
    let (dir, _tmp) = match &out {
        Some(d) => (d.clone(), None),
        None => {
            let d = std::env::temp_dir().join(format!("fjm-py-{}-{}", std::process::id(), RUNS.fetch_add(1, Ordering::Relaxed)));
            (d.clone(), Some(TempDir(d)))
        }
    };
    let stop = Arc::new(AtomicBool::new(false));
    let opts =
        ExecuteOptions { out_dir: dir, plots: Some(plots && out.is_some()), force, report: Some(false), stop: Some(Arc::clone(&stop)) };
    // A Python controller runs on the worker thread of run_interruptible, taking the GIL for
    // each `compute` (the waiting thread releases it between its signal checks).
    let failure = crate::user_controller::Failure::default();
    let ctrl = match controller {
        None => None,
        Some(obj) => {
            let n = loaded.nominal_model().map_err(|e| ScenarioError::new_err(line(e)))?.n();
            Some(crate::user_controller::PyController::new(obj, n, failure.clone())?)
        }
    };
    let (l, o) = (&loaded, &opts);
    let result = run_interruptible(py, &stop, move || match ctrl {
        None => execute(l, o),
        Some(c) => execute_with(l, move |_| Ok(Box::new(c)), o),
    })?;
    if let Some(e) = failure.lock().unwrap_or_else(|p| p.into_inner()).take() {
        return Err(e);
    }
    let report = result.map_err(|e| match e {
        SimError::Scenario(e) => ScenarioError::new_err(line(e)),
        e @ SimError::Precheck(_) => PrecheckError::new_err(line(e)),
        other => Error::new_err(line(other)),
    })?;
    let summary_json = serde_json::to_string(&report.summary).map_err(|e| Error::new_err(e.to_string()))?;
    Ok(RunData { record: report.record, summary: report.summary, summary_json, out, warnings })
}

/// The record and summary of one run (wrapped by `fjm.RunResult`).
#[pyclass(module = "fjm", name = "RunData", frozen)]
pub struct RunData {
    record: Record,
    summary: Summary,
    summary_json: String,
    out: Option<PathBuf>,
    warnings: Vec<String>,
}

impl RunData {
    fn matrix<'py>(&self, py: Python<'py>, data: &[f64], width: usize) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        to_array(py, data.to_vec(), &[self.record.len(), width])
    }
}

#[pymethods]
impl RunData {
    /// `summary.json` as text.
    #[getter]
    fn summary_json(&self) -> &str {
        &self.summary_json
    }

    /// True unless the run diverged.
    #[getter]
    fn ok(&self) -> bool {
        self.summary.status == Status::Ok
    }

    /// The divergence message (None when ok).
    #[getter]
    fn error(&self) -> Option<String> {
        self.summary.error.as_ref().map(|e| e.message.clone())
    }

    /// The output directory given to `run` (None: nothing was kept).
    #[getter]
    fn out(&self) -> Option<PathBuf> {
        self.out.clone()
    }

    /// What loading the robot and drive files had to say.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Sample times (N,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec1(py, &self.record.t)
    }

    /// States (N, 4n), columns `state_names`.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.matrix(py, &self.record.x, 4 * self.record.n())
    }

    /// Reference states (N, 4n).
    #[getter]
    fn x_des<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.matrix(py, &self.record.x_des, 4 * self.record.n())
    }

    /// Applied (saturated) inputs (N, n).
    #[getter]
    fn u<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.matrix(py, &self.record.u, self.record.n())
    }

    /// Controller diagnostics (N, len(diagnostic_names)).
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.matrix(py, &self.record.diag, self.record.diagnostic_names.len())
    }

    /// Controller internal states (N, len(internal_names)).
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.matrix(py, &self.record.z, self.record.internal_names.len())
    }

    /// Controller name.
    #[getter]
    fn controller(&self) -> &str {
        &self.record.controller
    }

    /// Joints in model order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.record.joint_names.clone()
    }

    /// Columns of `x`.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.record.state_names()
    }

    /// Columns of `diagnostics`.
    #[getter]
    fn diagnostic_names(&self) -> Vec<String> {
        self.record.diagnostic_names.clone()
    }

    /// Columns of `z`.
    #[getter]
    fn internal_names(&self) -> Vec<String> {
        self.record.internal_names.clone()
    }

    /// Indices in `diagnostics` of the sliding variables `s_i`.
    #[getter]
    fn sliding_indices(&self) -> Vec<usize> {
        self.record.sliding_indices()
    }

    /// Gear reductions r = 1/N per joint.
    #[getter]
    fn reduction<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        vec1(py, &self.record.reduction)
    }

    /// The column names of `trajectory.csv`.
    #[getter]
    fn header(&self) -> Vec<String> {
        trajectory_header(&self.record)
    }

    /// Writes `trajectory.csv` (decimated as `[output] decimate` says), `summary.json` and,
    /// with `plots=True`, the plots into `dir` (created); returns the paths written.
    #[pyo3(signature = (dir, *, plots = false))]
    fn save(&self, py: Python<'_>, dir: PathBuf, plots: bool) -> PyResult<Vec<PathBuf>> {
        py.detach(|| self.save_inner(&dir, plots)).map_err(Error::new_err)
    }
}

impl RunData {
    fn save_inner(&self, dir: &Path, plots: bool) -> Result<Vec<PathBuf>, String> {
        let io = |e: std::io::Error| format!("cannot write results: {}: {e}", dir.display());
        std::fs::create_dir_all(dir).map_err(io)?;
        let mut files = vec![write_trajectory(dir, &self.record, self.summary.scenario.output.decimate).map_err(io)?];
        if plots {
            files.extend(plot_run(dir, &self.record, &self.summary.name).map_err(line)?);
        }
        let path = dir.join("summary.json");
        write_json(&path, &self.summary).map_err(io)?;
        files.push(path);
        Ok(files)
    }
}

/// Runs a sweep (as `fjm sweep`): the CSV header and one row of text fields per run.
#[pyfunction]
#[pyo3(name = "_sweep", signature = (scenario, params, *, samples = None, seed = 0, force = false, base_dir = None))]
pub fn sweep_scenario(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    params: &Bound<'_, PyDict>,
    samples: Option<usize>,
    seed: u64,
    force: bool,
    base_dir: Option<PathBuf>,
) -> PyResult<(Vec<String>, Vec<Vec<String>>)> {
    let loaded = load(scenario, base_dir)?;
    let mut ps = Vec::new();
    for (k, v) in params.iter() {
        let path: String = k.extract()?;
        let values = if v.is_instance_of::<PyTuple>() {
            let (lo, hi): (f64, f64) =
                v.extract().map_err(|_| crate::errors::value(format!("{path}: a tuple is a range (lo, hi) of two numbers")))?;
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(crate::errors::value(format!("{path}: a range (lo, hi) needs finite lo ≤ hi")));
            }
            ParamValues::Range { lo, hi }
        } else {
            match to_toml(&path, &v)? {
                toml::Value::Array(a) if !a.is_empty() => ParamValues::List(a),
                _ => return Err(crate::errors::value(format!("{path}: expected a non-empty list of values or a (lo, hi) tuple"))),
            }
        };
        ps.push(SweepParam { path, values });
    }
    let mode = match samples {
        Some(samples) => SweepMode::MonteCarlo { samples, seed },
        None => SweepMode::Grid,
    };
    let plan = SweepPlan { params: ps, mode };
    let points = plan.points().map_err(|e| ScenarioError::new_err(line(e)))?;
    let rows = py.detach(|| run_points(&loaded, &plan.params, &points, true, force)).map_err(|e| ScenarioError::new_err(line(e)))?;
    Ok((header(&plan.params), rows.into_iter().map(|r| r.fields).collect()))
}
