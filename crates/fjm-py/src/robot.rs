//! `fjm.Robot`: the rigid-body dynamics of a URDF (fjm-urdf + fjm-dynamics).

use std::path::PathBuf;

use fjm_dynamics::{aba, bias, coriolis_matrix, crba, forward_kinematics, gravity, kinetic_energy, rnea, Model, Transform, Workspace};
use fjm_urdf::{LoadOptions, MimicMode};
use nalgebra::DMatrix;
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::arrays::{eval, rows, to_array, ArrayArg};
use crate::errors::{line, value, UrdfError};

/// Per-call scratch: the dynamics workspace and an nv × nv matrix.
pub struct Scratch {
    ws: Workspace<f64>,
    m: DMatrix<f64>,
}

impl Scratch {
    fn new(model: &Model<f64>) -> Self {
        Self { ws: Workspace::new(model), m: DMatrix::zeros(model.nv(), model.nv()) }
    }
}

/// The `mimic=` keyword: `"follow"` or `"independent"`.
pub fn mimic_mode(mimic: &str) -> PyResult<MimicMode> {
    mimic.parse().map_err(|e: String| value(format!("mimic: {e}")))
}

/// Loads a URDF from a path or from its text (a string starting with `<`).
pub fn load(source: &Bound<'_, PyAny>, repair_inertia: bool, mimic: MimicMode) -> PyResult<fjm_urdf::Robot> {
    let options = LoadOptions { repair_inertia, mimic, ..Default::default() };
    if let Ok(s) = source.cast::<PyString>() {
        let s = s.to_cow()?;
        if s.trim_start().starts_with('<') {
            return fjm_urdf::parse_urdf_with(&s, options).map_err(|e| UrdfError::new_err(line(e)));
        }
    }
    let path: PathBuf = source.extract()?;
    fjm_urdf::load_urdf_with(&path, options).map_err(|e| UrdfError::new_err(format!("{}: {}", path.display(), line(e))))
}

/// A rigid robot loaded from URDF: RNEA, CRBA, ABA, C, g and frame poses on numpy arrays.
///
/// Every method takes one state (`(nv,)` arrays) or a batch (`(N, nv)` arrays, 1-D
/// arguments broadcast) and returns arrays of the matching shape; batches run with the GIL
/// released.
#[pyclass(module = "fjm", name = "Robot")]
pub struct Robot {
    model: Model<f64>,
    scratch: Scratch,
    name: String,
    warnings: Vec<String>,
}

impl Robot {
    /// Wraps a loaded robot.
    pub fn from_loaded(robot: fjm_urdf::Robot) -> Self {
        let mut warnings = robot.warnings.clone();
        warnings.extend(robot.repaired_inertia.iter().map(|r| r.to_string()));
        let scratch = Scratch::new(&robot.model);
        Self { model: robot.model, scratch, name: robot.name, warnings }
    }

    /// [`eval`] with every argument nv wide and the robot's scratch.
    fn eval<'py, F>(
        &mut self,
        py: Python<'py>,
        args: &[(&str, &ArrayArg<'py>)],
        dims: &[usize],
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: Fn(&Model<f64>, &mut Scratch, &[&[f64]], &mut [f64]) + Send + Sync,
    {
        let nv = self.model.nv();
        let args: Vec<(&str, &ArrayArg<'py>, usize)> = args.iter().map(|(n, a)| (*n, *a, nv)).collect();
        let model = &self.model;
        eval(
            py,
            &args,
            dims,
            &mut self.scratch,
            || Scratch::new(model),
            |s, x, o| {
                f(model, s, x, o);
                Ok(())
            },
        )
    }

    fn frame_index(&self, frame: &str) -> PyResult<usize> {
        if frame == self.model.root_link() {
            return Ok(0);
        }
        self.model
            .link_frames()
            .iter()
            .position(|(n, _, _)| n == frame)
            .map(|k| k + 1)
            .ok_or_else(|| value(format!("unknown frame `{frame}` (the robot's links: {})", self.frame_names().join(", "))))
    }

    fn frame_names(&self) -> Vec<String> {
        std::iter::once(self.model.root_link().to_string()).chain(self.model.link_frames().iter().map(|(n, _, _)| n.clone())).collect()
    }

    /// The rigid model.
    pub fn model(&self) -> &Model<f64> {
        &self.model
    }
}

/// `ᶠX_0` of frame `frame` (0: the root link, k: link frame k − 1) after forward kinematics.
fn pose_of(model: &Model<f64>, ws: &Workspace<f64>, frame: usize) -> Transform<f64> {
    match frame {
        0 => Transform::identity(),
        k => {
            let (_, body, x) = &model.link_frames()[k - 1];
            match body {
                Some(b) => x.compose(ws.body_transform(*b)),
                None => *x,
            }
        }
    }
}

fn write_pose(x: &Transform<f64>, out: &mut [f64]) {
    // ⁱX_0 stores E (world → frame coordinates) and the frame origin r in world coordinates.
    let r = x.e.transpose();
    for i in 0..3 {
        for j in 0..3 {
            out[4 * i + j] = r[(i, j)];
        }
        out[4 * i + 3] = x.r[i];
    }
    out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
}

fn row_major(m: &DMatrix<f64>, out: &mut [f64]) {
    let n = m.ncols();
    for (j, col) in m.column_iter().enumerate() {
        for (i, v) in col.iter().enumerate() {
            out[i * n + j] = *v;
        }
    }
}

#[pymethods]
impl Robot {
    /// Loads a URDF from a path (str or os.PathLike) or from its XML text.
    ///
    /// `repair_inertia=True` replaces physically impossible inertia tensors by the nearest
    /// consistent ones (listed in `warnings`). `mimic="follow"` (default): mimic joints
    /// follow their leader (one degree of freedom per group); `"independent"`: each is its own
    /// degree of freedom (a warning says the constraint is not enforced; Pinocchio's
    /// default). Raises `fjm.UrdfError` naming the culprit.
    #[staticmethod]
    #[pyo3(signature = (path_or_text, *, repair_inertia = false, mimic = "follow"))]
    fn from_urdf(path_or_text: &Bound<'_, PyAny>, repair_inertia: bool, mimic: &str) -> PyResult<Self> {
        load(path_or_text, repair_inertia, mimic_mode(mimic)?).map(Self::from_loaded)
    }

    /// Number of degrees of freedom (movable joints).
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// `<robot name>`.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Movable joints in model order (the order of every vector).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// Link frames: the root link first, then every other link of the URDF.
    #[getter(frame_names)]
    fn py_frame_names(&self) -> Vec<String> {
        self.frame_names()
    }

    /// What loading had to say (mimic joints, repaired inertias, …).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Inverse dynamics τ = D(q) a + C(q, v) v + g(q).
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: ArrayArg<'py>,
        v: ArrayArg<'py>,
        a: ArrayArg<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nv = self.model.nv();
        self.eval(py, &[("q", &q), ("v", &v), ("a", &a)], &[nv], |m, s, x, o| rnea(m, &mut s.ws, x[0], x[1], x[2], o))
    }

    /// Forward dynamics (ABA) a = D(q)⁻¹ (τ − C(q, v) v − g(q)).
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: ArrayArg<'py>,
        v: ArrayArg<'py>,
        tau: ArrayArg<'py>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nv = self.model.nv();
        self.eval(py, &[("q", &q), ("v", &v), ("tau", &tau)], &[nv], |m, s, x, o| aba(m, &mut s.ws, x[0], x[1], x[2], o))
    }

    /// Joint-space inertia matrix D(q) (CRBA), `(nv, nv)` or `(N, nv, nv)`.
    fn mass_matrix<'py>(&mut self, py: Python<'py>, q: ArrayArg<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nv = self.model.nv();
        self.eval(py, &[("q", &q)], &[nv, nv], |m, s, x, o| {
            crba(m, &mut s.ws, x[0], &mut s.m);
            row_major(&s.m, o);
        })
    }

    /// Coriolis matrix C(q, v) (Christoffel-consistent: Ḋ = C + Cᵀ).
    fn coriolis_matrix<'py>(&mut self, py: Python<'py>, q: ArrayArg<'py>, v: ArrayArg<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nv = self.model.nv();
        self.eval(py, &[("q", &q), ("v", &v)], &[nv, nv], |m, s, x, o| {
            coriolis_matrix(m, &mut s.ws, x[0], x[1], &mut s.m);
            row_major(&s.m, o);
        })
    }

    /// Gravity torques g(q).
    fn gravity<'py>(&mut self, py: Python<'py>, q: ArrayArg<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nv = self.model.nv();
        self.eval(py, &[("q", &q)], &[nv], |m, s, x, o| gravity(m, &mut s.ws, x[0], o))
    }

    /// Bias forces C(q, v) v + g(q) (Pinocchio's `nonLinearEffects`).
    fn bias<'py>(&mut self, py: Python<'py>, q: ArrayArg<'py>, v: ArrayArg<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nv = self.model.nv();
        self.eval(py, &[("q", &q), ("v", &v)], &[nv], |m, s, x, o| bias(m, &mut s.ws, x[0], x[1], o))
    }

    /// Kinetic energy ½ vᵀ D(q) v: a float, or `(N,)` for a batch.
    fn kinetic_energy<'py>(&mut self, py: Python<'py>, q: ArrayArg<'py>, v: ArrayArg<'py>) -> PyResult<Bound<'py, PyAny>> {
        let out = self.eval(py, &[("q", &q), ("v", &v)], &[], |m, s, x, o| o[0] = kinetic_energy(m, &mut s.ws, x[0], x[1]))?;
        scalar_or_array(out)
    }

    /// World pose of link `frame` (name; default the last link) as a 4 × 4 homogeneous
    /// matrix `[[R, p], [0, 1]]`, or `(N, 4, 4)` for a batch of configurations.
    #[pyo3(signature = (q, frame = None))]
    fn frame_pose<'py>(&mut self, py: Python<'py>, q: ArrayArg<'py>, frame: Option<&str>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let k = match frame {
            Some(f) => self.frame_index(f)?,
            None => self.model.link_frames().len(),
        };
        self.eval(py, &[("q", &q)], &[4, 4], move |m, s, x, o| {
            forward_kinematics(m, &mut s.ws, x[0]);
            write_pose(&pose_of(m, &s.ws, k), o);
        })
    }

    /// World poses of every frame (`frame_names` order): `(F, 4, 4)`, one configuration.
    fn frame_poses<'py>(&mut self, py: Python<'py>, q: ArrayArg<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let nv = self.model.nv();
        let r = rows("q", &q, nv)?;
        if r.batch.is_some() {
            return Err(value("q: frame_poses takes one configuration (nv,); use frame_pose for a batch"));
        }
        forward_kinematics(&self.model, &mut self.scratch.ws, r.all());
        let nf = self.model.link_frames().len() + 1;
        let mut out = vec![0.0; nf * 16];
        for (k, o) in out.chunks_exact_mut(16).enumerate() {
            write_pose(&pose_of(&self.model, &self.scratch.ws, k), o);
        }
        to_array(py, out, &[nf, 4, 4])
    }

    fn __repr__(&self) -> String {
        format!("fjm.Robot('{}', nv={})", self.name, self.model.nv())
    }
}

/// A 0-d array as a Python float, anything else as is.
pub fn scalar_or_array<'py>(a: Bound<'py, PyArrayDyn<f64>>) -> PyResult<Bound<'py, PyAny>> {
    use numpy::PyUntypedArrayMethods;
    if a.ndim() == 0 {
        let v: f64 = a.call_method0("item")?.extract()?;
        return Ok(pyo3::types::PyFloat::new(a.py(), v).into_any());
    }
    Ok(a.into_any())
}
