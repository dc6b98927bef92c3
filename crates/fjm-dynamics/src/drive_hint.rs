//! [`DriveHint`]: drive data a robot description carries, as plain numbers. The URDF loader
//! finds them and the plant's drive-file reader takes them as defaults; both crates depend on
//! this one, so the type is defined once, here.

/// Drive data for one movable joint from the robot description (Drake `<drake:rotor_inertia>`,
/// `<drake:gear_ratio>`, ROS `<mechanicalReduction>`, `<limit effort>`). These are hints: the
/// drive side file is the authority for the flexible-joint plant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DriveHint {
    /// The joint.
    pub joint: String,
    /// Rotor inertia about the motor axis `J` \[kg·m²\].
    pub rotor_inertia: Option<f64>,
    /// Gear ratio N (motor turns per joint turn), as written (ROS uses a negative value to
    /// reverse the sense).
    pub gear_ratio: Option<f64>,
    /// `<limit effort>`: the largest joint-side effort (N·m for a revolute joint, N for a
    /// prismatic one); `None` when there is no limit (no `<limit>`, or effort 0 or infinite).
    /// The plant turns it into the default `input_limit` through the drive.
    pub effort: Option<f64>,
}
