//! `fjm bench ROBOT.urdf [--drives FILE] [--json]`: median time per call of the rigid-body
//! algorithms and, with a drive file, of the flexible-joint plant (`plant_derivatives`, one
//! `rk4_step` at h = 1e-4 s) and of one step of every controller (`rafsmc_step`,
//! `bl_smc_step`, `pd_step`, `composite_step`; default gains, designed at the first state).
//!
//! Measures what it says: `--states` seeded random states `(q, q̇, q̈)` (q̈ doubles as τ
//! for `aba`) are cycled through, every input and output goes through
//! [`std::hint::black_box`], and a batch is one pass over all states timed with
//! [`Instant`]. The figure reported is the median over `--batches` batches of
//! (batch time / states), in ns per call. One untimed pass warms caches first.
//!
//! `--dump-states FILE` writes the very states that are timed (and the fjm results at the
//! first state) so that other libraries can be timed on the same inputs
//! (`scripts/bench_peers.sh`).

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use fjm_dynamics::random::{random_state, SplitMix64};
use fjm_dynamics::{aba, coriolis_matrix, crba, gravity, rnea, Model, Workspace};
use nalgebra::DMatrix;

use super::CliError;

/// The algorithms timed, in report order.
pub const ALGORITHMS: [&str; 5] = ["rnea", "crba", "aba", "coriolis_matrix", "gravity"];

/// Arguments of `fjm bench`.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// The robot description.
    pub urdf: PathBuf,
    /// Print JSON (`{"nv", "joint_names", "<algorithm>": median ns per call, …}`).
    #[arg(long)]
    pub json: bool,
    /// Number of seeded random states cycled through (one batch = one pass over all).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub states: u64,
    /// Number of timed batches; the median over them is reported (at least 31 for a
    /// meaningful figure).
    #[arg(long, default_value_t = 51, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub batches: u64,
    /// Seed of the random states.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the states (and fjm's results at the first one) to this file.
    #[arg(long, value_name = "FILE")]
    pub dump_states: Option<PathBuf>,
    /// A drive file: also time the plant and the controllers.
    #[arg(long, value_name = "FILE")]
    pub drives: Option<PathBuf>,
    /// Replace physically impossible inertia tensors by the nearest consistent ones (a warning per link).
    #[arg(long = "repair-inertia")]
    pub repair_inertia: bool,
    /// Mimic joints: `follow` their leader (default; one degree of freedom per group) or stay `independent`.
    #[arg(long, value_name = "MODE", default_value = "follow")]
    pub mimic: fjm_urdf::MimicMode,
}

/// Median ns per call of the plant and of one step of each controller, on states near the
/// static equilibrium of the sampled configurations (θm consistent with q, small offsets).
pub fn time_fjm(model: &fjm_plant::FjmModel, states: &States, batches: usize) -> Result<Vec<(String, f64)>, CliError> {
    use fjm_control::{build_controller, ConsistentReference, ControllerSpec, LinkTrajectory, Reference, ReferenceSample, Signal};
    use fjm_plant::{DisturbanceInputs, PlantWorkspace, Rk4};
    let n = model.n();
    let count = states.len();
    let mut ws = PlantWorkspace::new(model);
    let xs: Vec<Vec<f64>> = (0..count)
        .map(|k| {
            let (mut x, _) = model.equilibrium(&mut ws, &states.q[k]);
            for i in 0..n {
                x[2 * n + i] = states.qd[k][i];
                x[3 * n + i] = states.qd[k][i] / model.reduction()[i];
            }
            x
        })
        .collect();
    let us: Vec<Vec<f64>> = (0..count).map(|k| states.qdd[k].iter().map(|v| 1e-2 * v).collect()).collect();
    let mut out = Vec::new();
    let mut xdot = vec![0.0; 4 * n];
    out.push((
        "plant_derivatives".to_string(),
        time_median_ns(count, batches, |k| {
            model.derivatives(&mut ws, 0.0, black_box(&xs[k]), black_box(&us[k]), &DisturbanceInputs::NONE, black_box(&mut xdot));
        }),
    ));
    let mut rk4 = Rk4::new(4 * n);
    let mut x = vec![0.0; 4 * n];
    let mut diverged = false;
    out.push((
        "rk4_step".to_string(),
        time_median_ns(count, batches, |k| {
            x.copy_from_slice(&xs[k]);
            let u = &us[k];
            let r = rk4.step(
                &mut |t, xx: &[f64], o: &mut [f64]| model.derivatives(&mut ws, t, xx, u, &DisturbanceInputs::NONE, o),
                0.0,
                1e-4,
                black_box(&mut x),
            );
            diverged |= r.is_err();
        }),
    ));
    if diverged {
        return Err(CliError::failed("rk4_step: a benchmark state diverged"));
    }
    let traj = LinkTrajectory::Signals {
        joints: (0..n).map(|i| Signal::Sine { amplitude: 0.3, omega: 1.0, phase: 0.3 * i as f64, offset: states.q[0][i] }).collect(),
    };
    let mut reference = ConsistentReference::new(traj, model.rigid(), model.reduction(), model.stiffness(), model.link_damping());
    let (mut xd, mut xdd) = (vec![0.0; 4 * n], vec![0.0; 4 * n]);
    reference.sample(0.5, &mut xd, &mut xdd);
    for name in ["rafsmc", "bl_smc", "pd", "composite"] {
        let spec = ControllerSpec::default_for(name).expect("known controller");
        let mut c = build_controller(&spec, model, &xd[..n], Some(1e-4), &[]).map_err(|e| CliError::failed(format!("{name}: {e}")))?;
        let mut z = vec![0.0; c.n_internal()];
        let mut zdot = z.clone();
        let mut u = vec![0.0; n];
        let rs = ReferenceSample { x_des: &xd, xdot_des: &xdd };
        c.init_internal(0.0, &xs[0], &rs, &mut z);
        out.push((
            format!("{name}_step"),
            time_median_ns(count, batches, |k| {
                c.compute(1e-3, black_box(&xs[k]), &rs, &z, black_box(&mut u), &mut zdot);
            }),
        ));
    }
    Ok(out)
}

/// The states timed: row k holds `q`, `q̇`, `q̈` (also used as τ) of state k.
pub struct States {
    /// Joint positions, one `Vec` per state.
    pub q: Vec<Vec<f64>>,
    /// Joint velocities.
    pub qd: Vec<Vec<f64>>,
    /// Joint accelerations (for `rnea`) and joint forces (for `aba`).
    pub qdd: Vec<Vec<f64>>,
}

impl States {
    /// `count` states from `seed` ([`fjm_dynamics::random::random_state`]).
    pub fn random(nv: usize, count: usize, seed: u64) -> Self {
        let mut rng = SplitMix64::new(seed);
        let mut s = States { q: Vec::with_capacity(count), qd: Vec::with_capacity(count), qdd: Vec::with_capacity(count) };
        for _ in 0..count {
            let (q, qd, qdd) = random_state(nv, &mut rng);
            s.q.push(q);
            s.qd.push(qd);
            s.qdd.push(qdd);
        }
        s
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.q.len()
    }
}

/// Median ns per call of `call(k)` over `batches` passes of `k = 0..count`.
pub fn time_median_ns(count: usize, batches: usize, mut call: impl FnMut(usize)) -> f64 {
    for k in 0..count {
        call(k);
    }
    let mut per_call: Vec<f64> = (0..batches)
        .map(|_| {
            let t0 = Instant::now();
            for k in 0..count {
                call(k);
            }
            t0.elapsed().as_nanos() as f64 / count as f64
        })
        .collect();
    per_call.sort_by(f64::total_cmp);
    let m = per_call.len() / 2;
    if per_call.len() % 2 == 1 {
        per_call[m]
    } else {
        0.5 * (per_call[m - 1] + per_call[m])
    }
}

/// Median ns per call of every algorithm in [`ALGORITHMS`], in that order.
pub fn time_algorithms(model: &Model<f64>, states: &States, batches: usize) -> Vec<(&'static str, f64)> {
    let n = model.nv();
    let count = states.len();
    let mut ws = Workspace::new(model);
    let mut out = vec![0.0; n];
    let mut mat = DMatrix::zeros(n, n);
    let (q, qd, qdd) = (&states.q, &states.qd, &states.qdd);
    let mut results = Vec::with_capacity(ALGORITHMS.len());
    for name in ALGORITHMS {
        let ns = match name {
            "rnea" => time_median_ns(count, batches, |k| {
                rnea(model, &mut ws, black_box(&q[k]), black_box(&qd[k]), black_box(&qdd[k]), black_box(&mut out));
            }),
            "crba" => time_median_ns(count, batches, |k| {
                crba(model, &mut ws, black_box(&q[k]), black_box(&mut mat));
            }),
            "aba" => time_median_ns(count, batches, |k| {
                aba(model, &mut ws, black_box(&q[k]), black_box(&qd[k]), black_box(&qdd[k]), black_box(&mut out));
            }),
            "coriolis_matrix" => time_median_ns(count, batches, |k| {
                coriolis_matrix(model, &mut ws, black_box(&q[k]), black_box(&qd[k]), black_box(&mut mat));
            }),
            "gravity" => time_median_ns(count, batches, |k| {
                gravity(model, &mut ws, black_box(&q[k]), black_box(&mut out));
            }),
            _ => unreachable!("every algorithm is listed"),
        };
        results.push((name, ns));
    }
    results
}

/// Text of the states file read by the peer benchmarks: a header line
/// `fjm-states <nv> <count>`, a line `joints <name>…` (model order), then one line per
/// state with `q`, `q̇`, `q̈/τ` (3·nv numbers); then fjm's results at state 0 for a
/// cross-check: lines `rnea …`, `aba …`, `gravity …` (nv numbers) and `crba …` (nv², row-major).
pub fn states_file(model: &Model<f64>, states: &States) -> String {
    let n = model.nv();
    let mut s = String::new();
    let _ = writeln!(s, "fjm-states {n} {}", states.len());
    let _ = writeln!(s, "joints {}", model.joint_names().join(" "));
    let row = |s: &mut String, label: &str, xs: &mut dyn Iterator<Item = f64>| {
        s.push_str(label);
        for x in xs {
            let _ = write!(s, " {x:e}");
        }
        s.push('\n');
    };
    for k in 0..states.len() {
        let mut it = states.q[k].iter().chain(&states.qd[k]).chain(&states.qdd[k]).copied();
        row(&mut s, "state", &mut it);
    }
    let mut ws = Workspace::new(model);
    let (q, qd, qdd) = (&states.q[0], &states.qd[0], &states.qdd[0]);
    let mut out = vec![0.0; n];
    rnea(model, &mut ws, q, qd, qdd, &mut out);
    row(&mut s, "rnea", &mut out.iter().copied());
    aba(model, &mut ws, q, qd, qdd, &mut out);
    row(&mut s, "aba", &mut out.iter().copied());
    gravity(model, &mut ws, q, &mut out);
    row(&mut s, "gravity", &mut out.iter().copied());
    let mut d = DMatrix::zeros(n, n);
    crba(model, &mut ws, q, &mut d);
    row(&mut s, "crba", &mut d.transpose().iter().copied());
    s
}

/// Runs `fjm bench`.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let robot = super::robot::load_robot_with(&args.urdf, None, args.repair_inertia, args.mimic)?;
    let model = &robot.model;
    let states = States::random(model.nv(), args.states as usize, args.seed);
    if let Some(path) = &args.dump_states {
        std::fs::write(path, states_file(model, &states)).map_err(|e| CliError::failed(format!("cannot write {}: {e}", path.display())))?;
    }
    let mut results: Vec<(String, f64)> =
        time_algorithms(model, &states, args.batches as usize).into_iter().map(|(n, v)| (n.to_string(), v)).collect();
    if let Some(drives) = &args.drives {
        let (_, fjm) = super::robot::load_fjm(&args.urdf, drives, args.repair_inertia, args.mimic)?;
        results.extend(time_fjm(&fjm, &states, args.batches as usize)?);
    }
    if args.json {
        let mut obj = serde_json::Map::new();
        obj.insert("nv".into(), model.nv().into());
        obj.insert("joint_names".into(), model.joint_names().to_vec().into());
        obj.insert("states".into(), args.states.into());
        obj.insert("batches".into(), args.batches.into());
        for (name, ns) in &results {
            obj.insert(name.clone(), (*ns).into());
        }
        println!("{}", serde_json::to_string_pretty(&obj).map_err(|e| CliError::failed(e.to_string()))?);
    } else {
        println!("{}: nv = {} ({})", args.urdf.display(), model.nv(), model.joint_names().join(", "));
        println!("median ns per call over {} batches of {} states:", args.batches, args.states);
        for (name, ns) in &results {
            println!("  {name:<16} {ns:>10.1} ns");
        }
    }
    Ok(())
}
