"""Python controllers in fjm's loop: fjm.run(scenario, controller=obj)."""

import json
import time

import numpy as np
import pytest

import fjm
from conftest import PLANAR2, PLANAR2_DRIVES
from test_run import short_scenario


class PyPD:
    """fjm's built-in PD (kind = "pd", default gains) written in numpy."""

    name = "py_pd"

    def __init__(self, plant, q_design, bandwidth_factor=0.5, damping_ratio=1.0):
        p = plant.parameters
        self.n = plant.n
        self.r, self.ks, self.j, self.b = p["reduction"], p["stiffness"], p["rotor_inertia"], p["motor_damping"]
        self.gain, self.limit = p["input_gain"], p["input_limit"]
        d = np.diag(plant.robot.mass_matrix(q_design))
        w = bandwidth_factor * np.sqrt(self.ks / d)
        jt = self.j + self.r * self.r * d
        self.kp = jt * w * w
        self.kd = 2.0 * damping_ratio * jt * w

    def compute(self, t, x, x_des, xdot_des):
        n = self.n
        th, thd, th_des, thd_des = x[n:2 * n], x[3 * n:], x_des[n:2 * n], x_des[3 * n:]
        tau = self.kp * (th_des - th) + self.kd * (thd_des - thd)
        tau += self.j * xdot_des[3 * n:] + self.b * thd_des + self.r * self.ks * (self.r * th_des - x_des[:n])
        return np.clip(tau / self.gain, -self.limit, self.limit)


def plant_and_design(sc):
    plant = fjm.Plant.from_files(PLANAR2, PLANAR2_DRIVES)
    builtin = fjm.run(sc, {"controller": {"kind": "pd"}})
    return plant, builtin, builtin.x_des[0, :plant.n]


def test_a_python_pd_in_the_loop_equals_the_built_in_pd(tmp_path):
    sc = short_scenario(tmp_path, duration=0.5)
    plant, builtin, q0 = plant_and_design(sc)
    res = fjm.run(sc, controller=PyPD(plant, q0), out=tmp_path / "py")
    assert res.ok
    assert res.x.shape == builtin.x.shape
    assert np.max(np.abs(res.x - builtin.x)) <= 1e-12
    assert np.max(np.abs(res.u - builtin.u)) <= 1e-12
    # fjm's metrics and outputs, the summary naming the controller that ran
    assert res.summary["controller"] == "py_pd"
    assert res.summary["scenario"]["controller"] == {"kind": "py_pd"}
    assert res.summary["metrics"]["link_error"] == builtin.summary["metrics"]["link_error"]
    assert res.summary["metrics"]["input_rms"] == builtin.summary["metrics"]["input_rms"]
    summary = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert summary["controller"] == "py_pd"
    assert (tmp_path / "py" / "trajectory.csv").is_file()


class WithIntegral:
    """u = 0 with one internal state ż = 1 started at z0 = 2 (the loop's z ← z + Ts ż)."""

    internal_names = ["clock"]

    def __init__(self, n):
        self.n = n

    def init_internal(self, t0, x0, x_des, xdot_des):
        return [2.0 + t0]

    def compute(self, t, x, x_des, xdot_des, z):
        return np.zeros(self.n), [1.0]


def test_internal_states_are_advanced_and_recorded(tmp_path):
    sc = short_scenario(tmp_path, duration=0.01)
    res = fjm.run(sc, controller=WithIntegral(2), force=True)
    assert res.z.shape == (len(res.t), 1)
    assert np.allclose(res.z[:, 0], 2.0 + res.t, atol=1e-12)
    assert res.summary["controller"] == "python"


class Broken:
    def compute(self, t, x, x_des, xdot_des):
        if t > 0.005:
            raise RuntimeError("boom at the sample")
        return [0.0, 0.0]


def test_an_exception_in_compute_stops_the_run_and_is_raised(tmp_path):
    sc = short_scenario(tmp_path, duration=0.02)
    with pytest.raises(RuntimeError, match="boom at the sample"):
        fjm.run(sc, controller=Broken(), force=True)
    with pytest.raises(TypeError, match="compute"):
        fjm.run(sc, controller=object())


class WrongLength:
    def compute(self, t, x, x_des, xdot_des):
        return [0.0]


def test_a_wrong_length_is_a_value_error(tmp_path):
    sc = short_scenario(tmp_path, duration=0.02)
    with pytest.raises(ValueError, match="u has 1 values, expected 2"):
        fjm.run(sc, controller=WrongLength(), force=True)


def test_per_step_overhead_is_measured(tmp_path):
    """Prints the cost of calling Python once per control sample (docs/python.md)."""
    sc = short_scenario(tmp_path, duration=0.5)
    plant, _, q0 = plant_and_design(sc)
    ctrl = PyPD(plant, q0)
    best = {}
    for label, kw in (("built-in pd", {}), ("python pd", {"controller": ctrl})):
        times = []
        for _ in range(3):
            start = time.perf_counter()
            res = fjm.run(sc, {"controller": {"kind": "pd"}}, **kw)
            times.append(time.perf_counter() - start)
        best[label] = (sorted(times)[1], len(res.t))
    (tb, n), (tp, _) = best["built-in pd"], best["python pd"]
    print(f"\nper control sample: built-in {tb / n * 1e6:.1f} µs, python {tp / n * 1e6:.1f} µs, overhead {(tp - tb) / n * 1e6:.1f} µs")
    assert tp > 0 and tb > 0
