"""Runs the 2-link benchmark from Python and plots the link error and the input.

    python examples/python/run_and_plot.py [OUT_DIR]      (default out/python_example)

Needs the fjm package (pip install ./crates/fjm-py) and matplotlib; writes
planar2_tracking.png and results.mat (when scipy is installed) into OUT_DIR.
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import fjm

REPO = pathlib.Path(__file__).resolve().parents[2]
out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "out" / "python_example"
out.mkdir(parents=True, exist_ok=True)

res = fjm.run(REPO / "scenarios" / "planar2_tracking.toml", overrides={"timing.duration": 4.0})
m = res.summary["metrics"]["link_error"]
print(f"{res.summary['name']}: {res.controller}, {len(res.t)} samples, link RMS after transient {m['rms_after_transient']:.3e} rad")

fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
ax[0].plot(res.t, res.q - res.q_des)
ax[0].set_ylabel("q − q_d [rad]")
ax[0].legend(res.joint_names)
ax[1].plot(res.t, res.s)
ax[1].set_ylabel("s")
ax[2].plot(res.t, res.u)
ax[2].set_ylabel("U [N·m]")
ax[2].set_xlabel("t [s]")
fig.suptitle(f"{res.summary['name']} ({res.controller})")
fig.tight_layout()
fig.savefig(out / "planar2_tracking.png", dpi=100)
print(f"wrote {out / 'planar2_tracking.png'}")
try:
    print(f"wrote {res.save_mat(out / 'results.mat')}")
except ImportError:
    print("scipy not installed: no results.mat")
