//! `[timing] integrator = "imex4"` on the Panda with a 1 kHz controller: the link
//! trajectory against RK4 at 1e-5 s, and the evaluations per simulated second
//! (docs/integrators.md; the figure for 10 s is in benches/RESULTS.md).

use fjm_sim::{Integrator, LoadedScenario};
use fjm_testkit::fixtures::repo;

/// The shipped Panda sine scenario with a 1 kHz composite controller, `seconds` long, with
/// the given integrator and step.
fn panda(seconds: f64, integrator: &str, step: f64) -> LoadedScenario {
    let text = std::fs::read_to_string(repo().join("scenarios/panda_sine_nominal.toml")).unwrap();
    let text = text
        .replace("kind = \"rafsmc\"", "kind = \"composite\"")
        .replace("duration = 10.0", &format!("duration = {seconds}"))
        .replace("control_rate = 10000.0", "control_rate = 1000.0")
        .replace("plant_step = 1e-4", &format!("plant_step = {step:e}\nintegrator = \"{integrator}\""));
    LoadedScenario::from_toml_str(&text, "panda_1khz.toml", repo().join("scenarios")).unwrap()
}

/// Per IMEX step: the max over samples and joints of |q_imex − q_rk4| and the dynamics
/// evaluations (f and CRBA) per simulated second; and RK4's at 1e-4 s.
fn compare(seconds: f64, imex_steps: &[f64]) -> (Vec<(f64, f64)>, f64) {
    compare_with(seconds, "imex4", imex_steps)
}

/// As [`compare`] for any integrator; a run that diverges counts as an infinite error.
fn compare_with(seconds: f64, integrator: &str, steps: &[f64]) -> (Vec<(f64, f64)>, f64) {
    let a = panda(seconds, "rk4", 1e-5).build().unwrap().run();
    assert!(a.divergence.is_none());
    let n = a.record.n();
    let per_second =
        |c: &fjm_sim::Clock| (c.integrator.evaluations_per_step() + c.integrator.crba_per_step()) as f64 * c.substeps as f64 / c.ts;
    let mut out = Vec::new();
    for &h in steps {
        let mut imex = panda(seconds, integrator, h).build().unwrap();
        let b = imex.run();
        if b.divergence.is_some() || a.record.len() != b.record.len() {
            out.push((f64::INFINITY, per_second(&imex.clock)));
            continue;
        }
        let mut worst: f64 = 0.0;
        for k in 0..a.record.len() {
            let (xa, xb) = (a.record.x(k), b.record.x(k));
            for i in 0..n {
                worst = worst.max((xa[i] - xb[i]).abs());
            }
        }
        out.push((worst, per_second(&imex.clock)));
    }
    (out, per_second(&panda(seconds, "rk4", 1e-4).build().unwrap().clock))
}

#[test]
fn panda_1khz_link_trajectory_within_1e6_rad_of_rk4() {
    assert_eq!(panda(1.0, "imex4", 1e-3).build().unwrap().clock.integrator, Integrator::Imex4);
    let (res, rk4) = compare(1.0, &[1e-3]);
    let (worst, imex) = res[0];
    eprintln!("1 s: IMEX h = 1e-3 s is {worst:.3e} rad from RK4 at 1e-5 s; {imex} vs {rk4} evaluations per simulated second");
    assert!(worst < 1e-6, "IMEX link trajectory {worst:e} rad from RK4 at 1e-5 s");
    assert!(rk4 / imex >= 5.0, "{rk4} vs {imex} evaluations per simulated second");
}

/// The 10 s figure of benches/RESULTS.md
/// (`cargo test -p fjm-sim --test integrators -- --ignored --nocapture`).
#[test]
#[ignore = "10 s of Panda at RK4 1e-5 s (about a minute): run by hand for benches/RESULTS.md"]
fn panda_1khz_ten_seconds() {
    let steps = [1e-3, 5e-4];
    let (res, rk4) = compare(10.0, &steps);
    for (h, (worst, imex)) in steps.iter().zip(res) {
        println!("IMEX h = {h:e} s: max link error vs RK4 1e-5 s over 10 s = {worst:.3e} rad; evaluations/s {imex} (RK4 at 1e-4 s: {rk4})");
    }
    let steps = [1e-4, 2e-4, 5e-4];
    let (res, _) = compare_with(10.0, "rk4", &steps);
    for (h, (worst, evals)) in steps.iter().zip(res) {
        println!("RK4 h = {h:e} s: max link error vs RK4 1e-5 s over 10 s = {worst:.3e} rad; evaluations/s {evals}");
    }
    let (res, _) = compare_with(10.0, "imex3", &[1e-3, 5e-4]);
    for (h, (worst, evals)) in [1e-3, 5e-4].iter().zip(res) {
        println!("imex3 h = {h:e} s: max link error vs RK4 1e-5 s over 10 s = {worst:.3e} rad; evaluations/s {evals}");
    }
}
