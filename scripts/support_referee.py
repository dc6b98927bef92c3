#!/usr/bin/env python3
"""Exact signed distance of two convex shapes from their support functions (the referee of
the collision fixtures where coal's EPA stops early).

For convex A and B with support functions h_A(n) = max_{a in A} n.a, the Minkowski difference
M = A - B has h(n) = h_A(n) + h_B(-n), and the signed distance (distance when apart, minus the
penetration depth when interpenetrating) is

    sd(A, B) = -min_{|n| = 1} h(n)

(separating-axis theorem: apart, the best separating direction gives the gap; interpenetrating,
the direction of least overlap of the two support intervals gives the depth). The shapes are
those URDF has: box, sphere, cylinder (axis z) and convex polytope (vertices), each with a
world pose. h is smooth on the sphere except on known kink sets, so the global minimum of h
is attained at one of three kinds of point, all of which are searched:

1. points where two kink curves cross (and the cone points of a cylinder): the face normals
   of boxes and polytopes, the cylinder axes, the cross products of every two edge / axis
   directions of the two shapes (box edges, polytope edges, cylinder axes: the
   edge-edge and rim-axis separating axes);
2. kink great circles (n perpendicular to a box edge, a polytope edge or a cylinder axis: face
   or side-line contacts): h restricted to the circle, 4096 samples, then golden-section
   search (which needs no smoothness) in the bracket of each local minimum;
3. smooth stationary points (rim-rim, rim-face, sphere contacts, vertex-vertex distances):
   40 000 Fibonacci directions, then from every local minimum among them Nelder-Mead in a
   tangent chart, restarted until it no longer improves (tolerances 1e-15 rad).

The answer is the smallest h found, i.e. an upper bound on min h from an actual direction;
every kind of minimiser is among the candidates, so it is the minimum to the accuracy of the
local searches. scripts/coal_fixtures.py, which imports this module, checks it against every
closed form of the fixture (largest difference 5.6e-17 m) and stops if one differs by more
than 1e-12 m.
"""

import math

import numpy as np
from scipy.optimize import minimize

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def rpy_matrix(rpy):
    """URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


class Shape:
    """A convex shape at a world pose: kind "box" (half extents), "sphere" (radius),
    "cylinder" (radius, half height, axis z) or "polytope" (vertices, local frame)."""

    def __init__(self, kind, params, rotation, translation):
        self.kind = kind
        self.params = params
        self.R = np.asarray(rotation, dtype=float)
        self.t = np.asarray(translation, dtype=float)
        if kind == "polytope":
            self.V = np.asarray(params, dtype=float)

    def support(self, n):
        """h(n) = max over the shape of n.x, for directions n of shape (..., 3) (world)."""
        u = n @ self.R  # local directions: R^T n
        k = self.kind
        if k == "box":
            e = self.params
            h = e[0] * np.abs(u[..., 0]) + e[1] * np.abs(u[..., 1]) + e[2] * np.abs(u[..., 2])
        elif k == "sphere":
            h = self.params * np.linalg.norm(u, axis=-1)
        elif k == "cylinder":
            r, hh = self.params
            h = r * np.hypot(u[..., 0], u[..., 1]) + hh * np.abs(u[..., 2])
        else:
            h = (u @ self.V.T).max(axis=-1)
        return h + n @ self.t

    def kink_directions(self):
        """World directions e such that h is not smooth across the great circle n.e = 0."""
        if self.kind == "box":
            return [self.R[:, i] for i in range(3)]
        if self.kind == "cylinder":
            return [self.R[:, 2]]
        if self.kind == "sphere":
            return []
        return [self.R @ e for e in polytope_edge_directions(self.V)]

    def kink_points(self):
        """World directions where h has a point kink (face normals, cylinder axis)."""
        if self.kind == "box":
            return [s * self.R[:, i] for i in range(3) for s in (1.0, -1.0)]
        if self.kind == "cylinder":
            return [s * self.R[:, 2] for s in (1.0, -1.0)]
        if self.kind == "polytope":
            return [self.R @ f for f in polytope_face_normals(self.V)]
        return []


def _hull(V):
    from scipy.spatial import ConvexHull

    return ConvexHull(V)


def polytope_face_normals(V):
    hull = _hull(V)
    out = []
    for eq in hull.equations:
        n = eq[:3] / np.linalg.norm(eq[:3])
        if not any(np.dot(n, m) > 1.0 - 1e-12 for m in out):
            out.append(n)
    return out


def polytope_edge_directions(V):
    """Directions of the hull's edges (between two faces of different normals), one per sign."""
    hull = _hull(V)
    normals = [eq[:3] / np.linalg.norm(eq[:3]) for eq in hull.equations]
    edges = {}
    for f, simplex in enumerate(hull.simplices):
        for i in range(3):
            a, b = sorted((simplex[i], simplex[(i + 1) % 3]))
            edges.setdefault((a, b), []).append(f)
    out = []
    for (a, b), faces in edges.items():
        if len(faces) == 2 and np.dot(normals[faces[0]], normals[faces[1]]) > 1.0 - 1e-12:
            continue  # coplanar triangles: not an edge of the polytope
        d = V[b] - V[a]
        d = d / np.linalg.norm(d)
        if not any(abs(np.dot(d, e)) > 1.0 - 1e-12 for e in out):
            out.append(d)
    return out


def fibonacci(m):
    k = np.arange(m) + 0.5
    z = 1.0 - 2.0 * k / m
    r = np.sqrt(1.0 - z * z)
    phi = math.pi * (3.0 - math.sqrt(5.0)) * np.arange(m)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=-1)


def tangent_basis(n):
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


class Referee:
    def __init__(self, a, b):
        self.a, self.b = a, b
        self.evals = 0

    def h(self, n):
        n = np.asarray(n, dtype=float)
        return self.a.support(n) + self.b.support(-n)

    def h_unit(self, n):
        n = np.asarray(n, dtype=float)
        return self.h(n / np.linalg.norm(n, axis=-1, keepdims=True))

    def points(self):
        pts = self.a.kink_points() + self.b.kink_points()
        dirs = self.a.kink_directions() + self.b.kink_directions()
        for i in range(len(dirs)):
            for j in range(i + 1, len(dirs)):
                c = np.cross(dirs[i], dirs[j])
                if np.linalg.norm(c) > 1e-12:
                    c /= np.linalg.norm(c)
                    pts += [c, -c]
        d = self.b.t - self.a.t
        if np.linalg.norm(d) > 1e-15:
            pts.append(d / np.linalg.norm(d))
        return pts

    def on_circle(self, e, samples=4096):
        """min of h over the great circle n.e = 0: samples, then golden section per local min."""
        t1, t2 = tangent_basis(e / np.linalg.norm(e))
        th = np.linspace(0.0, 2.0 * math.pi, samples, endpoint=False)
        step = th[1] - th[0]

        def f(x):
            return float(self.h(math.cos(x) * t1 + math.sin(x) * t2))

        hs = self.h(np.cos(th)[:, None] * t1 + np.sin(th)[:, None] * t2)
        best = math.inf
        for k in range(samples):
            if hs[k] <= hs[k - 1] and hs[k] <= hs[(k + 1) % samples]:
                lo, hi = th[k] - step, th[k] + step
                x1, x2 = hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo)
                f1, f2 = f(x1), f(x2)
                while hi - lo > 1e-15:
                    if f1 <= f2:
                        hi, x2, f2 = x2, x1, f1
                        x1 = hi - GOLDEN * (hi - lo)
                        f1 = f(x1)
                    else:
                        lo, x1, f1 = x1, x2, f2
                        x2 = lo + GOLDEN * (hi - lo)
                        f2 = f(x2)
                best = min(best, f1, f2, float(hs[k]))
        return best

    def polish(self, n0):
        """Nelder-Mead of h in the tangent chart at n0, restarted at each improvement."""
        n = np.asarray(n0, dtype=float) / np.linalg.norm(n0)
        best = float(self.h(n))
        scale = 0.02
        for _ in range(30):
            t1, t2 = tangent_basis(n)

            def g(p, n=n, t1=t1, t2=t2):
                return float(self.h_unit(n + p[0] * t1 + p[1] * t2))

            res = minimize(g, np.zeros(2), method="Nelder-Mead",
                           options={"xatol": 1e-15, "fatol": 1e-17, "maxiter": 4000,
                                    "initial_simplex": np.array([[0, 0], [scale, 0], [0, scale]])})
            if res.fun < best - 1e-17:
                best = float(res.fun)
                m = n + res.x[0] * t1 + res.x[1] * t2
                n = m / np.linalg.norm(m)
                scale = max(1e-9, min(0.02, 10 * np.linalg.norm(res.x)))
            else:
                if scale <= 1e-9:
                    break
                scale *= 1e-3
        return best, n

    def min_h(self, samples=40000, starts=24):
        cands = [float(self.h(p)) for p in self.points()]
        for e in self.a.kink_directions() + self.b.kink_directions():
            cands.append(self.on_circle(e))
        dirs = fibonacci(samples)
        hs = self.h(dirs)
        # Local minima among the samples: no better sample within 3 spacings.
        spacing = math.sqrt(4.0 * math.pi / samples)
        order = np.argsort(hs)
        chosen = []
        for i in order:
            if len(chosen) >= starts:
                break
            if all(np.dot(dirs[i], dirs[j]) < math.cos(3 * spacing) for j in chosen):
                chosen.append(i)
        for i in chosen:
            cands.append(self.polish(dirs[i])[0])
        return min(cands)

    def signed_distance(self):
        return -self.min_h()


def urdf_shape(geometry, xyz, rpy, octa_vertices=None):
    """A Shape from the fixture's URDF geometry and origin (box size and cylinder length full)."""
    R = rpy_matrix(rpy)
    if "box" in geometry:
        return Shape("box", [s / 2 for s in geometry["box"]], R, xyz)
    if "sphere" in geometry:
        return Shape("sphere", geometry["sphere"], R, xyz)
    if "cylinder" in geometry:
        c = geometry["cylinder"]
        return Shape("cylinder", (c["radius"], c["length"] / 2), R, xyz)
    return Shape("polytope", octa_vertices(geometry["mesh"]["scale"]), R, xyz)


def case_signed_distance(case, octa_vertices):
    a = urdf_shape(case["a"]["geometry"], case["a"]["xyz"], case["a"]["rpy"], octa_vertices)
    b = urdf_shape(case["b"]["geometry"], case["b"]["xyz"], case["b"]["rpy"], octa_vertices)
    return Referee(a, b).signed_distance()
