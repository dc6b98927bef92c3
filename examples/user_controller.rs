//! Run a shipped scenario with a controller of your own and get exactly `fjm run`'s outputs
//! (trajectory.csv, summary.json with the metrics, the plots, report.html):
//! [`fjm_sim::execute_with`] builds the scenario (plant, reference, initial state, clock)
//! and hands your closure the design context (nominal model, reference at t = 0, control
//! period) to make the controller.
//!
//! ```text
//! cargo run --example user_controller [-- OUT_DIR]      # default out/example-user-controller
//! ```
//!
//! It checks its own result: the controller of `common/my_smc.rs` with `my_gain = 0` is the
//! built-in PD written from scratch, so its run must equal `kind = "pd"` to 1e-12.

#[path = "common/my_smc.rs"]
mod my_smc;

use std::error::Error;
use std::path::{Path, PathBuf};

use fjm_control::{ControllerSpec, PdConfig};
use fjm_sim::{execute, execute_with, ExecuteOptions, LoadedScenario};
use my_smc::{MySmc, MySmcConfig};

/// A CSV's header and its rows of numbers.
type Table = (Vec<String>, Vec<Vec<f64>>);

/// The header and numbers of a trajectory.csv.
fn read_csv(path: &Path) -> Result<Table, Box<dyn Error>> {
    let text = std::fs::read_to_string(path)?;
    let mut lines = text.lines();
    let head = lines.next().ok_or("empty CSV")?.split(',').map(str::to_string).collect();
    let rows =
        lines.map(|l| l.split(',').map(|v| v.parse::<f64>().map_err(Into::into)).collect()).collect::<Result<_, Box<dyn Error>>>()?;
    Ok((head, rows))
}

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args().nth(1).map_or_else(|| PathBuf::from("out/example-user-controller"), PathBuf::from);
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/planar2_tracking.toml");
    let loaded = LoadedScenario::from_path(&scenario)?;

    // Your controller in fjm's loop, with fjm's outputs.
    let cfg = MySmcConfig { my_gain: 0.0, ..MySmcConfig::default() };
    let opts = ExecuteOptions { out_dir: out.join("my_smc"), ..Default::default() };
    let mine = execute_with(&loaded, |ctx| Ok(Box::new(MySmc::new(&cfg, ctx.nominal, ctx.q_design))), &opts)?;
    for f in &mine.files {
        assert!(f.is_file(), "{} was not written", f.display());
    }
    for f in ["trajectory.csv", "summary.json", "errors.png", "input.png", "sliding.png", "report.html"] {
        assert!(mine.files.contains(&opts.out_dir.join(f)), "{f} missing from {:?}", mine.files);
    }
    let m = &mine.summary.metrics;
    println!(
        "my_smc on {}: link RMS after the transient {:.3e} rad, input RMS {:.3e}, reaching time of s {:?} s → {}",
        loaded.scenario.name,
        m.value("link_rms_after_transient").unwrap_or(f64::NAN),
        m.value("input_rms").unwrap_or(f64::NAN),
        m.value("reaching_time"),
        opts.out_dir.display()
    );

    // The built-in PD with the same gains: the same run, sample for sample.
    let mut sc = loaded.scenario.clone();
    sc.controller =
        ControllerSpec::Pd(PdConfig { bandwidth_factor: cfg.bandwidth_factor, damping_ratio: cfg.damping_ratio, feedforward: true });
    let pd_dir = out.join("pd");
    execute(
        &loaded.with_scenario(sc),
        &ExecuteOptions { out_dir: pd_dir.clone(), plots: Some(false), report: Some(false), ..Default::default() },
    )?;
    let (head_mine, rows_mine) = read_csv(&opts.out_dir.join("trajectory.csv"))?;
    let (head_pd, rows_pd) = read_csv(&pd_dir.join("trajectory.csv"))?;
    assert_eq!(rows_mine.len(), rows_pd.len(), "sample counts differ");
    let mut worst = 0.0f64;
    for (a, b) in rows_mine.iter().zip(&rows_pd) {
        // The columns of the plant's signals (t, x, x_des, u) are common; my_smc adds s_i.
        for (name, va) in head_mine.iter().zip(a) {
            if let Some(j) = head_pd.iter().position(|h| h == name) {
                worst = worst.max((va - b[j]).abs());
            }
        }
    }
    assert!(worst <= 1e-12, "my_smc (my_gain = 0) differs from the built-in PD by {worst:e}");
    println!("my_smc with my_gain = 0 equals the built-in pd: max |difference| {worst:e} over {} samples", rows_pd.len());
    Ok(())
}
