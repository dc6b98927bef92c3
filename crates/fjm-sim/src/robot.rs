//! The one loader "URDF + drive file → plant", used by the scenario builder, the CLI, the
//! tests and the benches. The URDF half and the drive-file half are also offered alone (the
//! scenario applies its input-limit override between them; `fjm check` loads drives only
//! when given).
//!
//! ```no_run
//! use std::path::Path;
//! let r = fjm_sim::load_plant(Path::new("robots/panda/panda.urdf"), Path::new("robots/panda/panda.drives.toml"), Default::default())?;
//! assert_eq!(r.plant.n(), 7);
//! # Ok::<(), fjm_sim::LoadError>(())
//! ```

use std::path::{Path, PathBuf};

use fjm_plant::{load_drive_file_with_mimics, DriveError, DriveFileReport, FjmModel, MimicFollower, PlantError};
use fjm_urdf::{LoadOptions, Robot, UrdfError};

/// A robot and its flexible-joint plant.
#[derive(Clone, Debug)]
pub struct LoadedRobot {
    /// The URDF as loaded (rigid model, collision geometry, drive hints, repairs).
    pub robot: Robot,
    /// The drive file as read (drives, where each input limit came from, warnings).
    pub drives: DriveFileReport,
    /// The plant: the rigid model with one drive per movable joint.
    pub plant: FjmModel,
}

/// Why a robot could not be loaded: which file, and the loader's typed error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The URDF.
    #[error("{}: {source}", path.display())]
    Urdf {
        /// The file.
        path: PathBuf,
        /// The URDF loader's error.
        source: UrdfError,
    },
    /// The drive file.
    #[error("{}: {source}", path.display())]
    Drives {
        /// The file.
        path: PathBuf,
        /// The drive-file reader's error (boxed: it carries a location and a suggestion).
        source: Box<DriveError>,
    },
    /// The drives do not fit the rigid model.
    #[error("{}: {source}", path.display())]
    Plant {
        /// The drive file.
        path: PathBuf,
        /// The plant's error.
        source: PlantError,
    },
}

/// Loads the URDF at `urdf` with `options`.
///
/// # Errors
/// [`LoadError::Urdf`].
pub fn load_robot(urdf: &Path, options: LoadOptions<'_>) -> Result<Robot, LoadError> {
    fjm_urdf::load_urdf_with(urdf, options).map_err(|source| LoadError::Urdf { path: urdf.to_path_buf(), source })
}

/// Reads the drive file at `drives` for `robot` (its joint names, `<transmission>` hints and
/// mimic followers).
///
/// # Errors
/// [`LoadError::Drives`].
pub fn load_drives(robot: &Robot, drives: &Path) -> Result<DriveFileReport, LoadError> {
    load_drive_file_with_mimics(drives, robot.model.joint_names(), &robot.drive_hints, &MimicFollower::of(&robot.model))
        .map_err(|source| LoadError::Drives { path: drives.to_path_buf(), source: Box::new(source) })
}

/// Loads `urdf` with `options` and `drives` into the plant.
///
/// # Errors
/// [`LoadError`], naming the file.
pub fn load_plant(urdf: &Path, drives: &Path, options: LoadOptions<'_>) -> Result<LoadedRobot, LoadError> {
    let robot = load_robot(urdf, options)?;
    let report = load_drives(&robot, drives)?;
    let plant = FjmModel::new(robot.model.clone(), report.drives.clone())
        .map_err(|source| LoadError::Plant { path: drives.to_path_buf(), source })?;
    Ok(LoadedRobot { robot, drives: report, plant })
}

impl LoadedRobot {
    /// What loading had to say, one line each naming the file: repaired inertias, the drive
    /// file's warnings (a placeholder gear ratio).
    pub fn warnings(&self, urdf: &Path, drives: &Path) -> Vec<String> {
        let mut out: Vec<String> = self.robot.repaired_inertia.iter().map(|r| format!("{}: {r}", urdf.display())).collect();
        out.extend(self.drives.warnings.iter().map(|w| format!("{}: {w}", drives.display())));
        out
    }
}
