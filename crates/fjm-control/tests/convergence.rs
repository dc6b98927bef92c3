//! Finite-time reaching (49) on a feasible case, the paper-literal 2n×4n mode (documented as
//! not convergent), and the smooth-loop report of the designed surface.

mod common;

use common::{drives, planar2, trajectory};
use fjm_control::{ConsistentReference, Controller, EstimateKind, Rafsmc, RafsmcConfig, Reference, ReferenceSample, Switching};
use fjm_plant::{DisturbanceInputs, FjmModel, PlantWorkspace, Rk4};

struct Run {
    s_norm: Vec<f64>,
    alpha: Vec<f64>,
    dt: f64,
}

fn simulate(cfg: RafsmcConfig, t_end: f64) -> (Run, Rafsmc) {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let n = 2;
    let mut reference =
        ConsistentReference::new(trajectory(), nominal.rigid(), nominal.reduction(), nominal.stiffness(), nominal.link_damping());
    let (mut xd, mut xdd) = (vec![0.0; 8], vec![0.0; 8]);
    reference.sample(0.0, &mut xd, &mut xdd);
    let mut x = xd.clone();
    for i in 0..n {
        x[i] += 0.05;
        x[n + i] += 0.05 / nominal.reduction()[i];
    }
    let mut ctrl = Rafsmc::for_period(cfg, nominal.clone(), &xd[..n], 1e-4, &[]).unwrap();
    let mut z = vec![0.0; ctrl.n_internal()];
    let mut zdot = z.clone();
    ctrl.init_internal(0.0, &x, &ReferenceSample { x_des: &xd, xdot_des: &xdd }, &mut z);
    let (mut u, mut ws, mut rk4) = (vec![0.0; n], PlantWorkspace::new(&nominal), Rk4::new(8));
    let dt = 1e-4;
    let mut run = Run { s_norm: Vec::new(), alpha: Vec::new(), dt };
    let layout = ctrl.layout();
    let alpha = layout.estimate(EstimateKind::Alpha).expect("RAFSMC carries α̂");
    for k in 0..(t_end / dt).round() as usize {
        let t = k as f64 * dt;
        reference.sample(t, &mut xd, &mut xdd);
        ctrl.compute(t, &x, &ReferenceSample { x_des: &xd, xdot_des: &xdd }, &z, &mut u, &mut zdot);
        run.s_norm.push(ctrl.diagnostics()[layout.sliding.clone()].iter().map(|s| s * s).sum::<f64>().sqrt());
        run.alpha.push(z[alpha]);
        for (zi, dz) in z.iter_mut().zip(&zdot) {
            *zi += dt * dz;
        }
        if rk4
            .step(
                &mut |tt, xx: &[f64], out: &mut [f64]| nominal.derivatives(&mut ws, tt, xx, &u, &DisturbanceInputs::NONE, out),
                t,
                dt,
                &mut x,
            )
            .is_err()
        {
            break;
        }
    }
    (run, ctrl)
}

#[test]
fn s_reaches_zero_within_predicted_reaching_time() {
    // Nominal plant (H = 0, so ρ_n = ρ), sign switching at 10 kHz, not started on the surface.
    let cfg = RafsmcConfig { switching: Switching::Sign, start_on_surface: false, ..RafsmcConfig::default() };
    let (run, ctrl) = simulate(cfg, 1.0);
    let s0 = run.s_norm[0];
    assert!(s0 > 1.0, "the case must start off the surface, ‖s(0)‖ = {s0}");
    let ts = ctrl.predicted_reaching_time(s0);
    // Reached: ‖s‖ within the chattering band of a 10 kHz sign controller (≈ K·dt).
    let band = 1e-2;
    let reach = run.s_norm.iter().position(|&s| s < band).map(|k| k as f64 * run.dt).expect("s never reached the band");
    println!("‖s(0)‖ = {s0:.3}, predicted T_s = {ts:.4} s, observed {reach:.4} s");
    assert!(reach <= ts, "observed reaching time {reach} exceeds the bound (49) {ts}");
    // And it stays there.
    let k = (reach / run.dt) as usize;
    assert!(run.s_norm[k..].iter().all(|&s| s < 10.0 * band), "s left the band after reaching");
}

#[test]
fn paper_literal_surface_does_not_converge() {
    // 2n × 4n surface with (CB)⁺: half of s is uncontrolled; ‖s‖ does not go to 0 and α̂ keeps growing.
    let cfg = RafsmcConfig {
        literal_2n: true,
        adaptation: fjm_control::Adaptation { leakage: 0.0, ..Default::default() },
        ..RafsmcConfig::default()
    };
    let (run, _) = simulate(cfg, 1.0);
    let last = run.s_norm.last().copied().unwrap_or(f64::INFINITY);
    let a_mid = run.alpha[run.alpha.len() / 2];
    let a_end = *run.alpha.last().unwrap();
    println!("literal: final ‖s‖ = {last:e}, α̂(0.5) = {a_mid:e}, α̂(1) = {a_end:e}");
    assert!(!last.is_finite() || last > 1e-2, "the literal mode converged (‖s‖ = {last:e}) — the docs say it does not");
    assert!(!a_end.is_finite() || a_end > a_mid, "α̂ should keep growing");
}

#[test]
fn designed_surface_gives_a_stable_smooth_loop() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let ctrl = Rafsmc::for_period(RafsmcConfig::default(), nominal, &[0.3, -0.2], 1e-4, &[]).unwrap();
    let rep = ctrl.smooth_loop_report(&[0.3, -0.2]).unwrap();
    assert_eq!(rep.zero_dynamics.len(), 6);
    assert!(rep.stable, "closed loop {:?}", rep.closed_loop);
    assert!(rep.zero_dynamics.iter().all(|l| l.re < 0.0), "zero dynamics {:?}", rep.zero_dynamics);
    // The paper's example poles on this geared arm are stable too but much slower.
    let slow = RafsmcConfig {
        surface: fjm_control::SurfaceSpec::Poles { poles: vec![[-20.0, 0.0], [-6.0, 16.0], [-6.0, -16.0]] },
        ..Default::default()
    };
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let rep_slow = Rafsmc::for_period(slow, nominal, &[0.3, -0.2], 1e-4, &[]).unwrap().smooth_loop_report(&[0.3, -0.2]).unwrap();
    let slowest = |v: &[nalgebra::Complex<f64>]| v.iter().map(|l| -l.re).fold(f64::INFINITY, f64::min);
    assert!(slowest(&rep_slow.zero_dynamics) < slowest(&rep.zero_dynamics));
}
