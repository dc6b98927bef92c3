//! `fjm bench SCENARIO.toml`: times what that scenario runs, in the interleaved rounds of
//! `bench_rounds`, on the states its own closed loop visits:
//!
//! * `aba` on the plant's rigid model (the unit of the ratios),
//! * `reference`: the scenario's reference sampled at t_k,
//! * `controller`: the scenario's controller with its gains at (t_k, x_k, z_k),
//! * `plant_step`: one control period of the plant: the held steps of the scenario's
//!   integrator (`[timing] integrator`: RK4 or IMEX; substeps of h) with
//!   the scenario's disturbances, from x_k with the applied u_k,
//! * `loop_step`: one whole sample of the loop (reference + controller + zero-order hold +
//!   plant steps + disturbances + metrics + logging, as `fjm run` does it: the trajectory writer at
//!   its decimation into `/dev/null`, the metrics, the plot trace and the report's thinned
//!   record); it runs the scenario from x(0) and starts again at its end.
//!
//! The states are the first `--states` samples of the scenario's run (x, z, u, t). Printed
//! after the table: how far `loop_step` is above the sum of its parts (reference +
//! controller + plant_step) and above controller + plant_step. Collision checks are not
//! timed.

use std::hint::black_box;
use std::path::Path;

use fjm_control::ReferenceSample;
use fjm_dynamics::{aba, Workspace};
use fjm_plant::state::StateRef;
use fjm_sim::metrics::MetricsAccumulator;
use fjm_sim::output::TrajectoryWriter;
use fjm_sim::plot::PlotTrace;
use fjm_sim::report::{metrics_options, prediction_scale};
use fjm_sim::run::Thinned;
use fjm_sim::{SampleSink, Simulation};

use super::bench::{report, BenchArgs, Derived};
use super::bench_rounds::{Summary, Timed};
use super::error::CliError;

/// A `.toml` argument is a scenario.
pub fn is_scenario(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// The states the loop visits: sample time, state, internal state, applied input, reference.
struct Visited {
    t: Vec<f64>,
    x: Vec<Vec<f64>>,
    z: Vec<Vec<f64>>,
    u: Vec<Vec<f64>>,
    x_des: Vec<Vec<f64>>,
    xdot_des: Vec<Vec<f64>>,
}

fn visited(sim: &mut Simulation, count: usize) -> Result<Visited, CliError> {
    let mut rec = sim.layout();
    {
        let mut st = sim.stepper().map_err(|d| CliError::failed(d.to_string()))?;
        for _ in 0..count {
            st.step(&mut rec).map_err(|d| CliError::failed(format!("the scenario's run: {d}")))?;
        }
    }
    let nx = sim.plant.nx();
    let (mut x_des, mut xdot_des) = (Vec::with_capacity(count), Vec::with_capacity(count));
    for &t in &rec.t {
        let (mut a, mut b) = (vec![0.0; nx], vec![0.0; nx]);
        sim.reference.sample(t, &mut a, &mut b);
        x_des.push(a);
        xdot_des.push(b);
    }
    let rows = |v: &[f64], w: usize| v.chunks(w.max(1)).map(<[f64]>::to_vec).collect::<Vec<_>>();
    let nz = rec.internal_names.len();
    Ok(Visited {
        x: rows(&rec.x, nx),
        z: if nz == 0 { vec![Vec::new(); rec.len()] } else { rows(&rec.z, nz) },
        u: rows(&rec.u, sim.plant.n()),
        t: rec.t,
        x_des,
        xdot_des,
    })
}

/// What `fjm run` hands every sample to (fjm_sim::report::execute).
struct RunSinks {
    trajectory: TrajectoryWriter,
    acc: MetricsAccumulator,
    trace: PlotTrace,
    thinned: Thinned,
}

impl SampleSink for RunSinks {
    fn sample(&mut self, s: &fjm_sim::Sample<'_>) {
        self.trajectory.sample(s);
        self.acc.sample(s);
        self.trace.sample(s);
        self.thinned.sample(s);
    }
}

/// Runs `fjm bench SCENARIO.toml`.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let loaded = super::common::load(Some(&args.urdf), None, &fjm_sim::Registry::builtin())?;
    let build = || loaded.build().map_err(|e| CliError::input(e.to_string()));
    let count = args.states as usize;
    // One simulation per timed part (each owns its controller, reference and buffers).
    let mut sim_states = build()?;
    let v = visited(&mut sim_states, count)?;
    let (mut sim_ref, mut sim_ctrl, mut sim_plant, mut sim_loop) = (build()?, build()?, build()?, build()?);
    let clock = sim_loop.clock;
    let sc = &loaded.scenario;
    let layout = sim_loop.layout();
    let null = Path::new(if cfg!(unix) { "/dev/null" } else { "fjm-bench-trajectory.csv" });
    let trajectory = TrajectoryWriter::create(null, &layout, sc.output.decimate).map_err(|e| CliError::failed(e.to_string()))?;
    let acc = MetricsAccumulator::new(&layout, &metrics_options(sc), prediction_scale(sc, &layout));
    let trace = PlotTrace::new(&layout);
    let thinned = Thinned::new(layout.clone());

    let rigid = sim_plant.plant.rigid().clone();
    let n = rigid.nv();
    let mut quantities = Vec::new();
    {
        let (v, rigid) = (&v, &rigid);
        let mut ws = Workspace::new(rigid);
        let mut out = vec![0.0; n];
        quantities.push(Timed::new("aba", move |k| {
            let x = StateRef::split(&v.x[k], n);
            aba(rigid, &mut ws, black_box(x.q), black_box(x.qd), black_box(&v.u[k]), black_box(&mut out));
        }));
    }
    {
        let v = &v;
        let reference = sim_ref.reference.as_mut();
        let nx = 4 * n;
        let (mut a, mut b) = (vec![0.0; nx], vec![0.0; nx]);
        quantities.push(Timed::new("reference", move |k| reference.sample(black_box(v.t[k]), black_box(&mut a), black_box(&mut b))));
    }
    {
        let v = &v;
        let controller = sim_ctrl.controller.as_mut();
        let mut u = vec![0.0; n];
        let mut zdot = vec![0.0; controller.n_internal()];
        quantities.push(Timed::new("controller", move |k| {
            let r = ReferenceSample { x_des: &v.x_des[k], xdot_des: &v.xdot_des[k] };
            controller.compute(v.t[k], black_box(&v.x[k]), &r, &v.z[k], black_box(&mut u), black_box(&mut zdot));
        }));
    }
    {
        let v = &v;
        let mut st = sim_plant.stepper().map_err(|d| CliError::failed(d.to_string()))?;
        let mut bad = None;
        for k in 0..v.t.len() {
            if let Err(d) = st.plant_step(k, &v.x[k], &v.u[k]) {
                bad = Some(d);
            }
        }
        if let Some(d) = bad {
            return Err(CliError::failed(format!("plant_step: {d}")));
        }
        quantities.push(Timed::new("plant_step", move |k| {
            let _ = black_box(st.plant_step(k, black_box(&v.x[k]), &v.u[k]));
        }));
    }
    {
        let mut st = sim_loop.stepper().map_err(|d| CliError::failed(d.to_string()))?;
        let mut sink = RunSinks { trajectory, acc, trace, thinned };
        quantities.push(Timed::new("loop_step", move |_k| {
            let _ = black_box(st.step(&mut sink));
        }));
    }
    let header = format!(
        "{} ({}): {} joints, {} at Ts = {:e} s, {} {} step(s) of h = {:e} s per sample",
        sc.name,
        args.urdf.display(),
        n,
        layout.controller,
        clock.ts,
        clock.substeps,
        clock.integrator.label(),
        clock.h
    );
    let extra = vec![
        ("scenario".to_string(), sc.name.clone().into()),
        ("nv".to_string(), n.into()),
        ("substeps".to_string(), clock.substeps.into()),
    ];
    report(args, &header, extra, &mut quantities, "aba", &loop_overhead)
}

/// How far `loop_step` is above the sum of its parts (medians).
fn loop_overhead(summaries: &[Summary]) -> Vec<Derived> {
    let get = |name: &str| summaries.iter().find(|s| s.name == name).map_or(f64::NAN, |s| s.time.median);
    let (r, c, p, l) = (get("reference"), get("controller"), get("plant_step"), get("loop_step"));
    let over = |sum: f64| 100.0 * (l / sum - 1.0);
    let line = format!(
        "loop_step is {:+.1} % above the sum of its parts (reference + controller + plant_step = {:.1} ns), \
         {:+.1} % above controller + plant_step ({:.1} ns)",
        over(r + c + p),
        r + c + p,
        over(c + p),
        c + p,
    );
    vec![
        ("loop_over_parts".to_string(), (l / (r + c + p)).into(), line),
        ("loop_over_controller_plant".to_string(), (l / (c + p)).into(), String::new()),
    ]
}
