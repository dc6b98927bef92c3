//! # fjm — flexible-joint manipulators
//!
//! The facade crate: re-exports every layer, and holds the `fjm` command-line tool as a
//! library ([`cli`]).
//!
//! | crate | layer |
//! |---|---|
//! | [`dynamics`] | rigid-body dynamics (RNEA, CRBA, ABA, C, g) |
//! | [`urdf`] | URDF loading with strict validation |
//! | [`plant`] | the 4n-state flexible-joint plant |
//! | [`control`] | RAFSMC and baselines |
//! | [`sim`] | scenarios, closed-loop runs, metrics, results |
//! | [`collision`] | collision geometry (parry3d): self-collision, obstacles, clearance, inertia from geometry |
//!
//! A program that adds its own controller and reference kinds (docs/extending.md) runs
//! fjm's commands with them: [`main_with`] is `fjm`'s `main` with a
//! [`Registry`](fjm_sim::Registry) of those kinds, so the program's own binary accepts
//! `[controller] kind = "my_smc"` in `run`, `compare` and `sweep` exactly as `fjm` accepts
//! the built-in kinds; [`run_with`] runs one command line and returns its result.
//!
//! ```no_run
//! fn main() -> std::process::ExitCode {
//!     let registry = fjm::sim::Registry::new(); // .with_controller::<MyConfig>("my_smc")?
//!     fjm::main_with(registry)
//! }
//! ```

#![warn(missing_docs)]

pub mod cli;

pub use cli::{main_with, run_with, CliError};
pub use fjm_collision as collision;
pub use fjm_control as control;
pub use fjm_dynamics as dynamics;
pub use fjm_plant as plant;
pub use fjm_sim as sim;
pub use fjm_urdf as urdf;
