//! One collision check: poses from forward kinematics, then the signed clearance of every
//! pair (the clearance kernel, `query/kernel.rs`: parry's answers checked against support
//! functions, the fallback), folded into a [`Check`].

use fjm_dynamics::{forward_kinematics, Model, Workspace};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::epa::EPA;
use parry3d_f64::shape::SharedShape;

use crate::shape::{pose_of, Capsule};
use crate::{penetration, CheckError, CollisionModel, Pair};

mod kernel;

pub use kernel::signed_distance;
use kernel::*;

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
pub struct CollisionWorkspace {
    dynamics: Workspace<f64>,
    /// World pose per body (index 0: the base, then body i at i + 1).
    body_pose: Vec<Pose>,
    /// World pose per link shape.
    shape_pose: Vec<Pose>,
    /// World centre of each link shape's bounding sphere.
    shape_center: Vec<Vector>,
    /// World bounding capsule of each link shape.
    shape_capsule: Vec<Capsule>,
    /// Per pair (self pairs, then link–obstacle pairs): a lower bound on its distance from
    /// the bounding spheres (and capsules), `−∞` once computed in the first pass.
    lower: Vec<f64>,
    /// The pair count of the model it was built for.
    pairs: usize,
    contacts: Vec<Contact>,
    /// Pairs apart whose distance parry's GJK left with a gap above [`APART_TOL`]: the pair's
    /// index, the pair, the lower bound and the direction it was found along.
    pending: Vec<(usize, Pair, f64, Vector)>,
    /// parry's penetration solver with its buffers, kept between checks (it allocates only
    /// while they grow).
    epa: EPA,
}

impl Clone for CollisionWorkspace {
    fn clone(&self) -> Self {
        Self {
            dynamics: self.dynamics.clone(),
            body_pose: self.body_pose.clone(),
            shape_pose: self.shape_pose.clone(),
            shape_center: self.shape_center.clone(),
            shape_capsule: self.shape_capsule.clone(),
            lower: self.lower.clone(),
            pairs: self.pairs,
            contacts: self.contacts.clone(),
            pending: self.pending.clone(),
            epa: EPA::new(),
        }
    }
}

impl std::fmt::Debug for CollisionWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionWorkspace")
            .field("bodies", &(self.body_pose.len() - 1))
            .field("shapes", &self.shape_pose.len())
            .field("pairs", &self.pairs)
            .field("contacts", &self.contacts)
            .finish_non_exhaustive()
    }
}

impl CollisionWorkspace {
    /// Buffers for the dynamics `model` and the finished collision model `cm`.
    pub fn new(model: &Model<f64>, cm: &CollisionModel) -> Self {
        let mut ws = Self {
            dynamics: Workspace::new(model),
            body_pose: vec![Pose::IDENTITY; model.nb() + 1],
            shape_pose: vec![Pose::IDENTITY; cm.shapes.len()],
            shape_center: vec![Vector::ZERO; cm.shapes.len()],
            shape_capsule: cm.shapes.iter().map(|s| s.capsule).collect(),
            lower: vec![0.0; cm.n_pairs()],
            pairs: cm.n_pairs(),
            contacts: Vec::with_capacity(cm.n_pairs()),
            pending: Vec::with_capacity(cm.n_pairs()),
            epa: EPA::new(),
        };
        ws.warm_up_epa();
        ws
    }

    /// The contacts of the last check, in the order of the model's pairs.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Grows the penetration solver's buffers once, on a pair where it runs to its iteration
    /// limit (two concentric cylinders: a curved support function), so that checks seldom
    /// need to grow them further.
    fn warm_up_epa(&mut self) {
        let c = SharedShape::cylinder(0.1, 0.05);
        let turned = Pose::from_rotation(Rotation::from_rotation_x(0.3));
        let _ = penetration_answer(&Pose::IDENTITY, &c, &turned, &c, &mut self.epa);
    }
}

/// The running fold of one check: the result, and the index of its closest pair (ties go to
/// the pair that comes first in the model, whatever order the pairs are computed in).
struct Fold {
    out: Check,
    closest_k: usize,
}

impl Fold {
    fn offer(&mut self, k: usize, pair: Pair, d: f64) {
        if d < self.out.min_clearance || (d == self.out.min_clearance && k < self.closest_k) {
            self.out.min_clearance = d;
            self.out.closest = Some(pair);
            self.closest_k = k;
        }
    }
}

impl CollisionModel {
    /// One check at configuration `q`: forward kinematics, then the signed clearance of
    /// every pair. The contacts are left in `ws` ([`CollisionWorkspace::contacts`]).
    ///
    /// Pairs are bounded first by their bounding spheres and capsules (a lower bound on the
    /// distance of the shapes they contain): the pairs whose bounds overlap (the only ones
    /// that can be in contact) are computed first, then the others in order, each skipped when
    /// its bound is at least the smallest clearance found so far (exact: it can be neither the
    /// minimum nor in contact). Does not allocate once the buffers of parry's penetration
    /// solver (EPA), kept in `ws`, have grown: [`CollisionWorkspace::new`] grows them on a
    /// pair that runs EPA to its iteration limit, and a pass over 1000 seeded Panda
    /// configurations (most in contact) leaves a second pass allocation-free (tests/no_alloc.rs).
    ///
    /// Every finite `q` gets a signed clearance for every pair, exact to 1e-9 m: the
    /// support-function search behind parry's answers cannot fail, so there is no "depth
    /// unknown" outcome.
    ///
    /// # Errors
    /// [`CheckError`] if `q.len()` is not the model's number of joints, an entry of `q` is
    /// not finite (e.g. the state of a diverging simulation), a shape lies beyond
    /// [`MAX_REACH`] from the origin, or `ws` was built for another model (a different number
    /// of bodies, shapes or pairs). The workspace stays usable.
    pub fn check(&self, model: &Model<f64>, ws: &mut CollisionWorkspace, q: &[f64]) -> Result<Check, CheckError> {
        if ws.body_pose.len() != model.nb() + 1 || ws.shape_pose.len() != self.shapes.len() || ws.pairs != self.n_pairs() {
            return Err(CheckError::Workspace {
                bodies: ws.body_pose.len() - 1,
                shapes: ws.shape_pose.len(),
                pairs: ws.pairs,
                model_bodies: model.nb(),
                model_shapes: self.shapes.len(),
                model_pairs: self.n_pairs(),
            });
        }
        if q.len() != model.nv() {
            return Err(CheckError::Length { got: q.len(), nv: model.nv() });
        }
        if let Some((index, &value)) = q.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(CheckError::NonFinite { index, value });
        }
        forward_kinematics(model, &mut ws.dynamics, q);
        ws.body_pose[0] = Pose::IDENTITY;
        for i in 0..model.nb() {
            ws.body_pose[i + 1] = pose_of(ws.dynamics.body_transform(i));
        }
        for (s, shape) in self.shapes.iter().enumerate() {
            let body = shape.body.map_or(0, |i| i + 1);
            ws.shape_pose[s] = ws.body_pose[body] * shape.local;
            ws.shape_center[s] = ws.shape_pose[s].transform_point(shape.bound.0);
            ws.shape_capsule[s] = shape.capsule.at(&ws.shape_pose[s]);
            let distance = ws.shape_pose[s].translation.length();
            if distance.is_nan() || distance > MAX_REACH {
                return Err(CheckError::OutOfReach { link: shape.link.clone(), distance, max: MAX_REACH });
            }
        }
        ws.contacts.clear();
        ws.pending.clear();
        let n_self = self.self_pairs.len();
        for (k, &(a, b)) in self.self_pairs.iter().enumerate() {
            ws.lower[k] = ws.shape_center[a].distance(ws.shape_center[b]) - self.shapes[a].bound.1 - self.shapes[b].bound.1;
        }
        for (k, &(s, o)) in self.obstacle_pairs.iter().enumerate() {
            let (c, r) = self.placed[o].bound;
            ws.lower[n_self + k] = ws.shape_center[s].distance(c) - self.shapes[s].bound.1 - r;
        }
        let mut fold =
            Fold { out: Check { min_clearance: f64::INFINITY, closest: None, n_contacts: 0, deepest: None }, closest_k: usize::MAX };
        // First the pairs whose bounding spheres and capsules overlap, in order (every
        // contact is among them, so the contacts stay in the model's order); then the others,
        // each skipped when its bound is at least the smallest clearance so far (it can be
        // neither the closest pair nor in contact).
        for k in 0..ws.pairs {
            if ws.lower[k] <= 0.0 {
                let cap = self.capsule_lb(ws, k);
                if cap <= 0.0 {
                    self.compute(ws, &mut fold, k);
                    ws.lower[k] = f64::NEG_INFINITY; // done
                } else {
                    ws.lower[k] = cap;
                }
            }
        }
        for k in 0..ws.pairs {
            let lb = ws.lower[k];
            if lb == f64::NEG_INFINITY || lb >= fold.out.min_clearance || self.capsule_lb(ws, k) >= fold.out.min_clearance {
                continue;
            }
            self.compute(ws, &mut fold, k);
        }
        // The pairs apart whose GJK distance is not exact to APART_TOL and whose lower bound
        // leaves them a chance of being the closest: their exact distance (the others are
        // farther than the minimum whatever it is).
        for i in 0..ws.pending.len() {
            let (k, pair, lower, n) = ws.pending[i];
            if lower > fold.out.min_clearance || (lower == fold.out.min_clearance && k > fold.closest_k) {
                continue;
            }
            let (p1, s1, p2, s2) = self.operands(ws, pair);
            let d = penetration::polish(p1, s1, p2, s2, n);
            fold.offer(k, pair, d);
        }
        Ok(fold.out)
    }

    /// Pair `k` (self pairs, then link–obstacle pairs).
    fn pair_at(&self, k: usize) -> Pair {
        let n_self = self.self_pairs.len();
        if k < n_self {
            let (a, b) = self.self_pairs[k];
            Pair::SelfPair(a, b)
        } else {
            let (s, o) = self.obstacle_pairs[k - n_self];
            Pair::Obstacle(s, o)
        }
    }

    /// The bounding-capsule lower bound on the distance of pair `k` (−∞ for a plane).
    fn capsule_lb(&self, ws: &CollisionWorkspace, k: usize) -> f64 {
        match self.pair_at(k) {
            Pair::SelfPair(a, b) => ws.shape_capsule[a].lower_bound(&ws.shape_capsule[b]),
            Pair::Obstacle(s, o) => {
                let ob = &self.placed[o];
                if ob.is_plane {
                    f64::NEG_INFINITY
                } else {
                    ws.shape_capsule[s].lower_bound(&ob.capsule)
                }
            }
        }
    }

    /// The poses and shapes of a pair.
    fn operands<'a>(&'a self, ws: &'a CollisionWorkspace, pair: Pair) -> (&'a Pose, &'a SharedShape, &'a Pose, &'a SharedShape) {
        match pair {
            Pair::SelfPair(a, b) => (&ws.shape_pose[a], &self.shapes[a].shape, &ws.shape_pose[b], &self.shapes[b].shape),
            Pair::Obstacle(s, o) => (&ws.shape_pose[s], &self.shapes[s].shape, &self.placed[o].pose, &self.placed[o].shape),
        }
    }

    /// Pair `k` into the check: exact signed distances are recorded; a pair apart whose GJK
    /// gap is above [`APART_TOL`] is recorded at its upper bound and left in `pending`.
    fn compute(&self, ws: &mut CollisionWorkspace, fold: &mut Fold, k: usize) {
        let pair = self.pair_at(k);
        let d = if let Pair::Obstacle(s, o) = pair {
            let ob = &self.placed[o];
            if ob.is_plane {
                Some(plane_distance(&ws.shape_pose[s], &self.shapes[s].shape, &ob.pose, &ob.shape))
            } else {
                None
            }
        } else {
            None
        };
        let d = match d {
            Some(d) => d,
            None => {
                let (p1, s1, p2, s2) = match pair {
                    Pair::SelfPair(a, b) => (&ws.shape_pose[a], &self.shapes[a].shape, &ws.shape_pose[b], &self.shapes[b].shape),
                    Pair::Obstacle(s, o) => (&ws.shape_pose[s], &self.shapes[s].shape, &self.placed[o].pose, &self.placed[o].shape),
                };
                match bounds(p1, s1, p2, s2, &mut ws.epa) {
                    Bounds::Exact(d) => d,
                    Bounds::Apart { upper, lower, n } => {
                        if lower <= 0.0 {
                            // Touching within GJK's tolerance: whether in contact is decided exactly.
                            penetration::polish(p1, s1, p2, s2, n).min(upper)
                        } else {
                            ws.pending.push((k, pair, lower, n));
                            upper
                        }
                    }
                }
            }
        };
        record(fold, &mut ws.contacts, k, pair, d);
    }
}

/// Folds pair `k`'s signed clearance `d` into the check.
fn record(fold: &mut Fold, contacts: &mut Vec<Contact>, k: usize, pair: Pair, d: f64) {
    fold.offer(k, pair, d);
    if d <= 0.0 {
        // 0 − d, not −d: touching is a depth of +0, not −0.
        let c = Contact { pair, depth: 0.0 - d };
        contacts.push(c);
        let out = &mut fold.out;
        out.n_contacts += 1;
        if out.deepest.is_none_or(|x| c.depth > x.depth) {
            out.deepest = Some(c);
        }
    }
}

/// How far from the world origin (m) a shape may be for a check: far beyond any robot's
/// reach, far below where parry's distance queries overflow (~1e154 m).
pub const MAX_REACH: f64 = 1e9;

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::shape::segment_distance_lower;
    use crate::{CollisionModelBuilder, CollisionOptions, Obstacle, ObstacleShape};

    /// Skipping pairs by bounding spheres and capsules, and computing the overlapping ones
    /// first, changes nothing: the same minimum, pair, contacts (in the model's order) as
    /// every pair computed exactly in order, on seeded Panda configurations.
    #[test]
    fn bounding_volume_skip_is_exact() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
        let robot = fjm_urdf::load_urdf(&path).unwrap();
        let mut builder = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).unwrap();
        builder
            .add_obstacle(Obstacle {
                name: "ball".into(),
                shape: ObstacleShape::Sphere { radius: 0.2 },
                xyz: [0.5, 0.0, 0.5],
                rpy: [0.0; 3],
            })
            .unwrap()
            .add_obstacle(Obstacle {
                name: "table".into(),
                shape: ObstacleShape::Box { size: [0.4, 1.0, 0.1] },
                xyz: [0.7, 0.0, 0.05],
                rpy: [0.0, 0.0, 0.3],
            })
            .unwrap();
        let with_4_6 = builder.build();
        // Without the pair of links 4 and 6 (always in contact) many checks have no contact,
        // so the pairs apart decide the minimum.
        let without = builder.disable_pair("panda_link4", "panda_link6").unwrap().build();
        let m = &robot.model;
        let (mut far_pairs, mut clear_checks) = (0, 0);
        for cm in [&with_4_6, &without] {
            let mut ws = CollisionWorkspace::new(m, cm);
            let mut rng = fjm_dynamics::random::SplitMix64::new(7);
            for _ in 0..200 {
                let q: Vec<f64> = (0..m.nv()).map(|i| m.limits(i).map_or(0.0, |l| rng.range(l.lower, l.upper))).collect();
                let c = cm.check(m, &mut ws, &q).unwrap();
                let all: Vec<(f64, Pair)> = (0..cm.n_pairs())
                    .map(|k| {
                        let pair = cm.pair_at(k);
                        let (p1, s1, p2, s2) = cm.operands(&ws, pair);
                        (signed_distance(p1, s1, p2, s2), pair)
                    })
                    .collect();
                let (dmin, pmin) =
                    all.iter().copied().fold((f64::INFINITY, None), |acc, (d, p)| if d < acc.0 { (d, Some(p)) } else { acc });
                assert_eq!(c.min_clearance, dmin);
                assert_eq!(c.closest, pmin);
                let contacts: Vec<Contact> =
                    all.iter().filter(|(d, _)| *d <= 0.0).map(|&(d, pair)| Contact { pair, depth: 0.0 - d }).collect();
                assert_eq!(ws.contacts(), &contacts[..]);
                assert_eq!(c.n_contacts, contacts.len());
                far_pairs += all.iter().filter(|(d, _)| *d > 0.3).count();
                clear_checks += usize::from(contacts.is_empty());
            }
        }
        assert!(far_pairs > 0 && clear_checks > 20, "{far_pairs} far pairs, {clear_checks} checks without contact");
    }

    /// A workspace from another model of the same robot (more pairs) is refused with an
    /// error, not used with stale sizes.
    #[test]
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
        let e = all.check(&robot.model, &mut ws, &[0.0; 7]).unwrap_err();
        assert!(matches!(e, CheckError::Workspace { pairs: 49, model_pairs: 53, .. }), "{e:?}");
        assert!(e.to_string().starts_with("workspace built for 7 bodies, 13 shapes and 49 pairs"), "{e}");
    }

    /// The capsule lower bound never exceeds the segment distance (here brute force on a fine
    /// grid of both parameters, which can only overestimate it) and equals it to 1e-12 m,
    /// also for parallel, nearly parallel, crossing and degenerate segments.
    #[test]
    fn segment_distance_lower_is_a_tight_lower_bound() {
        let mut rng = fjm_dynamics::random::SplitMix64::new(3);
        let v = |rng: &mut fjm_dynamics::random::SplitMix64| Vector::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let brute = |p1: Vector, q1: Vector, p2: Vector, q2: Vector| {
            // Exact minimum over s of the distance to the second segment (point–segment
            // projection is exact), on a fine grid of s refined by golden section.
            let pd = |x: Vector| {
                let d = q2 - p2;
                let t = if d.length_squared() > 0.0 { ((x - p2).dot(d) / d.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
                x.distance(p2 + d * t)
            };
            let f = |s: f64| pd(p1 + (q1 - p1) * s);
            let n = 2000;
            let (mut best, mut at) = (f64::INFINITY, 0.0);
            for i in 0..=n {
                let s = i as f64 / n as f64;
                if f(s) < best {
                    (best, at) = (f(s), s);
                }
            }
            let (mut lo, mut hi) = ((at - 1.0 / n as f64).max(0.0), (at + 1.0 / n as f64).min(1.0));
            for _ in 0..200 {
                let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if f(m1) <= f(m2) {
                    hi = m2;
                } else {
                    lo = m1;
                }
            }
            best.min(f(lo)).min(f(hi))
        };
        let mut cases = Vec::new();
        for _ in 0..300 {
            cases.push((v(&mut rng), v(&mut rng), v(&mut rng), v(&mut rng)));
        }
        for _ in 0..100 {
            let (p, d, off) = (v(&mut rng), v(&mut rng), v(&mut rng) * 0.1);
            let tilt = v(&mut rng) * 1e-9;
            // Parallel and nearly parallel, overlapping or not.
            cases.push((p, p + d, p + off + d * 0.3, p + off + d * 1.7));
            cases.push((p, p + d, p + off + d * 0.3, p + off + (d + tilt) * 1.7));
            // Crossing (distance 0) and degenerate (a point).
            cases.push((p - d, p + d, p - off, p + off));
            cases.push((p, p, p + off, p + off + d));
            cases.push((p, p, p + off, p + off));
        }
        for (p1, q1, p2, q2) in cases {
            let lb = segment_distance_lower(p1, q1, p2, q2);
            let d = brute(p1, q1, p2, q2);
            assert!(lb <= d + 1e-15, "lower bound {lb} above the distance {d}");
            assert!(d - lb < 1e-12, "lower bound {lb}, distance {d}, {p1:?} {q1:?} {p2:?} {q2:?}");
        }
    }

    /// A non-finite configuration (a diverged state) and one of the wrong length are errors
    /// naming the entry, not a panic; the workspace stays usable.
    #[test]
    fn non_finite_or_short_configurations_are_errors() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
        let robot = fjm_urdf::load_urdf(&path).unwrap();
        let cm = CollisionModel::new(&robot, &CollisionOptions::default()).unwrap();
        let mut ws = CollisionWorkspace::new(&robot.model, &cm);
        let mut q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        let good = cm.check(&robot.model, &mut ws, &q).unwrap();
        for (index, value) in [(3, f64::NAN), (0, f64::INFINITY), (6, f64::NEG_INFINITY)] {
            let mut bad = q;
            bad[index] = value;
            let e = cm.check(&robot.model, &mut ws, &bad).unwrap_err();
            match e {
                CheckError::NonFinite { index: i, value: v } => {
                    assert_eq!(i, index);
                    assert!(v.is_nan() == value.is_nan() && (v.is_nan() || v == value));
                }
                other => panic!("{other:?}"),
            }
            assert!(e.to_string().contains(&format!("q[{index}] = {value}")), "{e}");
        }
        assert_eq!(cm.check(&robot.model, &mut ws, &q[..6]).unwrap_err(), CheckError::Length { got: 6, nv: 7 });
        q[0] += 0.0;
        assert_eq!(cm.check(&robot.model, &mut ws, &q).unwrap(), good);
    }

    /// A finite configuration that throws a shape out of reach (a prismatic joint of a
    /// diverged state) is an error naming the link, where parry's queries would overflow and
    /// panic; within reach the same robot is checked.
    #[test]
    fn a_shape_out_of_reach_is_an_error() {
        let robot = fjm_urdf::parse_urdf(
            r#"<robot name="r">
              <link name="base"><collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link>
              <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
              <link name="slider">
                <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
                <collision><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
              </link>
              <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
              <joint name="j2" type="prismatic"><parent link="a"/><child link="slider"/><axis xyz="1 0 0"/>
                <limit lower="-1e300" upper="1e300" effort="1" velocity="1"/></joint>
            </robot>"#,
        )
        .unwrap();
        let cm = CollisionModel::new(&robot, &CollisionOptions::default()).unwrap();
        let mut ws = CollisionWorkspace::new(&robot.model, &cm);
        let c = cm.check(&robot.model, &mut ws, &[0.0, 1.0]).unwrap();
        assert!((c.min_clearance - (1.0 - 0.1 - 0.05)).abs() < 1e-9, "{}", c.min_clearance);
        for x in [2e9, -1e200, 1e300] {
            let e = cm.check(&robot.model, &mut ws, &[0.3, x]).unwrap_err();
            assert!(matches!(&e, CheckError::OutOfReach { link, .. } if link == "slider"), "{e:?}");
            assert!(e.to_string().contains("link `slider`"), "{e}");
        }
        assert_eq!(cm.check(&robot.model, &mut ws, &[0.0, 1.0]).unwrap(), c);
    }
}
