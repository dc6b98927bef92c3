//! `fjm dynamics ROBOT.urdf --q Q [--v V] [--a A] [--tau TAU] [--json]`: the rigid-body
//! dynamics quantities at one state.
//!
//! Vectors are comma-separated, one value per degree of freedom in model order
//! (`fjm check` lists it); `v` and `a` default to zero. With `--json` one JSON object is
//! printed with the keys `robot`, `joint_names`, `q`, `v`, `a`, `mass_matrix` D(q) (row-major
//! nested lists), `coriolis_matrix` C(q, v), `bias` C v + g, `gravity` g(q), `rnea`
//! D a + C v + g and, when `--tau` is given, `tau` and `aba` D⁻¹(τ − C v − g). Without it the
//! same as a table.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use fjm_dynamics::{aba, bias, coriolis_matrix, crba, gravity, rnea, Workspace};
use nalgebra::DMatrix;
use serde::Serialize;

use super::error::CliError;
use super::numbers::{expect_len, parse_vector};
use super::robot::load_robot_with;

/// Arguments of `fjm dynamics`.
#[derive(Args, Debug, Clone)]
pub struct DynamicsArgs {
    /// The robot description.
    pub urdf: PathBuf,
    /// Joint positions, comma-separated (rad or m), one per degree of freedom.
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub q: String,
    /// Joint velocities (default zero).
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub v: Option<String>,
    /// Joint accelerations for `rnea` (default zero).
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub a: Option<String>,
    /// Joint forces: also compute the forward dynamics `aba`.
    #[arg(long, value_name = "TAU", allow_hyphen_values = true)]
    pub tau: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Replace physically impossible inertia tensors by the nearest consistent ones (a warning per link).
    #[arg(long = "repair-inertia")]
    pub repair_inertia: bool,
    /// Mimic joints: `follow` their leader (default; one degree of freedom per group) or stay `independent`.
    #[arg(long, value_name = "MODE", default_value = "follow")]
    pub mimic: fjm_urdf::MimicMode,
}

/// Everything `fjm dynamics` computes, in output order.
#[derive(Serialize, Debug, Clone)]
pub struct DynamicsReport {
    /// Robot name.
    pub robot: String,
    /// Movable joints in model order.
    pub joint_names: Vec<String>,
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub v: Vec<f64>,
    /// Joint accelerations.
    pub a: Vec<f64>,
    /// Joint forces, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau: Option<Vec<f64>>,
    /// D(q), rows.
    pub mass_matrix: Vec<Vec<f64>>,
    /// C(q, v), rows.
    pub coriolis_matrix: Vec<Vec<f64>>,
    /// C(q, v) v + g(q).
    pub bias: Vec<f64>,
    /// g(q).
    pub gravity: Vec<f64>,
    /// D(q) a + C(q, v) v + g(q).
    pub rnea: Vec<f64>,
    /// D(q)⁻¹ (τ − C v − g), when `tau` is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aba: Option<Vec<f64>>,
}

/// Parses an option's vector: numbers, finite, one per degree of freedom.
fn vector(option: &str, s: Option<&str>, n: usize) -> Result<Vec<f64>, CliError> {
    let Some(s) = s else { return Ok(vec![0.0; n]) };
    let v = parse_vector(option, s)?;
    expect_len(option, &v, n)?;
    Ok(v)
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// Computes the report for `args` (the robot is loaded from `args.urdf`).
pub fn compute(args: &DynamicsArgs) -> Result<DynamicsReport, CliError> {
    let robot = load_robot_with(&args.urdf, None, args.repair_inertia, args.mimic)?;
    let model = &robot.model;
    let n = model.nv();
    let q = vector("--q", Some(&args.q), n)?;
    let v = vector("--v", args.v.as_deref(), n)?;
    let a = vector("--a", args.a.as_deref(), n)?;
    let tau = args.tau.as_deref().map(|t| vector("--tau", Some(t), n)).transpose()?;

    let mut ws = Workspace::new(model);
    let mut d = DMatrix::zeros(n, n);
    crba(model, &mut ws, &q, &mut d);
    let mut c = DMatrix::zeros(n, n);
    coriolis_matrix(model, &mut ws, &q, &v, &mut c);
    let mut b = vec![0.0; n];
    bias(model, &mut ws, &q, &v, &mut b);
    let mut g = vec![0.0; n];
    gravity(model, &mut ws, &q, &mut g);
    let mut id = vec![0.0; n];
    rnea(model, &mut ws, &q, &v, &a, &mut id);
    let fd = tau.as_ref().map(|t| {
        let mut qdd = vec![0.0; n];
        aba(model, &mut ws, &q, &v, t, &mut qdd);
        qdd
    });
    Ok(DynamicsReport {
        robot: robot.name.clone(),
        joint_names: model.joint_names().to_vec(),
        q,
        v,
        a,
        tau,
        mass_matrix: rows(&d),
        coriolis_matrix: rows(&c),
        bias: b,
        gravity: g,
        rnea: id,
        aba: fd,
    })
}

/// Runs `fjm dynamics`.
pub fn run(args: &DynamicsArgs) -> Result<(), CliError> {
    let report = compute(args)?;
    if args.json {
        let s = serde_json::to_string(&report).map_err(|e| CliError::failed(format!("cannot write JSON: {e}")))?;
        outln!("{s}");
    } else {
        out!("{}", table(&report));
    }
    Ok(())
}

fn num(x: f64) -> String {
    if x == 0.0 || (1e-3..1e5).contains(&x.abs()) {
        format!("{x:.6}")
    } else {
        format!("{x:.4e}")
    }
}

/// The report as a readable table.
pub fn table(r: &DynamicsReport) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "robot `{}`, nv = {}", r.robot, r.joint_names.len());
    let wn = r.joint_names.iter().map(|s| s.chars().count()).max().unwrap_or(0).max(5);
    let mut cols: Vec<(&str, &[f64])> = vec![("q", &r.q), ("v", &r.v), ("a", &r.a)];
    if let Some(t) = &r.tau {
        cols.push(("tau", t));
    }
    cols.extend([("gravity", r.gravity.as_slice()), ("bias", &r.bias), ("rnea", &r.rnea)]);
    if let Some(x) = &r.aba {
        cols.push(("aba", x));
    }
    let w = 13;
    let _ = write!(out, "\n{:<wn$}", "joint");
    for (h, _) in &cols {
        let _ = write!(out, " {h:>w$}");
    }
    let _ = writeln!(out);
    for (i, name) in r.joint_names.iter().enumerate() {
        let _ = write!(out, "{name:<wn$}");
        for (_, v) in &cols {
            let _ = write!(out, " {:>w$}", num(v[i]));
        }
        let _ = writeln!(out);
    }
    let _ = writeln!(
        out,
        "\nbias = C(q,v) v + g(q); rnea = D(q) a + bias{}",
        if r.aba.is_some() { "; aba = D(q)^-1 (tau - bias)" } else { "" }
    );
    for (title, m) in [("mass matrix D(q)", &r.mass_matrix), ("Coriolis matrix C(q, v)", &r.coriolis_matrix)] {
        let _ = writeln!(out, "\n{title}:");
        for (i, row) in m.iter().enumerate() {
            let _ = write!(out, "{:<wn$}", r.joint_names[i]);
            for x in row {
                let _ = write!(out, " {:>w$}", num(*x));
            }
            let _ = writeln!(out);
        }
    }
    out
}
