//! Loading a URDF together with its drive side file into the flexible-joint model.

use std::path::Path;

use fjm_plant::{load_drive_file, DriveHint, FjmModel};
use fjm_urdf::Robot;

use super::check::load_robot;
use super::CliError;

/// The URDF's drive hints in the plant's terms.
pub fn drive_hints(robot: &Robot) -> Vec<DriveHint> {
    robot
        .drive_hints
        .iter()
        .map(|h| DriveHint { joint: h.joint.clone(), rotor_inertia: h.rotor_inertia, gear_ratio: h.gear_ratio, effort: h.effort })
        .collect()
}

/// Loads `urdf` and `drives` into the FJM model; errors are one-line bad-input errors naming
/// the file.
pub fn load_fjm(urdf: &Path, drives: &Path) -> Result<(Robot, FjmModel), CliError> {
    let robot = load_robot(urdf)?;
    let d = load_drive_file(drives, robot.model.joint_names(), &drive_hints(&robot))
        .map_err(|e| CliError::input(format!("{}: {e}", drives.display())))?;
    let model = FjmModel::new(robot.model.clone(), d).map_err(|e| CliError::input(format!("{}: {e}", drives.display())))?;
    Ok((robot, model))
}
