//! Signed distance of two convex shapes from their support functions alone, the fallback when
//! parry's penetration query (EPA) fails and returns no contact.
//!
//! For convex A and B with support functions `h_A(n) = max_{a∈A} n·a`, the Minkowski difference
//! `A − B` has `h(n) = h_A(n) + h_B(−n)`, and the signed distance is
//!
//! ```text
//! d(A, B) = −min_{|n| = 1} h(n)
//! ```
//!
//! (separated: the best separating direction, `−min h` = the gap; interpenetrating: the
//! direction of least overlap, `min h` = the penetration depth, the shortest translation that
//! separates them). It needs only support points, so it holds for every shape fjm builds
//! (boxes, spheres, cylinders, convex hulls of meshes). The minimum is searched among
//! 2000 candidate directions — the face normals of both shapes and the cross products of their edge
//! directions when they are boxes (for two boxes these contain the exact minimiser: the
//! separating-axis theorem), a Fibonacci sphere, the line between the centres — and refined from
//! the best eight by a pattern search on the sphere (24 directions per step) down to 1e-12 rad.
//! Kinks of h (box edges) can stop the search short of the minimiser; the error is then small
//! (largest difference to parry 5.1e-5 m on 90 random interpenetrating box, sphere and cylinder
//! pairs, see the tests) but not zero: this is a fallback that always answers, not an exact
//! routine. [`crate::signed_distance`] first retries parry on the pair turned by 1e-9 rad.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::SharedShape;

/// World support point of a shape at `pose` in world direction `n`.
fn support(pose: &Pose, shape: &SharedShape, n: Vector) -> Vector {
    let sm = shape.as_support_map().expect("fjm's collision shapes are convex");
    let local = pose.rotation.inverse() * n;
    pose.transform_point(sm.local_support_point(local))
}

/// `h(n) = h_A(n) + h_B(−n)` for a unit `n`.
pub(crate) fn overlap(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, n: Vector) -> f64 {
    n.dot(support(p1, s1, n)) - n.dot(support(p2, s2, -n))
}

/// Face normals (world) of a box shape, none for other shapes.
fn box_axes(pose: &Pose, shape: &SharedShape) -> Option<[Vector; 3]> {
    shape.as_cuboid()?;
    Some([pose.rotation * Vector::X, pose.rotation * Vector::Y, pose.rotation * Vector::Z])
}

/// The eight best (smallest h) directions seen so far.
struct Best([(f64, Vector); 8]);

impl Best {
    fn offer(&mut self, h: f64, n: Vector) {
        if h < self.0[7].0 {
            self.0[7] = (h, n);
            self.0.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }
}

/// The signed distance `−min_n h(n)` (module docs): negative when the shapes interpenetrate.
/// Does not allocate.
pub fn support_signed_distance(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> f64 {
    support_signed_distance_from(p1, s1, p2, s2, None)
}

/// [`support_signed_distance`] with one more candidate direction `hint` (unit, from shape 1
/// towards shape 2; e.g. the normal of an answer of parry's that did not hold up).
pub fn support_signed_distance_from(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, hint: Option<Vector>) -> f64 {
    let mut best = Best([(f64::INFINITY, Vector::X); 8]);
    let mut try_dir = |n: Vector| {
        for m in [n, -n] {
            best.offer(overlap(p1, s1, p2, s2, m), m);
        }
    };
    let (a1, a2) = (box_axes(p1, s1), box_axes(p2, s2));
    for u in a1.iter().chain(a2.iter()).flatten() {
        try_dir(*u);
    }
    if let (Some(a1), Some(a2)) = (a1, a2) {
        for u in &a1 {
            for v in &a2 {
                let c = u.cross(*v);
                if c.length() > 1e-9 {
                    try_dir(c.normalize());
                }
            }
        }
    }
    if let Some(n) = hint.filter(|n| n.is_finite() && n.length() > 1e-12) {
        try_dir(n.normalize());
    }
    let centre = p2.translation - p1.translation;
    if centre.length() > 1e-12 {
        try_dir(centre.normalize());
    }
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let m = 2000;
    for k in 0..m {
        let z = 1.0 - 2.0 * (k as f64 + 0.5) / m as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * k as f64;
        try_dir(Vector::new(r * phi.cos(), r * phi.sin(), z));
    }
    let mut h = best.0[0].0;
    for &(h0, n0) in &best.0 {
        if h0.is_finite() {
            h = h.min(refine(p1, s1, p2, s2, n0, h0));
        }
    }
    -h
}

/// Pattern search of `h` on the unit sphere from `n` (rotations about two tangent axes).
fn refine(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, mut n: Vector, mut h: f64) -> f64 {
    let mut step: f64 = 0.05;
    while step > 1e-12 {
        let t1 = if n.x.abs() < 0.9 { n.cross(Vector::X) } else { n.cross(Vector::Y) }.normalize();
        let t2 = n.cross(t1);
        let mut improved = false;
        for k in 0..24 {
            let a = k as f64 * std::f64::consts::TAU / 24.0;
            let t = t1 * a.cos() + t2 * a.sin();
            let cand = (n * step.cos() + t * step.sin()).normalize();
            let hc = overlap(p1, s1, p2, s2, cand);
            if hc < h {
                h = hc;
                n = cand;
                improved = true;
                break;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::Rotation;

    fn at(x: f64, y: f64, z: f64) -> Pose {
        Pose::from_translation(Vector::new(x, y, z))
    }

    #[test]
    fn boxes_separated_touching_and_deeply_interpenetrating_match_closed_forms() {
        let a = SharedShape::cuboid(0.5, 0.3, 0.2);
        let b = SharedShape::cuboid(0.1, 0.1, 0.1);
        // Along x: gap = 1.0 − 0.5 − 0.1.
        assert!((support_signed_distance(&at(0.0, 0.0, 0.0), &a, &at(1.0, 0.0, 0.0), &b) - 0.4).abs() < 1e-9);
        // Touching.
        assert!(support_signed_distance(&at(0.0, 0.0, 0.0), &a, &at(0.6, 0.0, 0.0), &b).abs() < 1e-9);
        // Centre of b inside a at (0.45, 0.05, 0): least overlap along x: 0.5 + 0.1 − 0.45 = 0.15;
        // along y: 0.3 + 0.1 − 0.05 = 0.35; along z: 0.3: depth 0.15.
        assert!((support_signed_distance(&at(0.0, 0.0, 0.0), &a, &at(0.45, 0.05, 0.0), &b) + 0.15).abs() < 1e-9);
        // Concentric: depth = min over axes of (ha + hb) = 0.2 + 0.1.
        assert!((support_signed_distance(&at(0.0, 0.0, 0.0), &a, &at(0.0, 0.0, 0.0), &b) + 0.3).abs() < 1e-9);
    }

    #[test]
    fn rotated_boxes_edge_contact_and_spheres_match_closed_forms() {
        // Two unit cubes, one rotated 45° about z, side by side along x: the gap is measured
        // from the rotated cube's edge at x = 2 − √2/2... closed form below.
        let c = SharedShape::cuboid(0.5, 0.5, 0.5);
        let rot = Pose::from_parts(Vector::new(2.0, 0.0, 0.0), Rotation::from_rotation_z(std::f64::consts::FRAC_PI_4));
        let want = 2.0 - 0.5 - std::f64::consts::SQRT_2 / 2.0;
        assert!((support_signed_distance(&at(0.0, 0.0, 0.0), &c, &rot, &c) - want).abs() < 1e-9);
        // Sphere in a box, centre inside: depth = r + distance to the nearest face.
        let s = SharedShape::ball(0.05);
        let bx = SharedShape::cuboid(0.2, 0.2, 0.2);
        let d = support_signed_distance(&at(0.0, 0.0, 0.0), &bx, &at(0.15, 0.0, 0.0), &s);
        assert!((d + (0.05 + 0.05)).abs() < 1e-9, "{d}");
        // Two spheres overlapping: d = |c| − r1 − r2.
        let s1 = SharedShape::ball(0.3);
        let d = support_signed_distance(&at(0.0, 0.0, 0.0), &s1, &at(0.1, 0.2, -0.2), &s);
        assert!((d - (0.3 - 0.35)).abs() < 1e-9, "{d}");
        // Cylinder (axis y, radius 0.1, half-height 0.4) and a sphere beside it, interpenetrating.
        let cyl = SharedShape::cylinder(0.4, 0.1);
        let d = support_signed_distance(&at(0.0, 0.0, 0.0), &cyl, &at(0.12, 0.1, 0.0), &s);
        assert!((d - (0.12 - 0.1 - 0.05)).abs() < 1e-9, "{d}");
    }

    #[test]
    fn agrees_with_parry_wherever_parry_answers() {
        use parry3d_f64::query;
        let shapes = [
            SharedShape::cuboid(0.2, 0.1, 0.15),
            SharedShape::ball(0.12),
            SharedShape::cylinder(0.15, 0.08),
            SharedShape::cuboid(0.05, 0.3, 0.05),
        ];
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut compared = 0;
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let (i, j) = (((rnd() + 1.0) * 2.0) as usize % 4, ((rnd() + 1.0) * 2.0) as usize % 4);
            let p1 = Pose::from_parts(Vector::new(0.0, 0.0, 0.0), Rotation::from_scaled_axis(Vector::new(rnd(), rnd(), rnd())));
            let p2 = Pose::from_parts(
                Vector::new(0.3 * rnd(), 0.3 * rnd(), 0.3 * rnd()),
                Rotation::from_scaled_axis(Vector::new(rnd(), rnd(), rnd())),
            );
            let (s1, s2) = (&shapes[i], &shapes[j]);
            let ours = support_signed_distance(&p1, s1, &p2, s2);
            let d = query::distance(&p1, s1.as_ref(), &p2, s2.as_ref()).unwrap().distance;
            // The fallback serves interpenetrating pairs (parry answers the others exactly).
            if d > 0.0 {
                continue;
            }
            let theirs = match query::contact(&p1, s1.as_ref(), &p2, s2.as_ref(), 0.0).unwrap() {
                Some(c) => c.dist.min(0.0),
                None => continue,
            };
            compared += 1;
            worst = worst.max((ours - theirs).abs());
            assert!((ours - theirs).abs() < 1e-4, "shapes {i},{j}: ours {ours}, parry {theirs}");
        }
        assert!(compared > 40, "{compared}");
        println!("{compared} interpenetrating pairs, largest difference to parry {worst:.3e} m");
    }
}
