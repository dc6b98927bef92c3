"""fjm's Python bindings against Pinocchio's (`pin` from PyPI), same URDF, same states.

    python benches/python_bindings.py [--n 10000] [--rounds 9] [--threads 2]

For rnea, aba and mass_matrix (crba) on the Panda, each round times, one after the other:
  - fjm single: a Python loop of single calls over N prepared states (binding overhead included;
    the states are a prepared list of row views, so no indexing is timed);
  - pin single: the same loop with pinocchio, when installed;
  - fjm batched on 1 thread and on `--threads` threads: one call on (N, 7) arrays.
Times are medians over the rounds; every ratio is taken within a round and its median reported,
so a change of machine load between rounds moves the ratios less than the times. The spread
(max/min over rounds of the batched time) is printed: above 1.3 the machine was disturbed.
Prints a Markdown table (benches/RESULTS.md, section "Python bindings").
"""

import argparse
import os
import pathlib
import platform
import statistics
import time

import numpy as np

import fjm

REPO = pathlib.Path(__file__).resolve().parents[1]
URDF = REPO / "robots" / "panda" / "panda.urdf"


def loop_time(f, states):
    """Time per call [µs] of a Python loop of f over the states."""
    t0 = time.perf_counter()
    for s in states:
        f(*s)
    return (time.perf_counter() - t0) / len(states) * 1e6


def batch_time(f, args, n, threads):
    """Time per state [µs] of one batched call on `threads` threads."""
    fjm.set_threads(threads)
    t0 = time.perf_counter()
    f(*args)
    return (time.perf_counter() - t0) / n * 1e6


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    a = ap.parse_args()
    robot = fjm.Robot.from_urdf(URDF)
    rng = np.random.default_rng(0)
    Q, V, A = rng.uniform(-1, 1, (3, a.n, robot.nv))
    calls = {
        "rnea": (robot.rnea, (Q, V, A)),
        "aba": (robot.aba, (Q, V, A)),
        "mass_matrix": (robot.mass_matrix, (Q,)),
    }
    try:
        import pinocchio as pin

        model = pin.buildModelFromUrdf(str(URDF))
        data = model.createData()
        perm = [robot.joint_names.index(model.names[i]) for i in range(1, model.njoints)]
        Qp, Vp, Ap = (np.ascontiguousarray(X[:, perm]) for X in (Q, V, A))
        pin_calls = {
            "rnea": (lambda q, v, acc: pin.rnea(model, data, q, v, acc), (Qp, Vp, Ap)),
            "aba": (lambda q, v, t: pin.aba(model, data, q, v, t), (Qp, Vp, Ap)),
            "mass_matrix": (lambda q: pin.crba(model, data, q), (Qp,)),
        }
        pin_version = pin.__version__
    except ImportError:
        pin_calls, pin_version = {}, None
    before = fjm.get_threads()
    t = {name: {k: [] for k in ("fjm", "pin", "b1", "bt")} for name in calls}
    for name, (f, args) in calls.items():  # warm-up
        loop_time(f, list(zip(*(x[:100] for x in args))))
        batch_time(f, args, a.n, a.threads)
    for _ in range(a.rounds):
        for name, (f, args) in calls.items():
            states = list(zip(*args))
            t[name]["fjm"].append(loop_time(f, states))
            if name in pin_calls:
                g, pargs = pin_calls[name]
                t[name]["pin"].append(loop_time(g, list(zip(*pargs))))
            t[name]["b1"].append(batch_time(f, args, a.n, 1))
            t[name]["bt"].append(batch_time(f, args, a.n, a.threads))
    fjm.set_threads(before)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"Panda (7 DoF), N = {a.n}, {a.rounds} interleaved rounds (medians); Python {platform.python_version()}, "
        f"numpy {np.__version__}, fjm {fjm.__version__}, pinocchio {pin_version or 'not installed'}, "
        f"{os.cpu_count()} cores, load average {load:.2f} at the end"
    )
    print()
    tt = a.threads
    print(
        f"| call | fjm single [µs/call] | pin single [µs/call] | fjm batched, 1 thread [µs/state] | "
        f"fjm batched, {tt} threads [µs/state] | batched 1 thread vs fjm loop | batched {tt} threads vs fjm loop | "
        f"spread ({tt} threads) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    med = statistics.median
    for name, r in t.items():
        pin_t = f"{med(r['pin']):.2f}" if r["pin"] else "–"
        ratio1 = med([s / b for s, b in zip(r["fjm"], r["b1"])])
        ratiot = med([s / b for s, b in zip(r["fjm"], r["bt"])])
        spread = max(r["bt"]) / min(r["bt"])
        print(
            f"| {name} | {med(r['fjm']):.2f} | {pin_t} | {med(r['b1']):.3f} | {med(r['bt']):.3f} | "
            f"{ratio1:.1f}× | {ratiot:.1f}× | {spread:.2f} |"
        )


if __name__ == "__main__":
    main()
