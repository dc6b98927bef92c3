//! `fjm analyze ROBOT.urdf --drives FILE [--q Q] [--json]`: linearization of the FJM at the
//! static equilibrium holding the links at `q` (default 0): eigenvalues, natural frequencies,
//! damping ratios and a recommended fixed RK4 step.

use std::path::PathBuf;

use clap::Args;
use fjm_plant::{linearize, PlantWorkspace};

use super::robot::load_fjm;
use super::{expect_len, parse_vector, CliError};

/// Arguments of `fjm analyze`.
#[derive(Args, Debug, Clone)]
pub struct AnalyzeArgs {
    /// The robot description.
    pub urdf: PathBuf,
    /// The drive side file.
    #[arg(long)]
    pub drives: PathBuf,
    /// Link configuration, n comma-separated values (default zeros).
    #[arg(long, allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Also design the RAFSMC sliding surface at q (zero-dynamics poles at κ times each
    /// joint's frequency) and report C and the coupled zero dynamics.
    #[arg(long)]
    pub surface: bool,
    /// κ of the surface design (default 2.5, as the RAFSMC default).
    #[arg(long, default_value_t = 2.5, allow_hyphen_values = true)]
    pub kappa: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Replace physically impossible inertia tensors by the nearest consistent ones (a warning per link).
    #[arg(long = "repair-inertia")]
    pub repair_inertia: bool,
}

/// The designed surface and the linear analysis of the smooth part of the loop.
fn surface_report(model: &fjm_plant::FjmModel, q: &[f64], kappa: f64) -> Result<serde_json::Value, CliError> {
    use fjm_control::{design_surface, Rafsmc, RafsmcConfig, SurfaceSpec};
    let spec = SurfaceSpec::Scaled { kappa };
    let design = design_surface(&spec, model, q).map_err(|e| CliError::input(format!("--kappa: {e}")))?;
    let ctrl = Rafsmc::new(RafsmcConfig { surface: spec, ..RafsmcConfig::default() }, model.clone(), q)
        .map_err(|e| CliError::input(e.to_string()))?;
    let rep = ctrl.smooth_loop_report(q).map_err(|e| CliError::failed(e.to_string()))?;
    let eig = |v: &[nalgebra::Complex<f64>]| v.iter().map(|l| serde_json::json!({ "re": l.re, "im": l.im })).collect::<Vec<_>>();
    Ok(serde_json::json!({
        "kappa": kappa,
        "joint_frequency": design.joint_frequency,
        "c1": design.c[0], "c2": design.c[1], "c3": design.c[2], "c4": design.c[3],
        "zero_dynamics": eig(&rep.zero_dynamics),
        "closed_loop": eig(&rep.closed_loop),
        "closed_loop_stable": rep.stable,
    }))
}

/// Runs `fjm analyze`.
pub fn run(args: &AnalyzeArgs) -> Result<(), CliError> {
    let (_, model) = load_fjm(&args.urdf, &args.drives, args.repair_inertia)?;
    let n = model.n();
    let q = match &args.q {
        Some(s) => {
            let q = parse_vector("--q", s)?;
            expect_len("--q", &q, n)?;
            q
        }
        None => vec![0.0; n],
    };
    let mut ws = PlantWorkspace::new(&model);
    let (x_eq, u_eq) = model.equilibrium(&mut ws, &q);
    let lin = linearize(&model, &x_eq, &u_eq);
    let modes = lin.modes().map_err(|e| CliError::failed(format!("modal analysis failed: {e}")))?;
    let surface = if args.surface { Some(surface_report(&model, &q, args.kappa)?) } else { None };
    if args.json {
        let m: Vec<_> = modes
            .modes
            .iter()
            .map(|m| serde_json::json!({ "re": m.eigenvalue.re, "im": m.eigenvalue.im, "natural_frequency": m.natural_frequency, "damping_ratio": m.damping_ratio, "oscillatory": m.oscillatory }))
            .collect();
        let out = serde_json::json!({
            "joint_names": model.joint_names(),
            "q": q,
            "x_equilibrium": x_eq,
            "u_equilibrium": u_eq,
            "modes": m,
            "max_abs_eigenvalue": modes.max_abs,
            "rk4_stability_limit": modes.rk4_stability_limit,
            "recommended_rk4_step": modes.recommended_rk4_step,
            "surface": surface,
        });
        println!("{out}");
        return Ok(());
    }
    println!("linearization at the static equilibrium q = {q:?}");
    println!("equilibrium input U* = {u_eq:?}");
    println!("{:>4} {:>14} {:>14} {:>14} {:>10}", "mode", "Re λ [1/s]", "Im λ [rad/s]", "ω_n [rad/s]", "ζ");
    for (k, m) in modes.modes.iter().enumerate() {
        let zeta = m.damping_ratio.map_or("-".to_string(), |z| format!("{z:.4}"));
        println!("{:>4} {:>14.6e} {:>14.6e} {:>14.6e} {:>10}", k, m.eigenvalue.re, m.eigenvalue.im, m.natural_frequency, zeta);
    }
    println!(
        "max |λ| = {:.6e} 1/s; RK4 stability limit {:.3e} s; recommended fixed step {:.3e} s",
        modes.max_abs, modes.rk4_stability_limit, modes.recommended_rk4_step
    );
    if let Some(sf) = &surface {
        println!("RAFSMC surface (κ = {}): s_i = c1 e_q + c2 r e_θm + c3 ė_q + c4 r ė_θm", args.kappa);
        for (i, name) in model.joint_names().iter().enumerate() {
            let c = |k: &str| sf[k][i].as_f64().unwrap_or(f64::NAN);
            let w = sf["joint_frequency"][i].as_f64().unwrap_or(f64::NAN);
            println!("  {name:<20} ω = {w:>10.4} rad/s  c = [{:.6e}, {:.6e}, {:.6e}, {:.6e}]", c("c1"), c("c2"), c("c3"), c("c4"));
        }
        let zd: Vec<String> = sf["zero_dynamics"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|l| format!("{:.4}{:+.4}j", l["re"].as_f64().unwrap_or(f64::NAN), l["im"].as_f64().unwrap_or(f64::NAN)))
            .collect();
        println!("  coupled zero dynamics: {}", zd.join(", "));
        println!("  smooth closed loop stable: {}", sf["closed_loop_stable"]);
    }
    Ok(())
}
