//! Helpers for the end-to-end tests of the `fjm` binary (the root package's `tests/`).
//!
//! The binary is the one Cargo builds for the test binary's own package: integration tests
//! live in `target/<profile>/deps/`, the binary one directory up (`target/<profile>/fjm`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `fjm` binary next to the running test binary.
pub fn bin() -> PathBuf {
    let exe = std::env::current_exe().expect("path of the test binary");
    let dir = exe.parent().and_then(Path::parent).expect("test binaries live in target/<profile>/deps");
    let bin = dir.join(format!("fjm{}", std::env::consts::EXE_SUFFIX));
    assert!(bin.is_file(), "no fjm binary at {} (run the test through `cargo test` of the fjm package)", bin.display());
    bin
}

/// Runs `fjm args…` in the current directory (with `RUST_BACKTRACE=1`, so a panic shows).
pub fn fjm(args: &[&str]) -> Output {
    Command::new(bin()).args(args).env("RUST_BACKTRACE", "1").output().expect("run fjm")
}

/// Runs `fjm args…` in `dir`.
pub fn fjm_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(bin()).args(args).current_dir(dir).env("RUST_BACKTRACE", "1").output().expect("run fjm")
}

/// Its standard output, lossily decoded.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Its standard error, lossily decoded.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The bad-input contract: exit code 2, exactly one line on stderr containing every needle,
/// no panic or backtrace, nothing on stdout. Returns that line.
pub fn assert_bad_input(o: &Output, needles: &[&str]) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code 2 expected; stderr: {err}");
    assert_eq!(err.lines().count(), 1, "exactly one stderr line expected, got: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr `{err}` does not contain `{n}`");
    }
    assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err}");
    assert!(o.stdout.is_empty(), "nothing on stdout on bad input, got: {}", stdout(o));
    err.trim_end().to_string()
}

/// A fresh, empty scratch directory unique to this test process and `name`.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fjm-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// Writes `text` to the file `name` in this test process's shared scratch directory (created
/// on first use, never emptied while the process runs) and returns its path.
pub fn scratch_file(name: &str, text: impl AsRef<[u8]>) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fjm-test-{}-files", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write scratch file");
    p
}

/// `p` as a string argument.
pub fn arg(p: &Path) -> String {
    p.display().to_string()
}
