//! One collision check: poses from forward kinematics, then the signed clearance of every
//! pair (the clearance kernel), folded into a [`Check`].

use fjm_dynamics::{forward_kinematics, Model, Workspace};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;

use crate::shape::pose_of;
use crate::{penetration, CollisionModel};

/// Which two things a pair is: shape indices `a < b` into the link shapes, or a link shape
/// and an obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pair {
    /// Two link shapes (indices into [`CollisionModel::shape_link`]).
    SelfPair(usize, usize),
    /// A link shape and an obstacle (index into [`CollisionModel::obstacles`]).
    Obstacle(usize, usize),
}

/// A pair in contact (signed clearance ≤ 0) at a check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The pair.
    pub pair: Pair,
    /// Penetration depth (m, ≥ 0).
    pub depth: f64,
}

/// The result of one check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Check {
    /// Smallest signed clearance over the pairs (m): the distance when apart, minus the
    /// penetration depth in contact; `+∞` when there is no pair.
    pub min_clearance: f64,
    /// The pair with the smallest clearance.
    pub closest: Option<Pair>,
    /// Number of pairs in contact (listed in [`CollisionWorkspace::contacts`]).
    pub n_contacts: usize,
    /// The deepest contact.
    pub deepest: Option<Contact>,
}

impl Check {
    /// Whether any pair is in contact.
    pub fn in_contact(&self) -> bool {
        self.n_contacts > 0
    }
}

/// Buffers for [`CollisionModel::check`], sized once for one finished model.
#[derive(Clone, Debug)]
pub struct CollisionWorkspace {
    dynamics: Workspace<f64>,
    /// World pose per body (index 0: the base, then body i at i + 1).
    body_pose: Vec<Pose>,
    /// World pose per link shape.
    shape_pose: Vec<Pose>,
    /// World centre of each link shape's bounding sphere.
    shape_center: Vec<Vector>,
    /// The pair count of the model it was built for.
    pairs: usize,
    contacts: Vec<Contact>,
    /// Pairs apart whose distance parry's GJK left with a gap above [`APART_TOL`]: the pair,
    /// the lower bound and the direction it was found along.
    pending: Vec<(Pair, f64, Vector)>,
}

impl CollisionWorkspace {
    /// Buffers for the dynamics `model` and the finished collision model `cm`.
    pub fn new(model: &Model<f64>, cm: &CollisionModel) -> Self {
        Self {
            dynamics: Workspace::new(model),
            body_pose: vec![Pose::IDENTITY; model.nb() + 1],
            shape_pose: vec![Pose::IDENTITY; cm.shapes.len()],
            shape_center: vec![Vector::ZERO; cm.shapes.len()],
            pairs: cm.n_pairs(),
            contacts: Vec::with_capacity(cm.n_pairs()),
            pending: Vec::with_capacity(cm.n_pairs()),
        }
    }

    /// The contacts of the last check.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }
}

impl CollisionModel {
    /// One check at configuration `q`: forward kinematics, then the signed clearance of
    /// every pair. The contacts are left in `ws` ([`CollisionWorkspace::contacts`]).
    /// Pairs whose bounding spheres are farther apart than the smallest clearance found so
    /// far are skipped (exact: they can be neither the minimum nor in contact). Does not
    /// allocate while no pair is in contact (parry's EPA allocates for the penetration depth
    /// of each pair in contact).
    ///
    /// Every finite `q` gets a signed clearance for every pair, exact to 1e-9 m: the
    /// support-function search behind parry's answers cannot fail, so there is no "depth
    /// unknown" outcome.
    ///
    /// # Panics
    /// If `q.len() != nv`, an entry of `q` is not finite, or `ws` was built for another model
    /// (a different number of bodies, shapes or pairs).
    pub fn check(&self, model: &Model<f64>, ws: &mut CollisionWorkspace, q: &[f64]) -> Check {
        assert!(
            ws.body_pose.len() == model.nb() + 1 && ws.shape_pose.len() == self.shapes.len() && ws.pairs == self.n_pairs(),
            "workspace built for {} bodies, {} shapes and {} pairs; the model has {}, {} and {}",
            ws.body_pose.len() - 1,
            ws.shape_pose.len(),
            ws.pairs,
            model.nb(),
            self.shapes.len(),
            self.n_pairs()
        );
        assert!(q.iter().all(|x| x.is_finite()), "collision check at a non-finite configuration {q:?}");
        forward_kinematics(model, &mut ws.dynamics, q);
        ws.body_pose[0] = Pose::IDENTITY;
        for i in 0..model.nb() {
            ws.body_pose[i + 1] = pose_of(ws.dynamics.body_transform(i));
        }
        for (s, shape) in self.shapes.iter().enumerate() {
            let body = shape.body.map_or(0, |i| i + 1);
            ws.shape_pose[s] = ws.body_pose[body] * shape.local;
            ws.shape_center[s] = ws.shape_pose[s].transform_point(shape.bound.0);
        }
        ws.contacts.clear();
        ws.pending.clear();
        let mut out = Check { min_clearance: f64::INFINITY, closest: None, n_contacts: 0, deepest: None };
        // A pair whose bounding spheres are apart by more than the smallest clearance so far
        // (and by more than 0) can neither be the closest pair nor in contact: skipped.
        let far = |lb: f64, min: f64| lb > 0.0 && lb >= min;
        for &(a, b) in &self.self_pairs {
            let lb = ws.shape_center[a].distance(ws.shape_center[b]) - self.shapes[a].bound.1 - self.shapes[b].bound.1;
            if far(lb, out.min_clearance) {
                continue;
            }
            let (p1, s1, p2, s2) = (&ws.shape_pose[a], &self.shapes[a].shape, &ws.shape_pose[b], &self.shapes[b].shape);
            fold(&mut out, &mut ws.contacts, &mut ws.pending, Pair::SelfPair(a, b), p1, s1, p2, s2);
        }
        for &(s, o) in &self.obstacle_pairs {
            let ob = &self.placed[o];
            let (c, r) = ob.bound;
            let lb = ws.shape_center[s].distance(c) - self.shapes[s].bound.1 - r;
            if far(lb, out.min_clearance) {
                continue;
            }
            if ob.is_plane {
                let d = plane_distance(&ws.shape_pose[s], &self.shapes[s].shape, &ob.pose, &ob.shape);
                record(&mut out, &mut ws.contacts, Pair::Obstacle(s, o), d);
            } else {
                fold(
                    &mut out,
                    &mut ws.contacts,
                    &mut ws.pending,
                    Pair::Obstacle(s, o),
                    &ws.shape_pose[s],
                    &self.shapes[s].shape,
                    &ob.pose,
                    &ob.shape,
                );
            }
        }
        // The pairs apart whose GJK distance is not exact to APART_TOL and whose lower bound
        // leaves them a chance of being the closest: their exact distance (the others are
        // farther than the minimum whatever it is).
        for &(pair, lower, n) in &ws.pending {
            if lower >= out.min_clearance {
                continue;
            }
            let (p1, s1, p2, s2) = match pair {
                Pair::SelfPair(a, b) => (&ws.shape_pose[a], &self.shapes[a].shape, &ws.shape_pose[b], &self.shapes[b].shape),
                Pair::Obstacle(s, o) => (&ws.shape_pose[s], &self.shapes[s].shape, &self.placed[o].pose, &self.placed[o].shape),
            };
            let d = penetration::polish(p1, s1, p2, s2, n);
            if d < out.min_clearance {
                out.min_clearance = d;
                out.closest = Some(pair);
            }
        }
        out
    }
}

/// One pair into the check: exact signed distances are recorded; a pair apart whose GJK gap
/// is above [`APART_TOL`] is recorded at its upper bound and left in `pending`.
#[allow(clippy::too_many_arguments)]
fn fold(
    out: &mut Check,
    contacts: &mut Vec<Contact>,
    pending: &mut Vec<(Pair, f64, Vector)>,
    pair: Pair,
    p1: &Pose,
    s1: &SharedShape,
    p2: &Pose,
    s2: &SharedShape,
) {
    match bounds(p1, s1, p2, s2) {
        Bounds::Exact(d) => record(out, contacts, pair, d),
        Bounds::Apart { upper, lower, n } => {
            if lower <= 0.0 {
                // Touching within GJK's tolerance: whether in contact is decided exactly.
                record(out, contacts, pair, penetration::polish(p1, s1, p2, s2, n).min(upper));
            } else {
                record(out, contacts, pair, upper);
                pending.push((pair, lower, n));
            }
        }
    }
}

/// Folds one pair's signed clearance `d` into the check.
fn record(out: &mut Check, contacts: &mut Vec<Contact>, pair: Pair, d: f64) {
    if d < out.min_clearance {
        out.min_clearance = d;
        out.closest = Some(pair);
    }
    if d <= 0.0 {
        // 0 − d, not −d: touching is a depth of +0, not −0.
        let c = Contact { pair, depth: 0.0 - d };
        contacts.push(c);
        out.n_contacts += 1;
        if out.deepest.is_none_or(|x| c.depth > x.depth) {
            out.deepest = Some(c);
        }
    }
}

/// Largest gap (m) between parry's GJK distance (an upper bound: the distance of two points of
/// the shapes) and the lower bound `−h(n)` along its direction below which the GJK distance
/// is taken as it is; above it (GJK stops at a relative gap of ~5e-8, up to 3e-9 m seen on
/// rotated cylinders) the distance is polished ([`penetration::polish`]).
const APART_TOL: f64 = 1e-10;

/// What parry's GJK leaves of a pair's signed distance.
enum Bounds {
    /// Exact to [`APART_TOL`] (apart), or the checked penetration answer (in contact).
    Exact(f64),
    /// Apart, the distance in `[lower, upper]`, `lower = −h(n)`.
    Apart { upper: f64, lower: f64, n: Vector },
}

/// Bounds on the signed distance of two convex shapes (see [`signed_distance`]).
fn bounds(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> Bounds {
    let cp = query::closest_points(p1, s1.as_ref(), p2, s2.as_ref(), f64::MAX)
        .expect("parry supports closest points between these convex shapes");
    if let query::ClosestPoints::WithinMargin(a, b) = cp {
        let upper = a.distance(b);
        let n = (b - a) / upper;
        if upper > 1e-6 {
            let lower = -penetration::overlap(p1, s1, p2, s2, n);
            if upper - lower <= APART_TOL {
                return Bounds::Exact(upper);
            }
            return Bounds::Apart { upper, lower, n };
        }
        // Within a micrometre: the direction between the points is too uncertain to start
        // from (rare; the global search).
        return Bounds::Exact(penetration::support_signed_distance_from(p1, s1, p2, s2, Some(n)).min(upper));
    }
    Bounds::Exact(penetrating(p1, s1, p2, s2))
}

/// Distance when apart, minus the penetration depth when overlapping (0 when touching), of
/// two convex shapes (the ones fjm builds: boxes, balls, cylinders, convex hulls), exact to
/// 1e-10 m: parry's GJK distance when its own direction bounds it from below to
/// 1e-10 m, else polished near that direction ([`penetration::polish`]); parry's EPA depth
/// when its normal realises it, else the support-function signed distance
/// ([`penetration::support_signed_distance`]).
///
/// # Panics
/// If a shape is not one parry computes distances and contacts for (fjm never builds one).
pub fn signed_distance(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> f64 {
    match bounds(p1, s1, p2, s2) {
        Bounds::Exact(d) => d,
        Bounds::Apart { upper, n, .. } => penetration::polish(p1, s1, p2, s2, n).min(upper),
    }
}

/// The signed distance of two shapes GJK finds touching or overlapping.
fn penetrating(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> f64 {
    let contact = query::contact(p1, s1.as_ref(), p2, s2.as_ref(), 0.0).expect("parry supports contact between these convex shapes");
    if let Some(c) = contact.filter(|c| holds(p1, s1, p2, s2, c)) {
        return c.dist.min(0.0);
    }
    // parry's EPA failed (it does on some deep box–box and hull overlaps) or gave a depth its
    // own normal does not realise (concentric shapes, cylinders against hulls): never a
    // silent 0 or a wrong depth. First parry again on shape 2 turned by 1e-9 rad about its
    // origin (EPA fails on degenerate configurations; the depth moves by ~1e-9 × the shape
    // size), polished on the pair itself near that normal; then the support-function signed
    // distance (penetration.rs), started also from parry's normal.
    for axis in [Vector::X, Vector::Y, Vector::Z] {
        let turned = Pose::from_parts(p2.translation, Rotation::from_scaled_axis(axis * 1e-9) * p2.rotation);
        if let Ok(Some(c)) = query::contact(p1, s1.as_ref(), &turned, s2.as_ref(), 0.0) {
            if holds(p1, s1, &turned, s2, &c) {
                // Exact for the turned pair; the pair itself near that normal.
                return penetration::polish(p1, s1, p2, s2, c.normal1).min(0.0);
            }
        }
    }
    penetration::support_signed_distance_from(p1, s1, p2, s2, contact.map(|c| c.normal1)).min(0.0)
}

/// Whether parry's contact is exact: translating shape 2 by its depth along its normal
/// separates the pair, i.e. the support-function overlap along `normal1` (an upper bound on
/// the depth) equals the reported depth (EPA's face distance of a polytope inside the
/// Minkowski difference, a lower bound), within 1e-10 m and 1e-10 of the shapes' size. A
/// converged EPA answer satisfies this; the wrong ones seen (depth 0 for concentric shapes, a
/// too-small depth for cylinders against hulls) do not, nor do 16 of the 1676 contact answers
/// over the Panda bench's 1000 configurations (off by 1e-10 to at most 1.4e-9 m: those take the retry).
fn holds(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, c: &query::Contact) -> bool {
    let n = c.normal1;
    if !(n.is_finite() && (n.length() - 1.0).abs() < 1e-6) {
        return false;
    }
    let h = penetration::overlap(p1, s1, p2, s2, n);
    let size = s1.compute_local_bounding_sphere().radius + s2.compute_local_bounding_sphere().radius;
    (h + c.dist).abs() <= 1e-10 * (1.0 + size)
}

/// Signed distance of a convex shape to a half-space: `n·(s(−n) − p0)` with `s(−n)` the
/// shape's support point deepest along the inward normal (exact; parry's contact query
/// reports a wrong depth for a half-space in this configuration).
fn plane_distance(p1: &Pose, s1: &SharedShape, plane_pose: &Pose, plane: &SharedShape) -> f64 {
    let n = plane.as_halfspace().expect("a plane obstacle is a half-space").normal;
    let sm = s1.as_support_map().expect("link shapes are convex");
    let dir = p1.rotation.inverse() * (-n);
    let deepest = p1.transform_point(sm.local_support_point(dir));
    n.dot(deepest - plane_pose.translation)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::{CollisionModelBuilder, CollisionOptions, Obstacle, ObstacleShape};

    /// Skipping pairs by bounding spheres changes nothing: the same minimum, pair and number
    /// of contacts as every pair computed exactly, on seeded Panda configurations.
    #[test]
    fn bounding_sphere_skip_is_exact() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
        let robot = fjm_urdf::load_urdf(&path).unwrap();
        let cm = CollisionModelBuilder::new(&robot, &CollisionOptions::default())
            .unwrap()
            .add_obstacle(Obstacle {
                name: "ball".into(),
                shape: ObstacleShape::Sphere { radius: 0.2 },
                xyz: [0.5, 0.0, 0.5],
                rpy: [0.0; 3],
            })
            .unwrap()
            .build();
        let m = &robot.model;
        let mut ws = CollisionWorkspace::new(m, &cm);
        let mut rng = fjm_dynamics::random::SplitMix64::new(7);
        let mut far_pairs_exist = false;
        for _ in 0..200 {
            let q: Vec<f64> = (0..m.nv()).map(|i| m.limits(i).map_or(0.0, |l| rng.range(l.lower, l.upper))).collect();
            let c = cm.check(m, &mut ws, &q);
            let mut all: Vec<(f64, Pair)> = cm
                .self_pairs
                .iter()
                .map(|&(a, b)| {
                    let d = signed_distance(&ws.shape_pose[a], &cm.shapes[a].shape, &ws.shape_pose[b], &cm.shapes[b].shape);
                    (d, Pair::SelfPair(a, b))
                })
                .collect();
            for &(s, o) in &cm.obstacle_pairs {
                let ob = &cm.placed[o];
                all.push((signed_distance(&ws.shape_pose[s], &cm.shapes[s].shape, &ob.pose, &ob.shape), Pair::Obstacle(s, o)));
            }
            let (dmin, pmin) = all.iter().copied().fold((f64::INFINITY, None), |acc, (d, p)| if d < acc.0 { (d, Some(p)) } else { acc });
            assert_eq!(c.min_clearance, dmin);
            assert_eq!(c.closest, pmin);
            assert_eq!(c.n_contacts, all.iter().filter(|(d, _)| *d <= 0.0).count());
            far_pairs_exist |= all.iter().filter(|(d, _)| *d > 0.3).count() > 0;
        }
        assert!(far_pairs_exist);
    }

    /// A workspace from another model of the same robot (more pairs) is refused, not used
    /// with stale sizes.
    #[test]
    #[should_panic(expected = "workspace built for")]
    fn workspace_of_another_model_is_refused() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
        let robot = fjm_urdf::load_urdf(&path).unwrap();
        let all = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).unwrap().build();
        let fewer = CollisionModelBuilder::new(&robot, &CollisionOptions::default())
            .unwrap()
            .disable_pair("panda_link4", "panda_link6")
            .unwrap()
            .build();
        assert_eq!(all.n_shapes(), fewer.n_shapes());
        let mut ws = CollisionWorkspace::new(&robot.model, &fewer);
        let _ = all.check(&robot.model, &mut ws, &[0.0; 7]);
    }
}
