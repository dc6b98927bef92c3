//! `fjm analyze ROBOT.urdf --drives FILE [--q Q] [--json]`: linearization of the FJM at the
//! static equilibrium holding the links at `q` (default 0): eigenvalues, natural frequencies,
//! damping ratios and a recommended fixed RK4 step (an open-loop plant figure); with
//! `--surface` the RAFSMC surface design, with `--control-rate HZ` also the sampled-data check.

use std::path::PathBuf;

use clap::Args;
use fjm_plant::{linearize, PlantWorkspace};

use super::error::CliError;
use super::numbers::{expect_len, parse_vector};
use super::robot::load_fjm;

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
    /// joint's frequency, limited to pole_limit / Ts with --control-rate) and report C, the
    /// coupled zero dynamics and the smooth closed loop.
    #[arg(long)]
    pub surface: bool,
    /// κ of the surface design (default 2.5, as the RAFSMC default).
    #[arg(long, default_value_t = 2.5, allow_hyphen_values = true, value_parser = super::numbers::kappa)]
    pub kappa: f64,
    /// Pole limit max |λ|·Ts of the surface design (default 0.4, as the RAFSMC default;
    /// `inf` for none).
    #[arg(long, default_value_t = fjm_control::DEFAULT_POLE_LIMIT, allow_hyphen_values = true, value_parser = super::numbers::pole_limit)]
    pub pole_limit: f64,
    /// Control rate [Hz]: design for it and report the sampled-data check of the default
    /// RAFSMC (the verdict `fjm run` gives before a run) and the discrete-time margins.
    #[arg(long, allow_hyphen_values = true, value_parser = super::numbers::control_rate)]
    pub control_rate: Option<f64>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Replace physically impossible inertia tensors by the nearest consistent ones (a warning per link).
    #[arg(long = "repair-inertia")]
    pub repair_inertia: bool,
    /// Mimic joints: `follow` their leader (default; one degree of freedom per group) or stay `independent`.
    #[arg(long, value_name = "MODE", default_value = "follow")]
    pub mimic: fjm_urdf::MimicMode,
}

/// The designed surface and the linear analysis of the smooth part of the loop (and, with a
/// control rate, of the sampled loop).
fn surface_report(model: &fjm_plant::FjmModel, q: &[f64], args: &AnalyzeArgs, ts: Option<f64>) -> Result<serde_json::Value, CliError> {
    use fjm_control::{design_surface, sampled_loop_check, Controller, Rafsmc, RafsmcConfig, ReferenceSample, SurfaceSpec};
    if !(args.kappa.is_finite() && args.kappa > 0.0) {
        return Err(CliError::input(format!("--kappa: must be > 0, got {}", args.kappa)));
    }
    if args.pole_limit.is_nan() || args.pole_limit <= 0.0 {
        return Err(CliError::input(format!("--pole-limit: must be > 0 (inf: none), got {}", args.pole_limit)));
    }
    let spec = SurfaceSpec::Scaled { kappa: args.kappa, pole_limit: args.pole_limit };
    let design = design_surface(&spec, model, q, ts, &[]).map_err(|e| CliError::input(format!("--kappa: {e}")))?;
    let cfg = RafsmcConfig { surface: spec, ..RafsmcConfig::default() };
    let mut ctrl = match ts {
        Some(ts) => Rafsmc::for_period(cfg, model.clone(), q, ts, &[]),
        // Without a rate the smooth report does not depend on the switching function.
        None => Rafsmc::new(RafsmcConfig { switching: fjm_control::Switching::Tanh { epsilon: 0.05 }, ..cfg }, model.clone(), q),
    }
    .map_err(|e| CliError::input(e.to_string()))?;
    let rep = ctrl.smooth_loop_report(q).map_err(|e| CliError::failed(e.to_string()))?;
    let eig = |v: &[nalgebra::Complex<f64>]| v.iter().map(|l| serde_json::json!({ "re": l.re, "im": l.im })).collect::<Vec<_>>();
    let n = model.n();
    let diag = |k: usize| (0..n).map(|i| design.c[(i, k * n + i)]).collect::<Vec<f64>>();
    let poles: Vec<f64> = design.poles.iter().map(|p| p[0].norm()).collect();
    let sampled = match ts {
        Some(ts) => {
            let mut ws = fjm_plant::PlantWorkspace::new(model);
            let (x_eq, _) = model.equilibrium(&mut ws, q);
            let zeros = vec![0.0; x_eq.len()];
            let law = ctrl.linear_law(&x_eq, &ReferenceSample { x_des: &x_eq, xdot_des: &zeros });
            let r = sampled_loop_check(model, &law, &x_eq, ts).map_err(|e| CliError::failed(e.to_string()))?;
            let mut v = serde_json::to_value(&r).map_err(|e| CliError::failed(e.to_string()))?;
            v["joint_name"] = serde_json::json!(model.joint_names()[r.joint]);
            v["control_rate"] = serde_json::json!(1.0 / ts);
            v["margin_to_unit_circle"] = serde_json::json!(1.0 - r.spectral_radius);
            v["rate_for_pole_limit"] = serde_json::json!(r.rate_for(fjm_control::DEFAULT_POLE_LIMIT));
            Some(v)
        }
        None => None,
    };
    let zd_max = rep.zero_dynamics.iter().map(|l| l.norm()).fold(0.0, f64::max);
    Ok(serde_json::json!({
        "kappa": args.kappa,
        "pole_limit": args.pole_limit,
        "pole_limit_rad_s": design.pole_limit_rad_s,
        "joint_frequency": design.joint_frequency,
        "pole_magnitude": poles,
        "limited": design.limited,
        "c1": diag(0), "c2": diag(1), "c3": diag(2), "c4": diag(3),
        "zero_dynamics": eig(&rep.zero_dynamics),
        "zero_dynamics_max_abs": zd_max,
        "closed_loop": eig(&rep.closed_loop),
        "closed_loop_stable": rep.stable,
        "sampled": sampled,
    }))
}

/// Runs `fjm analyze`.
pub fn run(args: &AnalyzeArgs) -> Result<(), CliError> {
    let (_, model) = load_fjm(&args.urdf, &args.drives, args.repair_inertia, args.mimic)?;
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
    let ts = match args.control_rate {
        Some(hz) if hz.is_finite() && hz > 0.0 && hz <= 1e9 => Some(1.0 / hz),
        Some(hz) => return Err(CliError::input(format!("--control-rate: must be a rate in (0, 1e9] Hz, got {hz}"))),
        None => None,
    };
    let surface = if args.surface || ts.is_some() { Some(surface_report(&model, &q, args, ts)?) } else { None };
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
        outln!("{out}");
        return Ok(());
    }
    outln!("linearization at the static equilibrium q = {q:?}");
    outln!("equilibrium input U* = {u_eq:?}");
    outln!("{:>4} {:>14} {:>14} {:>14} {:>10}", "mode", "Re λ [1/s]", "Im λ [rad/s]", "ω_n [rad/s]", "ζ");
    for (k, m) in modes.modes.iter().enumerate() {
        let zeta = m.damping_ratio.map_or("-".to_string(), |z| format!("{z:.4}"));
        outln!("{:>4} {:>14.6e} {:>14.6e} {:>14.6e} {:>10}", k, m.eigenvalue.re, m.eigenvalue.im, m.natural_frequency, zeta);
    }
    outln!(
        "max |λ| = {:.6e} 1/s; RK4 stability limit {:.3e} s; recommended fixed step {:.3e} s",
        modes.max_abs,
        modes.rk4_stability_limit,
        modes.recommended_rk4_step
    );
    if let Some(sf) = &surface {
        let lim = sf["pole_limit_rad_s"].as_f64().map_or("none".to_string(), |l| format!("{l:.4e} rad/s"));
        outln!("RAFSMC surface (κ = {}, pole limit {lim}): s = C1 e_q + C2 r e_θm + C3 ė_q + r ė_θm, placed per joint on the linearization with gravity, the other links free", args.kappa);
        for (i, name) in model.joint_names().iter().enumerate() {
            let c = |k: &str| sf[k][i].as_f64().unwrap_or(f64::NAN);
            let limited = if sf["limited"][i].as_bool() == Some(true) { " (limited)" } else { "" };
            outln!(
                "  {name:<24} ω = {:>10.4} rad/s  poles |λ| = {:>10.4}{limited}  C_i = [{:.4e}, {:.4e}, {:.4e}, {:.4e}]",
                c("joint_frequency"),
                c("pole_magnitude"),
                c("c1"),
                c("c2"),
                c("c3"),
                c("c4")
            );
        }
        outln!("  coupled zero dynamics: max |λ| = {:.4e} rad/s", sf["zero_dynamics_max_abs"].as_f64().unwrap_or(f64::NAN));
        outln!("  smooth closed loop (continuous time) stable: {}", sf["closed_loop_stable"]);
        if let Some(sm) = sf["sampled"].as_object() {
            let f = |k: &str| sm.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
            outln!(
                "  sampled closed loop at {} Hz (ZOH): {} — spectral radius {:.6} (margin {:.3e}), fastest mode |λ| = {:.4e} rad/s, |λ|·Ts = {:.3} on joint `{}`; |λ|·Ts ≤ {} needs ≥ {:.0} Hz",
                f("control_rate"),
                sm.get("verdict").and_then(|v| v.as_str()).unwrap_or("?"),
                f("spectral_radius"),
                f("margin_to_unit_circle"),
                f("fastest_continuous"),
                f("fastest_continuous_ts"),
                sm.get("joint_name").and_then(|v| v.as_str()).unwrap_or("?"),
                fjm_control::DEFAULT_POLE_LIMIT,
                f("rate_for_pole_limit").ceil()
            );
        }
    }
    Ok(())
}
