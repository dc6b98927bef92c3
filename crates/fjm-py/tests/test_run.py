"""fjm.run against the CLI's summary.json and trajectory.csv, overrides, errors, .mat files."""

import csv
import json
import os
import re
import signal
import threading
import time

import numpy as np
import pytest

import fjm
from conftest import PLANAR2, PLANAR2_DRIVES, SCENARIOS


def short_scenario(tmp_path, duration=0.5):
    """scenarios/planar2_tracking.toml, shorter, with absolute robot paths, as a file."""
    text = (SCENARIOS / "planar2_tracking.toml").read_text()
    text = text.replace('"../robots/planar2/planar2.urdf"', json.dumps(str(PLANAR2)))
    text = text.replace('"../robots/planar2/planar2.drives.toml"', json.dumps(str(PLANAR2_DRIVES)))
    text = re.sub(r"(?m)^duration = .*$", f"duration = {duration}", text)
    text = re.sub(r"(?m)^transient = .*$", "transient = 0.2", text)
    path = tmp_path / "short.toml"
    path.write_text(text)
    return path


def without_run_details(summary):
    s = dict(summary)
    for k in ("wall_time_s", "files"):
        s.pop(k)
    return s


def test_summary_and_arrays_equal_the_clis_results(cli, tmp_path):
    sc = short_scenario(tmp_path)
    cli("run", sc, "--out", tmp_path / "cli", "--quiet", "--no-plots")
    want = json.loads((tmp_path / "cli" / "summary.json").read_text())
    res = fjm.run(sc)
    assert without_run_details(res.summary) == without_run_details(want)
    assert res.ok and res.summary["status"] == "ok"
    # the arrays are trajectory.csv's columns (the CSV keeps every 10th sample and the last)
    with open(tmp_path / "cli" / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    cols = res.columns()
    assert list(cols) == header
    idx = sorted(set(range(0, len(res.t), 10)) | {len(res.t) - 1})
    for j, name in enumerate(header):
        assert np.array_equal(cols[name][idx], data[:, j]), name
    n = res.n
    assert np.array_equal(res.q, res.x[:, :n]) and np.array_equal(res.dtheta_m_des, res.x_des[:, 3 * n :])
    assert res.s.shape == (len(res.t), 2) and set(res.estimates) == {"alpha_hat", "beta_hat"}
    # save() writes what the CLI wrote
    res.save(tmp_path / "py")
    assert (tmp_path / "py" / "trajectory.csv").read_bytes() == (tmp_path / "cli" / "trajectory.csv").read_bytes()
    again = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert without_run_details(again) == without_run_details(want)


def test_text_dict_and_overrides_give_the_same_run(tmp_path):
    sc = short_scenario(tmp_path, duration=1.0)
    text = sc.read_text()
    a = fjm.run(sc, overrides={"timing.duration": 0.2, "controller.k": 3.0})
    b = fjm.run(text.replace("duration = 1.0", "duration = 0.2").replace('kind = "rafsmc"', 'kind = "rafsmc"\nk = 3.0'))
    import tomllib

    c = fjm.run(tomllib.loads(text), {"timing.duration": 0.2, "controller.k": 3.0})
    assert a.summary["scenario"]["controller"]["k"] == 3.0
    assert len(a.t) == 2001
    for r in (b, c):
        assert np.array_equal(a.x, r.x) and np.array_equal(a.u, r.u)


def test_scenario_errors_name_the_key(tmp_path):
    sc = short_scenario(tmp_path)
    with pytest.raises(fjm.ScenarioError, match=r"unknown key `timing\.durat`") as e:
        fjm.run(sc.read_text().replace("duration =", "durat ="))
    assert "\n" not in str(e.value) and isinstance(e.value, fjm.Error)
    with pytest.raises(fjm.ScenarioError, match="timing.duration"):
        fjm.run(sc, {"timing.duration": -1.0})
    with pytest.raises(fjm.ScenarioError, match="robot.urdf"):
        fjm.run(sc, {"robot.urdf": str(tmp_path / "none.urdf")})
    with pytest.raises(fjm.ScenarioError, match="nope.toml"):
        fjm.run(tmp_path / "nope.toml")


def test_a_diverging_run_raises_with_the_partial_result(tmp_path):
    sc = short_scenario(tmp_path)
    boom = {"disturbances.link_uncertainty": [{"kind": "state_norm", "c": -1e9}, {"kind": "zero"}]}
    with pytest.raises(fjm.DivergedError, match="diverged|not finite") as e:
        fjm.run(sc, boom)
    r = e.value.result
    assert not r.ok and r.summary["status"] == "diverged" and r.summary["error"]["kind"] == "state"
    assert 0 < len(r.t) < 5001 and r.x.shape == (len(r.t), 8)
    quiet = fjm.run(sc, boom, raise_on_divergence=False)
    assert not quiet.ok and np.array_equal(quiet.x, r.x)


def test_ctrl_c_stops_a_long_run_and_keeps_the_partial_result(tmp_path):
    # 1000 s at 10 kHz (1e7 samples): minutes of work; SIGINT after 1 s must stop it at the
    # next sample, raise KeyboardInterrupt and carry the samples computed by then.
    sc = short_scenario(tmp_path, duration=1000.0)
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt, match="interrupted at t =") as e:
            fjm.run(sc)
    finally:
        timer.cancel()
    assert time.monotonic() - start < 30
    r = e.value.result
    assert r.summary["status"] == "interrupted" and not r.ok
    n = r.summary["metrics"]["samples"]
    assert 0 < len(r.t) <= n < 10_000_001
    assert r.t[-1] < 1000.0 and r.x.shape == (len(r.t), 8)
    # The interpreter is usable afterwards: a short run still runs.
    assert fjm.run(short_scenario(tmp_path, duration=0.05)).ok


def load_mat(path):
    sio = pytest.importorskip("scipy.io")
    return sio.loadmat(path, squeeze_me=True, simplify_cells=True)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def check_mat_names(m):
    for name in m:
        if not name.startswith("__"):
            assert re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,62}", name), name


def test_save_mat_round_trips_through_scipy(tmp_path):
    res = fjm.run(short_scenario(tmp_path, duration=0.1))
    path = res.save_mat(tmp_path / "results.mat")
    m = load_mat(path)
    assert np.array_equal(m["t"], res.t)
    for block in ("q", "theta_m", "dq", "dtheta_m", "q_des", "theta_m_des", "dq_des", "dtheta_m_des", "u", "s", "z"):
        assert np.array_equal(m[block], getattr(res, block)), block
    assert np.array_equal(m["q_shoulder"], res.q[:, 0]) and np.array_equal(m["alpha_hat"], res.estimates["alpha_hat"])
    assert list(m["joint_names"]) == res.joint_names
    s = m["summary"]
    assert s["name"] == "planar2_tracking" and s["controller"] == "rafsmc" and s["status"] == "ok"
    assert s["metrics"]["link_error"]["rms"] == res.summary["metrics"]["link_error"]["rms"]
    assert list(s["robot"]["input_units"]) == res.summary["robot"]["input_units"]  # non-ASCII "N·m" survives
    check_mat_names(m)
    with pytest.raises(ValueError, match="decimate"):
        res.save_mat(tmp_path / "x.mat", decimate=0)


def test_the_clis_mat_file_equals_its_trajectory_csv_and_the_python_run(cli, tmp_path):
    # 2 s at 10 kHz: 20001 samples, more than the 16384 a thinned record keeps, decimated by
    # 10 in trajectory.csv (2001 rows); the .mat has exactly the CSV's rows.
    sc = short_scenario(tmp_path, duration=2.0)
    cli("run", sc, "--out", tmp_path / "cli", "--quiet", "--no-plots", "--no-report", "--mat")
    m = load_mat(tmp_path / "cli" / "results.mat")
    header, data = read_csv(tmp_path / "cli" / "trajectory.csv")
    assert data.shape[0] == 2001
    check_mat_names(m)
    for j, name in enumerate(header):
        assert np.array_equal(m[name], data[:, j]), name
    n = 2
    assert np.array_equal(m["q"], data[:, 1 : 1 + n]) and np.array_equal(m["u"], data[:, 1 + 8 * n : 1 + 9 * n])
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert "results.mat" in summary["files"] and list(m["summary"]["files"]) == summary["files"]
    assert m["summary"]["metrics"]["link_error"]["rms_after_transient"] == summary["metrics"]["link_error"]["rms_after_transient"]
    assert m["summary"]["predictions"]["reaching_time_bound"] == summary["predictions"]["reaching_time_bound"]
    # The Python run keeps every sample (not a thinned record) and writes the same rows.
    res = fjm.run(sc)
    assert len(res.t) == 20001 and np.array_equal(res.t[::10], m["t"])
    res.save(tmp_path / "py", mat=True)
    assert (tmp_path / "py" / "trajectory.csv").read_bytes() == (tmp_path / "cli" / "trajectory.csv").read_bytes()
    again = load_mat(tmp_path / "py" / "results.mat")
    assert set(again) == set(m)
    for name in m:
        if not name.startswith("__") and name != "summary":
            assert np.array_equal(again[name], m[name]), name


def test_compare_writes_a_mat_file_per_controller(cli, tmp_path):
    sc = short_scenario(tmp_path, duration=0.1)
    cli("compare", sc, "--controllers", "rafsmc,pd", "--out", tmp_path / "cmp", "--quiet", "--no-plots", "--no-report", "--mat")
    for ctrl in ("rafsmc", "pd"):
        m = load_mat(tmp_path / "cmp" / ctrl / "results.mat")
        header, data = read_csv(tmp_path / "cmp" / ctrl / "trajectory.csv")
        assert m["summary"]["controller"] == ctrl
        assert np.array_equal(m["t"], data[:, 0]) and np.array_equal(m[header[-1]], data[:, -1])


def test_sweep_rows_equal_single_runs(tmp_path):
    sc = short_scenario(tmp_path, duration=0.2)
    table = fjm.sweep(sc, {"controller.k": [3.0, 4.0], "controller.mu": [0.8]})
    assert list(table["controller.k"]) == [3.0, 4.0] and list(table["status"]) == ["ok", "ok"]
    for row, k in enumerate([3.0, 4.0]):
        r = fjm.run(sc, {"controller.k": k, "controller.mu": 0.8})
        assert table["link_rms_after_transient"][row] == r.summary["metrics"]["link_error"]["rms_after_transient"]
    mc = fjm.sweep(sc, {"controller.k": (3.0, 4.0)}, samples=3, seed=1)
    assert len(mc["index"]) == 3 and all(3.0 <= k < 4.0 for k in mc["controller.k"])
    with pytest.raises(fjm.ScenarioError, match="controller.kk"):
        fjm.sweep(sc, {"controller.kk": [1.0]})


def test_ctrl_c_stops_a_sweep_and_keeps_the_partial_table(tmp_path):
    # Four points of 1000 s each at 10 kHz: minutes of work on two cores; SIGINT after 1.5 s
    # must stop the runs in progress at their next sample, start no more, and raise
    # KeyboardInterrupt carrying the rows computed.
    sc = short_scenario(tmp_path, duration=1000.0)
    timer = threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt, match="sweep interrupted") as e:
            fjm.sweep(sc, {"controller.k": [3.0, 3.5, 4.0, 4.5]})
    finally:
        timer.cancel()
    assert time.monotonic() - start < 30
    table = e.value.result
    assert 1 <= len(table["index"]) < 4
    assert set(table["status"]) == {"interrupted"}
    assert all(k in (3.0, 3.5, 4.0, 4.5) for k in table["controller.k"])
    assert all(0 < k < 10_000_001 for k in table["samples"])
    # The interpreter is usable afterwards: a short sweep still runs.
    ok = fjm.sweep(short_scenario(tmp_path, duration=0.05), {"controller.k": [3.0]})
    assert list(ok["status"]) == ["ok"]
