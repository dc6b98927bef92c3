//! Your own `fjm` binary with your own kinds: `[controller] kind = "my_smc"` and
//! `[reference] kind = "smooth_step"` (both in `common/my_smc.rs`), read strictly into your
//! configuration types, in `run`, `compare` and `sweep` — a [`fjm_sim::Registry`] value
//! passed to [`fjm::main_with`], no global state.
//!
//! ```text
//! cargo run --example custom_kind -- run my_scenario.toml      # your binary, fjm's commands
//! cargo run --example custom_kind -- sweep my_scenario.toml --param controller.my_gain=0,0.5,1
//! cargo run --example custom_kind                              # the self-check below
//! ```
//!
//! Without arguments it checks itself (out/example-custom-kind): a run of a `my_smc` +
//! `smooth_step` scenario writes fjm's outputs; an unknown key in the `my_smc` table is
//! refused with the key and its line; a gain out of its range is refused naming it;
//! `sweep --param controller.my_gain=0,0.5,1` gives one row per value.

#[path = "common/my_smc.rs"]
mod my_smc;

use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fjm_sim::Registry;
use my_smc::{MySmcConfig, SmoothStepConfig};

/// The kinds this program adds.
fn registry() -> Result<Registry, fjm_sim::RegistryError> {
    Registry::new().with_controller::<MySmcConfig>("my_smc")?.with_reference::<SmoothStepConfig>("smooth_step")
}

/// A scenario with both kinds; `extra` is appended to the `[controller]` table (as line 19).
fn scenario_text(extra: &str) -> String {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/planar2");
    format!(
        r#"name = "my_smc_step"
[robot]
urdf = "{urdf}"
drives = "{drives}"

[reference]
kind = "smooth_step"
start = [0.0, 0.0]
step = [0.5, -0.3]
rise = 1.0

[timing]
duration = 3.0
control_rate = 10000.0

[controller]
kind = "my_smc"
my_gain = 0.5
{extra}"#,
        urdf = robots.join("planar2.urdf").display(),
        drives = robots.join("planar2.drives.toml").display(),
    )
}

fn run(args: &[&str]) -> Result<(), fjm::CliError> {
    let registry = registry().expect("the kinds register");
    fjm::run_with(registry, std::iter::once("my-fjm").chain(args.iter().copied()))
}

fn self_check() -> Result<(), Box<dyn Error>> {
    let out = PathBuf::from("out/example-custom-kind");
    std::fs::create_dir_all(&out)?;
    let path = out.join("my_smc_step.toml");
    std::fs::write(&path, scenario_text(""))?;
    let p = path.to_str().ok_or("path")?;

    // fjm run: the outputs of any run, the summary naming the kinds.
    let run_dir = out.join("run");
    run(&["run", p, "--out", run_dir.to_str().ok_or("path")?, "--quiet"])?;
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json"))?)?;
    assert_eq!(summary["status"], "ok", "{summary}");
    assert_eq!(summary["controller"], "my_smc");
    assert_eq!(summary["scenario"]["controller"]["my_gain"], 0.5);
    assert_eq!(summary["scenario"]["reference"]["kind"], "smooth_step");
    for f in ["trajectory.csv", "errors.png", "sliding.png", "report.html"] {
        assert!(run_dir.join(f).is_file(), "{f} missing");
    }
    println!("run: ok, link RMS after the transient {} rad", summary["metrics"]["link_error"]["rms_after_transient"]);

    // An unknown key: refused with the key and its line (line 19, after `my_gain`).
    let bad = out.join("bad_key.toml");
    std::fs::write(&bad, scenario_text("my_gian = 1.0\n"))?;
    let e = run(&["run", bad.to_str().ok_or("path")?, "--out", out.join("bad").to_str().ok_or("path")?]).unwrap_err();
    assert_eq!(e.code, 2, "{e}");
    assert!(e.message.contains("unknown key `controller.my_gian`") && e.message.contains("line 19"), "{e}");
    assert!(e.message.contains("did you mean `my_gain`"), "{e}");
    println!("unknown key: {e}");
    // A value out of its range (the config's validate): refused naming the key, before any run.
    std::fs::write(&bad, scenario_text("boundary = -1.0\n"))?;
    let e = run(&["run", bad.to_str().ok_or("path")?, "--out", out.join("bad").to_str().ok_or("path")?]).unwrap_err();
    assert!(e.message.contains("`controller.boundary`: must be > 0") && e.message.contains("line 19"), "{e}");
    println!("out of range: {e}");

    // fjm sweep over the user's gain: one row per value.
    let sweep_dir = out.join("sweep");
    run(&["sweep", p, "--param", "controller.my_gain=0,0.5,1", "--out", sweep_dir.to_str().ok_or("path")?, "--quiet"])?;
    let csv = std::fs::read_to_string(sweep_dir.join("sweep.csv"))?;
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().ok_or("empty sweep.csv")?.split(',').collect();
    let (col, status) = (
        head.iter().position(|h| *h == "controller.my_gain").ok_or("no controller.my_gain column")?,
        head.iter().position(|h| *h == "status").ok_or("no status column")?,
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    for (row, want) in rows.iter().zip(["0", "0.5", "1"]) {
        assert_eq!(row[col].parse::<f64>()?, want.parse::<f64>()?, "{csv}");
        assert_eq!(row[status], "ok", "{csv}");
    }
    println!("sweep: {} rows, one per value of controller.my_gain → {}", rows.len(), sweep_dir.display());
    Ok(())
}

fn main() -> ExitCode {
    if std::env::args().len() > 1 {
        return match registry() {
            Ok(r) => fjm::main_with(r),
            Err(e) => {
                eprintln!("my-fjm: {e}");
                ExitCode::from(2)
            }
        };
    }
    match self_check() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("custom_kind: {e}");
            ExitCode::FAILURE
        }
    }
}
