//! Records the git commit fjm is built from (`FJM_COMMIT`, shown in `report.html`): the
//! environment's `FJM_COMMIT` if set, else `git rev-parse HEAD`, else `unknown`. (Local
//! changes not yet committed are not flagged: the commit is the one they sit on.)

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=FJM_COMMIT");
    let commit = std::env::var("FJM_COMMIT").ok().filter(|c| !c.is_empty()).or_else(|| {
        let head = git(&["rev-parse", "HEAD"])?;
        // Rebuild when HEAD moves (the files git itself reads to answer).
        if let Some(path) = git(&["rev-parse", "--git-path", "HEAD"]) {
            println!("cargo:rerun-if-changed={path}");
        }
        if let Some(refname) = git(&["symbolic-ref", "-q", "HEAD"]) {
            if let Some(path) = git(&["rev-parse", "--git-path", &refname]) {
                println!("cargo:rerun-if-changed={path}");
            }
        }
        Some(head)
    });
    println!("cargo:rustc-env=FJM_COMMIT={}", commit.unwrap_or_else(|| "unknown".into()));
}
