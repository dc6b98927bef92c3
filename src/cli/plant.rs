//! `fjm plant ROBOT.urdf --drives FILE --x X --u U [--t T] --json`: the FJM right-hand side
//! ẋ = f(x, U, t) at one state (no disturbances), x = [q, θm, q̇, θ̇m] (4n), U (n).

use std::path::PathBuf;

use clap::Args;
use fjm_plant::{DisturbanceInputs, PlantWorkspace};

use super::error::CliError;
use super::numbers::{expect_len, parse_vector};
use super::robot::load_fjm;

/// Arguments of `fjm plant`.
#[derive(Args, Debug, Clone)]
pub struct PlantArgs {
    /// The robot description.
    pub urdf: PathBuf,
    /// The drive side file.
    #[arg(long)]
    pub drives: PathBuf,
    /// The state, 4n comma-separated values in the order [q, θm, q̇, θ̇m].
    #[arg(long, allow_hyphen_values = true)]
    pub x: String,
    /// The input, n comma-separated values (V or N·m as the drives say).
    #[arg(long, allow_hyphen_values = true)]
    pub u: String,
    /// Time (s); only disturbances depend on it, and there are none here.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = super::numbers::time)]
    pub t: f64,
    /// Print JSON (`xdot`, `joint_names`) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Replace physically impossible inertia tensors by the nearest consistent ones (a warning per link).
    #[arg(long = "repair-inertia")]
    pub repair_inertia: bool,
    /// Mimic joints: `follow` their leader (default; one degree of freedom per group) or stay `independent`.
    #[arg(long, value_name = "MODE", default_value = "follow")]
    pub mimic: fjm_urdf::MimicMode,
}

/// Runs `fjm plant`.
pub fn run(args: &PlantArgs) -> Result<(), CliError> {
    let (_, model) = load_fjm(&args.urdf, &args.drives, args.repair_inertia, args.mimic)?;
    let n = model.n();
    let x = parse_vector("--x", &args.x)?;
    expect_len("--x", &x, 4 * n)
        .map_err(|_| CliError::input(format!("--x: expected 4n = {} values [q, θm, q̇, θ̇m], got {}", 4 * n, x.len())))?;
    let u = parse_vector("--u", &args.u)?;
    expect_len("--u", &u, n)?;
    if let Some(bad) = x.iter().chain(&u).find(|v| !v.is_finite()) {
        return Err(CliError::input(format!("non-finite value {bad} in --x or --u")));
    }
    let mut ws = PlantWorkspace::new(&model);
    let mut xdot = vec![0.0; 4 * n];
    model.derivatives(&mut ws, args.t, &x, &u, &DisturbanceInputs::NONE, &mut xdot);
    if args.json {
        let out = serde_json::json!({ "xdot": xdot, "joint_names": model.joint_names() });
        outln!("{out}");
    } else {
        outln!("{:<24} {:>16} {:>16} {:>16} {:>16}", "joint", "dq/dt", "dθm/dt", "d²q/dt²", "d²θm/dt²");
        let xd = fjm_plant::StateRef::split(&xdot, n);
        for (i, name) in model.joint_names().iter().enumerate() {
            outln!("{:<24} {:>16.9e} {:>16.9e} {:>16.9e} {:>16.9e}", name, xd.q[i], xd.theta[i], xd.qd[i], xd.thetad[i]);
        }
    }
    Ok(())
}
