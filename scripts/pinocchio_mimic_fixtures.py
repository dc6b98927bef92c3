#!/usr/bin/env python3
"""Reference reduced dynamics of robots with mimic joints from Pinocchio, as JSON fixtures.

Pinocchio (>= 3) builds a mimic joint as JointModelMimic when asked,
pinocchio.buildModelFromUrdf(path, mimic=True): the follower has no coordinate of its own
(nv = 0) and the algorithms return the reduced quantities in the independent coordinates.
This script draws seeded random states in those coordinates and writes, like
scripts/pinocchio_fixtures.py (whose helpers it reuses), D, C, C v, g, C v + g, RNEA, ABA and
the kinetic energy to tests/fixtures/pinocchio/<robot>_mimic.json with "mimic": true, which
tests/pinocchio_fixtures.rs compares with fjm's default loading (mimic joints follow).

Regenerate:  pip install pin==4.1.0 example-robot-data
             python3 scripts/pinocchio_mimic_fixtures.py
"""

import json
import os

import numpy as np
import pinocchio as pin

import pinocchio_fixtures as pf

GENERATOR = "scripts/pinocchio_mimic_fixtures.py"

# fixture name -> URDF (repository-relative, or example-robot-data/robots/...)
ROBOTS = {
    # 19 movable joints, each gripper's right finger mimics its left finger (multiplier -1): nv = 17.
    "vendor_baxter_mimic": "robots/vendor/baxter/baxter.urdf",
    # panda_finger_joint2 mimics panda_finger_joint1: nv = 8.
    "vendor_panda_mimic": "example-robot-data/robots/panda_description/urdf/panda.urdf",
}


def independent_joints(model):
    """(joint index, joint model) of every joint with a coordinate of its own."""
    return [(j, model.joints[j]) for j in range(1, model.njoints) if model.joints[j].nv > 0]


def aba_by_solve(model, data, q, v, tau):
    """Pinocchio 4.1's ABA refuses JointModelMimic: q̈ = D⁻¹(τ − nle) from its CRBA and
    nonLinearEffects instead (so the fixture's "aba" checks fjm's Cholesky path against those)."""
    d = pf.full_symmetric(pin.crba(model, data, q).copy())
    return np.linalg.solve(d, tau - pin.nonLinearEffects(model, data, q, v))


def kinetic_energy_by_crba(model, data, q, v):
    """Pinocchio 4.1's computeKineticEnergy refuses JointModelMimic too: ½ vᵀ D v."""
    d = pf.full_symmetric(pin.crba(model, data, q).copy())
    return 0.5 * v @ d @ v


def main():
    pf.movable_joints = independent_joints  # the helpers then skip JointModelMimic
    pin.aba = aba_by_solve
    pin.computeKineticEnergy = kinetic_energy_by_crba
    # computeCoriolisMatrix accepts mimic joints but its C breaks rnea = D a + C v + g (off by
    # ~10 N m on the Baxter): not stored; C v is stored as nle - g instead.
    pin.computeCoriolisMatrix = lambda model, data, q, v: np.zeros((model.nv, model.nv))
    erd = pf.example_robot_data_dir()
    for name, rel in ROBOTS.items():
        if rel.startswith("example-robot-data/robots/"):
            if erd is None:
                raise SystemExit("example-robot-data not found: pip install example-robot-data")
            path = os.path.join(erd, rel[len("example-robot-data/robots/"):])
        else:
            path = os.path.join(pf.REPO, rel)
        model = pin.buildModelFromUrdf(path, mimic=True)
        data = model.createData()
        pf.check_supported(model, name)
        rng = np.random.default_rng(pf.SEED)
        checks = dict.fromkeys(["asym_D_rnea", "crba_vs_rnea", "rnea_vs_DCg", "nle_vs_Cvg", "aba_vs_solve", "ke_vs_vDv"], 0.0)
        states = []
        for _ in range(pf.N_STATES):
            theta = pf.sample_theta(model, rng)
            v = rng.standard_normal(model.nv)
            a = rng.standard_normal(model.nv)
            tau = rng.standard_normal(model.nv)
            rec = pf.state_record(model, data, theta, v, a, tau, checks)
            del rec["coriolis_matrix"]
            rec["coriolis_times_v"] = (np.array(rec["nonlinear_effects"]) - np.array(rec["gravity"])).tolist()
            d = np.array(rec["mass_matrix"])
            own = float(np.abs(np.array(rec["rnea"]) - (d @ a + np.array(rec["nonlinear_effects"]))).max())
            checks["rnea_vs_Da_nle"] = max(checks.get("rnea_vs_Da_nle", 0.0), own)
            states.append(rec)
        for k in ["rnea_vs_DCg", "nle_vs_Cvg"]:
            del checks[k]
        joints = independent_joints(model)
        mimics = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv == 0]
        fixture = {
            "robot": name,
            "urdf": rel,
            "generator": GENERATOR,
            "pinocchio_version": pin.__version__,
            "seed": pf.SEED,
            "mimic": True,
            "mimic_joints": mimics,
            "note": "Pinocchio 4.1 has no mimic support in aba and computeKineticEnergy, and its computeCoriolisMatrix is not consistent with rnea for mimic joints: aba is D^-1 (tau - nle), kinetic_energy v'Dv/2, coriolis_times_v nle - g (no coriolis_matrix), from its crba, rnea and nonLinearEffects",
            "joint_names": [model.names[j] for j, _ in joints],
            "nq": model.nv,
            "nv": model.nv,
            "states": states,
        }
        out = os.path.join(pf.OUT_DIR, f"{name}.json")
        with open(out, "w") as f:
            json.dump(fixture, f, indent=1)
            f.write("\n")
        print(f"{name}: nv = {model.nv}, mimic joints {mimics}; Pinocchio's own cross-checks: "
              + ", ".join(f"{k} {x:.1e}" for k, x in checks.items()))
        bad = {k: x for k, x in checks.items() if x > 1e-8}
        if bad:
            raise SystemExit(f"{name}: Pinocchio's algorithms disagree with each other: {bad}")


if __name__ == "__main__":
    main()
