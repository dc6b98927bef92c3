"""fjm.Controller: specs from dicts and TOML, a user-written loop equal to fjm.run, errors."""

import numpy as np
import pytest

import fjm
from conftest import PLANAR2, PLANAR2_DRIVES


@pytest.fixture(scope="module")
def plant():
    return fjm.Plant.from_files(PLANAR2, PLANAR2_DRIVES)


def regulation_scenario(kind, x_star, offset):
    """planar2 holding the equilibrium x* (an explicit constant reference) from x* + offset."""
    return {
        "name": f"hold_{kind}",
        "robot": {"urdf": str(PLANAR2), "drives": str(PLANAR2_DRIVES)},
        "reference": {"kind": "explicit", "components": [{"kind": "constant", "value": float(v)} for v in x_star]},
        "initial": {"x0": (x_star + offset).tolist()},
        "controller": {"kind": kind},
        "timing": {"duration": 0.05, "control_rate": 2000.0, "plant_step": 2.5e-4},
        "output": {"plots": False},
    }


@pytest.mark.parametrize("kind", ["rafsmc", "pd", "bl_smc", "composite"])
def test_a_python_loop_with_plant_and_controller_reproduces_run(plant, kind):
    x_star, _ = plant.equilibrium(np.array([0.3, -0.2]))
    offset = np.array([0.02, -0.01, 0, 0, 0, 0, 0, 0])
    res = fjm.run(regulation_scenario(kind, x_star, offset), force=True)
    ts, h = 1 / 2000.0, 2.5e-4
    ctrl = fjm.Controller({"kind": kind}, plant, ts=ts, q_design=x_star[:2])
    assert ctrl.name == kind and ctrl.internal_names == res.internal_names
    x = x_star + offset
    ctrl.reset(0.0, x, x_star)
    us, xs = [], []
    for k in range(len(res.t)):
        t = k * ts
        u = ctrl.compute(t, x, (x_star, np.zeros(8)))
        us.append(u)
        xs.append(x)
        x = plant.rk4_step(x, u, h, t, steps=2)
    assert np.allclose(np.array(xs), res.x, rtol=0, atol=1e-12)
    assert np.allclose(np.array(us), res.u, rtol=1e-10, atol=1e-12)


def test_specs_from_dict_and_toml_agree_and_fill_defaults(plant):
    a = fjm.Controller({"kind": "rafsmc", "k": 3.0}, plant, ts=1e-4)
    b = fjm.Controller('[controller]\nkind = "rafsmc"\nk = 3.0\n', plant, ts=1e-4)
    c = fjm.Controller('kind = "rafsmc"\nk = 3.0\n', plant, ts=1e-4)
    assert a.spec == b.spec == c.spec and a.spec["k"] == 3.0 and "gamma" in a.spec
    x, _ = plant.equilibrium(np.zeros(2))
    for ctrl in (a, b, c):
        ctrl.reset(0.0, x, x)
    ua, ub = a.compute(0.0, x + 0.01, x), b.compute(0.0, x + 0.01, x)
    assert np.array_equal(ua, ub) and ua.shape == (2,)


def test_internal_states_advance_by_ts_times_zdot_and_reset(plant):
    ctrl = fjm.Controller({"kind": "rafsmc"}, plant, ts=1e-3)
    x, _ = plant.equilibrium(np.zeros(2))
    ctrl.reset(0.0, x, x)
    z0 = ctrl.z.copy()
    ctrl.compute(0.0, x + 0.05, x)
    assert np.allclose(ctrl.z, z0 + 1e-3 * ctrl.zdot, rtol=0, atol=1e-15)
    assert len(ctrl.diagnostics) == len(ctrl.diagnostic_names)
    z1 = ctrl.z.copy()
    ctrl.compute(0.0, x + 0.05, x, advance=False)
    assert np.array_equal(ctrl.z, z1)
    ctrl.z = np.ones(len(z1))
    assert np.array_equal(ctrl.z, np.ones(len(z1)))
    ctrl.reset()
    assert not ctrl.z.any()


def test_bad_specs_raise_controller_errors(plant):
    with pytest.raises(fjm.ControllerError, match="kapa"):
        fjm.Controller({"kind": "rafsmc", "kapa": 1.0}, plant)
    with pytest.raises(fjm.ControllerError, match="lqr"):
        fjm.Controller({"kind": "lqr"}, plant)
    with pytest.raises(fjm.ControllerError, match="syntax"):
        fjm.Controller("kind = ", plant)
    with pytest.raises(ValueError, match="x: expected shape"):
        fjm.Controller({"kind": "pd"}, plant).compute(0.0, np.zeros(3), np.zeros(8))
