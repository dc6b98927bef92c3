//! # fjm-plant
//!
//! The flexible-joint manipulator plant of the paper's eqs. (3)–(7): drives from a strict
//! side file, the 4n-state model, disturbances and faults, integrators and linearization.
//!
//! ## Equations as used
//!
//! Per movable joint `i` a link angle `q_i` and a motor angle `θm_i`, coupled by a spring
//! (all drive quantities diagonal, per joint; `r = 1/N` is the gear **reduction**):
//!
//! ```text
//! D(q) q̈ + C(q,q̇) q̇ + g(q) + Δf(x,t) = Ks (r θm − q) − b_l q̇ + d_s(t)                (3)
//! J θ̈m + (B + b_emf) θ̇m + r Ks (r θm − q) = k_u U + F_a f_a(t) + d_m(t)                (4)
//! x = [x1, x2, x3, x4] = [q, θm, q̇, θ̇m] ∈ ℝ⁴ⁿ                                          (5)
//! ẋ1 = x3,  ẋ2 = x4,
//! ẋ3 = D⁻¹(x1) (Ks(r x2 − x1) − b_l x3 − C(x1,x3) x3 − g(x1) − Δf + d_s),
//! ẋ4 = J⁻¹ (k_u U + F_a f_a + d_m − (B + b_emf) x4 − r Ks (r x2 − x1))                 (6)
//! ẋ = A x + B U + H + Φ                                                                (7)
//!
//! A = [ 0         0          I   0                  B = [0; 0; 0; J⁻¹ k_u]
//!       0         0          0   I
//!       0         0          0   0                  H = [0; 0; D⁻¹(d_s − Δf); J⁻¹(F_a f_a + d_m)]
//!       J⁻¹rKs   −J⁻¹r²Ks    0  −J⁻¹(B + b_emf) ]   Φ = [0; 0; D⁻¹(Ks(rθm − q) − b_l q̇ − C q̇ − g); 0]
//! ```
//!
//! `k_u = Rm⁻¹ Km` and `b_emf = Rm⁻¹ Km Kb` (times efficiencies) for voltage input, `k_u = 1`,
//! `b_emf = 0` for torque input (`docs/drive-file.md`). The printed A is garbled; note the
//! `r²`. Departures from the paper (docs/math.md §1): the link damping `b_l` sits in (3) only —
//! the rotary-flexible-joint example (52) also puts its reaction on the motor, we do not;
//! the rotor inertia `J` lives in (4) only and never in `D(q)`; `|U_i| ≤ input_limit_i` is
//! applied inside [`FjmModel::derivatives`].
//!
//! Φ (link acceleration) is one ABA call with the torque `Ks(rθm − q) − b_l q̇ + d_s − Δf`,
//! so the disturbance adds no extra solve. The hot calls ([`FjmModel::drift`],
//! [`FjmModel::derivatives`], [`Rk4::step`]) do not allocate.
//!
//! ```
//! use fjm_dynamics::{JointSpec, JointType, LinkInertia, ModelBuilder};
//! use fjm_plant::{Drive, FjmModel, MotorTorqueDrive, PlantWorkspace, DisturbanceInputs};
//! use nalgebra::{Matrix3, Vector3};
//! let mut b = ModelBuilder::new();
//! b.add_link("base", None).unwrap();
//! b.add_link("arm", Some(LinkInertia { mass: 1.0, com: Vector3::new(0.5, 0.0, 0.0),
//!     inertia: Matrix3::from_diagonal(&Vector3::new(1e-3, 0.02, 0.02)) })).unwrap();
//! b.add_joint(JointSpec { name: "shoulder".into(), kind: JointType::Revolute,
//!     parent: "base".into(), child: "arm".into(), origin_rotation: Matrix3::identity(),
//!     origin_position: Vector3::zeros(), axis: Vector3::y(), limits: None }).unwrap();
//! let plant = FjmModel::new(b.build().unwrap(), vec![Drive::motor_torque(MotorTorqueDrive { rotor_inertia: 2e-5, gear_ratio: 100.0, stiffness: 2000.0, motor_damping: 2e-5, link_damping: 0.05 })]).unwrap();
//! let mut ws = PlantWorkspace::new(&plant);
//! // Static equilibrium at q = 0.3: ẋ = 0.
//! let (x, u) = plant.equilibrium(&mut ws, &[0.3]);
//! let mut xdot = vec![0.0; plant.nx()];
//! plant.derivatives(&mut ws, 0.0, &x, &u, &DisturbanceInputs::NONE, &mut xdot);
//! assert!(xdot.iter().all(|v| v.abs() < 1e-9));
//! ```

#![warn(missing_docs)]

pub mod disturbance;
pub mod drive_file;
pub mod drives;
pub mod error;
pub mod fjm_model;
pub mod imex;
pub mod integrate;
pub mod linearize;
pub mod perturbation;
pub mod state;

pub use disturbance::{Channel, CustomTerm, DisturbanceInputs, Disturbances, EvalContext, Term, UserTerm};
pub use drive_file::{
    glob_match, load_drive_file, load_drive_file_report, load_drive_file_with_mimics, parse_drive_file, parse_drive_file_report,
    parse_drive_file_with_mimics, DriveError, DriveFileReport, DriveHint, LimitSource, Location, MimicFollower, Scope,
};
pub use drives::{Drive, DriveKind, Electrics, InputKind, LumpedVoltageDrive, MotorTorqueDrive};
pub use error::PlantError;
pub use fjm_model::{FjmModel, Input, PlantWorkspace};
pub use imex::{ImexTableau, SpringImex, ARK436, ARS443};
pub use integrate::{
    simulate_open_loop, simulate_open_loop_with, AdaptiveOptions, AdaptiveStats, Diverged, DormandPrince, IntegrationError, Rk4, Trajectory,
};
pub use linearize::{
    eigenvalues, linearize, linearize_exact, modal_analysis, rk4_stability_step, Eigenvalue, Linearization, LinearizeError, ModalAnalysis,
    Mode,
};
pub use perturbation::{Perturbation, Scale};
pub use state::{link_side_scale, link_side_scales, Block, StateMut, StateRef};
