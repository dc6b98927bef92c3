"""fjm's Python bindings against Pinocchio's (`pin` from PyPI), same URDF, same states.

    python benches/python_bindings.py [--n 10000] [--repeat 7]

Per single call from Python (median over repeats of a loop over N prepared states, so the
binding overhead is included) of rnea, aba and mass_matrix on the Panda, for fjm and, when
installed, pinocchio; then a batched fjm call over (N, 7) against a Python loop of single
calls. Prints a Markdown table (benches/RESULTS.md, section "Python bindings").
"""

import argparse
import pathlib
import platform
import statistics
import time

import numpy as np

import fjm

REPO = pathlib.Path(__file__).resolve().parents[1]
URDF = REPO / "robots" / "panda" / "panda.urdf"


def per_call(f, states, repeat):
    """Median over `repeat` runs of the time per call [µs] of f over the states."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for s in states:
            f(*s)
        times.append((time.perf_counter() - t0) / len(states) * 1e6)
    return statistics.median(times)


def batched(f, args, n, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f(*args)
        times.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    robot = fjm.Robot.from_urdf(URDF)
    rng = np.random.default_rng(0)
    Q, V, A = rng.uniform(-1, 1, (3, a.n, robot.nv))
    rows = {}
    rows["rnea"] = [per_call(robot.rnea, list(zip(Q, V, A)), a.repeat)]
    rows["aba"] = [per_call(robot.aba, list(zip(Q, V, A)), a.repeat)]
    rows["mass_matrix"] = [per_call(robot.mass_matrix, [(q,) for q in Q], a.repeat)]
    try:
        import pinocchio as pin

        model = pin.buildModelFromUrdf(str(URDF))
        data = model.createData()
        perm = [robot.joint_names.index(model.names[i]) for i in range(1, model.njoints)]
        Qp, Vp, Ap = (np.ascontiguousarray(X[:, perm]) for X in (Q, V, A))
        rows["rnea"].append(per_call(lambda q, v, acc: pin.rnea(model, data, q, v, acc), list(zip(Qp, Vp, Ap)), a.repeat))
        rows["aba"].append(per_call(lambda q, v, t: pin.aba(model, data, q, v, t), list(zip(Qp, Vp, Ap)), a.repeat))
        rows["mass_matrix"].append(per_call(lambda q: pin.crba(model, data, q), [(q,) for q in Qp], a.repeat))
        pin_version = pin.__version__
    except ImportError:
        pin_version = None
    rows["rnea"].append(batched(robot.rnea, (Q, V, A), a.n, a.repeat))
    rows["aba"].append(batched(robot.aba, (Q, V, A), a.n, a.repeat))
    rows["mass_matrix"].append(batched(robot.mass_matrix, (Q,), a.n, a.repeat))
    print(f"Panda (7 DoF), N = {a.n}, median of {a.repeat}; Python {platform.python_version()}, numpy {np.__version__}, "
          f"fjm {fjm.__version__}, pinocchio {pin_version or 'not installed'}")
    print()
    print("| call | fjm single [µs/call] | pin single [µs/call] | fjm batched [µs/state] | batched vs fjm loop |")
    print("|---|---|---|---|---|")
    for name, r in rows.items():
        single, rest = r[0], r[1:]
        pin_t = f"{rest[0]:.2f}" if pin_version else "–"
        b = rest[-1]
        print(f"| {name} | {single:.2f} | {pin_t} | {b:.3f} | {single / b:.1f}× |")


if __name__ == "__main__":
    main()
