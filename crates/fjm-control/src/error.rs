//! Errors raised when a controller is built.

/// Why a controller cannot be built. Validated once, at construction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain or option is out of its valid range.
    #[error("{name}: {reason}")]
    InvalidParameter {
        /// Parameter path, e.g. `gamma`.
        name: String,
        /// What was expected and what was found.
        reason: String,
    },
    /// A vector or matrix has the wrong size.
    #[error("{what}: expected {expected} values, got {got}")]
    Dimension {
        /// What.
        what: String,
        /// Expected length.
        expected: usize,
        /// Found length.
        got: usize,
    },
    /// `C T B` is not invertible.
    #[error("the input matrix of the sliding variable, CB, is singular (smallest singular value {sigma_min:e}): check C4 and the drives' input gains")]
    SingularCb {
        /// Its smallest singular value.
        sigma_min: f64,
    },
    /// Unknown controller name.
    #[error("unknown controller `{name}` (known: {})", crate::kind::preset_names().join(", "))]
    UnknownController {
        /// The name given.
        name: String,
    },
}
