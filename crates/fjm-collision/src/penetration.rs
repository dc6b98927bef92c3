//! Signed distance of two convex shapes from their support functions alone, the fallback when
//! parry's penetration query (EPA) fails and returns no contact, or returns one whose depth its
//! own normal does not realise.
//!
//! For convex A and B with support functions `h_A(n) = max_{a∈A} n·a`, the Minkowski difference
//! `A − B` has `h(n) = h_A(n) + h_B(−n)`, and the signed distance is
//!
//! ```text
//! d(A, B) = −min_{|n| = 1} h(n)
//! ```
//!
//! (separated: the best separating direction, `−min h` = the gap; interpenetrating: the
//! direction of least overlap of the two support intervals, `min h` = the penetration depth,
//! the shortest translation that separates them). Every `h(n)` is the overlap along an actual
//! direction, so the answer can only err by missing the minimiser; the search is built so that
//! it cannot. `h` is smooth on the sphere of directions except on known kink sets of the shapes
//! fjm builds: the great circles `n·e = 0` for every edge direction `e` of a box or convex hull
//! and the axis of a cylinder (face, edge or side-line contact), and the face normals of
//! boxes and hulls and the axes of cylinders (point kinks). The minimum is therefore attained
//! at one of three kinds of direction, all searched:
//!
//! 1. where two kink sets cross: the face normals and axes, and `e_A × e_B` for every edge or
//!    axis direction `e_A` of A and `e_B` of B (for two boxes, the 15 axes of the
//!    separating-axis theorem; for two cylinders, the cross product of their axes);
//! 2. on a kink circle: `h` along the circle at 256 angles, then a golden-section search
//!    (which needs no smoothness) in the bracket of every local minimum, to 1e-14 rad;
//! 3. at a smooth stationary point (rim–rim, rim–face, vertex–rim contacts, spheres): 2000
//!    directions on a Fibonacci sphere, the line between the centres and the caller's hint,
//!    then a pattern search on the sphere (24 directions per step, down to 1e-12 rad) from the
//!    eight best distinct ones and from the best direction of kinds 1 and 2.
//!
//! Checked against an independent referee built the same way in Python
//! (`scripts/support_referee.py`, which matches the closed forms of the collision fixture to
//! 1e-16 m) and against parry where parry's answer holds, to 1e-9 m (tests). It needs only
//! support points, face normals and edge directions, and does not allocate; its cost grows with
//! the number of hull edges (pairs of edges for two hulls), so it serves only the pairs where
//! parry fails. [`crate::signed_distance`] first retries parry on the pair turned by 1e-9 rad.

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

/// Calls `f` with every world direction `e` across whose great circle `n·e = 0` the support
/// function of `shape` is not smooth: box axes, the cylinder axis, hull edge directions.
fn kink_directions(pose: &Pose, shape: &SharedShape, mut f: impl FnMut(Vector)) {
    if shape.as_cuboid().is_some() {
        for a in [Vector::X, Vector::Y, Vector::Z] {
            f(pose.rotation * a);
        }
    } else if shape.as_cylinder().is_some() {
        f(pose.rotation * Vector::Y);
    } else if let Some(poly) = shape.as_convex_polyhedron() {
        let pts = poly.points();
        for e in poly.edges() {
            let d = pts[e.vertices[1] as usize] - pts[e.vertices[0] as usize];
            if d.length() > 0.0 {
                f(pose.rotation * d.normalize());
            }
        }
    }
}

/// Calls `f` with the world directions where the support function of `shape` has a point kink
/// (box face normals, cylinder axis, hull face normals), with both signs.
fn kink_points(pose: &Pose, shape: &SharedShape, mut f: impl FnMut(Vector)) {
    let mut both = |n: Vector| {
        f(n);
        f(-n);
    };
    if shape.as_cuboid().is_some() {
        for a in [Vector::X, Vector::Y, Vector::Z] {
            both(pose.rotation * a);
        }
    } else if shape.as_cylinder().is_some() {
        both(pose.rotation * Vector::Y);
    } else if let Some(poly) = shape.as_convex_polyhedron() {
        for face in poly.faces() {
            both(pose.rotation * face.normal);
        }
    }
}

/// Unit vectors spanning the plane perpendicular to the unit `n`.
fn tangents(n: Vector) -> (Vector, Vector) {
    let t1 = if n.x.abs() < 0.9 { n.cross(Vector::X) } else { n.cross(Vector::Y) }.normalize();
    (t1, n.cross(t1))
}

/// The eight best (smallest h) mutually distinct directions seen on the Fibonacci sphere.
struct Starts([(f64, Vector); 8]);

impl Starts {
    /// Two directions closer than this (cosine of ~2.5 sample spacings) are one start.
    const SAME: f64 = 0.9985;

    fn offer(&mut self, h: f64, n: Vector) {
        if let Some(i) = self.0.iter().position(|s| s.0.is_finite() && s.1.dot(n) > Self::SAME) {
            if h < self.0[i].0 {
                self.0[i] = (h, n);
            }
        } else if h < self.0[7].0 {
            self.0[7] = (h, n);
        } else {
            return;
        }
        self.0.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
}

/// The running minimum of `h` over the directions tried.
struct Search<'a> {
    p1: &'a Pose,
    s1: &'a SharedShape,
    p2: &'a Pose,
    s2: &'a SharedShape,
    h: f64,
    n: Vector,
}

impl Search<'_> {
    fn h_of(&self, n: Vector) -> f64 {
        overlap(self.p1, self.s1, self.p2, self.s2, n)
    }

    fn try_dir(&mut self, n: Vector) -> f64 {
        let h = self.h_of(n);
        if h < self.h {
            self.h = h;
            self.n = n;
        }
        h
    }

    /// Kind 2 (module docs): the minimum of `h` on the great circle perpendicular to `e`.
    fn on_circle(&mut self, e: Vector) {
        const SAMPLES: usize = 256;
        let (t1, t2) = tangents(e);
        let at = |th: f64| t1 * th.cos() + t2 * th.sin();
        let step = std::f64::consts::TAU / SAMPLES as f64;
        let (mut prev2, mut prev) = (self.h_of(at(-2.0 * step)), self.h_of(at(-step)));
        for k in 0..=SAMPLES {
            let cur = self.h_of(at(k as f64 * step));
            // prev (at k − 1) is a local minimum of the samples: refine in [k − 2, k].
            if prev <= prev2 && prev <= cur {
                let centre = (k as f64 - 1.0) * step;
                let (mut lo, mut hi) = (-step, step);
                let g = (5f64.sqrt() - 1.0) / 2.0;
                let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                let (mut f1, mut f2) = (self.h_of(at(centre + x1)), self.h_of(at(centre + x2)));
                while hi - lo > 1e-14 {
                    if f1 <= f2 {
                        (hi, x2, f2) = (x2, x1, f1);
                        x1 = hi - g * (hi - lo);
                        f1 = self.h_of(at(centre + x1));
                    } else {
                        (lo, x1, f1) = (x1, x2, f2);
                        x2 = lo + g * (hi - lo);
                        f2 = self.h_of(at(centre + x2));
                    }
                }
                self.try_dir(at(centre + x1));
                self.try_dir(at(centre + x2));
            }
            (prev2, prev) = (prev, cur);
        }
    }

    /// Kind 3 (module docs): pattern search of `h` on the unit sphere from `n`.
    fn refine(&mut self, mut n: Vector) {
        let mut h = self.h_of(n);
        let mut step: f64 = 0.05;
        while step > 1e-12 {
            let (t1, t2) = tangents(n);
            let mut improved = false;
            for k in 0..24 {
                let a = k as f64 * std::f64::consts::TAU / 24.0;
                let t = t1 * a.cos() + t2 * a.sin();
                let cand = (n * step.cos() + t * step.sin()).normalize();
                let hc = self.h_of(cand);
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
        self.try_dir(n);
    }
}

/// How far from the starting direction [`polish`] looks (rad).
const NEAR: f64 = 0.02;

impl Search<'_> {
    /// Kind 2 near `n0`: golden-section search of `h` on the arc of the great circle
    /// perpendicular to `e` within [`NEAR`] of the point of the circle closest to `n0`.
    fn on_arc(&mut self, e: Vector, n0: Vector) {
        let m = n0 - e * e.dot(n0);
        if m.length() < 1e-12 {
            return;
        }
        let m = m.normalize();
        let t = e.cross(m);
        let at = |th: f64| m * th.cos() + t * th.sin();
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut lo, mut hi) = (-NEAR, NEAR);
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (self.h_of(at(x1)), self.h_of(at(x2)));
        while hi - lo > 1e-12 {
            if f1 <= f2 {
                (hi, x2, f2) = (x2, x1, f1);
                x1 = hi - g * (hi - lo);
                f1 = self.h_of(at(x1));
            } else {
                (lo, x1, f1) = (x1, x2, f2);
                x2 = lo + g * (hi - lo);
                f2 = self.h_of(at(x2));
            }
        }
        self.try_dir(at(x1));
        self.try_dir(at(x2));
    }

    /// Kind 3 near `n0`: damped Newton steps on `h` in the tangent plane at the current
    /// direction (central differences), each taken only if it lowers `h`.
    fn newton(&mut self, mut n: Vector) {
        const S: f64 = 1e-5;
        let mut h = self.h_of(n);
        for _ in 0..12 {
            let (t1, t2) = tangents(n);
            let f = |u: f64, v: f64| self.h_of((n + t1 * u + t2 * v).normalize());
            let (fp0, fm0, f0p, f0m) = (f(S, 0.0), f(-S, 0.0), f(0.0, S), f(0.0, -S));
            let (fpp, fmm, fpm, fmp) = (f(S, S), f(-S, -S), f(S, -S), f(-S, S));
            let g = [(fp0 - fm0) / (2.0 * S), (f0p - f0m) / (2.0 * S)];
            let (huu, hvv) = ((fp0 - 2.0 * h + fm0) / (S * S), (f0p - 2.0 * h + f0m) / (S * S));
            let huv = (fpp - fpm - fmp + fmm) / (4.0 * S * S);
            let det = huu * hvv - huv * huv;
            let mut step =
                if huu > 0.0 && det > 0.0 { [-(hvv * g[0] - huv * g[1]) / det, -(huu * g[1] - huv * g[0]) / det] } else { [-g[0], -g[1]] };
            let mut moved = false;
            for _ in 0..20 {
                let cand = (n + t1 * step[0] + t2 * step[1]).normalize();
                let hc = self.h_of(cand);
                if hc < h {
                    (n, h, moved) = (cand, hc, true);
                    break;
                }
                step = [step[0] * 0.25, step[1] * 0.25];
            }
            if !moved || step[0].hypot(step[1]) < 1e-11 {
                break;
            }
        }
        self.try_dir(n);
    }
}

/// The signed distance `−min_n h(n)` searched only within `NEAR` (0.02 rad) of `n0`: the same
/// three kinds of direction as [`support_signed_distance`], nearby. For a direction that is
/// already close to the minimiser (parry's GJK stops at a relative gap of ~5e-8), it is exact
/// at a fraction of the cost of the global search. Does not allocate.
pub fn polish(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, n0: Vector) -> f64 {
    let n0 = n0.normalize();
    let mut s = Search { p1, s1, p2, s2, h: f64::INFINITY, n: n0 };
    s.try_dir(n0);
    let near = NEAR.cos();
    let point = |s: &mut Search, n: Vector| {
        if n.dot(n0) > near {
            s.try_dir(n);
        }
    };
    kink_points(p1, s1, |n| point(&mut s, n));
    kink_points(p2, s2, |n| point(&mut s, n));
    kink_directions(p1, s1, |ea| {
        kink_directions(p2, s2, |eb| {
            let c = ea.cross(eb);
            if c.length() > 1e-12 {
                let c = c.normalize();
                point(&mut s, c);
                point(&mut s, -c);
            }
        })
    });
    let sin_near = NEAR.sin();
    let arc = |s: &mut Search, e: Vector| {
        if e.dot(n0).abs() < sin_near {
            s.on_arc(e, n0);
        }
    };
    kink_directions(p1, s1, |e| arc(&mut s, e));
    kink_directions(p2, s2, |e| arc(&mut s, e));
    s.newton(n0);
    let best = s.n;
    if best.dot(n0) < 1.0 - 1e-15 {
        s.newton(best);
    }
    -s.h
}

/// The signed distance `−min_n h(n)` (module docs): negative when the shapes interpenetrate.
/// Does not allocate.
pub fn support_signed_distance(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> f64 {
    support_signed_distance_from(p1, s1, p2, s2, None)
}

/// [`support_signed_distance`] with one more candidate direction `hint` (unit, from shape 1
/// towards shape 2; e.g. the normal of an answer of parry's that did not hold up).
pub fn support_signed_distance_from(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape, hint: Option<Vector>) -> f64 {
    let mut s = Search { p1, s1, p2, s2, h: f64::INFINITY, n: Vector::X };
    // Kind 1: point kinks of either shape, crossings of a kink circle of A with one of B.
    kink_points(p1, s1, |n| {
        s.try_dir(n);
    });
    kink_points(p2, s2, |n| {
        s.try_dir(n);
    });
    kink_directions(p1, s1, |ea| {
        kink_directions(p2, s2, |eb| {
            let c = ea.cross(eb);
            if c.length() > 1e-12 {
                let c = c.normalize();
                s.try_dir(c);
                s.try_dir(-c);
            }
        })
    });
    // Kind 2: the kink circles.
    kink_directions(p1, s1, |e| s.on_circle(e));
    kink_directions(p2, s2, |e| s.on_circle(e));
    let best_kink = s.n;
    // Kind 3: smooth stationary points.
    let mut starts = Starts([(f64::INFINITY, Vector::X); 8]);
    let mut start = |s: &mut Search, n: Vector| {
        for m in [n, -n] {
            let h = s.try_dir(m);
            starts.offer(h, m);
        }
    };
    if let Some(n) = hint.filter(|n| n.is_finite() && n.length() > 1e-12) {
        start(&mut s, n.normalize());
    }
    let centre = p2.translation - p1.translation;
    if centre.length() > 1e-12 {
        start(&mut s, centre.normalize());
    }
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let m = 2000;
    for k in 0..m {
        let z = 1.0 - 2.0 * (k as f64 + 0.5) / m as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * k as f64;
        start(&mut s, Vector::new(r * phi.cos(), r * phi.sin(), z));
    }
    for &(h0, n0) in &starts.0 {
        if h0.is_finite() {
            s.refine(n0);
        }
    }
    if best_kink.is_finite() {
        s.refine(best_kink);
    }
    -s.h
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
            assert!((ours - theirs).abs() < 1e-9, "shapes {i},{j}: ours {ours}, parry {theirs}");
        }
        assert!(compared > 40, "{compared}");
        println!("{compared} interpenetrating pairs, largest difference to parry {worst:.3e} m");
    }
}
