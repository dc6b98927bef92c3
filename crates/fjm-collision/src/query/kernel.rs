//! The clearance kernel: the signed distance of one pair of shapes from parry's GJK/EPA
//! answers, each checked against the shapes' support functions, with the exact fallback
//! ([`penetration`]) where an answer does not hold.

use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query;
use parry3d_f64::query::epa::EPA;
use parry3d_f64::query::gjk::{GJKResult, VoronoiSimplex};
use parry3d_f64::shape::SharedShape;

use crate::penetration;

/// Largest gap (m) between parry's GJK distance (an upper bound: the distance of two points of
/// the shapes) and the lower bound `−h(n)` along its direction below which the GJK distance
/// is taken as it is; above it (GJK stops at a relative gap of ~5e-8, up to 3e-9 m seen on
/// rotated cylinders) the distance is polished ([`penetration::polish`]).
pub(super) const APART_TOL: f64 = 1e-10;

/// What parry's GJK leaves of a pair's signed distance.
pub(super) enum Bounds {
    /// Exact to [`APART_TOL`] (apart), or the checked penetration answer (in contact).
    Exact(f64),
    /// Apart, the distance in `[lower, upper]`, `lower = −h(n)`.
    Apart { upper: f64, lower: f64, n: Vector },
}

/// What GJK (then EPA) says of two convex shapes, in world coordinates.
pub(super) enum Answer {
    /// Apart: the two closest points found (on shape 1, on shape 2).
    Apart(Vector, Vector),
    /// Overlapping: parry's contact (normal from shape 1 to shape 2, signed distance), if any.
    Overlap(Option<(Vector, f64)>),
}

/// parry's answer for two shapes: for two support maps other than balls (the pairs parry
/// sends to EPA), GJK's closest points and, when GJK finds them overlapping, EPA started from
/// GJK's own simplex with `epa`'s buffers (one GJK per pair, no allocation); otherwise parry's
/// closest-point and contact queries.
pub(super) fn answer(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, epa: &mut EPA) -> Answer {
    if s1.as_ball().is_none() && s2.as_ball().is_none() {
        if let (Some(g1), Some(g2)) = (s1.as_support_map(), s2.as_support_map()) {
            let pos12 = p1.inv_mul(p2);
            let mut simplex = VoronoiSimplex::new();
            // Started along the centre line as parry's contact query starts it: for overlapping
            // shapes GJK then ends on the same simplex, and EPA gives the same answer as
            // parry's contact query (started the other way, EPA's answers fail the check in
            // `holds` several times as often).
            match query::details::closest_points_support_map_support_map_with_params(
                &pos12,
                g1,
                g2,
                f64::MAX,
                &mut simplex,
                Some(pos12.translation),
            ) {
                // Both points in shape 1's frame.
                GJKResult::ClosestPoints(a, b, _) => return Answer::Apart(p1.transform_point(a), p1.transform_point(b)),
                GJKResult::Intersection => {
                    let c = epa.closest_points(&pos12, g1, g2, &simplex).map(|(a, b, n)| (p1.rotation * n, (b - a).dot(n)));
                    return Answer::Overlap(c);
                }
                // Not returned without a distance limit; parry's queries decide.
                GJKResult::NoIntersection(_) | GJKResult::Proximity(_) => {}
            }
        }
    }
    let cp = query::closest_points(p1, s1.as_ref(), p2, s2.as_ref(), f64::MAX)
        .expect("parry supports closest points between these convex shapes");
    if let query::ClosestPoints::WithinMargin(a, b) = cp {
        return Answer::Apart(a, b);
    }
    Answer::Overlap(penetration_answer(p1, s1, p2, s2, epa))
}

/// parry's contact answer for two shapes it finds overlapping (normal from shape 1 to shape 2,
/// signed distance), EPA with `epa`'s buffers for two support maps other than balls.
pub(super) fn penetration_answer(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, epa: &mut EPA) -> Option<(Vector, f64)> {
    if s1.as_ball().is_none() && s2.as_ball().is_none() {
        if let (Some(g1), Some(g2)) = (s1.as_support_map(), s2.as_support_map()) {
            let pos12 = p1.inv_mul(p2);
            let mut simplex = VoronoiSimplex::new();
            // GJK as parry's contact query runs it (prediction 0), then EPA in `epa`.
            return match query::details::closest_points_support_map_support_map_with_params(
                &pos12,
                g1,
                g2,
                0.0,
                &mut simplex,
                Some(pos12.translation),
            ) {
                GJKResult::ClosestPoints(a, b, n) => Some((p1.rotation * n, (b - a).dot(n))),
                GJKResult::Intersection => epa.closest_points(&pos12, g1, g2, &simplex).map(|(a, b, n)| (p1.rotation * n, (b - a).dot(n))),
                GJKResult::NoIntersection(_) | GJKResult::Proximity(_) => None,
            };
        }
    }
    query::contact(p1, s1.as_ref(), p2, s2.as_ref(), 0.0)
        .expect("parry supports contact between these convex shapes")
        .map(|c| (c.normal1, c.dist))
}

/// Bounds on the signed distance of two convex shapes (see [`signed_distance`]).
pub(super) fn bounds(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, epa: &mut EPA) -> Bounds {
    match answer(p1, s1, p2, s2, epa) {
        Answer::Apart(a, b) => {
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
            Bounds::Exact(penetration::support_signed_distance_from(p1, s1, p2, s2, Some(n)).min(upper))
        }
        Answer::Overlap(c) => Bounds::Exact(penetrating(p1, s1, p2, s2, c, epa)),
    }
}

/// Distance when apart, minus the penetration depth when overlapping (0 when touching), of
/// two convex shapes (the ones fjm builds: boxes, balls, cylinders, convex hulls), exact to
/// 1e-10 m: parry's GJK distance when its own direction bounds it from below to
/// 1e-10 m, else polished near that direction ([`penetration::polish`]); parry's EPA depth
/// when its normal realises it, else the support-function signed distance
/// ([`penetration::support_signed_distance`]). The same computation as a check's for one
/// pair; it allocates parry's penetration buffers for the call.
///
/// # Panics
/// If a shape is not one parry computes distances and contacts for (fjm never builds one).
pub fn signed_distance(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> f64 {
    match bounds(p1, s1, p2, s2, &mut EPA::new()) {
        Bounds::Exact(d) => d,
        Bounds::Apart { upper, n, .. } => penetration::polish(p1, s1, p2, s2, n).min(upper),
    }
}

/// The signed distance of two shapes GJK finds touching or overlapping, from parry's contact
/// answer `contact` (normal from shape 1 to shape 2, signed distance).
pub(super) fn penetrating(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, contact: Option<(Vector, f64)>, epa: &mut EPA) -> f64 {
    if let Some((_, dist)) = contact.filter(|&(n, dist)| holds(p1, s1, p2, s2, n, dist)) {
        return dist.min(0.0);
    }
    // parry's EPA failed (it does on some deep box–box and hull overlaps) or gave a depth its
    // own normal does not realise (concentric shapes, cylinders against hulls): never a
    // silent 0 or a wrong depth. First parry again on shape 2 turned by 1e-9 rad about its
    // origin (EPA fails on degenerate configurations; the depth moves by ~1e-9 × the shape
    // size), polished on the pair itself near that normal; then the support-function signed
    // distance (penetration.rs), started also from parry's normal.
    for axis in [Vector::X, Vector::Y, Vector::Z] {
        let turned = Pose::from_parts(p2.translation, Rotation::from_scaled_axis(axis * 1e-9) * p2.rotation);
        if let Some((n, dist)) = penetration_answer(p1, s1, &turned, s2, epa) {
            if holds(p1, s1, &turned, s2, n, dist) {
                // Exact for the turned pair; the pair itself near that normal.
                return penetration::polish(p1, s1, p2, s2, n).min(0.0);
            }
        }
    }
    penetration::support_signed_distance_from(p1, s1, p2, s2, contact.map(|c| c.0)).min(0.0)
}

/// Whether parry's contact is exact: translating shape 2 by its depth along its normal
/// separates the pair, i.e. the support-function overlap along `normal1` (an upper bound on
/// the depth) equals the reported depth (EPA's face distance of a polytope inside the
/// Minkowski difference, a lower bound), within 1e-10 m and 1e-10 of the shapes' size. A
/// converged EPA answer satisfies this; the wrong ones seen (depth 0 for concentric shapes, a
/// too-small depth for cylinders against hulls) do not, nor do 16 of the 1676 contact answers
/// over the Panda bench's 1000 configurations (off by 1e-10 to at most 1.4e-9 m: those take the retry).
pub(super) fn holds(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, n: Vector, dist: f64) -> bool {
    if !(n.is_finite() && (n.length() - 1.0).abs() < 1e-6) {
        return false;
    }
    let h = penetration::overlap(p1, s1, p2, s2, n);
    let size = s1.compute_local_bounding_sphere().radius + s2.compute_local_bounding_sphere().radius;
    (h + dist).abs() <= 1e-10 * (1.0 + size)
}

/// Signed distance of a convex shape to a half-space: `n·(s(−n) − p0)` with `s(−n)` the
/// shape's support point deepest along the inward normal (exact; parry's contact query
/// reports a wrong depth for a half-space in this configuration).
pub(super) fn plane_distance(p1: &Pose, s1: &SharedShape, plane_pose: &Pose, plane: &SharedShape) -> f64 {
    let n = plane.as_halfspace().expect("a plane obstacle is a half-space").normal;
    let sm = s1.as_support_map().expect("link shapes are convex");
    let dir = p1.rotation.inverse() * (-n);
    let deepest = p1.transform_point(sm.local_support_point(dir));
    n.dot(deepest - plane_pose.translation)
}
