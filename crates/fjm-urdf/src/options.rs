//! The loader's opt-ins: [`LoadOptions`] (mimic joints, inertia filling, inertia repair).

use std::fmt;

use fjm_dynamics::LinkInertia;

use crate::robot::LinkCollision;

/// What a `<mimic>` on a movable joint does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MimicMode {
    /// The joint follows its leader (one degree of freedom for the group; the default).
    #[default]
    Follow,
    /// The joint stays an independent degree of freedom; a warning per joint says the
    /// constraint is not enforced (Pinocchio's default parser).
    Independent,
}

impl std::str::FromStr for MimicMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "follow" => Ok(MimicMode::Follow),
            "independent" => Ok(MimicMode::Independent),
            other => Err(format!("unknown mimic mode `{other}` (expected \"follow\" or \"independent\")")),
        }
    }
}

/// Opt-ins of the loader (all off by default: the strict behaviour of [`parse_urdf`](crate::parse_urdf)).
#[derive(Clone, Copy, Default)]
pub struct LoadOptions<'a> {
    /// Whether mimic joints follow their leader (default) or stay independent.
    pub mimic: MimicMode,
    /// Mass properties for links without `<inertial>` (see [`parse_urdf_filling_inertia`](crate::parse_urdf_filling_inertia)).
    pub fill: Option<InertiaFill<'a>>,
    /// Replace every inertia tensor the model builder would refuse (not positive definite,
    /// triangle inequality violated) by the nearest physically consistent one
    /// ([`repair_inertia`](crate::repair_inertia)); each change is listed in [`Robot::repaired_inertia`](crate::Robot::repaired_inertia) and as a
    /// warning naming the link, with the old and new principal moments.
    pub repair_inertia: bool,
}

impl fmt::Debug for LoadOptions<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LoadOptions")
            .field("mimic", &self.mimic)
            .field("fill", &self.fill.is_some())
            .field("repair_inertia", &self.repair_inertia)
            .finish()
    }
}

/// Mass properties for a link without `<inertial>`, from its name and its `<collision>`
/// elements; `None` leaves the link massless.
pub type InertiaFill<'a> = &'a dyn Fn(&str, &[LinkCollision]) -> Option<LinkInertia>;
