//! The `fjm` command-line tool. Every subcommand lives in `src/cli/<name>.rs`; the
//! dispatcher is [`fjm::main_with`] (here with the built-in kinds only).
//!
//! Exit codes: 0 success, 1 a run failed (e.g. diverged; results so far are kept),
//! 2 bad input (a one-line error on stderr naming the culprit).

use std::process::ExitCode;

fn main() -> ExitCode {
    fjm::main_with(fjm_sim::Registry::new())
}
