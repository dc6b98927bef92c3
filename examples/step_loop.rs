//! Your own loop, step by step, without a scenario: the plant (URDF + drive file → the
//! flexible-joint model), a controller, a reference and the RK4 integrator, with the
//! zero-order hold written out. This is the loop `fjm run` runs (docs/math.md §4); the
//! example checks that it gives the same samples as [`fjm_sim::Simulation`] on the same
//! pieces (to 1e-12), then prints the final tracking error.
//!
//! ```text
//! cargo run --example step_loop
//! ```

use std::error::Error;
use std::path::Path;

use fjm_control::{build_controller, ConsistentReference, ControllerSpec, LinkTrajectory, Reference, ReferenceSample, Signal};
use fjm_plant::{DisturbanceInputs, FjmModel, MimicFollower, PlantWorkspace, Rk4};
use fjm_sim::run::Integrator;
use fjm_sim::{Clock, Simulation};

fn main() -> Result<(), Box<dyn Error>> {
    // The plant: the URDF's rigid model with the drive file's springs, rotors and gears.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/planar2");
    let robot = fjm_urdf::load_urdf(&dir.join("planar2.urdf"))?;
    let followers = MimicFollower::of(&robot.model);
    let drives =
        fjm_plant::load_drive_file_with_mimics(dir.join("planar2.drives.toml"), robot.model.joint_names(), &robot.drive_hints, &followers)?;
    let plant = FjmModel::new(robot.model, drives.drives)?;
    let n = plant.n();

    // The reference: q_d = [0.5 sin t, 0.4 sin 1.3t] with the consistent motor reference.
    let sine = |amplitude, omega| Signal::Sine { amplitude, omega, phase: 0.0, offset: 0.0 };
    let trajectory = LinkTrajectory::Signals { joints: vec![sine(0.5, 1.0), sine(0.4, 1.3)] };
    let make_reference =
        || ConsistentReference::new(trajectory.clone(), plant.rigid(), plant.reduction(), plant.stiffness(), plant.link_damping());

    // The controller (any `Controller`: a built-in one here), designed at q_d(0) for 5 kHz.
    let (ts, substeps, intervals) = (2e-4, 2, 10_000);
    let (mut x_des, mut xdot_des) = (vec![0.0; 4 * n], vec![0.0; 4 * n]);
    make_reference().sample(0.0, &mut x_des, &mut xdot_des);
    let spec = ControllerSpec::default_for("rafsmc").ok_or("no rafsmc")?;
    let q_design = x_des[..n].to_vec();
    let make_controller = || build_controller(&spec, &plant, &q_design, Some(ts), &[]);

    // The initial state: on the reference, links 0.05 rad off.
    let mut x0 = x_des.clone();
    x0[..n].iter_mut().for_each(|q| *q += 0.05);

    // The loop.
    let mut reference = make_reference();
    let mut controller = make_controller()?;
    let (mut x, h) = (x0.clone(), ts / substeps as f64);
    let mut z = vec![0.0; controller.n_internal()];
    let (mut zdot, mut u, mut u_held) = (z.clone(), vec![0.0; n], vec![0.0; n]);
    let (mut ws, mut rk4) = (PlantWorkspace::new(&plant), Rk4::new(4 * n));
    let mut samples = Vec::with_capacity(intervals + 1);
    reference.sample(0.0, &mut x_des, &mut xdot_des);
    controller.init_internal(0.0, &x, &ReferenceSample { x_des: &x_des, xdot_des: &xdot_des }, &mut z);
    for k in 0..=intervals {
        let t = k as f64 * ts;
        // 1. the reference and the control law at the sample,
        reference.sample(t, &mut x_des, &mut xdot_des);
        controller.compute(t, &x, &ReferenceSample { x_des: &x_des, xdot_des: &xdot_des }, &z, &mut u, &mut zdot);
        plant.saturate(&u, &mut u_held);
        samples.push((x.clone(), u_held.clone()));
        if k == intervals {
            break;
        }
        // 2. the controller's own update z ← z + Ts ż,
        z.iter_mut().zip(&zdot).for_each(|(zi, dz)| *zi += ts * dz);
        // 3. the plant over one period with the input held (RK4 steps of h).
        for j in 0..substeps {
            let t0 = (k * substeps + j) as f64 * h;
            rk4.step(
                &mut |tau, xs: &[f64], xd: &mut [f64]| plant.derivatives(&mut ws, tau, xs, &u_held, &DisturbanceInputs::NONE, xd),
                t0,
                h,
                &mut x,
            )?;
        }
    }

    // The same pieces in fjm's loop.
    let mut sim = Simulation {
        plant: plant.clone(),
        nominal: plant.clone(),
        reference: Box::new(make_reference()),
        controller: make_controller()?,
        disturbances: None,
        x0,
        clock: Clock { ts, h, substeps, intervals, integrator: Integrator::Rk4 },
    };
    let record = sim.run().into_result()?;
    assert_eq!(record.len(), samples.len());
    let mut worst = 0.0f64;
    for (k, (xk, uk)) in samples.iter().enumerate() {
        for (a, b) in xk.iter().zip(record.x(k)).chain(uk.iter().zip(record.u(k))) {
            worst = worst.max((a - b).abs());
        }
    }
    assert!(worst <= 1e-12, "the hand-written loop differs from fjm's by {worst:e}");
    let e: f64 = (0..n).map(|i| (x[i] - x_des[i]).powi(2)).sum::<f64>().sqrt();
    assert!(e < 1e-3, "final link error {e:e} rad");
    println!("{} samples at {} Hz: final ‖q − q_d‖ = {e:.3e} rad; equals fjm's loop to {worst:e}", samples.len(), 1.0 / ts);
    Ok(())
}
