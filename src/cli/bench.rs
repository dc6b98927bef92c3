//! `fjm bench ROBOT.urdf [--drives FILE] [--json]`: time per call of the rigid-body
//! algorithms and, with a drive file, of the flexible-joint plant (`plant_derivatives`, one
//! `rk4_step` at h = 1e-4 s) and of one step of every controller (`rafsmc_step`,
//! `bl_smc_step`, `pd_step`, `composite_step`; default gains, designed at the first state).
//! `fjm bench SCENARIO.toml` times what that scenario runs instead (`bench_scenario`).
//!
//! Measures what it says: `--states` seeded random states `(q, q̇, q̈)` (q̈ doubles as τ
//! for `aba`) are cycled through, every input and output goes through
//! [`std::hint::black_box`]. The quantities are timed in interleaved rounds
//! (`bench_rounds`: A B C … A B C …, one pass over all states each): reported are the median
//! over `--rounds` rounds of (pass time / states) in ns per call, its spread (IQR / median),
//! and the ratio to `aba` taken per round, then its median and spread. A spread above 10 %
//! prints a warning that the machine was disturbed.
//!
//! `--dump-states FILE` writes the very states that are timed (and the fjm results at the
//! first state) so that other libraries can be timed on the same inputs
//! (`scripts/bench_peers.sh`).

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::PathBuf;
use std::rc::Rc;

use clap::Args;
use fjm_dynamics::random::{random_state, SplitMix64};
use fjm_dynamics::{aba, coriolis_matrix, crba, gravity, rnea, Model, Workspace};
use nalgebra::DMatrix;

use super::bench_rounds::{disturbance_warnings, summarize, time_rounds, Summary, Timed, WallClock};
use super::error::CliError;

/// The algorithms timed, in report order.
pub const ALGORITHMS: [&str; 5] = ["rnea", "crba", "aba", "coriolis_matrix", "gravity"];

/// Arguments of `fjm bench`.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// The robot description, or a scenario file (`.toml`): then the scenario's own
    /// controller, reference, plant step and whole loop step are timed.
    pub urdf: PathBuf,
    /// Print JSON (`{"nv", "joint_names", "<quantity>": median ns per call, "spread",
    /// "ratio_to_aba", "ratio_spread", "disturbed", "warnings", …}`).
    #[arg(long)]
    pub json: bool,
    /// Number of seeded random states cycled through (one pass over all per quantity and round).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub states: u64,
    /// Number of timed passes over all the states, chunk by chunk (`--chunk`), every quantity
    /// once per chunk; the medians are over the rounds (passes × chunks). `--batches` is an alias.
    #[arg(long, alias = "batches", default_value_t = 51, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub rounds: u64,
    /// States per round and quantity (the rounds cycle through the chunks of the states).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub chunk: u64,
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

/// The plant and one step of each controller as timed quantities, on states near the static
/// equilibrium of the sampled configurations (θm consistent with q, small offsets).
///
/// # Errors
/// A controller that cannot be built on this plant, or a state on which one RK4 step of
/// h = 1e-4 s diverges.
pub fn fjm_quantities<'a>(model: &'a fjm_plant::FjmModel, states: &States) -> Result<Vec<Timed<'a>>, CliError> {
    use fjm_control::{build_controller, ConsistentReference, ControllerSpec, LinkTrajectory, Reference, ReferenceSample, Signal};
    use fjm_plant::state::StateMut;
    use fjm_plant::{DisturbanceInputs, PlantWorkspace, Rk4};
    let n = model.n();
    let count = states.len();
    let mut ws = PlantWorkspace::new(model);
    let xs: Vec<Vec<f64>> = (0..count)
        .map(|k| {
            let (mut x, _) = model.equilibrium(&mut ws, &states.q[k]);
            let s = StateMut::split(&mut x, n);
            for i in 0..n {
                s.qd[i] = states.qd[k][i];
                s.thetad[i] = states.qd[k][i] / model.reduction()[i];
            }
            x
        })
        .collect();
    let us: Vec<Vec<f64>> = (0..count).map(|k| states.qdd[k].iter().map(|v| 1e-2 * v).collect()).collect();
    let (xs, us) = (Rc::new(xs), Rc::new(us));
    let mut rk4 = Rk4::new(4 * n);
    let mut x = vec![0.0; 4 * n];
    for k in 0..count {
        x.copy_from_slice(&xs[k]);
        let u = &us[k];
        let mut f = |t, xx: &[f64], o: &mut [f64]| model.derivatives(&mut ws, t, xx, u, &DisturbanceInputs::NONE, o);
        if rk4.step(&mut f, 0.0, 1e-4, &mut x).is_err() {
            return Err(CliError::failed(format!("rk4_step: benchmark state {k} diverged")));
        }
    }
    let mut out = Vec::new();
    {
        let (xs, us) = (xs.clone(), us.clone());
        let mut ws = PlantWorkspace::new(model);
        let mut xdot = vec![0.0; 4 * n];
        out.push(Timed::new("plant_derivatives", move |k| {
            model.derivatives(&mut ws, 0.0, black_box(&xs[k]), black_box(&us[k]), &DisturbanceInputs::NONE, black_box(&mut xdot));
        }));
    }
    {
        let (xs, us) = (xs.clone(), us.clone());
        out.push(Timed::new("rk4_step", move |k| {
            x.copy_from_slice(&xs[k]);
            let u = &us[k];
            let mut f = |t, xx: &[f64], o: &mut [f64]| model.derivatives(&mut ws, t, xx, u, &DisturbanceInputs::NONE, o);
            let _ = black_box(rk4.step(&mut f, 0.0, 1e-4, black_box(&mut x)));
        }));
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
        let (xd, xdd, xs) = (xd.clone(), xdd.clone(), xs.clone());
        c.init_internal(0.0, &xs[0], &ReferenceSample { x_des: &xd, xdot_des: &xdd }, &mut z);
        out.push(Timed::new(format!("{name}_step"), move |k| {
            let rs = ReferenceSample { x_des: &xd, xdot_des: &xdd };
            c.compute(1e-3, black_box(&xs[k]), &rs, &z, black_box(&mut u), &mut zdot);
        }));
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

    /// True without states.
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }
}

/// Every algorithm in [`ALGORITHMS`] as a timed quantity, in that order.
pub fn algorithm_quantities<'a>(model: &'a Model<f64>, states: &'a States) -> Vec<Timed<'a>> {
    let n = model.nv();
    let (q, qd, qdd) = (&states.q, &states.qd, &states.qdd);
    ALGORITHMS
        .iter()
        .map(|&name| {
            let mut ws = Workspace::new(model);
            let mut out = vec![0.0; n];
            let mut mat = DMatrix::zeros(n, n);
            let call: Box<dyn FnMut(usize) + 'a> = match name {
                "rnea" => {
                    Box::new(move |k| rnea(model, &mut ws, black_box(&q[k]), black_box(&qd[k]), black_box(&qdd[k]), black_box(&mut out)))
                }
                "crba" => Box::new(move |k| crba(model, &mut ws, black_box(&q[k]), black_box(&mut mat))),
                "aba" => {
                    Box::new(move |k| aba(model, &mut ws, black_box(&q[k]), black_box(&qd[k]), black_box(&qdd[k]), black_box(&mut out)))
                }
                "coriolis_matrix" => {
                    Box::new(move |k| coriolis_matrix(model, &mut ws, black_box(&q[k]), black_box(&qd[k]), black_box(&mut mat)))
                }
                "gravity" => Box::new(move |k| gravity(model, &mut ws, black_box(&q[k]), black_box(&mut out))),
                _ => unreachable!("every algorithm is listed"),
            };
            Timed { name: name.to_string(), call }
        })
        .collect()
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

/// Runs `fjm bench URDF` (a scenario file goes to `bench_scenario::run`; the dispatcher
/// decides, so this module does not depend on that one).
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let robot = super::robot::load_robot_with(&args.urdf, None, args.repair_inertia, args.mimic)?;
    let model = &robot.model;
    let states = States::random(model.nv(), args.states as usize, args.seed);
    if let Some(path) = &args.dump_states {
        std::fs::write(path, states_file(model, &states)).map_err(|e| CliError::failed(format!("cannot write {}: {e}", path.display())))?;
    }
    let fjm = match &args.drives {
        Some(drives) => Some(super::robot::load_fjm(&args.urdf, drives, args.repair_inertia, args.mimic)?.1),
        None => None,
    };
    let mut quantities = algorithm_quantities(model, &states);
    if let Some(fjm) = &fjm {
        quantities.extend(fjm_quantities(fjm, &states)?);
    }
    let header = format!("{}: nv = {} ({})", args.urdf.display(), model.nv(), model.joint_names().join(", "));
    let extra = vec![("nv".to_string(), model.nv().into()), ("joint_names".to_string(), model.joint_names().to_vec().into())];
    report(args, &header, extra, &mut quantities, "aba", &|_| Vec::new())
}

/// A figure derived from the summaries: a JSON key, its value and a line of text.
pub type Derived = (String, serde_json::Value, String);

/// Times `quantities` in interleaved rounds and prints the table (or JSON): per quantity the
/// median ns per call and its spread, and the per-round ratio to `reference`; then a warning
/// per disturbed statistic. `extra` goes into the JSON object first, `derived` figures after
/// the medians (text: a line each after the table).
pub fn report(
    args: &BenchArgs,
    header: &str,
    extra: Vec<(String, serde_json::Value)>,
    quantities: &mut [Timed<'_>],
    reference: &str,
    derived: &dyn Fn(&[Summary]) -> Vec<Derived>,
) -> Result<(), CliError> {
    let load_before = load_average();
    let samples = time_rounds(quantities, args.states as usize, args.chunk as usize, args.rounds as usize, &mut WallClock::new());
    let load_after = load_average();
    let names: Vec<String> = quantities.iter().map(|q| q.name.clone()).collect();
    let r = names.iter().position(|n| n == reference);
    let summaries = summarize(&names, &samples, r);
    let warnings = disturbance_warnings(&summaries);
    let derived = derived(&summaries);
    if args.json {
        let mut obj = serde_json::Map::new();
        for (k, v) in extra {
            obj.insert(k, v);
        }
        obj.insert("states".into(), args.states.into());
        obj.insert("passes".into(), args.rounds.into());
        obj.insert("chunk".into(), args.chunk.min(args.states).into());
        obj.insert("rounds".into(), samples.first().map_or(0, Vec::len).into());
        let (mut spread, mut ratio, mut ratio_spread) = (serde_json::Map::new(), serde_json::Map::new(), serde_json::Map::new());
        for s in &summaries {
            obj.insert(s.name.clone(), s.time.median.into());
            spread.insert(s.name.clone(), s.time.spread.into());
            if let Some(rs) = s.ratio {
                ratio.insert(s.name.clone(), rs.median.into());
                ratio_spread.insert(s.name.clone(), rs.spread.into());
            }
        }
        obj.insert("spread".into(), spread.into());
        obj.insert(format!("ratio_to_{reference}"), ratio.into());
        obj.insert("ratio_spread".into(), ratio_spread.into());
        for (k, v, _) in &derived {
            obj.insert(k.clone(), v.clone());
        }
        obj.insert("disturbed".into(), (!warnings.is_empty()).into());
        obj.insert("warnings".into(), warnings.clone().into());
        obj.insert("load_average".into(), serde_json::json!([load_before, load_after]));
        outln!("{}", serde_json::to_string_pretty(&obj).map_err(|e| CliError::failed(e.to_string()))?);
    } else {
        outln!("{header}");
        outln!(
            "{} rounds ({} passes over {} states in chunks of {}), quantities interleaved in each round; median over rounds,",
            samples.first().map_or(0, Vec::len),
            args.rounds,
            args.states,
            args.chunk.min(args.states)
        );
        out!("spread = IQR / median, ");
        outln!("ratio to {reference} taken per round (1-min load average {} → {}):", fmt_load(load_before), fmt_load(load_after));
        outln!("  {:<24} {:>12} {:>7} {:>9} {:>7}", "quantity", "ns per call", "spread", format!("×{reference}"), "spread");
        for s in &summaries {
            let (ratio, rspread) = match s.ratio {
                Some(rs) => (format!("{:.3}", rs.median), format!("{:.1} %", 100.0 * rs.spread)),
                None => ("-".into(), "-".into()),
            };
            outln!("  {:<24} {:>12.1} {:>7} {ratio:>9} {rspread:>7}", s.name, s.time.median, format!("{:.1} %", 100.0 * s.time.spread));
        }
        for (_, _, line) in derived.iter().filter(|d| !d.2.is_empty()) {
            outln!("{line}");
        }
    }
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// The 1-min load average from /proc/loadavg (`None` where there is none).
fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg").ok()?.split_whitespace().next()?.parse().ok()
}

fn fmt_load(l: Option<f64>) -> String {
    l.map_or_else(|| "n/a".into(), |v| format!("{v:.2}"))
}
