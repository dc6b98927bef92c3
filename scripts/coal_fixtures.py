#!/usr/bin/env python3
"""Reference signed distances from coal (hpp-fcl), written as a JSON test fixture.

Every pair kind of the shapes URDF has -- box, sphere, cylinder (axis z), convex mesh -- in
four kinds of configuration: separated, touching, deeply interpenetrating, and with the
centre of one shape inside the other; on axis-aligned poses (where a closed form exists) and
on seeded random rotations (coal only). For each case the fixture holds the two shapes as
URDF <collision> geometry with xyz/rpy origins, coal's signed distance (distance when apart,
minus the penetration depth when interpenetrating) and the closed form where there is one.

The convex mesh is an irregular octahedron written by this script as ASCII STL,
tests/fixtures/coal/octahedron.stl; coal gets its convex hull (qhull), fjm reads the STL.

Closed forms (both shapes unrotated, B's centre at c relative to A's): A and B interpenetrate
iff c lies in the Minkowski difference M = A + (-B) (= A + B here: every shape is symmetric),
and the signed distance is the signed distance of the point c to M. M is a ball-swept shape
for a sphere (sd = sd_A(c) - R), a box of summed half-extents for two boxes, a cylinder of
summed radius and length for two cylinders, and a rounded rectangle extruded along z for a
box and a cylinder. For the octahedron against a box, a cylinder or another octahedron M has
no short form; on the x axis (B's centre at (x, 0, 0)) the distance of two separated shapes
that are symmetric about the x axis is the gap between their extents along x (the slab
between them separates, and both extreme points lie on the axis), which covers the
separated and touching cases; interpenetrating ones have no closed form and coal is the
only referee there.

coal is run with gjk/epa tolerances of 1e-12. Every case also gets the exact support-function
signed distance of scripts/support_referee.py (`referee`: -min over unit directions n of the
overlap of the two shapes' support intervals along n, searched over every kind of minimiser;
it matches the closed forms to 1e-16 m). Where a closed form exists the script checks coal and
the referee against it (`coal_vs_closed_form`); elsewhere coal against the referee. Cases where
coal differs from the exact value by more than 1e-9 m (its EPA stops early on some concentric
and deep cylinder pairs) are listed by this script and marked `coal_exact: false`. The Rust test
(crates/fjm-collision/tests/coal_cross_check.rs) compares fjm to the closed form where there is
one, else to the referee, and to coal wherever `coal_exact`, all to 1e-9 m.

Regenerate:  pip install pin==4.1.0 scipy   (pin brings coal 3.0)
             python3 scripts/coal_fixtures.py    (~10 s per case: the referee's searches)
"""

import json
import math
import os

import coal
import numpy as np
import pinocchio as pin

import support_referee

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT_DIR = os.path.join(REPO, "tests", "fixtures", "coal")
GENERATOR = "scripts/coal_fixtures.py"
SEED = 17
TOL = 1e-9

# The irregular octahedron: vertices on the axes at +-(A, B, C).
OCTA = (0.12, 0.08, 0.10)
OCTA_FILE = "octahedron.stl"
OCTA_SCALE = (1.0, 1.5, 0.8)   # the URDF scale the convex cases use (so it is honoured)

SHAPES = {
    "box": {"box": [0.3, 0.2, 0.16]},
    "sphere": {"sphere": 0.07},
    "cylinder": {"cylinder": {"radius": 0.06, "length": 0.25}},
    "convex": {"mesh": {"filename": OCTA_FILE, "scale": list(OCTA_SCALE)}},
}
KINDS = ["box", "sphere", "cylinder", "convex"]


def octa_vertices(scale=(1.0, 1.0, 1.0)):
    a, b, c = (OCTA[i] * scale[i] for i in range(3))
    return [(a, 0, 0), (-a, 0, 0), (0, b, 0), (0, -b, 0), (0, 0, c), (0, 0, -c)]


def octa_faces():
    """The 8 triangles, outward (counter-clockwise seen from outside)."""
    faces = []
    for sx in (0, 1):
        for sy in (2, 3):
            for sz in (4, 5):
                tri = [sx, sy, sz]
                v = np.array(octa_vertices())
                n = np.cross(v[tri[1]] - v[tri[0]], v[tri[2]] - v[tri[0]])
                if np.dot(n, v[tri[0]]) < 0:
                    tri = [tri[0], tri[2], tri[1]]
                faces.append(tri)
    return faces


def write_octahedron_stl(path):
    v = np.array(octa_vertices())
    lines = ["solid octahedron"]
    for f in octa_faces():
        n = np.cross(v[f[1]] - v[f[0]], v[f[2]] - v[f[0]])
        n = n / np.linalg.norm(n)
        lines.append("  facet normal " + " ".join(repr(float(x)) for x in n))
        lines.append("    outer loop")
        for k in f:
            lines.append("      vertex " + " ".join(repr(float(x)) for x in v[k]))
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append("endsolid octahedron")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def coal_shape(kind):
    g = SHAPES[kind]
    if "box" in g:
        return coal.Box(*g["box"])
    if "sphere" in g:
        return coal.Sphere(g["sphere"])
    if "cylinder" in g:
        return coal.Cylinder(g["cylinder"]["radius"], g["cylinder"]["length"])
    pts = coal.StdVec_Vec3s()
    for p in octa_vertices(OCTA_SCALE):
        pts.append(np.array(p, dtype=float))
    return coal.Convex.convexHull(pts, False, None)


def extent_x(kind):
    """Half extent along x of the unrotated shape."""
    g = SHAPES[kind]
    if "box" in g:
        return g["box"][0] / 2
    if "sphere" in g:
        return g["sphere"]
    if "cylinder" in g:
        return g["cylinder"]["radius"]
    return OCTA[0] * OCTA_SCALE[0]


def sd_box(p, h):
    q = np.abs(p) - np.asarray(h)
    return np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0)


def sd_extruded(d2, dz):
    """Signed distance of an extrusion from the 2-D signed distance d2 and |z| - half-height."""
    return math.hypot(max(d2, 0.0), max(dz, 0.0)) + min(max(d2, dz), 0.0)


def sd_cylinder(p, r, hh):
    return sd_extruded(math.hypot(p[0], p[1]) - r, abs(p[2]) - hh)


def closest_on_triangle(p, a, b, c):
    """Closest point to p on triangle abc (Voronoi regions of vertices, edges, face)."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = ab @ ap, ac @ ap
    if d1 <= 0 and d2 <= 0:
        return a
    bp = p - b
    d3, d4 = ab @ bp, ac @ bp
    if d3 >= 0 and d4 <= d3:
        return b
    vc = d1 * d4 - d3 * d2
    if vc <= 0 and d1 >= 0 and d3 <= 0:
        return a + ab * (d1 / (d1 - d3))
    cp = p - c
    d5, d6 = ab @ cp, ac @ cp
    if d6 >= 0 and d5 <= d6:
        return c
    vb = d5 * d2 - d1 * d6
    if vb <= 0 and d2 >= 0 and d6 <= 0:
        return a + ac * (d2 / (d2 - d6))
    va = d3 * d6 - d5 * d4
    if va <= 0 and (d4 - d3) >= 0 and (d5 - d6) >= 0:
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))
    denom = 1.0 / (va + vb + vc)
    return a + ab * (vb * denom) + ac * (vc * denom)


def sd_octa(p):
    v = np.array(octa_vertices(OCTA_SCALE))
    planes = []
    for f in octa_faces():
        n = np.cross(v[f[1]] - v[f[0]], v[f[2]] - v[f[0]])
        n = n / np.linalg.norm(n)
        planes.append(n @ p - n @ v[f[0]])
    if max(planes) <= 0:
        return max(planes)
    return min(np.linalg.norm(p - closest_on_triangle(p, v[f[0]], v[f[1]], v[f[2]])) for f in octa_faces())


def sd_point(kind, p):
    g = SHAPES[kind]
    if "box" in g:
        return sd_box(p, np.asarray(g["box"]) / 2)
    if "sphere" in g:
        return np.linalg.norm(p) - g["sphere"]
    if "cylinder" in g:
        return sd_cylinder(p, g["cylinder"]["radius"], g["cylinder"]["length"] / 2)
    return sd_octa(p)


def closed_form(ka, kb, c):
    """Signed distance of unrotated A at 0 and B at c, or None (module docs)."""
    c = np.asarray(c, dtype=float)
    if kb == "sphere":
        return sd_point(ka, c) - SHAPES["sphere"]["sphere"]
    if ka == "sphere":
        return sd_point(kb, -c) - SHAPES["sphere"]["sphere"]
    pair = {ka, kb}
    if pair == {"box"}:
        return sd_box(c, np.asarray(SHAPES["box"]["box"]))  # half-extents summed: 2 * size / 2
    if pair == {"cylinder"}:
        cy = SHAPES["cylinder"]["cylinder"]
        return sd_cylinder(c, 2 * cy["radius"], cy["length"])
    if pair == {"box", "cylinder"}:
        h = np.asarray(SHAPES["box"]["box"]) / 2
        cy = SHAPES["cylinder"]["cylinder"]
        d2 = sd_box(np.array([c[0], c[1]]), [h[0], h[1]]) - cy["radius"]
        return sd_extruded(d2, abs(c[2]) - (h[2] + cy["length"] / 2))
    # With the octahedron: on the x axis, separated or touching only.
    if abs(c[1]) < 1e-15 and abs(c[2]) < 1e-15:
        gap = abs(c[0]) - extent_x(ka) - extent_x(kb)
        if gap >= 0:
            return gap
    return None


def coal_sd(ka, xyz_a, rpy_a, kb, xyz_b, rpy_b):
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    req.gjk_tolerance = 1e-12
    req.epa_tolerance = 1e-12
    req.epa_max_iterations = 1000
    req.gjk_max_iterations = 1000
    res = coal.DistanceResult()
    ta = coal.Transform3s(pin.rpy.rpyToMatrix(*rpy_a), np.asarray(xyz_a, dtype=float))
    tb = coal.Transform3s(pin.rpy.rpyToMatrix(*rpy_b), np.asarray(xyz_b, dtype=float))
    return float(coal.distance(coal_shape(ka), ta, coal_shape(kb), tb, req, res))


def configurations(ka, kb, rng):
    """(label, xyz_b, rpy_a, rpy_b): A at the origin."""
    ea, eb = extent_x(ka), extent_x(kb)
    zero = [0.0, 0.0, 0.0]
    out = [
        ("separated", [ea + eb + 0.05, 0.0, 0.0], zero, zero),
        ("separated", [-(ea + eb + 0.013), 0.0, 0.0], zero, zero),
        ("touching", [ea + eb, 0.0, 0.0], zero, zero),
        ("deep", [0.5 * (ea + eb), 0.0, 0.0], zero, zero),
        ("deep", [0.55 * (ea + eb), 0.02, -0.015], zero, zero),
        ("centre_inside", [0.3 * ea, 0.0, 0.0], zero, zero),
        ("centre_inside", [0.2 * ea, -0.01, 0.012], zero, zero),
        ("centre_inside", [0.0, 0.0, 0.0], zero, zero),
    ]
    if ka != "sphere" and kb != "sphere":
        out.append(("separated", [0.0, 0.0, 0.3], zero, zero))
    for label, scale in [("separated", 1.6), ("deep", 0.6), ("centre_inside", 0.1)]:
        for _ in range(2):
            d = rng.normal(size=3)
            d /= np.linalg.norm(d)
            xyz = list(d * scale * (ea + eb))
            ra, rb = list(rng.uniform(-math.pi, math.pi, 3)), list(rng.uniform(-math.pi, math.pi, 3))
            out.append((label + "_rotated", xyz, ra, rb))
    return out


# Vendor meshes (tests/fixtures/example-robot-data/robots, read by coal through assimp): their convex hull at
# rpy (0.1, -0.2, 0.3) against a ball of radius 0.02 at probe positions around it.
MESHES = [
    ("tiago_description/meshes/arm/arm_4_collision.dae", (1.0, 1.0, 1.0), 0.08),
    ("tiago_description/meshes/arm/arm_4_collision.stl", (1.0, 1.0, 1.0), 0.08),
    ("quadruped_description/urdf/cube.obj", (0.2, 0.4, 0.05), 0.15),
    ("quadruped_description/urdf/sphere.obj", (0.025, 0.025, 0.025), 0.03),
]
MESH_RPY = (0.1, -0.2, 0.3)
BALL = 0.02


def probes(r):
    """Ball positions around a shape of size ~r: far, near, in contact, at the centre."""
    out = []
    for s in (3.0, 1.5, 1.1, 0.9, 0.6, 0.3, 0.0):
        for d in ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), (0.577, 0.577, -0.577)):
            out.append([s * r * d[0], s * r * d[1], s * r * d[2]])
    return out


def mesh_cases():
    loader = coal.MeshLoader()
    out = []
    for rel, scale, size in MESHES:
        bvh = loader.load(os.path.join(REPO, "tests", "fixtures", "example-robot-data", "robots", rel), np.asarray(scale, dtype=float))
        pts = coal.StdVec_Vec3s()
        for i in range(bvh.num_vertices):
            pts.append(np.asarray(bvh.vertices(i), dtype=float))
        hull = coal.Convex.convexHull(pts, False, None)
        tm = coal.Transform3s(pin.rpy.rpyToMatrix(*MESH_RPY), np.zeros(3))
        dists = []
        for p in probes(size):
            req = coal.DistanceRequest()
            req.gjk_tolerance = 1e-12
            req.epa_tolerance = 1e-12
            res = coal.DistanceResult()
            dists.append(float(coal.distance(hull, tm, coal.Sphere(BALL), coal.Transform3s(np.eye(3), np.asarray(p)), req, res)))
        out.append({"file": rel, "scale": list(scale), "vertices": bvh.num_vertices, "probes": probes(size), "coal": dists})
    return out


def main():
    os.makedirs(OUT_DIR, exist_ok=True)
    write_octahedron_stl(os.path.join(OUT_DIR, OCTA_FILE))
    rng = np.random.default_rng(SEED)
    cases = []
    inexact = []
    for i, ka in enumerate(KINDS):
        for kb in KINDS[i:]:
            for label, xyz_b, rpy_a, rpy_b in configurations(ka, kb, rng):
                xyz_a = [0.0, 0.0, 0.0]
                d = coal_sd(ka, xyz_a, rpy_a, kb, xyz_b, rpy_b)
                cf = closed_form(ka, kb, xyz_b) if label in ("separated", "touching", "deep", "centre_inside") else None
                cf = None if cf is None else float(cf)
                ref = float(support_referee.Referee(
                    support_referee.urdf_shape(SHAPES[ka], xyz_a, rpy_a, octa_vertices),
                    support_referee.urdf_shape(SHAPES[kb], xyz_b, rpy_b, octa_vertices)).signed_distance())
                if cf is not None and abs(ref - cf) > 1e-12:
                    raise SystemExit(f"referee {ref!r} vs closed form {cf!r}: {ka}-{kb} {label} at {xyz_b}")
                exact = bool(abs(d - (ref if cf is None else cf)) <= TOL)
                if not exact:
                    inexact.append((ka, kb, label, xyz_b, d, ref if cf is None else cf))
                cases.append({
                    "a": {"kind": ka, "geometry": SHAPES[ka], "xyz": xyz_a, "rpy": rpy_a},
                    "b": {"kind": kb, "geometry": SHAPES[kb], "xyz": [float(x) for x in xyz_b], "rpy": [float(x) for x in rpy_b]},
                    "configuration": label,
                    "coal": d,
                    "closed_form": cf,
                    "referee": ref,
                    "coal_vs_closed_form": None if cf is None else abs(d - cf),
                    "coal_vs_referee": abs(d - ref),
                    "coal_exact": exact,
                })
    fx = {
        "generator": GENERATOR,
        "coal": coal.__version__,
        "pinocchio": pin.__version__,
        "seed": SEED,
        "convention": "signed distance [m]: distance when apart, minus the penetration depth when interpenetrating; "
                      "shapes as URDF <collision> geometry (cylinder axis z), origins xyz [m] / rpy [rad] in the world",
        "cases": cases,
        "mesh_rpy": list(MESH_RPY),
        "ball_radius": BALL,
        "meshes": mesh_cases(),
    }
    with open(os.path.join(OUT_DIR, "signed_distance.json"), "w") as fh:
        json.dump(fx, fh, indent=1)
        fh.write("\n")
    with_cf = [c for c in cases if c["closed_form"] is not None]
    worst = max(c["coal_vs_closed_form"] for c in with_cf)
    worst_ref = max(abs(c["referee"] - c["closed_form"]) for c in with_cf)
    others = [c["coal_vs_referee"] for c in cases if c["closed_form"] is None and c["coal_exact"]]
    print(f"{len(cases)} cases, {len(with_cf)} with a closed form; coal vs closed form: largest difference {worst:.3e} m; "
          f"referee vs closed form {worst_ref:.3e} m; coal vs referee elsewhere (where exact) {max(others):.3e} m")
    for ka, kb, label, xyz, d, want in inexact:
        print(f"  coal inexact: {ka}-{kb} {label} at {np.round(xyz, 4).tolist()}: coal {d!r}, exact {want!r}")


if __name__ == "__main__":
    main()
