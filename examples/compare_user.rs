//! Your controller beside RAFSMC and the baselines on one shipped scenario: `fjm compare`'s
//! table, compare.csv, compare.json, the overlaid plots and report.html, with `my_smc`
//! (`common/my_smc.rs`) registered as a kind ([`fjm_sim::Registry`]) and named in
//! `--controllers` like any built-in controller.
//!
//! ```text
//! cargo run --example compare_user [-- OUT_DIR]          # default out/example-compare-user
//! ```
//!
//! Its gains come from the scenario's `[controllers.my_smc]` table when it has one (as for
//! the built-in names), else from `MySmcConfig::default()`. It checks its own result: one
//! row per controller, all `ok`, and the overlay plots written.

#[path = "common/my_smc.rs"]
mod my_smc;

use std::error::Error;
use std::path::{Path, PathBuf};

use fjm_sim::Registry;
use my_smc::MySmcConfig;

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args().nth(1).map_or_else(|| PathBuf::from("out/example-compare-user"), PathBuf::from);
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/planar2_tracking.toml");
    let registry = Registry::new().with_controller::<MySmcConfig>("my_smc")?;
    let controllers = "my_smc,rafsmc,bl_smc,pd,composite";
    let args = ["fjm", "compare", scenario.to_str().ok_or("path")?, "--controllers", controllers, "--out", out.to_str().ok_or("path")?];
    fjm::run_with(registry, args)?;

    let csv = std::fs::read_to_string(out.join("compare.csv"))?;
    let names: Vec<&str> = csv.lines().skip(1).filter_map(|l| l.split(',').next()).collect();
    assert_eq!(names, controllers.split(',').collect::<Vec<_>>(), "{csv}");
    assert!(csv.lines().skip(1).all(|l| l.split(',').nth(1) == Some("ok")), "{csv}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("compare.json"))?)?;
    assert_eq!(json["runs"][0]["controller"], "my_smc");
    assert_eq!(json["runs"][0]["gains"], "defaults");
    for f in ["compare_errors.png", "compare_input.png", "report.html", "my_smc/summary.json", "my_smc/trajectory.csv"] {
        assert!(out.join(f).is_file(), "{f} missing in {}", out.display());
    }
    println!("compare: {} controllers in one table → {}", names.len(), out.display());
    Ok(())
}
