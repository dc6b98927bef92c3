"""fjm.Plant against the CLI, RK4, linearization, modes, energy and equilibrium."""

import numpy as np
import pytest

import fjm
from conftest import PANDA, PANDA_DRIVES, PLANAR2, PLANAR2_DRIVES, REPO, csv_list


@pytest.fixture(scope="module")
def planar2():
    return fjm.Plant.from_files(PLANAR2, PLANAR2_DRIVES)


@pytest.mark.parametrize("files", [(PLANAR2, PLANAR2_DRIVES), (PANDA, PANDA_DRIVES)], ids=["planar2", "panda"])
def test_derivatives_equal_the_cli(cli_json, files):
    plant = fjm.Plant.from_files(*files)
    rng = np.random.default_rng(11)
    for _ in range(3):
        x = rng.uniform(-1, 1, plant.nx)
        u = rng.uniform(-1, 1, plant.n)
        d = cli_json("plant", files[0], "--drives", files[1], "--x", csv_list(x), "--u", csv_list(u), "--json")
        assert d["joint_names"] == plant.joint_names
        want = np.array(d["xdot"])
        assert np.linalg.norm(plant.derivatives(x, u) - want) <= 1e-12 * (1 + np.linalg.norm(want))


def test_batched_equals_looped(planar2):
    rng = np.random.default_rng(2)
    X = rng.uniform(-1, 1, (333, planar2.nx))  # enough rows for several threads
    U = rng.uniform(-1, 1, (333, planar2.n))
    assert np.array_equal(planar2.derivatives(X, U), np.array([planar2.derivatives(x, u) for x, u in zip(X, U)]))
    assert np.array_equal(planar2.rk4_step(X, U, 1e-4), np.array([planar2.rk4_step(x, u, 1e-4) for x, u in zip(X, U)]))
    assert np.array_equal(planar2.energy(X), np.array([planar2.energy(x) for x in X]))


def test_rk4_step_is_classical_rk4_on_derivatives(planar2):
    rng = np.random.default_rng(3)
    x, u, h, t = rng.uniform(-1, 1, planar2.nx), rng.uniform(-1, 1, planar2.n), 1e-3, 0.2
    f = lambda x: planar2.derivatives(x, u, t)
    k1 = f(x)
    k2 = f(x + h / 2 * k1)
    k3 = f(x + h / 2 * k2)
    k4 = f(x + h * k3)
    want = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.allclose(planar2.rk4_step(x, u, h, t), want, rtol=1e-12, atol=1e-13)
    two = planar2.rk4_step(planar2.rk4_step(x, u, h, t), u, h, t + h)
    assert np.array_equal(planar2.rk4_step(x, u, h, t, steps=2), two)
    with pytest.raises(ValueError, match="h: must be"):
        planar2.rk4_step(x, u, 0.0)


def test_equilibrium_is_at_rest_and_linearization_matches_differences(planar2):
    q = np.array([0.4, -0.3])
    x, u = planar2.equilibrium(q)
    assert np.array_equal(x[:2], q) and np.array_equal(x[4:], [0, 0, 0, 0])
    assert np.linalg.norm(planar2.derivatives(x, u)) < 1e-9
    A, B = planar2.linearize(x, u)
    assert A.shape == (8, 8) and B.shape == (8, 2)
    eps = 1e-6
    for j in range(8):
        dx = np.zeros(8)
        dx[j] = eps
        col = (planar2.derivatives(x + dx, u) - planar2.derivatives(x - dx, u)) / (2 * eps)
        assert np.allclose(A[:, j], col, rtol=1e-6, atol=1e-4), j
    A2, B2 = planar2.linearize(x, u, exact=False)
    assert np.allclose(A, A2, rtol=1e-5, atol=1e-3) and np.allclose(B, B2, rtol=1e-6)


def test_modes_are_the_eigenvalues_of_the_linearization(planar2):
    x, u = planar2.equilibrium(np.zeros(2))
    A, _ = planar2.linearize(x, u)
    m = planar2.modes()
    ev = np.sort_complex(np.linalg.eigvals(A))
    assert np.allclose(np.sort_complex(m["eigenvalues"]), ev, rtol=1e-8)
    assert m["recommended_rk4_step"] == pytest.approx(m["rk4_stability_limit"] / 2)
    assert len(m["natural_frequencies"]) == len(m["damping_ratios"]) == len(m["oscillatory"])
    with pytest.raises(ValueError, match="both x and u"):
        planar2.modes(x)


def test_energy_is_conserved_without_damping_and_input():
    text = PLANAR2_DRIVES.read_text()
    for key in ("motor_damping", "link_damping"):
        text = "\n".join(f"{key} = 0.0" if line.startswith(key) else line for line in text.splitlines())
    plant = fjm.Plant.from_files(PLANAR2, text)
    assert plant.parameters["link_damping"].tolist() == [0.0, 0.0]
    x = np.array([0.5, 30.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    e0 = plant.energy(x)
    x1 = plant.rk4_step(x, np.zeros(2), 1e-5, steps=2000)
    assert abs(plant.energy(x1) - e0) < 1e-6 * abs(e0)


def test_drive_file_errors_are_typed(tmp_path):
    with pytest.raises(fjm.DriveFileError, match="no_such.toml"):
        fjm.Plant.from_files(PLANAR2, tmp_path / "no_such.toml")
    with pytest.raises(fjm.DriveFileError, match="stiffnes") as e:
        fjm.Plant.from_files(PLANAR2, PLANAR2_DRIVES.read_text().replace("stiffness =", "stiffnes ="))
    assert isinstance(e.value, fjm.Error) and "\n" not in str(e.value)
    with pytest.raises(fjm.UrdfError):
        fjm.Plant.from_files(tmp_path / "none.urdf", PLANAR2_DRIVES)


BAXTER = REPO / "robots" / "vendor" / "baxter" / "baxter.urdf"
BAXTER_DRIVES = REPO / "robots" / "vendor" / "baxter" / "baxter.drives.toml"


def test_a_drive_file_of_a_robot_with_mimic_followers_loads_and_equals_the_cli(cli_json):
    # Baxter: 19 movable joints, each gripper's second finger mimics the first, so 17 degrees
    # of freedom and 17 drives; the drive file has no table for the followers.
    plant = fjm.Plant.from_files(BAXTER, BAXTER_DRIVES)
    assert plant.n == 17 and plant.robot.nv == 17
    assert "r_gripper_r_finger_joint" not in plant.joint_names and "r_gripper_l_finger_joint" in plant.joint_names
    rng = np.random.default_rng(5)
    for _ in range(3):
        x = rng.uniform(-0.5, 0.5, plant.nx)
        u = rng.uniform(-1, 1, plant.n)
        d = cli_json("plant", BAXTER, "--drives", BAXTER_DRIVES, "--x", csv_list(x), "--u", csv_list(u), "--json")
        assert d["joint_names"] == plant.joint_names
        want = np.array(d["xdot"])
        assert np.linalg.norm(plant.derivatives(x, u) - want) <= 1e-12 * (1 + np.linalg.norm(want))
    # the same plant through the batched path
    X = rng.uniform(-0.5, 0.5, (100, plant.nx))
    U = rng.uniform(-1, 1, (100, plant.n))
    assert np.array_equal(plant.derivatives(X, U), np.array([plant.derivatives(x, u) for x, u in zip(X, U)]))


def test_mimic_followers_have_no_drive_and_independent_mimics_need_one():
    text = BAXTER_DRIVES.read_text() + "\n[joints.r_gripper_r_finger_joint]\nrotor_inertia = 1e-5\nstiffness = 1e5\nlink_damping = 0.1\n"
    with pytest.raises(fjm.DriveFileError, match=r"r_gripper_r_finger_joint.*mimics `r_gripper_l_finger_joint`"):
        fjm.Plant.from_files(BAXTER, text)
    # loaded independent, the followers are degrees of freedom that the file gives no drive
    with pytest.raises(fjm.DriveFileError, match="r_finger_joint"):
        fjm.Plant.from_files(BAXTER, BAXTER_DRIVES, mimic="independent")
    assert fjm.Robot.from_urdf(BAXTER, mimic="independent").nv == 19
    with pytest.raises(ValueError, match="mimic: unknown mimic mode `sideways`"):
        fjm.Robot.from_urdf(BAXTER, mimic="sideways")
