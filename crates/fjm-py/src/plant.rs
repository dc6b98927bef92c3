//! `fjm.Plant`: the 4n-state flexible-joint plant of a URDF and its drive file (fjm-plant).

use std::path::PathBuf;

use fjm_plant::{
    linearize, linearize_exact, parse_drive_file_with_mimics, DisturbanceInputs, DriveHint, FjmModel, MimicFollower, PlantWorkspace, Rk4,
};
use numpy::{Complex64, PyArray1, PyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::arrays::{eval, matrix, rows, vec1, ArrayArg};
use crate::errors::{line, value, DriveFileError, Error};
use crate::robot::{load, mimic_mode, scalar_or_array, Robot};

/// Two arrays returned together.
type Pair<'py, A> = (Bound<'py, A>, Bound<'py, A>);

/// The URDF's drive hints in the plant's terms.
fn hints(robot: &fjm_urdf::Robot) -> Vec<DriveHint> {
    robot.drive_hints.to_vec()
}

/// Reads a drive file (path, or TOML text: a string with a newline or `=`) for `robot`.
fn load_plant(robot: &fjm_urdf::Robot, drives: &Bound<'_, PyAny>) -> PyResult<(FjmModel, Vec<String>)> {
    let names = robot.model.joint_names();
    let (text, origin) = match drives.cast::<PyString>() {
        Ok(s) if s.to_cow()?.contains(['\n', '=']) => (s.to_cow()?.into_owned(), "<drive file text>".to_string()),
        _ => {
            let path: PathBuf = drives.extract()?;
            let text =
                std::fs::read_to_string(&path).map_err(|e| DriveFileError::new_err(format!("{}: cannot read: {e}", path.display())))?;
            (text, path.display().to_string())
        }
    };
    // As fjm-sim's loader (`load_drives`): mimic followers have no drive of their own.
    let followers = MimicFollower::of(&robot.model);
    let report = parse_drive_file_with_mimics(&text, names, &hints(robot), &followers)
        .map_err(|e| DriveFileError::new_err(format!("{origin}: {}", line(e))))?;
    let warnings = report.warnings.iter().map(|w| format!("{origin}: {w}")).collect();
    let model = FjmModel::new(robot.model.clone(), report.drives).map_err(|e| DriveFileError::new_err(format!("{origin}: {}", line(e))))?;
    Ok((model, warnings))
}

/// The flexible-joint plant ẋ = f(x, U, t), x = [q, θm, q̇, θ̇m] (4n), U (n), without
/// disturbances.
///
/// Methods take one state or a batch (`(N, 4n)` states, `(N, n)` inputs; 1-D arguments
/// broadcast); batches run with the GIL released.
#[pyclass(module = "fjm", name = "Plant")]
pub struct Plant {
    model: FjmModel,
    scratch: PlantScratch,
    robot: fjm_urdf::Robot,
    warnings: Vec<String>,
}

impl Plant {
    /// The FJM model.
    pub fn model(&self) -> &FjmModel {
        &self.model
    }
}

/// Scratch of a plant evaluation.
struct PlantScratch {
    ws: PlantWorkspace,
    rk: Rk4,
}

impl PlantScratch {
    fn new(model: &FjmModel) -> Self {
        Self { ws: PlantWorkspace::new(model), rk: Rk4::new(model.nx()) }
    }
}

#[pymethods]
impl Plant {
    /// Loads a URDF (path or XML text) and its drive side file (path or TOML text).
    ///
    /// `mimic="follow"` (default): mimic joints follow their leader and have no drive of
    /// their own (a drive-file table naming one is refused); `"independent"`: they are
    /// degrees of freedom with drives, as `--mimic independent` in the CLI. Raises
    /// `fjm.UrdfError` or `fjm.DriveFileError` naming the file and the culprit.
    #[staticmethod]
    #[pyo3(signature = (urdf, drives, *, repair_inertia = false, mimic = "follow"))]
    fn from_files(urdf: &Bound<'_, PyAny>, drives: &Bound<'_, PyAny>, repair_inertia: bool, mimic: &str) -> PyResult<Self> {
        let robot = load(urdf, repair_inertia, mimic_mode(mimic)?)?;
        let (model, mut warnings) = load_plant(&robot, drives)?;
        warnings.splice(0..0, robot.warnings.iter().cloned());
        let scratch = PlantScratch::new(&model);
        Ok(Self { model, scratch, robot, warnings })
    }

    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        self.model.n()
    }

    /// State size 4n.
    #[getter]
    fn nx(&self) -> usize {
        self.model.nx()
    }

    /// Joints in model order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// State names `q_<j>`, `thm_<j>`, `qd_<j>`, `thmd_<j>` (the columns of trajectory.csv).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        let j = self.model.joint_names();
        ["q", "thm", "qd", "thmd"].iter().flat_map(|p| j.iter().map(move |n| format!("{p}_{n}"))).collect()
    }

    /// What loading the URDF and the drive file had to say.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The rigid robot (a new `fjm.Robot`).
    #[getter]
    fn robot(&self) -> Robot {
        Robot::from_loaded(self.robot.clone())
    }

    /// The drive parameters per joint: `rotor_inertia` J, `reduction` r = 1/N, `stiffness`
    /// Ks, `motor_damping` B + b_emf, `link_damping` B_l, `input_gain` k_u, `input_limit`
    /// (inf: none).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.model;
        let d = PyDict::new(py);
        d.set_item("rotor_inertia", vec1(py, m.rotor_inertia()))?;
        d.set_item("reduction", vec1(py, m.reduction()))?;
        d.set_item("stiffness", vec1(py, m.stiffness()))?;
        d.set_item("motor_damping", vec1(py, m.motor_damping()))?;
        d.set_item("link_damping", vec1(py, m.link_damping()))?;
        d.set_item("input_gain", vec1(py, m.input_gain_per_joint()))?;
        d.set_item("input_limit", vec1(py, m.input_limits()))?;
        Ok(d)
    }

    /// ẋ = f(x, U, t) (no disturbances, U not saturated).
    #[pyo3(signature = (x, u, t = 0.0))]
    fn derivatives<'py>(&mut self, py: Python<'py>, x: ArrayArg<'py>, u: ArrayArg<'py>, t: f64) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (n, nx) = (self.model.n(), self.model.nx());
        let model = &self.model;
        eval(
            py,
            &[("x", &x, nx), ("u", &u, n)],
            &[nx],
            &mut self.scratch,
            || PlantScratch::new(model),
            |s, a, o| {
                model.derivatives(&mut s.ws, t, a[0], a[1], &DisturbanceInputs::NONE, o);
                Ok(())
            },
        )
    }

    /// `steps` classical RK4 steps of size `h` from (t, x) with U held: x(t + steps·h).
    /// Raises `fjm.Error` when the state stops being finite.
    #[pyo3(signature = (x, u, h, t = 0.0, steps = 1))]
    fn rk4_step<'py>(
        &mut self,
        py: Python<'py>,
        x: ArrayArg<'py>,
        u: ArrayArg<'py>,
        h: f64,
        t: f64,
        steps: usize,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        if !(h.is_finite() && h > 0.0) {
            return Err(value(format!("h: must be a finite step > 0, got {h}")));
        }
        let (n, nx) = (self.model.n(), self.model.nx());
        let model = &self.model;
        eval(
            py,
            &[("x", &x, nx), ("u", &u, n)],
            &[nx],
            &mut self.scratch,
            || PlantScratch::new(model),
            |s, a, o| {
                o.copy_from_slice(a[0]);
                let (ws, uu) = (&mut s.ws, a[1]);
                let mut f = |t: f64, x: &[f64], xdot: &mut [f64]| model.derivatives(ws, t, x, uu, &DisturbanceInputs::NONE, xdot);
                for k in 0..steps {
                    s.rk.step(&mut f, t + k as f64 * h, h, o).map_err(line)?;
                }
                Ok(())
            },
        )
    }

    /// Total mechanical energy (link and rotor kinetic, spring, gravity): a float or `(N,)`.
    fn energy<'py>(&mut self, py: Python<'py>, x: ArrayArg<'py>) -> PyResult<Bound<'py, PyAny>> {
        let nx = self.model.nx();
        let model = &self.model;
        let out = eval(
            py,
            &[("x", &x, nx)],
            &[],
            &mut self.scratch,
            || PlantScratch::new(model),
            |s, a, o| {
                o[0] = model.energy(&mut s.ws, a[0]);
                Ok(())
            },
        )?;
        scalar_or_array(out)
    }

    /// Static equilibrium at link angles q: `(x*, u*)` with x* = [q, θm*, 0, 0] and the input
    /// u* that holds it (not clipped to the input limit).
    fn equilibrium<'py>(&mut self, py: Python<'py>, q: ArrayArg<'py>) -> PyResult<Pair<'py, PyArray1<f64>>> {
        let r = rows("q", &q, self.model.n())?;
        if r.batch.is_some() {
            return Err(value("q: equilibrium takes one configuration (n,)"));
        }
        let (x, u) = self.model.equilibrium(&mut self.scratch.ws, r.all());
        Ok((PyArray1::from_vec(py, x), PyArray1::from_vec(py, u)))
    }

    /// The linearization δẋ = A δx + B δU at (x, u): `(A, B)`, (4n × 4n) and (4n × n).
    /// `exact=True` (default): dual-number Jacobians; `False`: central differences.
    #[pyo3(signature = (x, u, *, exact = true))]
    fn linearize<'py>(&self, py: Python<'py>, x: ArrayArg<'py>, u: ArrayArg<'py>, exact: bool) -> PyResult<Pair<'py, PyArrayDyn<f64>>> {
        let lin = self.linearization(&x, &u, exact)?;
        Ok((matrix(py, &lin.a)?, matrix(py, &lin.b)?))
    }

    /// The modes of the linearization at (x, u) (default: the equilibrium at q = 0):
    /// a dict with `eigenvalues` (complex, sorted by |λ|), `natural_frequencies` [rad/s],
    /// `damping_ratios` (nan for λ ≈ 0), `oscillatory`, `rk4_stability_limit` and
    /// `recommended_rk4_step` [s], as `fjm analyze` prints them.
    #[pyo3(signature = (x = None, u = None))]
    fn modes<'py>(&mut self, py: Python<'py>, x: Option<ArrayArg<'py>>, u: Option<ArrayArg<'py>>) -> PyResult<Bound<'py, PyDict>> {
        let lin = match (x, u) {
            (Some(x), Some(u)) => self.linearization(&x, &u, true)?,
            (None, None) => {
                let (x, u) = self.model.equilibrium(&mut self.scratch.ws, &vec![0.0; self.model.n()]);
                linearize_exact(&self.model, &x, &u)
            }
            _ => return Err(value("modes: give both x and u, or neither")),
        };
        let m = lin.modes().map_err(|e| Error::new_err(line(e)))?;
        let d = PyDict::new(py);
        let eig: Vec<Complex64> = m.eigenvalues.iter().map(|e| Complex64::new(e.re, e.im)).collect();
        let eig = PyArray1::from_vec(py, eig);
        d.set_item("eigenvalues", eig)?;
        d.set_item("natural_frequencies", vec1(py, &m.modes.iter().map(|m| m.natural_frequency).collect::<Vec<_>>()))?;
        d.set_item("damping_ratios", vec1(py, &m.modes.iter().map(|m| m.damping_ratio.unwrap_or(f64::NAN)).collect::<Vec<_>>()))?;
        d.set_item("oscillatory", m.modes.iter().map(|m| m.oscillatory).collect::<Vec<_>>())?;
        d.set_item("rk4_stability_limit", m.rk4_stability_limit)?;
        d.set_item("recommended_rk4_step", m.recommended_rk4_step)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("fjm.Plant('{}', n={})", self.robot.name, self.model.n())
    }
}

impl Plant {
    fn linearization(&self, x: &ArrayArg<'_>, u: &ArrayArg<'_>, exact: bool) -> PyResult<fjm_plant::Linearization> {
        let (n, nx) = (self.model.n(), self.model.nx());
        let (x, u) = (rows("x", x, nx)?, rows("u", u, n)?);
        if x.batch.is_some() || u.batch.is_some() {
            return Err(value("linearize: takes one state (4n,) and one input (n,)"));
        }
        Ok(if exact { linearize_exact(&self.model, x.all(), u.all()) } else { linearize(&self.model, x.all(), u.all()) })
    }
}
