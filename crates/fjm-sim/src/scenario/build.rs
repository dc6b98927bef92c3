//! [`LoadedScenario`]: a scenario with its files, and building the runtime objects of a run
//! (plant, reference, initial state, controller) from it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fjm_control::{ConsistentReference, Controller, DesignContext, ExplicitReference, Reference};
use fjm_dynamics::{rnea, Workspace};
use fjm_plant::{Channel, FjmModel, PlantError, StateMut, StateRef};

use super::validate::len_is;
use super::{InitialSpec, MotorStart, ReferenceSpec, Scenario};
use crate::collision::CollisionMonitor;
use crate::error::{invalid, ScenarioError};
use crate::registry::Registry;
use crate::run::{Clock, Simulation};

/// A scenario with where it came from: the directory its relative paths start from and the
/// text for error locations.
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    /// The scenario.
    pub scenario: Scenario,
    /// Directory the robot paths are relative to.
    pub base_dir: PathBuf,
    /// Name used in error messages (the file path, or `<embedded>`).
    pub origin: String,
    text: Option<String>,
    registry: Arc<Registry>,
}

impl LoadedScenario {
    /// Reads and validates a scenario file; robot paths are relative to its directory.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        Self::from_path_with(path, None)
    }

    /// [`LoadedScenario::from_path`] with the work budget `timing.max_steps` set to
    /// `max_steps` when given ([`Scenario::from_toml_str_with`]).
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_path_with(path: impl AsRef<Path>, max_steps: Option<f64>) -> Result<Self, ScenarioError> {
        Self::from_path_in(path, max_steps, Registry::builtin())
    }

    /// [`LoadedScenario::from_path_with`] with the controller and reference kinds of
    /// `registry` (kept for building, sweeps and comparisons).
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_path_in(path: impl AsRef<Path>, max_steps: Option<f64>, registry: Arc<Registry>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io { path: path.to_path_buf(), message: e.to_string() })?;
        let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_toml_str_in(&text, &path.display().to_string(), base_dir, max_steps, registry)
    }

    /// Parses and validates scenario text whose robot paths are relative to `base_dir`.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_toml_str(text: &str, origin: &str, base_dir: impl Into<PathBuf>) -> Result<Self, ScenarioError> {
        Self::from_toml_str_with(text, origin, base_dir, None)
    }

    /// [`LoadedScenario::from_toml_str`] with the work budget `timing.max_steps` set to `max_steps`
    /// when given.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_toml_str_with(
        text: &str,
        origin: &str,
        base_dir: impl Into<PathBuf>,
        max_steps: Option<f64>,
    ) -> Result<Self, ScenarioError> {
        Self::from_toml_str_in(text, origin, base_dir, max_steps, Registry::builtin())
    }

    /// [`LoadedScenario::from_toml_str_with`] with the kinds of `registry`.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_toml_str_in(
        text: &str,
        origin: &str,
        base_dir: impl Into<PathBuf>,
        max_steps: Option<f64>,
        registry: Arc<Registry>,
    ) -> Result<Self, ScenarioError> {
        let scenario = Scenario::from_toml_str_in(text, origin, max_steps, &registry)?;
        Ok(Self { scenario, base_dir: base_dir.into(), origin: origin.to_string(), text: Some(text.to_string()), registry })
    }

    /// The same files (and registry) with another scenario (overrides, another controller);
    /// errors of the new scenario have no line numbers.
    pub fn with_scenario(&self, scenario: Scenario) -> Self {
        Self { scenario, base_dir: self.base_dir.clone(), origin: self.origin.clone(), text: None, registry: Arc::clone(&self.registry) }
    }

    /// The kinds this scenario was read with.
    pub fn registry(&self) -> &Arc<Registry> {
        &self.registry
    }

    /// A scenario from a table (after sweep overrides), read and validated with this
    /// scenario's registry; errors name the key, without location.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn scenario_from_table(&self, table: toml::Table, origin: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_table_in(table, origin, &self.registry)
    }

    /// The URDF path, resolved.
    pub fn urdf_path(&self) -> PathBuf {
        self.base_dir.join(&self.scenario.robot.urdf)
    }

    /// The drive file path, resolved.
    pub fn drives_path(&self) -> PathBuf {
        self.base_dir.join(&self.scenario.robot.drives)
    }

    fn context(&self, mut e: ScenarioError) -> ScenarioError {
        match &self.text {
            Some(t) => e.set_context(&self.origin, Some(&fjm_toml::KeyIndex::new(t))),
            None => e.set_context(&self.origin, None),
        }
        e
    }

    /// Loads the robot and its drives (the nominal model, input-limit override applied).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] on `robot.urdf`, `robot.drives` or `plant.input_limit`.
    pub fn nominal_model(&self) -> Result<FjmModel, ScenarioError> {
        self.nominal_model_inner().map_err(|e| self.context(e))
    }

    /// The robot as `[robot]` says (`repair_inertia` applied).
    fn load_robot(&self) -> Result<fjm_urdf::Robot, ScenarioError> {
        let urdf = self.urdf_path();
        let options = fjm_urdf::LoadOptions {
            repair_inertia: self.scenario.robot.repair_inertia,
            mimic: self.scenario.robot.mimic.mode(),
            ..Default::default()
        };
        crate::robot::load_robot(&urdf, options).map_err(|e| match e {
            crate::LoadError::Urdf { source, .. } => invalid("robot.urdf", format!("cannot load `{}`: {source}", urdf.display())),
            e => invalid("robot.urdf", e.to_string()),
        })
    }

    /// What loading the robot and its drives has to say: repaired inertias
    /// (`[robot] repair_inertia`) and the drive file's warnings (a placeholder gear ratio),
    /// one line each naming the file.
    ///
    /// # Errors
    /// As [`LoadedScenario::nominal_model`].
    pub fn robot_warnings(&self) -> Result<Vec<String>, ScenarioError> {
        let inner = || {
            let robot = self.load_robot()?;
            let urdf = self.urdf_path();
            let mut out: Vec<String> = robot.repaired_inertia.iter().map(|r| format!("{}: {r}", urdf.display())).collect();
            let drives_path = self.drives_path();
            let report = self.load_drives(&robot)?;
            out.extend(report.warnings.iter().map(|w| format!("{}: {w}", drives_path.display())));
            Ok(out)
        };
        inner().map_err(|e| self.context(e))
    }

    /// The drive file for `robot` (`robot.drives` on error).
    fn load_drives(&self, robot: &fjm_urdf::Robot) -> Result<fjm_plant::DriveFileReport, ScenarioError> {
        let drives_path = self.drives_path();
        crate::robot::load_drives(robot, &drives_path).map_err(|e| match e {
            crate::LoadError::Drives { source, .. } => invalid("robot.drives", format!("`{}`: {source}", drives_path.display())),
            e => invalid("robot.drives", e.to_string()),
        })
    }

    fn nominal_model_inner(&self) -> Result<FjmModel, ScenarioError> {
        let robot = self.load_robot()?;
        let drives_path = self.drives_path();
        let mut drives = self.load_drives(&robot)?.drives;
        let n = robot.model.nv();
        if let Some(l) = &self.scenario.plant.input_limit {
            let v = l.values(n).map_err(|r| invalid("plant.input_limit", r))?;
            for (d, l) in drives.iter_mut().zip(v) {
                d.input_limit = Some(l);
            }
        }
        FjmModel::new(robot.model, drives).map_err(|e| invalid("robot.drives", format!("`{}`: {e}", drives_path.display())))
    }

    /// The collision checks of the `[collision]` section (`None` without it: no work at all).
    /// Mesh paths are relative to the scenario file.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key (`robot.urdf`, `collision.disabled_pairs[i]`,
    /// `collision.obstacles[k]`).
    pub fn collision_monitor(&self) -> Result<Option<CollisionMonitor>, ScenarioError> {
        let Some(spec) = &self.scenario.collision else { return Ok(None) };
        let inner = || {
            let robot = self.load_robot()?;
            let paths = spec.mesh_paths.iter().map(|p| self.base_dir.join(p)).collect();
            let srdf = spec.srdf.as_ref().map(|p| self.base_dir.join(p));
            CollisionMonitor::new(&robot, spec, paths, srdf.as_deref()).map(Some).map_err(|e| invalid(e.key(), e.to_string()))
        };
        inner().map_err(|e| self.context(e))
    }

    /// Builds everything a run needs: nominal and perturbed plant, disturbances, reference,
    /// initial state and controller.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key (lengths against the number of joints, files that do
    /// not load, controller gains that cannot be built).
    pub fn build(&self) -> Result<Simulation, ScenarioError> {
        let registry = Arc::clone(&self.registry);
        self.build_with_controller(|ctx| registry.build_controller(&self.scenario.controller, "controller", ctx))
    }

    /// [`LoadedScenario::build`] with the controller made by `make` instead of the
    /// scenario's `[controller]`: it gets the design context (the nominal model, the
    /// reference at t = 0, the control period, samples along the reference) and returns any
    /// [`Controller`] for the robot's n joints.
    ///
    /// # Errors
    /// As [`LoadedScenario::build`]; `make`'s error; [`ScenarioError::Invalid`] under
    /// `controller` when its controller is for another number of joints.
    pub fn build_with_controller(
        &self,
        make: impl FnOnce(&DesignContext<'_>) -> Result<Box<dyn Controller>, ScenarioError>,
    ) -> Result<Simulation, ScenarioError> {
        self.build_inner(make).map_err(|e| self.context(e))
    }

    fn build_inner(
        &self,
        make: impl FnOnce(&DesignContext<'_>) -> Result<Box<dyn Controller>, ScenarioError>,
    ) -> Result<Simulation, ScenarioError> {
        let sc = &self.scenario;
        let nominal = self.nominal_model_inner()?;
        let n = nominal.n();
        let plant = nominal.perturbed(&sc.plant.perturbation).map_err(|e| match &e {
            PlantError::Perturbation { what, reason } => invalid(format!("plant.perturbation.{what}"), reason.clone()),
            other => invalid("plant.perturbation", other.to_string()),
        })?;
        // Disturbances: each channel empty or n terms.
        let d = &sc.disturbances;
        for c in Channel::ALL {
            let ch = d.channel(c);
            if !(ch.is_empty() || ch.len() == n) {
                return Err(invalid(
                    format!("disturbances.{}", c.as_str()),
                    format!("expected {n} terms (one per joint) or none, got {}", ch.len()),
                ));
            }
        }
        if !(d.fault_matrix.is_empty() || d.fault_matrix.len() == n) {
            return Err(invalid(
                "disturbances.fault_matrix",
                format!("expected {n} diagonal entries or none, got {}", d.fault_matrix.len()),
            ));
        }
        let mut d = d.clone();
        // Custom terms (`Registry::with_term`), built on the plant they disturb.
        self.registry.build_disturbances(&mut d, &plant)?;
        d.check(n).map_err(|e| invalid("disturbances", e.to_string()))?;
        let disturbances = (!d.is_none()).then_some(d);
        // Reference, on the nominal model.
        let mut reference: Box<dyn Reference> = match &sc.reference {
            ReferenceSpec::Consistent { trajectory } => {
                if trajectory.n() != n {
                    return Err(invalid("reference.trajectory", format!("has {} joints, the robot has {n}", trajectory.n())));
                }
                Box::new(ConsistentReference::new(
                    trajectory.clone(),
                    nominal.rigid(),
                    nominal.reduction(),
                    nominal.stiffness(),
                    nominal.link_damping(),
                ))
            }
            ReferenceSpec::Explicit { components } => {
                if components.len() != 4 * n {
                    return Err(invalid("reference.components", format!("expected 4n = {} signals, got {}", 4 * n, components.len())));
                }
                Box::new(ExplicitReference::new(components.clone()).map_err(|r| invalid("reference.components", r))?)
            }
            ReferenceSpec::Custom(c) => {
                let r = self.registry.build_reference(c, &nominal)?;
                if r.n() != n {
                    return Err(invalid("reference", format!("`{}` is for {} joints, the robot has {n}", c.kind, r.n())));
                }
                r
            }
        };
        let mut x_des = vec![0.0; 4 * n];
        let mut xdot_des = vec![0.0; 4 * n];
        reference.sample(0.0, &mut x_des, &mut xdot_des);
        let x0 = initial_state(&sc.initial, &plant, &x_des, &xdot_des)?;
        let clock = sc.timing.clock()?;
        let along = reference_configurations(reference.as_mut(), &clock, n);
        let controller = make(&DesignContext { nominal: &nominal, q_design: &x_des[..n], ts: Some(clock.ts), along: &along })?;
        if controller.n() != n {
            return Err(invalid("controller", format!("`{}` is for {} joints, the robot has {n}", controller.name(), controller.n())));
        }
        Ok(Simulation { plant, nominal, reference, controller, disturbances, x0, clock })
    }
}

/// The initial state from `[initial]` and the reference at t = 0.
fn initial_state(init: &InitialSpec, plant: &FjmModel, x_des: &[f64], xdot_des: &[f64]) -> Result<Vec<f64>, ScenarioError> {
    let n = plant.n();
    if let Some(x0) = &init.x0 {
        len_is("initial.x0", x0, 4 * n, "4n: [q, θm, q̇, θ̇m]")?;
        return Ok(x0.clone());
    }
    let zeros = vec![0.0; n];
    let offset = init.offset.as_ref().unwrap_or(&zeros);
    len_is("initial.offset", offset, n, "one per joint")?;
    let voff = init.velocity_offset.as_ref().unwrap_or(&zeros);
    len_is("initial.velocity_offset", voff, n, "one per joint")?;
    let mut x = x_des.to_vec();
    let s = StateMut::split(&mut x, n);
    for i in 0..n {
        s.q[i] += offset[i];
        s.qd[i] += voff[i];
    }
    if init.motor == MotorStart::Consistent {
        // τ = D(q0) q̈_d + C(q0, q̇0) q̇0 + g(q0) + b_l q̇0;  θm0 = r⁻¹ (q0 + Ks⁻¹ τ)
        let rigid = plant.rigid();
        let mut ws = Workspace::new(rigid);
        let mut tau = vec![0.0; n];
        let (q0, qd0) = (&*s.q, &*s.qd);
        rnea(rigid, &mut ws, q0, qd0, StateRef::split(xdot_des, n).qd, &mut tau);
        for i in 0..n {
            tau[i] += plant.link_damping()[i] * qd0[i];
        }
        let mut theta = vec![0.0; n];
        plant.motor_angle_for(q0, &tau, &mut theta);
        s.theta.copy_from_slice(&theta);
    }
    Ok(x)
}

/// How many instants after t = 0 the design and the check sample the reference at.
pub const ALONG: usize = 16;

/// The link configurations of the reference at `ALONG` evenly spaced instants of the run after
/// t = 0 (`k T / ALONG`, k = 1 … ALONG); the controller design and the check use them.
pub fn reference_configurations(reference: &mut dyn Reference, clock: &Clock, n: usize) -> Vec<Vec<f64>> {
    let duration = clock.intervals as f64 * clock.ts;
    let mut x = vec![0.0; 4 * n];
    let mut xd = vec![0.0; 4 * n];
    (1..=ALONG)
        .map(|k| {
            reference.sample(duration * k as f64 / ALONG as f64, &mut x, &mut xd);
            x[..n].to_vec()
        })
        .filter(|q| q.iter().all(|v| v.is_finite()))
        .collect()
}
