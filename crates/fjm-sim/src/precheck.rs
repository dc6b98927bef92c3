//! The pre-run check: the sampled closed loop (zero-order hold at the control period, the
//! smooth part of the law) linearized at the static equilibria holding the reference at its
//! start and at [`ALONG`] more instants of the run ([`fjm_control::sampled_check`]); the
//! worst of them is the verdict. `fjm run`, `compare` and `sweep`
//! refuse an unstable or marginal design before simulating (exit 2), naming the joint and a
//! fix that passes the same check, unless `--force`.

use fjm_control::{build_controller, sampled_loop_check, ControllerSpec, ReferenceSample, SampledLoopReport, SurfaceSpec, Verdict};
use fjm_plant::{FjmModel, PlantWorkspace};
use serde::Serialize;

use crate::error::ScenarioError;
use crate::run::Simulation;
use crate::scenario::LoadedScenario;
pub use crate::scenario::{reference_configurations, ALONG};

/// The design target for suggested fixes: `|λ| Ts` of the fastest closed-loop mode.
const FIX_TARGET: f64 = fjm_control::DEFAULT_POLE_LIMIT;

/// The check's result, with a suggested fix when it did not pass.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Precheck {
    /// Controller name.
    pub controller: String,
    /// Control rate \[Hz\].
    pub control_rate: f64,
    /// The joint the critical mode lives on.
    pub joint_name: String,
    /// The instant of the reference whose hold point gave the worst result \[s\].
    pub t: f64,
    /// What the check found.
    pub report: SampledLoopReport,
    /// A change that passes the check (`None` when it passed, or when no fix was found).
    pub fix: Option<String>,
}

impl Precheck {
    /// The check passed.
    pub fn passed(&self) -> bool {
        self.report.verdict == Verdict::Stable
    }

    /// One line for the terminal.
    pub fn line(&self) -> String {
        let r = &self.report;
        let what = match r.verdict {
            Verdict::Stable => "stable",
            Verdict::Marginal => "marginal",
            Verdict::Unstable => "unstable",
        };
        let mut s = format!(
            "sampled-data check of {} at {} Hz: {what} at the reference's t = {:.3} s (spectral radius {:.6}; fastest closed-loop mode |λ| = {:.4e} rad/s, |λ|·Ts = {:.3}, on joint `{}`)",
            self.controller,
            fmt_rate(self.control_rate),
            self.t,
            r.spectral_radius,
            r.fastest_continuous,
            r.fastest_continuous_ts,
            self.joint_name
        );
        if !self.passed() {
            match &self.fix {
                Some(f) => s.push_str(&format!("; fix: {f}")),
                None => s.push_str("; no single gain change found: see docs/controller.md"),
            }
        }
        s
    }
}

fn fmt_rate(hz: f64) -> String {
    if hz >= 100.0 {
        format!("{:.0}", hz.ceil())
    } else {
        format!("{hz:.4}")
    }
}

/// Runs the check on a built simulation's controller at the start of the reference and at
/// the [`reference_configurations`]; returns the worst report and its instant.
///
/// # Errors
/// [`ScenarioError::Invalid`] under `controller` when the linear analysis itself fails.
pub fn check_simulation(sim: &mut Simulation) -> Result<(SampledLoopReport, f64), ScenarioError> {
    let nominal = sim.nominal.clone();
    let qs = instants(sim);
    worst(&nominal, sim.controller.as_mut(), &qs, sim.clock.ts)
}

/// `(t, q_d(t))` at t = 0 and the instants of [`reference_configurations`].
fn instants(sim: &mut Simulation) -> Vec<(f64, Vec<f64>)> {
    let n = sim.nominal.n();
    let duration = sim.clock.intervals as f64 * sim.clock.ts;
    let mut x = vec![0.0; 4 * n];
    let mut xd = vec![0.0; 4 * n];
    (0..=ALONG)
        .map(|k| {
            let t = duration * k as f64 / ALONG as f64;
            sim.reference.sample(t, &mut x, &mut xd);
            (t, x[..n].to_vec())
        })
        .filter(|(_, q)| q.iter().all(|v| v.is_finite()))
        .collect()
}

fn rank(r: &SampledLoopReport) -> (u8, f64) {
    let v = match r.verdict {
        Verdict::Stable => 0,
        Verdict::Marginal => 1,
        Verdict::Unstable => 2,
    };
    (v, r.spectral_radius.max(r.fastest_continuous_ts))
}

fn worst(
    nominal: &FjmModel,
    ctrl: &mut dyn fjm_control::Controller,
    qs: &[(f64, Vec<f64>)],
    ts: f64,
) -> Result<(SampledLoopReport, f64), ScenarioError> {
    let mut out: Option<(SampledLoopReport, f64)> = None;
    for (t, q) in qs {
        let r = check_controller(nominal, ctrl, q, ts)?;
        if out.as_ref().is_none_or(|(o, _)| rank(&r) > rank(o)) {
            out = Some((r, *t));
        }
    }
    out.ok_or_else(|| invalid("the reference has no finite configuration to check".into()))
}

fn check_controller(
    nominal: &FjmModel,
    ctrl: &mut dyn fjm_control::Controller,
    q0: &[f64],
    ts: f64,
) -> Result<SampledLoopReport, ScenarioError> {
    let mut ws = PlantWorkspace::new(nominal);
    let (x_eq, _) = nominal.equilibrium(&mut ws, q0);
    let zeros = vec![0.0; x_eq.len()];
    let reference = ReferenceSample { x_des: &x_eq, xdot_des: &zeros };
    let law = ctrl.linear_law(&x_eq, &reference);
    sampled_loop_check(nominal, &law, &x_eq, ts).map_err(|e| invalid(e.to_string()))
}

fn invalid(message: String) -> ScenarioError {
    ScenarioError::Invalid { origin: "pre-run check".into(), key: "controller".into(), message, location: None }
}

/// The check of a loaded scenario's controller, with a verified fix when it does not pass.
///
/// # Errors
/// As [`LoadedScenario::build`].
pub fn precheck(loaded: &LoadedScenario) -> Result<Precheck, ScenarioError> {
    precheck_built(loaded, &mut loaded.build()?)
}

/// [`precheck`] on a simulation already built from `loaded` (nothing is built twice).
///
/// # Errors
/// As [`check_simulation`].
pub fn precheck_built(loaded: &LoadedScenario, sim: &mut Simulation) -> Result<Precheck, ScenarioError> {
    let qs = instants(sim);
    let ts = sim.clock.ts;
    let nominal = sim.nominal.clone();
    let (report, t) = worst(&nominal, sim.controller.as_mut(), &qs, ts)?;
    let joint_name = nominal.joint_names().get(report.joint).cloned().unwrap_or_default();
    let fix = if report.verdict == Verdict::Stable { None } else { find_fix(&loaded.scenario.controller, &nominal, &qs, ts, &report) };
    Ok(Precheck { controller: sim.controller.name().to_string(), control_rate: 1.0 / ts, joint_name, t, report, fix })
}

fn passes(spec: &ControllerSpec, nominal: &FjmModel, qs: &[(f64, Vec<f64>)], ts: f64) -> bool {
    let along: Vec<Vec<f64>> = qs[1..].iter().map(|(_, q)| q.clone()).collect();
    let Ok(mut c) = build_controller(spec, nominal, &qs[0].1, Some(ts), &along) else { return false };
    worst(nominal, c.as_mut(), qs, ts).is_ok_and(|(r, _)| r.verdict == Verdict::Stable)
}

/// A surface change (for the sliding-mode controllers) or a control rate that passes.
fn find_fix(spec: &ControllerSpec, nominal: &FjmModel, qs: &[(f64, Vec<f64>)], ts: f64, report: &SampledLoopReport) -> Option<String> {
    let surface = match spec {
        ControllerSpec::Rafsmc(c) => Some(&c.surface),
        ControllerSpec::BlSmc(c) => Some(&c.surface),
        _ => None,
    };
    let with_surface = |s: SurfaceSpec| -> ControllerSpec {
        match spec.clone() {
            ControllerSpec::Rafsmc(mut c) => {
                c.surface = s;
                ControllerSpec::Rafsmc(c)
            }
            ControllerSpec::BlSmc(mut c) => {
                c.surface = s;
                ControllerSpec::BlSmc(c)
            }
            other => other,
        }
    };
    let mut fixes = Vec::new();
    if let Some(s) = surface {
        let kappa = match s {
            SurfaceSpec::Scaled { kappa, .. } => *kappa,
            _ => 2.5,
        };
        let default_limit = SurfaceSpec::Scaled { kappa, pole_limit: fjm_control::DEFAULT_POLE_LIMIT };
        if s != &default_limit && passes(&with_surface(default_limit.clone()), nominal, qs, ts) {
            fixes.push(format!(
                "[controller] surface = {{ kind = \"scaled\", kappa = {kappa}, pole_limit = {} }}",
                fjm_control::DEFAULT_POLE_LIMIT
            ));
        } else {
            // A smaller κ (with the default limit: what the user will write), scaled by how far
            // the fastest mode is over target.
            let mut k = kappa * (FIX_TARGET / report.fastest_continuous_ts.max(1e-12)).min(1.0);
            for _ in 0..8 {
                let cand = SurfaceSpec::Scaled { kappa: round2(k), pole_limit: fjm_control::DEFAULT_POLE_LIMIT };
                if passes(&with_surface(cand), nominal, qs, ts) {
                    fixes.push(format!("[controller] surface = {{ kind = \"scaled\", kappa = {} }}", round2(k)));
                    break;
                }
                k *= 0.5;
            }
        }
    }
    // A faster controller (the surface redesigned at that rate, as the run would).
    let mut rate = report.rate_for(FIX_TARGET).max(1.0 / ts);
    for _ in 0..6 {
        let rate_r = nice_rate(rate);
        if passes(spec, nominal, qs, 1.0 / rate_r) {
            fixes.push(format!("[timing] control_rate = {rate_r} with plant_step ≤ {:.3e}", 1.0 / rate_r));
            break;
        }
        rate *= 2.0;
    }
    (!fixes.is_empty()).then(|| fixes.join(", or "))
}

/// Two significant digits, rounded down.
fn round2(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return v;
    }
    let e = 10f64.powf(v.log10().floor() - 1.0);
    (v / e).floor() * e
}

/// A rate rounded up to two significant digits.
fn nice_rate(v: f64) -> f64 {
    let e = 10f64.powf(v.log10().floor() - 1.0);
    (v / e).ceil() * e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding() {
        assert_eq!(round2(0.5678), 0.56);
        assert_eq!(nice_rate(12345.0), 13000.0);
        assert_eq!(nice_rate(10000.0), 10000.0);
    }
}
