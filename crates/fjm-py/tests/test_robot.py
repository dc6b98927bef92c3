"""fjm.Robot against Pinocchio's fixtures, the CLI, batched against looped, frame poses."""

import json

import numpy as np
import pytest

import fjm
from conftest import PANDA, PLANAR2, REPO, csv_list

FIXTURES = sorted((REPO / "tests" / "fixtures" / "pinocchio").glob("*.json"))
SHIPPED = [f for f in FIXTURES if not json.loads(f.read_text())["urdf"].startswith("example-robot-data/")]


def close(got, want, tol=1e-9):
    got, want = np.asarray(got), np.asarray(want)
    assert got.shape == want.shape
    err = np.linalg.norm(got - want)
    assert err <= tol * (1.0 + np.linalg.norm(want)), f"differs by {err:e}"


@pytest.mark.parametrize("fixture", SHIPPED, ids=lambda p: p.stem)
def test_every_function_matches_pinocchio_on_the_shipped_robots(fixture):
    fx = json.loads(fixture.read_text())
    robot = fjm.Robot.from_urdf(REPO / fx["urdf"])
    assert robot.nv == fx["nv"]
    perm = [robot.joint_names.index(j) for j in fx["joint_names"]]  # Pinocchio's k → ours

    def ours(v):
        o = np.zeros(len(perm))
        o[perm] = v
        return o

    def pin(v):
        return np.asarray(v)[..., perm]

    def pin_mat(m):
        return np.asarray(m)[np.ix_(perm, perm)]

    assert len(fx["states"]) >= 4
    for st in fx["states"]:
        q, v, a, tau = (ours(st[k]) for k in ("q", "v", "a", "tau"))
        close(pin_mat(robot.mass_matrix(q)), st["mass_matrix"])
        if "coriolis_matrix" in st:
            close(pin_mat(robot.coriolis_matrix(q, v)), st["coriolis_matrix"])
        else:
            # Mimic fixtures store only C v (Pinocchio's C with mimic joints is not the projected one).
            close(pin(robot.coriolis_matrix(q, v) @ v), st["coriolis_times_v"])
        close(pin(robot.gravity(q)), st["gravity"])
        close(pin(robot.bias(q, v)), st["nonlinear_effects"])
        close(pin(robot.rnea(q, v, a)), st["rnea"])
        close(pin(robot.aba(q, v, tau)), st["aba"])
        close(robot.kinetic_energy(q, v), st["kinetic_energy"])


@pytest.mark.parametrize("urdf", [PLANAR2, PANDA, REPO / "robots/ur5/ur5.urdf"], ids=lambda p: p.stem)
def test_every_function_equals_the_cli(cli_json, urdf):
    robot = fjm.Robot.from_urdf(urdf)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q, v, a, tau = rng.uniform(-1, 1, (4, robot.nv))
        d = cli_json("dynamics", urdf, "--q", csv_list(q), "--v", csv_list(v), "--a", csv_list(a), "--tau", csv_list(tau), "--json")
        assert d["joint_names"] == robot.joint_names
        close(robot.mass_matrix(q), d["mass_matrix"], 1e-12)
        close(robot.coriolis_matrix(q, v), d["coriolis_matrix"], 1e-12)
        close(robot.bias(q, v), d["bias"], 1e-12)
        close(robot.gravity(q), d["gravity"], 1e-12)
        close(robot.rnea(q, v, a), d["rnea"], 1e-12)
        close(robot.aba(q, v, tau), d["aba"], 1e-12)


def test_batched_calls_equal_looped_single_calls():
    robot = fjm.Robot.from_urdf(PANDA)
    rng = np.random.default_rng(1)
    n = 50
    Q, V, A = rng.uniform(-1, 1, (3, n, robot.nv))
    cases = {
        "rnea": (Q, V, A),
        "aba": (Q, V, A),
        "mass_matrix": (Q,),
        "coriolis_matrix": (Q, V),
        "gravity": (Q,),
        "bias": (Q, V),
        "kinetic_energy": (Q, V),
        "frame_pose": (Q,),
    }
    for name, args in cases.items():
        f = getattr(robot, name)
        batched = f(*args)
        looped = np.array([f(*(x[k] for x in args)) for k in range(n)])
        assert batched.shape == looped.shape, name
        assert np.array_equal(batched, looped), name
    # 1-D arguments broadcast over the batch
    assert np.array_equal(robot.rnea(Q, V[0], A[0]), np.array([robot.rnea(Q[k], V[0], A[0]) for k in range(n)]))
    assert robot.mass_matrix(Q).shape == (n, 7, 7)


def test_large_batches_split_over_threads_equal_looped_calls():
    robot = fjm.Robot.from_urdf(PANDA)
    Q, V, A = np.random.default_rng(4).uniform(-1, 1, (3, 1001, robot.nv))  # > 64 rows per thread, uneven split
    want = np.array([robot.rnea(q, v, a) for q, v, a in zip(Q, V, A)])
    want_m = np.array([robot.mass_matrix(q) for q in Q])
    before = fjm.get_threads()
    try:
        for t in (1, 2, 3, 7):
            fjm.set_threads(t)
            assert fjm.get_threads() == t
            assert np.array_equal(robot.rnea(Q, V, A), want), t
            assert np.array_equal(robot.mass_matrix(Q), want_m), t
    finally:
        fjm.set_threads(before)


def test_set_threads_refuses_zero():
    before = fjm.get_threads()
    with pytest.raises(ValueError, match="at least 1, got 0"):
        fjm.set_threads(0)
    assert fjm.get_threads() == before


def test_bad_shapes_and_values_are_value_errors():
    robot = fjm.Robot.from_urdf(PLANAR2)
    with pytest.raises(ValueError, match=r"q: expected shape \(2,\) or \(N, 2\), got \[3\]"):
        robot.gravity([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="v: batch of 4 rows, but q has 3"):
        robot.bias(np.zeros((3, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="not finite"):
        robot.gravity([0.0, float("nan")])
    with pytest.raises(ValueError, match="unknown frame `nope`"):
        robot.frame_pose([0.0, 0.0], "nope")


def test_lists_and_integer_arrays_are_accepted():
    robot = fjm.Robot.from_urdf(PLANAR2)
    assert np.array_equal(robot.gravity([0, 1]), robot.gravity(np.array([0.0, 1.0])))
    # non-contiguous input (a column slice)
    Q = np.random.default_rng(3).uniform(-1, 1, (5, 4))[:, ::2]
    assert np.array_equal(robot.gravity(Q), np.array([robot.gravity(np.ascontiguousarray(q)) for q in Q]))


def test_frame_poses_of_the_planar_arm_are_its_geometry():
    robot = fjm.Robot.from_urdf(PLANAR2)
    assert robot.frame_names == ["base_link", "link1", "link2", "tool"]
    q1, q2 = 0.3, -0.7
    T = robot.frame_pose([q1, q2], "tool")
    c, s = np.cos(q1 + q2), np.sin(q1 + q2)
    assert np.allclose(T[:3, :3], [[1, 0, 0], [0, c, -s], [0, s, c]], atol=1e-14)
    p = [0.0, 0.5 * np.cos(q1) + 0.4 * c, 0.5 * np.sin(q1) + 0.4 * s]
    assert np.allclose(T[:3, 3], p, atol=1e-14)
    assert np.array_equal(T[3], [0, 0, 0, 1])
    all_poses = robot.frame_poses([q1, q2])
    assert all_poses.shape == (4, 4, 4)
    assert np.array_equal(all_poses[3], T)
    assert np.array_equal(all_poses[0], np.eye(4))
    assert np.array_equal(robot.frame_pose([q1, q2]), T)  # default: the last link


def test_frame_poses_match_pinocchio_when_installed():
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(PANDA))
    data = model.createData()
    robot = fjm.Robot.from_urdf(PANDA)
    perm = [robot.joint_names.index(model.names[i]) for i in range(1, model.njoints)]
    q = np.random.default_rng(5).uniform(-1, 1, robot.nv)
    pin.framesForwardKinematics(model, data, q[perm])
    for k, name in enumerate(robot.frame_names):
        M = data.oMf[model.getFrameId(name)].homogeneous
        assert np.allclose(robot.frame_poses(q)[k], M, atol=1e-12), name


def test_urdf_text_loads_and_errors_name_the_culprit():
    text = PLANAR2.read_text()
    assert fjm.Robot.from_urdf(text).joint_names == fjm.Robot.from_urdf(PLANAR2).joint_names
    with pytest.raises(fjm.UrdfError, match="no_such.urdf"):
        fjm.Robot.from_urdf(REPO / "no_such.urdf")
    bad = text.replace('<axis xyz="1 0 0"/>', '<axis xyz="1 abc 0"/>', 1)
    with pytest.raises(fjm.UrdfError, match="abc") as e:
        fjm.Robot.from_urdf(bad)
    assert "\n" not in str(e.value)
    assert isinstance(e.value, fjm.Error)
