//! Subcommands of the `fjm` binary, one file each.

pub mod analyze;
pub mod bench;
pub mod bench_rounds;
pub mod bench_scenario;
pub mod check;
pub mod common;
pub mod compare;
pub mod dynamics;
pub mod merge;
pub mod numbers;
pub mod plant;
pub mod robot;
pub mod run;
pub mod sweep;

pub use numbers::abbreviate;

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

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // One line: newlines in nested messages are folded.
        write!(f, "{}", self.message.replace('\n', " "))
    }
}

/// Parses a comma-separated list of numbers (each under [`numbers::problem`]'s rule), naming the option in the error.
pub fn parse_vector(option: &str, s: &str) -> Result<Vec<f64>, CliError> {
    s.split(',')
        .map(|t| t.trim())
        .enumerate()
        .map(|(k, t)| {
            if t.is_empty() {
                return Err(CliError::input(format!("{option}: value {} is empty", k + 1)));
            }
            match t.parse::<f64>() {
                Ok(v) => match numbers::problem(v) {
                    None => Ok(v),
                    Some(why) => Err(CliError::input(format!("{option}: value {} (`{}`) {why}", k + 1, abbreviate(t)))),
                },
                Err(_) => Err(CliError::input(format!("{option}: value {} (`{}`) is not a number", k + 1, abbreviate(t)))),
            }
        })
        .collect()
}

/// Checks a vector's length against the number of joints.
pub fn expect_len(option: &str, v: &[f64], n: usize) -> Result<(), CliError> {
    if v.len() != n {
        return Err(CliError::input(format!("{option}: expected {n} values (one per degree of freedom), got {}", v.len())));
    }
    Ok(())
}
