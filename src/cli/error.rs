//! [`CliError`]: how every command ends in failure (a one-line message and an exit code).

/// An error that ends a command: a one-line message and an exit code.
#[derive(Debug)]
pub struct CliError {
    /// One line, naming the culprit.
    pub message: String,
    /// 2 for bad input, 1 for a failed run.
    pub code: u8,
}

impl CliError {
    /// Bad input (exit code 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self { message: message.into(), code: 2 }
    }
    /// A run that failed after it started (exit code 1).
    pub fn failed(message: impl Into<String>) -> Self {
        Self { message: message.into(), code: 1 }
    }
    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        self.code
    }
}

impl std::error::Error for CliError {}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // One line: newlines in nested messages are folded.
        write!(f, "{}", self.message.replace('\n', " "))
    }
}
