//! Loading a URDF (with the CLI's inertia options) and its drive side file into the
//! flexible-joint model: the one loading module every subcommand uses (none reaches into
//! another subcommand's file).

use std::path::Path;

use fjm_plant::{DriveFileReport, FjmModel};
use fjm_sim::LoadError;
use fjm_urdf::{Robot, UrdfError};

use super::error::CliError;

/// Reads the drive file for `robot`; its warnings (a placeholder gear ratio, …) are printed
/// on stderr as `warning: …`.
pub fn load_drives(robot: &Robot, drives: &Path) -> Result<DriveFileReport, CliError> {
    let report = fjm_sim::load_drives(robot, drives).map_err(|e| CliError::input(e.to_string()))?;
    for w in &report.warnings {
        eprintln!("warning: {}: {w}", drives.display());
    }
    Ok(report)
}

/// Loads `urdf` and `drives` into the FJM model (`repair`: `--repair-inertia`, `mimic`:
/// `--mimic`); errors are one-line bad-input errors naming the file, warnings go to stderr.
pub fn load_fjm(urdf: &Path, drives: &Path, repair: bool, mimic: fjm_urdf::MimicMode) -> Result<(Robot, FjmModel), CliError> {
    let robot = load_robot_with(urdf, None, repair, mimic)?;
    let d = load_drives(&robot, drives)?.drives;
    let model = FjmModel::new(robot.model.clone(), d).map_err(|e| CliError::input(format!("{}: {e}", drives.display())))?;
    Ok((robot, model))
}

/// Loads a URDF, turning any error into a one-line bad-input error that names the file;
/// filling missing `<inertial>` from collision shapes at `density` when given, and repairing impossible inertia tensors when `repair` (each repair is printed on stderr as
/// `warning: …`).
pub fn load_robot_with(path: &Path, density: Option<f64>, repair: bool, mimic: fjm_urdf::MimicMode) -> Result<Robot, CliError> {
    if let Some(rho) = density {
        if !(rho.is_finite() && rho > 0.0) {
            return Err(CliError::input(format!("--inertia-from-geometry: density must be positive and finite, got {rho}")));
        }
    }
    let fill = density.map(|rho| move |_: &str, c: &[fjm_urdf::LinkCollision]| fjm_collision::inertia_from_geometry(c, rho));
    let options = fjm_urdf::LoadOptions { fill: fill.as_ref().map(|f| f as fjm_urdf::InertiaFill<'_>), repair_inertia: repair, mimic };
    let robot = fjm_sim::load_robot(path, options).map_err(|e| match e {
        LoadError::Urdf { source: source @ UrdfError::Io { .. }, .. } => CliError::input(source.to_string()),
        e => CliError::input(e.to_string()),
    })?;
    for r in &robot.repaired_inertia {
        eprintln!("warning: {}: {r}", path.display());
    }
    Ok(robot)
}
