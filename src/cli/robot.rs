//! Loading a URDF together with its drive side file into the flexible-joint model.

use std::path::Path;

use fjm_plant::{load_drive_file_with_mimics, DriveFileReport, DriveHint, FjmModel, MimicFollower};
use fjm_urdf::Robot;

use super::check::load_robot_with;
use super::CliError;

/// The URDF's drive hints in the plant's terms.
pub fn drive_hints(robot: &Robot) -> Vec<DriveHint> {
    robot.drive_hints.to_vec()
}

/// Reads the drive file for `robot`; its warnings (a placeholder gear ratio, …) are printed
/// on stderr as `warning: …`.
pub fn load_drives(robot: &Robot, drives: &Path) -> Result<DriveFileReport, CliError> {
    let report = load_drive_file_with_mimics(drives, robot.model.joint_names(), &drive_hints(robot), &MimicFollower::of(&robot.model))
        .map_err(|e| CliError::input(format!("{}: {e}", drives.display())))?;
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
