//! Test support for fjm's test suites: one counting allocator, the test robots, helpers for the
//! end-to-end CLI tests, the short fixture scenario and the committed vendor fixtures.
//!
//! A dev-dependency only (`publish = false`). Modules:
//!
//! - [`alloc`]: [`counting_allocator!`] declares a counting `#[global_allocator]` in a test
//!   binary; [`alloc::allocations`] and [`alloc::measure`] count what a closure allocates on
//!   the calling thread (and refuse to answer when the allocator is not installed).
//! - [`models`] (features `dynamics`, `plant`): planar2 and the rotflex link built in code from
//!   the numbers of `robots/planar2/README.md` and `robots/rotflex/README.md`, with scaled
//!   variants; a test of this crate checks them against the shipped URDF and drive files.
//! - [`checks`] (feature `dynamics`): properties any loaded model must have (D symmetric
//!   positive definite, RNEA = D a + bias, ABA inverting RNEA).
//! - [`cli`]: run the `fjm` binary of the package under test, read its output, assert the
//!   "bad input" contract (exit 2, one line on stderr, no panic); scratch directories.
//! - [`scenario`]: the short planar2 scenario text the loaders and the CLI are tested with.
//! - [`fixtures`]: paths into the repository: `robots/`, `tests/fixtures/` and the committed
//!   example-robot-data subset.
//! - [`tol`]: tolerances with one stated origin (multiples of the machine epsilon, scaled to
//!   the size of the quantity).
#![warn(missing_docs)]

pub mod alloc;
#[cfg(feature = "dynamics")]
pub mod checks;
pub mod cli;
pub mod fixtures;
#[cfg(feature = "dynamics")]
pub mod models;
pub mod scenario;
pub mod tol;
