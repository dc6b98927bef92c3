//! Closed-loop convergence on the 2-link benchmark of robots/planar2/README.md and a 1-link FJM,
//! with a plain sampled-data loop (10 kHz control, RK4 at the same step, zero-order hold).

mod common;

use common::{drives, planar2, trajectory};
use fjm_control::{build_controller, ConsistentReference, ControllerSpec, Reference, ReferenceSample};
use fjm_plant::{Channel, DisturbanceInputs, Disturbances, FjmModel, PlantWorkspace, Rk4, Term};

struct Outcome {
    link_rms: f64,
    final_s: f64,
}

/// Runs the benchmark: start 0.1 rad off on each link, motor at its consistent value.
fn run(spec: &ControllerSpec, plant: &FjmModel, nominal: &FjmModel, dist: Option<&Disturbances>, t_end: f64) -> Outcome {
    let n = nominal.n();
    let mut reference =
        ConsistentReference::new(trajectory(), nominal.rigid(), nominal.reduction(), nominal.stiffness(), nominal.link_damping());
    let (mut xd, mut xdd) = (vec![0.0; 4 * n], vec![0.0; 4 * n]);
    reference.sample(0.0, &mut xd, &mut xdd);
    let mut x = xd.clone();
    for i in 0..n {
        x[i] += 0.1;
        // motor at its consistent value for the offset link angle: θm = r⁻¹(q + Ks⁻¹ τ_d)
        x[n + i] += 0.1 / nominal.reduction()[i];
    }
    let mut ctrl = build_controller(spec, nominal, &xd[..n], Some(1e-4), &[]).unwrap();
    let mut z = vec![0.0; ctrl.n_internal()];
    let mut zdot = vec![0.0; ctrl.n_internal()];
    ctrl.init_internal(0.0, &x, &ReferenceSample { x_des: &xd, xdot_des: &xdd }, &mut z);
    let mut u = vec![0.0; n];
    let mut ws = PlantWorkspace::new(plant);
    let mut rk4 = Rk4::new(4 * n);
    let dt = 1e-4;
    let steps = (t_end / dt).round() as usize;
    let (mut sum, mut count) = (0.0, 0usize);
    let mut xhat = vec![0.0; 4 * n];
    let mut final_s = 0.0;
    for k in 0..steps {
        let t = k as f64 * dt;
        reference.sample(t, &mut xd, &mut xdd);
        if t >= 2.0 {
            let e2: f64 = (0..n).map(|i| (x[i] - xd[i]).powi(2)).sum();
            sum += e2;
            count += 1;
        }
        ctrl.compute(t, &x, &ReferenceSample { x_des: &xd, xdot_des: &xdd }, &z, &mut u, &mut zdot);
        for (zi, dz) in z.iter_mut().zip(&zdot) {
            *zi += dt * dz;
        }
        for k in 0..4 * n {
            xhat[k] = x[k] - xd[k];
        }
        let inputs = match dist {
            Some(d) => DisturbanceInputs::new(d, Some(&xhat)),
            None => DisturbanceInputs::NONE,
        };
        rk4.step(&mut |tt, xx: &[f64], out: &mut [f64]| plant.derivatives(&mut ws, tt, xx, &u, &inputs, out), t, dt, &mut x)
            .expect("finite");
        let diag = ctrl.diagnostics();
        if !diag.is_empty() {
            final_s = diag[..n].iter().map(|s| s * s).sum::<f64>().sqrt();
        }
    }
    Outcome { link_rms: (sum / count.max(1) as f64).sqrt(), final_s }
}

fn benchmark_disturbances() -> Disturbances {
    let mut d = Disturbances::none(2);
    for (i, a) in [0.89, 0.17].into_iter().enumerate() {
        let t = Term::Sum {
            terms: vec![
                Term::sine(0.5 * a, 0.3, 0.0),
                Term::SignOfLinkAngle { c: 0.7 * a },
                Term::ErrorNorm { c: 2.0 * a, scale_motor_by_reduction: true },
            ],
        };
        d.set(Channel::LinkUncertainty, i, t);
    }
    for (i, f) in [0.0106, 0.0020].into_iter().enumerate() {
        d.set(Channel::MotorDisturbance, i, Term::step(f, 4.0, 9.0));
    }
    d
}

#[test]
fn rafsmc_tracks_planar2_nominal() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let out = run(&ControllerSpec::default_for("rafsmc").unwrap(), &nominal, &nominal, None, 10.0);
    println!("nominal link RMS = {:e}, final |s| = {:e}", out.link_rms, out.final_s);
    assert!(out.link_rms <= 1e-5, "nominal link RMS {:e} > 1e-5", out.link_rms);
}

#[test]
fn rafsmc_tracks_planar2_disturbed() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let d = benchmark_disturbances();
    let out = run(&ControllerSpec::default_for("rafsmc").unwrap(), &nominal, &nominal, Some(&d), 10.0);
    println!("disturbed link RMS = {:e}", out.link_rms);
    assert!(out.link_rms <= 3e-4, "disturbed link RMS {:e} > 3e-4", out.link_rms);
}

#[test]
fn rafsmc_tracks_planar2_perturbed() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let plant = FjmModel::new(planar2(0.8), drives(1.2, 1.15)).unwrap();
    let out = run(&ControllerSpec::default_for("rafsmc").unwrap(), &plant, &nominal, None, 10.0);
    println!("perturbed link RMS = {:e}", out.link_rms);
    assert!(out.link_rms <= 1e-3, "perturbed link RMS {:e} > 1e-3", out.link_rms);
}

#[test]
fn baselines_run_and_converge_nominal() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    for name in ["bl_smc", "pd", "composite"] {
        let out = run(&ControllerSpec::default_for(name).unwrap(), &nominal, &nominal, None, 10.0);
        println!("{name}: nominal link RMS = {:e}", out.link_rms);
        assert!(out.link_rms < 1e-2, "{name}: nominal link RMS {:e}", out.link_rms);
    }
}

/// The paper's single link (rotflex, docs/deviations.md §4) built in code: output-side lumped voltage
/// drive, inverted-pendulum gravity. RAFSMC tracks q_d = 0.8 sin(0.5 t) with the consistent
/// reference from a 0.2 rad offset.
#[test]
fn rafsmc_tracks_a_single_flexible_link() {
    use fjm_dynamics::LinkInertia;
    use fjm_plant::{Drive, Electrics, LumpedVoltageDrive};
    use nalgebra::{Matrix3, Vector3};
    let (m, h, jarm) = (0.1, 0.15, 0.00352);
    let rigid = common::one_link(LinkInertia {
        mass: m,
        com: Vector3::new(0.0, 0.0, h),
        inertia: Matrix3::from_diagonal(&Vector3::new(jarm - m * h * h, jarm - m * h * h, 1e-5)),
    });
    let e =
        Electrics { torque_constant: 0.00767, back_emf_constant: 0.00767, resistance: 2.4, motor_efficiency: 0.84, gear_efficiency: 0.89 };
    let drive = Drive::lumped_voltage(LumpedVoltageDrive {
        inertia: 0.0023,
        damping: 0.07,
        stiffness: 1.2485,
        link_damping: 0.004,
        gear_ratio: 70.0,
        electrics: e,
    });
    let nominal = FjmModel::new(rigid, vec![drive]).unwrap();
    let traj = fjm_control::LinkTrajectory::Signals {
        joints: vec![fjm_control::Signal::Sine { amplitude: 0.8, omega: 0.5, phase: 0.0, offset: 0.0 }],
    };
    let mut reference = ConsistentReference::new(traj, nominal.rigid(), nominal.reduction(), nominal.stiffness(), nominal.link_damping());
    let (mut xd, mut xdd) = (vec![0.0; 4], vec![0.0; 4]);
    reference.sample(0.0, &mut xd, &mut xdd);
    let mut x = xd.clone();
    x[0] += 0.2;
    x[1] += 0.2;
    let mut ctrl = build_controller(&ControllerSpec::default_for("rafsmc").unwrap(), &nominal, &xd[..1], Some(1e-4), &[]).unwrap();
    let mut z = vec![0.0; ctrl.n_internal()];
    let mut zdot = z.clone();
    ctrl.init_internal(0.0, &x, &ReferenceSample { x_des: &xd, xdot_des: &xdd }, &mut z);
    let (mut u, mut ws, mut rk4) = (vec![0.0], PlantWorkspace::new(&nominal), Rk4::new(4));
    let dt = 1e-4;
    let (mut sum, mut count) = (0.0, 0);
    for k in 0..60_000 {
        let t = k as f64 * dt;
        reference.sample(t, &mut xd, &mut xdd);
        if t >= 3.0 {
            sum += (x[0] - xd[0]).powi(2);
            count += 1;
        }
        ctrl.compute(t, &x, &ReferenceSample { x_des: &xd, xdot_des: &xdd }, &z, &mut u, &mut zdot);
        for (zi, dz) in z.iter_mut().zip(&zdot) {
            *zi += dt * dz;
        }
        rk4.step(
            &mut |tt, xx: &[f64], out: &mut [f64]| nominal.derivatives(&mut ws, tt, xx, &u, &DisturbanceInputs::NONE, out),
            t,
            dt,
            &mut x,
        )
        .expect("finite");
    }
    let rms = (sum / count as f64).sqrt();
    println!("single link: RMS of q − q_d over [3, 6] s = {rms:e}");
    assert!(rms < 1e-6, "single-link RMS {rms:e}");
}
