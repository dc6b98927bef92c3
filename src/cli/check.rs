//! `fjm check ROBOT.urdf`: validate a URDF and print a one-screen summary.
//!
//! Exit 0 with the summary (robot, nv, each movable joint with its type, axis, parent → child
//! links and body mass including merged fixed links, total moving mass, drive hints from
//! `<transmission>`, warnings); exit 2 with one line on stderr naming the culprit otherwise.
//!
//! With `--drives FILE`, the drive table says where each input limit came from (the file's
//! table, or the URDF effort through the gear); the drive file's warnings go to stderr as
//! `warning: …`. With `--repair-inertia`, physically impossible inertia tensors are replaced
//! (named on stderr and in the summary's warnings).
//!
//! With `--q Q`, also the collision check at Q: the minimum clearance, its pair and the pairs
//! in contact (shapes from `<collision>`, `--mesh-path` for meshes). With
//! `--inertia-from-geometry DENSITY`, links without `<inertial>` get mass properties from
//! their collision shapes (off by default: the loader's strict errors stay).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use fjm_urdf::Robot;

use super::error::CliError;
use super::robot::{load_drives, load_robot_with};

/// Arguments of `fjm check`.
#[derive(Args, Debug, Clone)]
pub struct CheckArgs {
    /// The robot description.
    pub urdf: PathBuf,
    /// A drive side file to validate against the robot (`docs/drive-file.md`).
    #[arg(long)]
    pub drives: Option<PathBuf>,
    /// A configuration (comma-separated, one value per joint): report the collision clearance there.
    #[arg(long, allow_hyphen_values = true)]
    pub q: Option<String>,
    /// A directory searched for collision meshes (`package://PKG/...` and relative names); repeatable.
    #[arg(long = "mesh-path")]
    pub mesh_paths: Vec<PathBuf>,
    /// Fill missing `<inertial>` from the collision shapes at this density (kg/m^3).
    #[arg(long = "inertia-from-geometry", value_name = "DENSITY", allow_hyphen_values = true, value_parser = super::numbers::density)]
    pub inertia_from_geometry: Option<f64>,
    /// An SRDF whose `<disable_collisions>` pairs are not checked.
    #[arg(long)]
    pub srdf: Option<PathBuf>,
    /// Never check this pair of links (`LINK_A,LINK_B`); repeatable.
    #[arg(long = "disable-pair", value_name = "A,B")]
    pub disable_pairs: Vec<String>,
    /// Replace physically impossible inertia tensors by the nearest consistent ones (a warning per link).
    #[arg(long = "repair-inertia")]
    pub repair_inertia: bool,
    /// Mimic joints: `follow` their leader (default; one degree of freedom per group) or stay `independent`.
    #[arg(long, value_name = "MODE", default_value = "follow")]
    pub mimic: fjm_urdf::MimicMode,
    /// Print the report as JSON (robot, and with --q the collision report: clearance, closest
    /// pair, contacts with depths, at full f64 precision).
    #[arg(long)]
    pub json: bool,
}

/// Runs `fjm check`.
pub fn run(args: &CheckArgs) -> Result<(), CliError> {
    let robot = load_robot_with(&args.urdf, args.inertia_from_geometry, args.repair_inertia, args.mimic)?;
    let q = match &args.q {
        Some(s) => {
            let q = super::numbers::parse_vector("--q", s)?;
            super::numbers::expect_len("--q", &q, robot.model.nv())?;
            Some(q)
        }
        None => None,
    };
    let report = q.as_ref().map(|q| collision_report(&robot, q, args)).transpose()?;
    if args.json {
        let mut v = serde_json::json!({
            "robot": robot.name,
            "nv": robot.model.nv(),
            "joints": robot.model.joint_names(),
        });
        if let Some(drives) = &args.drives {
            let rep = load_drives(&robot, drives)?;
            fjm_plant::FjmModel::new(robot.model.clone(), rep.drives).map_err(|e| CliError::input(format!("{}: {e}", drives.display())))?;
            v["drives"] = serde_json::json!(drives.display().to_string());
        }
        if let (Some(r), Some(q)) = (&report, &q) {
            v["collision"] = r.json(q);
        }
        outln!("{v}");
        return Ok(());
    }
    let clearance = q.as_ref().zip(report.as_ref()).map(|(q, r)| r.text(q));
    if let Some(drives) = &args.drives {
        let report = load_drives(&robot, drives)?;
        let sources = report.limit_sources.clone();
        let model = fjm_plant::FjmModel::new(robot.model.clone(), report.drives)
            .map_err(|e| CliError::input(format!("{}: {e}", drives.display())))?;
        out!("{}", summary(&robot));
        out!("{}", drive_summary(&model, drives, &sources));
    } else {
        out!("{}", summary(&robot));
    }
    if let Some(c) = clearance {
        out!("{c}");
    }
    Ok(())
}

/// The collision check of `fjm check --q`, for the text and the JSON report.
struct CollisionReport {
    shapes: usize,
    links: usize,
    pairs: usize,
    min_clearance: Option<(f64, String, String)>,
    contacts: Vec<(String, String, f64)>,
    warnings: Vec<String>,
}

impl CollisionReport {
    fn text(&self, q: &[f64]) -> String {
        let mut out = String::new();
        let q_text: Vec<String> = q.iter().map(|x| compact(*x, 6)).collect();
        let _ = writeln!(out, "collision at q = [{}]:", q_text.join(", "));
        let _ = writeln!(
            out,
            "  {} shapes on {} links, {} pairs checked (adjacent bodies and disabled pairs skipped)",
            self.shapes, self.links, self.pairs
        );
        match &self.min_clearance {
            Some((d, a, b)) => {
                let _ = writeln!(out, "  minimum clearance: {d:.6} m between `{a}` and `{b}`");
            }
            None => {
                let _ = writeln!(out, "  minimum clearance: none (no pair to check)");
            }
        }
        if self.contacts.is_empty() {
            let _ = writeln!(out, "  in collision: no");
        } else {
            let _ = writeln!(out, "  in collision ({} pairs):", self.contacts.len());
            for (a, b, depth) in &self.contacts {
                let _ = writeln!(out, "    `{a}` - `{b}`: penetration depth {depth:.6} m");
            }
        }
        for w in &self.warnings {
            let _ = writeln!(out, "  warning: {w}");
        }
        out
    }

    fn json(&self, q: &[f64]) -> serde_json::Value {
        serde_json::json!({
            "q": q,
            "shapes": self.shapes,
            "links_with_shapes": self.links,
            "pairs_checked": self.pairs,
            "min_clearance": self.min_clearance.as_ref().map(|c| c.0),
            "closest_pair": self.min_clearance.as_ref().map(|c| [c.1.clone(), c.2.clone()]),
            "in_collision": !self.contacts.is_empty(),
            "contacts": self.contacts.iter().map(|(a, b, d)| serde_json::json!({ "links": [a, b], "depth": d })).collect::<Vec<_>>(),
            "warnings": self.warnings,
        })
    }
}

/// Runs the collision check at `q`: shapes, pairs, minimum clearance and contacts.
fn collision_report(robot: &Robot, q: &[f64], args: &CheckArgs) -> Result<CollisionReport, CliError> {
    use fjm_collision::{CollisionModelBuilder, CollisionOptions, CollisionWorkspace};
    let opts = CollisionOptions { mesh_paths: args.mesh_paths.clone() };
    let mut builder = CollisionModelBuilder::new(robot, &opts).map_err(|e| CliError::input(e.to_string()))?;
    if let Some(p) = &args.srdf {
        builder.disable_srdf_file(p).map_err(|e| CliError::input(format!("--srdf: {e}")))?;
    }
    for p in &args.disable_pairs {
        let Some((a, b)) = p.split_once(',') else {
            return Err(CliError::input(format!("--disable-pair: expected `LINK_A,LINK_B`, got `{p}`")));
        };
        builder.disable_pair(a.trim(), b.trim()).map_err(|e| CliError::input(format!("--disable-pair: {e}")))?;
    }
    let cm = builder.build();
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    let c = cm.check(&robot.model, &mut ws, q).map_err(|e| CliError::input(format!("--q: {e}")))?;
    let min_clearance = c.closest.map(|p| {
        let (a, b) = cm.pair_names(p);
        (c.min_clearance, a.to_string(), b.to_string())
    });
    let contacts = ws
        .contacts()
        .iter()
        .map(|k| {
            let (a, b) = cm.pair_names(k.pair);
            (a.to_string(), b.to_string(), k.depth)
        })
        .collect();
    Ok(CollisionReport {
        shapes: cm.n_shapes(),
        links: cm.links_with_shapes().len(),
        pairs: cm.n_pairs(),
        min_clearance,
        contacts,
        warnings: cm.warnings().to_vec(),
    })
}

/// A number with at most `digits` decimals, trailing zeros dropped (`1`, `-0.9925`).
fn compact(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// The summary printed by `fjm check`.
pub fn summary(robot: &Robot) -> String {
    let m = &robot.model;
    let mut out = String::new();
    let name = if robot.name.is_empty() { "(unnamed)" } else { robot.name.as_str() };
    let _ = write!(out, "robot `{name}`");
    if let Some(p) = &robot.source {
        let _ = write!(out, " ({})", p.display());
    }
    let g = m.gravity();
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "base: link `{}` fixed at the world origin; gravity ({}, {}, {}) m/s^2",
        m.root_link(),
        compact(g[0], 4),
        compact(g[1], 4),
        compact(g[2], 4)
    );
    match m.coupling() {
        None => {
            let _ = writeln!(out, "nv = {}", m.nv());
        }
        Some(_) => {
            let _ = writeln!(out, "nv = {} ({} movable joints, {} follow a leader: <mimic>)", m.nv(), m.nb(), m.nb() - m.nv());
        }
    }

    let masses = m.body_masses();
    let mut rows: Vec<[String; 6]> = vec![["#", "joint", "type", "axis", "parent -> child", "mass [kg]"].map(String::from)];
    for (i, j) in robot.joints.iter().enumerate() {
        let merged: Vec<&str> = m
            .link_frames()
            .iter()
            .filter(|(link, body, _)| *body == Some(i) && link != m.body_link(i))
            .map(|(link, _, _)| link.as_str())
            .collect();
        let mut mass = format!("{:.3}", masses.get(i).copied().unwrap_or(0.0));
        if !merged.is_empty() {
            let _ = write!(mass, " (incl. {})", merged.join(", "));
        }
        let axis = format!("{} {} {}", compact(j.axis[0], 4), compact(j.axis[1], 4), compact(j.axis[2], 4));
        let kind = match (&j.mimic, m.coupling()) {
            (Some(mm), Some(c)) if c.is_follower(i) => {
                format!(
                    "{} (follows {}: × {} + {})",
                    j.kind,
                    m.joint_names()[c.dof_of_body(i)],
                    compact(c.multiplier(i), 6),
                    compact(c.offset(i), 6)
                )
            }
            (Some(mm), _) => format!("{} (mimics {}, independent)", j.kind, mm.joint),
            (None, _) => j.kind.to_string(),
        };
        rows.push([i.to_string(), j.name.clone(), kind, axis, format!("{} -> {}", j.parent_link, j.child_link), mass]);
    }
    if m.nb() > 0 {
        let _ = writeln!(out);
        let widths: Vec<usize> = (0..6).map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
        for r in &rows {
            let mut line = String::new();
            for (c, cell) in r.iter().enumerate() {
                if c + 1 == r.len() {
                    line.push_str(cell);
                } else {
                    let _ = write!(line, "{cell:<w$}  ", w = widths[c]);
                }
            }
            let _ = writeln!(out, "  {}", line.trim_end());
        }
    }
    let _ = writeln!(out, "total moving mass: {:.3} kg", m.moving_mass());
    if !robot.filled_inertia.is_empty() {
        let _ = writeln!(out, "inertia from collision geometry: {}", robot.filled_inertia.join(", "));
    }

    let hints: Vec<String> = robot
        .drive_hints
        .iter()
        .filter(|h| h.rotor_inertia.is_some() || h.gear_ratio.is_some())
        .map(|h| {
            let mut s = format!("  {}:", h.joint);
            if let Some(n) = h.gear_ratio {
                let _ = write!(s, " gear ratio {n}");
            }
            if let Some(j) = h.rotor_inertia {
                let _ = write!(s, " rotor inertia {j:e} kg m^2");
            }
            s
        })
        .collect();
    if !hints.is_empty() {
        let _ = writeln!(out, "drive hints from <transmission>:");
        for h in hints {
            let _ = writeln!(out, "{h}");
        }
    }
    if robot.warnings.is_empty() {
        let _ = writeln!(out, "warnings: none");
    } else {
        let _ = writeln!(out, "warnings ({}):", robot.warnings.len());
        for w in &robot.warnings {
            let _ = writeln!(out, "  - {w}");
        }
    }
    out
}

/// The drive table printed by `fjm check --drives`: what the plant uses per joint, and where
/// each input limit came from (`sources`, one per joint; empty: not shown).
pub fn drive_summary(model: &fjm_plant::FjmModel, path: &Path, sources: &[fjm_plant::LimitSource]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "drives ({}): every movable joint has a motor, a gearbox and a spring", path.display());
    let _ = writeln!(
        out,
        "{:<22} {:>8} {:>8} {:>11} {:>11} {:>11} {:>11} {:>11} {:>9}  limit from",
        "joint", "input", "N", "J [kg m2]", "Ks [Nm/rad]", "B+b_emf", "b_link", "k_u", "limit"
    );
    for (k, (name, d)) in model.joint_names().iter().zip(model.drives()).enumerate() {
        let limit = d.input_limit.map_or("-".to_string(), |l| compact(l, 4));
        let source = sources.get(k).map_or(String::new(), |s| match s {
            fjm_plant::LimitSource::UrdfEffort { effort } => {
                use fjm_plant::{DriveKind, InputKind};
                let through = match (d.kind, d.input) {
                    (DriveKind::Motor, InputKind::Torque) => " / N",
                    (DriveKind::Motor, InputKind::Voltage) => " / (N k_u)",
                    (DriveKind::Lumped, InputKind::Voltage) => " / K1",
                    (DriveKind::Lumped, InputKind::Torque) => "",
                };
                format!("URDF effort {}{through}", compact(*effort, 4))
            }
            other => other.to_string(),
        });
        let _ = writeln!(
            out,
            "{:<22} {:>8} {:>8} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>9}  {source}",
            name,
            d.input.as_str(),
            compact(1.0 / d.reduction, 3),
            d.rotor_inertia,
            d.stiffness,
            d.total_motor_damping(),
            d.link_damping,
            d.input_gain,
            limit
        );
    }
    out
}
