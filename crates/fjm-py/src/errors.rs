//! The exception hierarchy: `fjm.Error` and one subclass per kind of failure.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::PyErr;

create_exception!(fjm, Error, PyException, "Base class of every fjm error.");
create_exception!(fjm, UrdfError, Error, "A URDF that does not load (the message names the element and line).");
create_exception!(fjm, DriveFileError, Error, "A drive side file that does not load or does not fit the robot.");
create_exception!(fjm, ScenarioError, Error, "A scenario that cannot be run (the message names the key).");
create_exception!(fjm, PrecheckError, ScenarioError, "The pre-run sampled-data check refused the design (`force=True` runs it anyway).");
create_exception!(fjm, ControllerError, Error, "A controller spec that does not parse or cannot be built.");
create_exception!(fjm, DivergedError, Error, "A run that diverged; `.result` holds the samples computed up to then.");

/// One line, as the CLI prints it (nested messages may contain newlines).
pub fn line(e: impl std::fmt::Display) -> String {
    e.to_string().replace('\n', " ")
}

/// A `ValueError` for input of the wrong shape or value.
pub fn value(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}
