//! What the 3-D replay draws: the robot's shapes on its bodies, the obstacles, and the body
//! poses at the replay frames from [`fjm_dynamics::forward_kinematics`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use fjm_dynamics::spatial::rpy;
use fjm_dynamics::{forward_kinematics, Model, Transform, Workspace};
use fjm_urdf::{CollisionGeometry, Robot};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde::Serialize;

use super::b64::{f32s, f64s};
use crate::collision::ObstacleSpec;
use crate::run::Record;

/// At most this many bytes of mesh vertices are embedded (all meshes together); meshes
/// beyond it are left out with a note.
pub const MESH_BUDGET_BYTES: usize = 3_000_000;

/// Replay frames per second of simulated time, at most.
pub const REPLAY_FPS: f64 = 50.0;

/// At most this many replay frames per run.
pub const MAX_REPLAY_FRAMES: usize = 3000;

/// One drawable shape fixed to a body (`body`: index into the model's bodies, `None`: the
/// base), placed by `pos` and `quat` (x, y, z, w) in the body frame.
#[derive(Clone, Debug, Serialize)]
pub struct Shape {
    /// The URDF link it belongs to.
    pub link: String,
    /// Body index, `None` for the fixed base.
    pub body: Option<usize>,
    /// Position in the body frame \[m\].
    pub pos: [f64; 3],
    /// Orientation in the body frame, quaternion x, y, z, w.
    pub quat: [f64; 4],
    /// `box`, `cylinder` (axis z), `sphere` or `mesh`.
    pub kind: &'static str,
    /// Box edge lengths; cylinder radius, length; sphere radius; mesh scale.
    pub dims: Vec<f64>,
    /// Index into [`Scene::meshes`] for a mesh.
    pub mesh: Option<usize>,
    /// Colour, red, green, blue, alpha in [0, 1].
    pub rgba: [f64; 4],
    /// `visual`, `collision` (drawn from `<collision>` when the link has no drawable visual)
    /// or `skeleton` (a stick figure for a body with nothing else drawable).
    pub source: &'static str,
}

/// An obstacle in the world frame.
#[derive(Clone, Debug, Serialize)]
pub struct ObstacleShape {
    /// Its name.
    pub name: String,
    /// `box`, `cylinder` (axis z), `sphere` or `plane` (`dims` = its normal).
    pub kind: &'static str,
    /// As in [`Shape::dims`]; the normal for a plane.
    pub dims: Vec<f64>,
    /// Position (a point of a plane) \[m\].
    pub pos: [f64; 3],
    /// Orientation, quaternion x, y, z, w.
    pub quat: [f64; 4],
}

/// The robot's geometry for the replay.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Scene {
    /// Body names (the child link of each movable joint; joint i moves body i), in model
    /// order (mimic followers included).
    pub bodies: Vec<String>,
    /// Per body, the degree of freedom that drives it (itself, or a mimic follower's leader):
    /// the index into the joints, the deflections and q.
    pub body_dof: Vec<usize>,
    /// The shapes on the bodies and the base.
    pub shapes: Vec<Shape>,
    /// Triangle soups (base64 little-endian f32 x, y, z per vertex, three vertices per
    /// triangle, unscaled).
    pub meshes: Vec<String>,
    /// Obstacles of the `[collision]` section.
    pub obstacles: Vec<ObstacleShape>,
    /// What could not be drawn, and what was drawn from `<collision>` instead.
    pub notes: Vec<String>,
}

fn quat_of(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    [q.i, q.j, q.k, q.w]
}

/// Position and rotation of a frame given as `ᴮX_A` (B's pose in A).
fn pose_of(x: &Transform<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    (x.r, x.e.transpose())
}

/// Reads the geometry of `robot`: `<visual>` shapes (colours from their materials), and for
/// every link without a drawable visual its `<collision>` shapes in grey. Meshes (STL,
/// COLLADA, OBJ, read by [`fjm_collision::mesh::read_triangles`]) are resolved like
/// collision meshes (relative to the URDF, then `mesh_paths`); other formats are skipped
/// with a note.
pub fn scene(robot: &Robot, mesh_paths: &[PathBuf], obstacles: &[ObstacleSpec]) -> Scene {
    let model = &robot.model;
    let mut frames: HashMap<&str, (Option<usize>, Transform<f64>)> = HashMap::new();
    frames.insert(model.root_link(), (None, Transform::identity()));
    for (name, body, x) in model.link_frames() {
        frames.insert(name.as_str(), (*body, *x));
    }
    let bodies: Vec<String> = robot.joints.iter().map(|j| j.child_link.clone()).collect();
    let body_dof = (0..model.nb()).map(|i| model.coupling().map_or(i, |c| c.dof_of_body(i))).collect();
    let base_dir = robot.source.as_deref().and_then(Path::parent);
    let mut sc = Scene { bodies, body_dof, ..Default::default() };
    let mut mesh_index: HashMap<PathBuf, Option<usize>> = HashMap::new();
    let mut mesh_bytes = 0usize;
    let mut drawn_links: Vec<&str> = Vec::new();
    // Meshes that cannot be found, by reason: one note per reason (a vendor URDF without its
    // meshes would otherwise list every link twice).
    let mut unresolved: Vec<(String, Vec<(String, String)>)> = Vec::new();
    let mut place = |sc: &mut Scene,
                     link: &str,
                     xyz: &[f64; 3],
                     rpy_: &[f64; 3],
                     g: &CollisionGeometry,
                     rgba: [f64; 4],
                     source: &'static str|
     -> bool {
        let Some((body, x)) = frames.get(link) else { return false };
        let (kind, dims, mesh) = match g {
            CollisionGeometry::Box { size } => ("box", size.to_vec(), None),
            CollisionGeometry::Cylinder { radius, length } => ("cylinder", vec![*radius, *length], None),
            CollisionGeometry::Sphere { radius } => ("sphere", vec![*radius], None),
            CollisionGeometry::Mesh { filename, scale } => {
                let path = match fjm_urdf::mesh::resolve(filename, base_dir, mesh_paths) {
                    Ok(p) => p,
                    Err(e) => {
                        let entry = (format!("link `{link}`: {source} mesh `{filename}`"), format!("{link} ({source})"));
                        let reason = e.to_string();
                        match unresolved.iter_mut().find(|(r, _)| *r == reason) {
                            Some((_, v)) => v.push(entry),
                            None => unresolved.push((reason, vec![entry])),
                        }
                        return false;
                    }
                };
                let k = match mesh_index.get(&path) {
                    Some(k) => *k,
                    None => {
                        let k = load_mesh(&path, &mut mesh_bytes)
                            .map_err(|e| sc.notes.push(format!("link `{link}`: {source} mesh `{filename}` {e}; not drawn")));
                        let k = k.ok().map(|m| {
                            sc.meshes.push(m);
                            sc.meshes.len() - 1
                        });
                        mesh_index.insert(path, k);
                        k
                    }
                };
                let Some(k) = k else { return false };
                ("mesh", scale.to_vec(), Some(k))
            }
            _ => {
                sc.notes.push(format!("link `{link}`: a {source} geometry of a kind the report does not draw"));
                return false;
            }
        };
        let (p, r) = pose_of(x);
        let ro = rpy(rpy_[0], rpy_[1], rpy_[2]);
        let pos = p + r * Vector3::from(*xyz);
        sc.shapes.push(Shape {
            link: link.to_string(),
            body: *body,
            pos: [pos.x, pos.y, pos.z],
            quat: quat_of(&(r * ro)),
            kind,
            dims,
            mesh,
            rgba,
            source,
        });
        true
    };
    for v in &robot.visuals {
        let rgba = v.material.as_ref().and_then(|m| m.rgba).unwrap_or([0.75, 0.75, 0.78, 1.0]);
        if place(&mut sc, &v.link, &v.xyz, &v.rpy, &v.geometry, rgba, "visual") {
            drawn_links.push(v.link.as_str());
        }
    }
    let mut from_collision: Vec<&str> = Vec::new();
    for c in &robot.collisions {
        if !drawn_links.contains(&c.link.as_str())
            && place(&mut sc, &c.link, &c.xyz, &c.rpy, &c.geometry, [0.62, 0.64, 0.68, 1.0], "collision")
            && !from_collision.contains(&c.link.as_str())
        {
            from_collision.push(c.link.as_str());
        }
    }
    for (reason, entries) in unresolved {
        if let [(one, _)] = &entries[..] {
            sc.notes.push(format!("{one} {reason}; not drawn"));
        } else {
            // The first dozen by name; the rest counted.
            const LISTED: usize = 12;
            let short: Vec<&str> = entries.iter().take(LISTED).map(|(_, s)| s.as_str()).collect();
            let more = entries.len().saturating_sub(LISTED);
            let more = if more > 0 { format!(" and {more} more") } else { String::new() };
            sc.notes.push(format!(
                "{} meshes {reason}, not drawn (the first: {}): {}{more}",
                entries.len(),
                entries[0].0,
                short.join(", ")
            ));
        }
    }
    if !from_collision.is_empty() {
        sc.notes.push(format!("drawn from <collision> (no drawable <visual>): {}", from_collision.join(", ")));
    }
    skeleton(model, &mut sc);
    for (k, o) in obstacles.iter().enumerate() {
        let o = o.to_obstacle(k);
        let q = quat_of(&rpy(o.rpy[0], o.rpy[1], o.rpy[2]));
        let (kind, dims) = match o.shape {
            fjm_collision::ObstacleShape::Box { size } => ("box", size.to_vec()),
            fjm_collision::ObstacleShape::Sphere { radius } => ("sphere", vec![radius]),
            fjm_collision::ObstacleShape::Cylinder { radius, length } => ("cylinder", vec![radius, length]),
            fjm_collision::ObstacleShape::Plane { normal } => ("plane", normal.to_vec()),
        };
        sc.obstacles.push(ObstacleShape { name: o.name, kind, dims, pos: o.xyz, quat: q });
    }
    sc
}

/// Half the largest extent of a shape (a mesh counts as large: its size is not known here).
fn half_extent(s: &Shape) -> f64 {
    match s.kind {
        "box" => s.dims.iter().fold(0.0, |m: f64, &d| m.max(0.5 * d)),
        "cylinder" => s.dims[0].max(0.5 * s.dims[1]),
        "sphere" => s.dims[0],
        _ => f64::INFINITY,
    }
}

/// A stick figure for the bodies on which nothing could be drawn, or nothing larger than the
/// figure's own radius (a vendor URDF whose meshes are not at hand, placeholder spheres of a
/// millimetre): on each such body, and then also on a bare base, a sphere at its origin and a
/// cylinder from it to every child joint and to the origin of every fixed link merged into it
/// (its frame in the body). Radius: 6 % of the mean segment length, at least 5 mm. Adds a note
/// naming the links so drawn.
fn skeleton(model: &Model<f64>, sc: &mut Scene) {
    let nb = model.nb();
    // Segment ends (body, end in the body frame), in a fixed order so that the radius, a sum
    // over them, is the same in every run: child joints, then merged fixed links.
    let ends: Vec<(Option<usize>, Vector3<f64>)> = (0..nb)
        .map(|i| (model.parent(i), pose_of(model.x_tree(i)).0))
        .chain(model.link_frames().iter().map(|(_, body, x)| (*body, pose_of(x).0)))
        .collect();
    let lengths: Vec<f64> = ends.iter().map(|(_, p)| p.norm()).filter(|&l| l > 1e-9).collect();
    let mean = if lengths.is_empty() { 0.1 } else { lengths.iter().sum::<f64>() / lengths.len() as f64 };
    let radius = (0.06 * mean).max(0.005);
    let seen = |b: Option<usize>| sc.shapes.iter().any(|s| s.body == b && half_extent(s) >= radius);
    let bare_bodies: Vec<Option<usize>> = (0..nb).map(Some).filter(|&b| !seen(b)).collect();
    if bare_bodies.is_empty() {
        return;
    }
    let bare: Vec<Option<usize>> = std::iter::once(None).filter(|&b| !seen(b)).chain(bare_bodies).collect();
    let link_of = |b: Option<usize>| b.map_or(model.root_link(), |i| model.body_link(i)).to_string();
    let rgba = [0.55, 0.6, 0.7, 1.0];
    let mut names = Vec::new();
    for &b in &bare {
        let link = link_of(b);
        sc.shapes.push(Shape {
            link: link.clone(),
            body: b,
            pos: [0.0; 3],
            quat: [0.0, 0.0, 0.0, 1.0],
            kind: "sphere",
            dims: vec![1.5 * radius],
            mesh: None,
            rgba,
            source: "skeleton",
        });
        for (_, p) in ends.iter().filter(|(body, _)| *body == b) {
            let len = p.norm();
            if len <= 1e-9 {
                continue;
            }
            // The cylinder's axis (z) along p; antiparallel to z: a half turn about x.
            let q = UnitQuaternion::rotation_between(&Vector3::z(), p)
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
            let mid = p * 0.5;
            sc.shapes.push(Shape {
                link: link.clone(),
                body: b,
                pos: [mid.x, mid.y, mid.z],
                quat: [q.i, q.j, q.k, q.w],
                kind: "cylinder",
                dims: vec![radius, len],
                mesh: None,
                rgba,
                source: "skeleton",
            });
        }
        names.push(link);
    }
    sc.notes.push(format!("drawn as a stick figure (nothing else drawable): {}", names.join(", ")));
}

fn load_mesh(path: &Path, budget_used: &mut usize) -> Result<String, String> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let Some(format) = fjm_collision::mesh::format_name(&ext) else {
        return Err(format!("at {} is not a mesh format fjm reads (STL, COLLADA .dae, OBJ)", path.display()));
    };
    let bytes = std::fs::read(path).map_err(|e| format!("cannot be read at {}: {e}", path.display()))?;
    let tris = fjm_collision::mesh::read_triangles(&bytes, &ext, path)
        .map_err(|e| format!("at {} is not a valid {format} file: {e}", path.display()))?;
    let size = tris.len() * 36;
    if *budget_used + size > MESH_BUDGET_BYTES {
        return Err(format!("at {} would exceed the report's mesh budget of {} MB", path.display(), MESH_BUDGET_BYTES / 1_000_000));
    }
    *budget_used += size;
    let flat: Vec<f32> = tris.iter().flatten().flatten().map(|&v| v as f32).collect();
    Ok(f32s(&flat))
}

/// The record samples shown by the replay: evenly spaced in time at no more than
/// [`REPLAY_FPS`] per simulated second and [`MAX_REPLAY_FRAMES`] in all, always the first
/// and the last sample.
pub fn replay_frames(t: &[f64]) -> Vec<usize> {
    let len = t.len();
    if len == 0 {
        return Vec::new();
    }
    let duration = (t[len - 1] - t[0]).max(0.0);
    let want = ((duration * REPLAY_FPS).ceil() as usize + 1).clamp(1, MAX_REPLAY_FRAMES).min(len);
    if want <= 1 {
        return vec![0];
    }
    let mut out: Vec<usize> = (0..want).map(|j| ((j as f64) * (len - 1) as f64 / (want - 1) as f64).round() as usize).collect();
    out.dedup();
    out
}

/// Body poses at the given samples, from fjm's forward kinematics of `q(k)` (`desired`: of
/// `q_d(k)`): per frame, per body (all `nb`, mimic followers included), position x, y, z and
/// quaternion x, y, z, w (7 numbers).
pub fn body_poses(model: &Model<f64>, rec: &Record, frames: &[usize], desired: bool) -> Vec<f64> {
    let (n, nb) = (model.nv(), model.nb());
    let mut ws = Workspace::new(model);
    let mut out = Vec::with_capacity(frames.len() * nb * 7);
    for &k in frames {
        let x = if desired { rec.x_des(k) } else { rec.x(k) };
        forward_kinematics(model, &mut ws, &x[..n]);
        for i in 0..nb {
            let (p, r) = pose_of(ws.body_transform(i));
            out.extend_from_slice(&[p.x, p.y, p.z]);
            out.extend_from_slice(&quat_of(&r));
        }
    }
    out
}

/// [`body_poses`] encoded for the page.
pub fn body_poses_b64(model: &Model<f64>, rec: &Record, frames: &[usize], desired: bool) -> String {
    f64s(&body_poses(model, rec, frames, desired))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_spaced_and_keep_the_ends() {
        let t: Vec<f64> = (0..=100_000).map(|k| k as f64 * 1e-4).collect();
        let f = replay_frames(&t);
        assert_eq!(f.len(), 501);
        assert_eq!((f[0], *f.last().unwrap()), (0, 100_000));
        assert!(f.windows(2).all(|w| w[1] - w[0] == 200));
        assert_eq!(replay_frames(&[0.0]), vec![0]);
        assert!(replay_frames(&[]).is_empty());
        let long: Vec<f64> = (0..=1_000_000).map(|k| k as f64 * 1e-3).collect();
        assert_eq!(replay_frames(&long).len(), MAX_REPLAY_FRAMES);
    }

    #[test]
    fn quaternion_round_trip() {
        let r = rpy(0.3, -1.2, 2.9);
        let [x, y, z, w] = quat_of(&r);
        let back = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z)).to_rotation_matrix();
        assert!((back.matrix() - r).abs().max() < 1e-14);
    }
}
