//! Drives: what the plant needs of each motor + gearbox + joint spring, and the primitives
//! they were derived from (kept for display).
//!
//! The motor equation (4) as the plant uses it, per joint:
//!
//! ```text
//! J θ̈m + (B + b_emf) θ̇m + r Ks (r θm − q) = k_u U + F_a f_a + d_m
//! ```
//!
//! | field | symbol | unit |
//! |---|---|---|
//! | [`Drive::rotor_inertia`] | J | kg·m², motor side |
//! | [`Drive::motor_damping`] | B | N·m·s/rad, motor side |
//! | [`Drive::back_emf_damping`] | b_emf = Rm⁻¹ Km Kb (× efficiencies) | N·m·s/rad |
//! | [`Drive::input_gain`] | k_u = Rm⁻¹ Km (× efficiencies), 1 for torque input | N·m/V or 1 |
//! | [`Drive::reduction`] | r = 1/N | – |
//! | [`Drive::stiffness`] | Ks | N·m/rad, link side |
//! | [`Drive::link_damping`] | viscous, link side (in (3)) | N·m·s/rad |
//!
//! See `docs/drive-file.md` for the side file that produces them
//! ([`parse_drive_file`](crate::parse_drive_file)).

use serde::{Deserialize, Serialize};

/// What the input `U` of a drive is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputKind {
    /// `U` is the motor torque \[N·m\] (`k_u = 1`).
    Torque,
    /// `U` is the armature voltage \[V\].
    Voltage,
}

impl InputKind {
    /// The name used in the drive file (`"torque"`, `"voltage"`).
    pub fn as_str(self) -> &'static str {
        match self {
            InputKind::Torque => "torque",
            InputKind::Voltage => "voltage",
        }
    }

    /// Unit of `U`.
    pub fn unit(self) -> &'static str {
        match self {
            InputKind::Torque => "N·m",
            InputKind::Voltage => "V",
        }
    }
}

impl std::fmt::Display for InputKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How a drive is described.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveKind {
    /// Motor-side primitives and a gear ratio `N` (`r = 1/N`).
    Motor,
    /// Output-side equivalent quantities (`r = 1`), as Quanser documents its rotary flexible joint.
    Lumped,
}

impl DriveKind {
    /// The name used in the drive file (`"motor"`, `"lumped"`).
    pub fn as_str(self) -> &'static str {
        match self {
            DriveKind::Motor => "motor",
            DriveKind::Lumped => "lumped",
        }
    }
}

impl std::fmt::Display for DriveKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Motor electrics as read from the drive file (voltage input), kept for display.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Electrics {
    /// Torque constant `Km` \[N·m/A\].
    pub torque_constant: f64,
    /// Back-EMF constant `Kb` \[V·s/rad\].
    pub back_emf_constant: f64,
    /// Armature resistance `Rm` \[Ω\].
    pub resistance: f64,
    /// Motor efficiency `ηm` ∈ (0, 1].
    pub motor_efficiency: f64,
    /// Gear efficiency `ηg` ∈ (0, 1].
    pub gear_efficiency: f64,
}

impl Electrics {
    /// `ηm ηg Km / Rm` \[N·m/V\]: the motor-side input gain.
    pub fn gain(&self) -> f64 {
        self.motor_efficiency * self.gear_efficiency * self.torque_constant / self.resistance
    }

    /// `ηm ηg Km Kb / Rm` \[N·m·s/rad\]: the motor-side back-EMF damping.
    pub fn emf_damping(&self) -> f64 {
        self.gain() * self.back_emf_constant
    }
}

/// One flexible-joint drive: exactly what the plant uses in (3)–(4), plus the primitives it
/// was derived from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Drive {
    /// `J` \[kg·m²\]: rotor (+ gear input) inertia on the motor side; the output-side
    /// equivalent inertia for a lumped drive. Never part of `D(q)`.
    pub rotor_inertia: f64,
    /// `B` \[N·m·s/rad\]: viscous friction on the motor side.
    pub motor_damping: f64,
    /// `b_emf` \[N·m·s/rad\]: back-EMF damping (0 for torque input).
    pub back_emf_damping: f64,
    /// `k_u`: torque per unit input (1 for torque input, N·m/V for voltage input).
    pub input_gain: f64,
    /// `r = 1/N`: gear reduction (1 for a lumped drive).
    pub reduction: f64,
    /// `Ks` \[N·m/rad\]: joint spring, link side.
    pub stiffness: f64,
    /// Viscous friction on the link side \[N·m·s/rad\] (a `−b q̇` torque in (3)).
    pub link_damping: f64,
    /// `|U| ≤ input_limit` in the unit of [`Drive::input`]; `None`: no saturation.
    pub input_limit: Option<f64>,
    /// What `U` is.
    pub input: InputKind,
    /// How the drive was described (display only).
    pub kind: DriveKind,
    /// Gear ratio `N` as read: `1/r` for a motor drive, Quanser's `K_g` for a lumped drive
    /// computed from electrics, `None` otherwise (display only).
    pub gear_ratio: Option<f64>,
    /// Electrics as read, when the input gain was computed from them (display only).
    pub electrics: Option<Electrics>,
}

/// The primitives of a motor-side drive with torque input, by name
/// ([`Drive::motor_torque`]).
///
/// ```
/// use fjm_plant::{Drive, MotorTorqueDrive};
/// let d = Drive::motor_torque(MotorTorqueDrive {
///     rotor_inertia: 2e-5,
///     gear_ratio: 100.0,
///     stiffness: 2000.0,
///     motor_damping: 2e-5,
///     link_damping: 0.05,
/// });
/// assert_eq!((d.reduction, d.input_gain, d.gear_ratio), (0.01, 1.0, Some(100.0)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorTorqueDrive {
    /// `J` \[kg·m²\], motor side.
    pub rotor_inertia: f64,
    /// Gear ratio `N` (`r = 1/N`).
    pub gear_ratio: f64,
    /// `Ks` \[N·m/rad\], link side.
    pub stiffness: f64,
    /// `B` \[N·m·s/rad\], motor side.
    pub motor_damping: f64,
    /// Viscous friction on the link side \[N·m·s/rad\].
    pub link_damping: f64,
}

/// The quantities of an output-side (lumped, `r = 1`) drive with voltage input, by name
/// ([`Drive::lumped_voltage`]), as Quanser documents its rotary flexible joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LumpedVoltageDrive {
    /// Output-side equivalent inertia \[kg·m²\].
    pub inertia: f64,
    /// Output-side viscous damping \[N·m·s/rad\] (the drive's `B`).
    pub damping: f64,
    /// `Ks` \[N·m/rad\].
    pub stiffness: f64,
    /// Viscous friction on the link side \[N·m·s/rad\].
    pub link_damping: f64,
    /// Quanser's `K_g`.
    pub gear_ratio: f64,
    /// Motor electrics.
    pub electrics: Electrics,
}

impl From<MotorTorqueDrive> for Drive {
    fn from(d: MotorTorqueDrive) -> Self {
        Drive::motor_torque(d)
    }
}

impl From<LumpedVoltageDrive> for Drive {
    fn from(d: LumpedVoltageDrive) -> Self {
        Drive::lumped_voltage(d)
    }
}

impl Drive {
    /// A motor-side drive with torque input: `J`, gear ratio `N` (`r = 1/N`), `Ks`, `B` and
    /// link damping.
    pub fn motor_torque(d: MotorTorqueDrive) -> Self {
        let MotorTorqueDrive { rotor_inertia, gear_ratio, stiffness, motor_damping, link_damping } = d;
        Self {
            rotor_inertia,
            motor_damping,
            back_emf_damping: 0.0,
            input_gain: 1.0,
            reduction: 1.0 / gear_ratio,
            stiffness,
            link_damping,
            input_limit: None,
            input: InputKind::Torque,
            kind: DriveKind::Motor,
            gear_ratio: Some(gear_ratio),
            electrics: None,
        }
    }

    /// An output-side (lumped, `r = 1`) drive with voltage input and Quanser's electrics:
    /// `K1 = ηg Kg ηm Km / Rm`, `K2 = ηg Kg² ηm Km Kb / Rm`.
    pub fn lumped_voltage(d: LumpedVoltageDrive) -> Self {
        let LumpedVoltageDrive { inertia, damping, stiffness, link_damping, gear_ratio, electrics } = d;
        Self {
            rotor_inertia: inertia,
            motor_damping: damping,
            back_emf_damping: electrics.emf_damping() * gear_ratio * gear_ratio,
            input_gain: electrics.gain() * gear_ratio,
            reduction: 1.0,
            stiffness,
            link_damping,
            input_limit: None,
            input: InputKind::Voltage,
            kind: DriveKind::Lumped,
            gear_ratio: Some(gear_ratio),
            electrics: Some(electrics),
        }
    }

    /// The same drive with `|U| ≤ limit`.
    pub fn with_input_limit(mut self, limit: f64) -> Self {
        self.input_limit = Some(limit);
        self
    }

    /// Total motor-side viscous coefficient `B + b_emf`.
    pub fn total_motor_damping(&self) -> f64 {
        self.motor_damping + self.back_emf_damping
    }

    /// Rotor inertia reflected to the link side, `N² J = J / r²` (for comparisons with a
    /// rigid robot; the plant never adds it to `D(q)`).
    pub fn reflected_inertia(&self) -> f64 {
        self.rotor_inertia / (self.reduction * self.reduction)
    }

    /// Checks the values the plant relies on: `J, r, Ks, k_u > 0`, dampings `≥ 0`, a limit
    /// `> 0`, everything finite. Returns the offending field and value.
    pub fn check(&self) -> Result<(), (&'static str, f64)> {
        let positive = [
            ("rotor_inertia", self.rotor_inertia),
            ("reduction", self.reduction),
            ("stiffness", self.stiffness),
            ("input_gain", self.input_gain),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((name, v));
            }
        }
        let non_negative =
            [("motor_damping", self.motor_damping), ("back_emf_damping", self.back_emf_damping), ("link_damping", self.link_damping)];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err((name, v));
            }
        }
        if let Some(l) = self.input_limit {
            if !(l.is_finite() && l > 0.0) {
                return Err(("input_limit", l));
            }
        }
        Ok(())
    }
}
