#!/usr/bin/env python3
"""Vendor robots fjm was not tuned for: copies URDFs from the PyPI package example-robot-data
into robots/vendor/<name>/, writes a drive file for each as a user would (from
docs/drive-file.md: harmonic drives, N = 100, J and Ks by joint size, prismatic fingers as a
ball screw), and Panda-style sine-tracking scenarios under scenarios/vendor/ (nominal,
disturbed, perturbed; 10 kHz, RK4 1e-4 s, 10 s).

The disturbances are the Panda's classes scaled to each robot's torques: with the RMS of the
consistent link torque tau_d,i along the reference (computed here with Pinocchio's RNEA, an
implementation independent of fjm's),
    link_uncertainty_i = a_i (0.5 sin 0.3t + 0.7 sign(q_i) + 2 ||T x_hat||), a_i = 7.5 % RMS tau_d,i
    motor_disturbance_i = step 0.09 % RMS tau_d,i (motor N m) on 4 <= t <= 9 s
(the 2-link benchmark's relative sizes). Joints whose RMS torque is tiny (fingers) get a floor
of 1e-3 N m.

    pip install example-robot-data pin
    python3 scripts/vendor_scenarios.py
"""
import math
import pathlib
import shutil
import site

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent


def erd() -> pathlib.Path:
    for s in site.getsitepackages():
        p = pathlib.Path(s) / "cmeel.prefix/share/example-robot-data/robots"
        if p.is_dir():
            return p
    raise SystemExit("example-robot-data not found: pip install example-robot-data")


# name: (path in example-robot-data, description)
ROBOTS = {
    "ur10": ("ur_description/urdf/ur10_robot.urdf", "Universal Robots UR10, 6-DOF industrial arm"),
    "kinova": ("kinova_description/robots/kinova.urdf", "Kinova Jaco j2s6s200, light 6-DOF arm with continuous joints"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", "UFACTORY xArm 7, 7-DOF arm"),
    "so100": ("so_arm_description/urdf/so100.urdf", "SO-ARM100, small hobby arm with a gripper joint"),
    "z1": ("z1_description/urdf/z1.urdf", "Unitree Z1, 6-DOF arm with a gripper joint"),
    "ur3": ("ur_description/urdf/ur3_robot.urdf", "Universal Robots UR3, small 6-DOF arm"),
    "talos_arm": ("talos_data/robots/talos_left_arm.urdf", "PAL Talos left arm, 7 DoF with gripper joint"),
    "baxter": ("baxter_description/urdf/baxter.urdf", "Rethink Baxter, 17-DoF two-arm tree with head pan and prismatic fingers (19 movable joints; each second finger mimics the first)"),
}


def drive_for(effort: float, prismatic: bool) -> dict:
    """What a user writes from a datasheet: bigger joints, bigger drives."""
    if prismatic:
        # ball screw, lead 2 mm: N = 2 pi / lead = 3141.6 rad/m; Ks in N/m
        return {"gear_ratio": 3141.6, "rotor_inertia": 1e-6, "stiffness": 1e5, "link_damping": 1.0}
    if effort >= 100:
        return {"rotor_inertia": 1e-4, "stiffness": 5e4, "link_damping": 0.5}
    if effort >= 30:
        return {"rotor_inertia": 5e-5, "stiffness": 1e4, "link_damping": 0.2}
    return {"rotor_inertia": 1e-5, "stiffness": 3e3, "link_damping": 0.05}


def fmt(v: float) -> str:
    return repr(float(f"{v:.5g}"))


def main() -> None:
    src = erd()
    rob_dir = ROOT / "robots/vendor"
    sc_dir = ROOT / "scenarios/vendor"
    rob_dir.mkdir(parents=True, exist_ok=True)
    sc_dir.mkdir(parents=True, exist_ok=True)
    for name, (rel, desc) in ROBOTS.items():
        d = rob_dir / name
        d.mkdir(exist_ok=True)
        urdf = d / f"{name}.urdf"
        shutil.copyfile(src / rel, urdf)
        # mimic=True: a <mimic> joint follows its leader (fjm's default), so the degrees of
        # freedom are the other movable joints (JointModelMimic has nv = 0).
        model = pin.buildModelFromUrdf(str(urdf), mimic=True)
        data = model.createData()
        dofs = [j for j in range(1, model.njoints) if model.joints[j].nv == 1]
        joints = [model.joints[j] for j in dofs]
        names = [model.names[j] for j in dofs]
        n = model.nv
        assert len(dofs) == n, f"{name}: {len(dofs)} independent joints, nv = {n}"
        prismatic = [jm.shortname().startswith("JointModelP") for jm in joints]
        # Reference: around the middle of each joint's range, nudged off aligned axes.
        offs, amps, omegas, phases = [], [], [], []
        for i in range(n):
            lo, hi = model.lowerPositionLimit[joints[i].idx_q], model.upperPositionLimit[joints[i].idx_q]
            cont = joints[i].nq == 2 or not (np.isfinite(lo) and np.isfinite(hi)) or hi - lo > 2 * math.pi
            if cont:
                lo, hi = -math.pi, math.pi
            mid = 0.5 * (lo + hi)
            span = hi - lo
            amp = min(0.3, 0.2 * span)
            nudge = 0.0 if prismatic[i] else 0.3 * (1 if i % 2 == 0 else -1)
            off = min(max(mid + nudge, lo + amp + 0.05 * span), hi - amp - 0.05 * span)
            offs.append(off)
            amps.append(amp)
            omegas.append(0.8 + 0.1 * (i % 8))
            phases.append(0.4 * i)
        # RMS of the consistent link torque along the reference (rigid RNEA + link damping).
        drives = [drive_for(model.effortLimit[joints[i].idx_v], prismatic[i]) for i in range(n)]
        ts = np.linspace(0, 10, 2001)
        taus = []
        for t in ts:
            qd = np.array([offs[i] + amps[i] * math.sin(omegas[i] * t + phases[i]) for i in range(n)])
            vd = np.array([amps[i] * omegas[i] * math.cos(omegas[i] * t + phases[i]) for i in range(n)])
            ad = np.array([-amps[i] * omegas[i] ** 2 * math.sin(omegas[i] * t + phases[i]) for i in range(n)])
            qpin = np.concatenate([[math.cos(qd[i]), math.sin(qd[i])] if joints[i].nq == 2 else [qd[i]] for i in range(n)])
            tau = pin.rnea(model, data, qpin, vd, ad) + np.array([drives[i]["link_damping"] for i in range(n)]) * vd
            taus.append(tau)
        rms = np.sqrt(np.mean(np.array(taus) ** 2, axis=0))
        rms = np.maximum(rms, 1e-3)
        # Drive file.
        lines = [
            f"# {name}.drives.toml: harmonic-drive flexible joints for the {desc}",
            "# (format: docs/drive-file.md), written from generic datasheet classes, not vendor data:",
            "#   effort >= 100 N m: J = 1e-4 kg m^2, Ks = 5e4 N m/rad;  30-100 N m: J = 5e-5, Ks = 1e4;",
            "#   < 30 N m: J = 1e-5, Ks = 3e3; N = 100 everywhere; prismatic fingers: ball screw with",
            "#   2 mm lead (N = 2 pi / lead = 3141.6 rad/m), Ks = 1e5 N/m.",
            "# Generated by scripts/vendor_scenarios.py.",
            "# input_limit = \"none\": the URDF efforts through N = 100 would limit the motor torque;",
            "# these scenarios compare the controllers unsaturated (docs/results.md: with the",
            "# URDF-derived limits the UR10, UR3, xArm 7 and Z1 still track; the Baxter and Talos-arm",
            "# references need more than the URDF effort, so no controller can follow them).",
            "",
            "[defaults]",
            'kind = "motor"',
            'input = "torque"',
            "gear_ratio = 100.0",
            "motor_damping = 1e-5",
            'input_limit = "none"',
            "",
        ]
        for i, jn in enumerate(names):
            lines.append(f"[joints.{jn}]")
            for k, v in drives[i].items():
                lines.append(f"{k} = {fmt(v)}")
            lines.append("")
        (d / f"{name}.drives.toml").write_text("\n".join(lines))
        signals = "\n".join(
            f'    {{ kind = "sine", offset = {fmt(offs[i])}, amplitude = {fmt(amps[i])}, omega = {fmt(omegas[i])}, phase = {fmt(phases[i])} }},'
            for i in range(n)
        )
        init = ", ".join("0.005" if prismatic[i] else "0.05" for i in range(n))
        link_u = "\n".join(
            f'    {{ kind = "sum", terms = [ {{ kind = "sine", amplitude = {fmt(0.5 * 0.075 * rms[i])}, omega = 0.3 }}, '
            f'{{ kind = "sign_of_link_angle", c = {fmt(0.7 * 0.075 * rms[i])} }}, '
            f'{{ kind = "error_norm", c = {fmt(2 * 0.075 * rms[i])}, scale_motor_by_reduction = true }} ] }},'
            for i in range(n)
        )
        motor = "\n".join(f'    {{ kind = "step", value = {fmt(0.0009 * rms[i])}, t0 = 4.0, t1 = 9.0 }},' for i in range(n))
        for case in ["nominal", "disturbed", "perturbed"]:
            body = [
                f"# {desc} (example-robot-data), drives from robots/vendor/{name}: sine tracking around",
                "# mid-range, consistent motor reference, every controller gain at its default.",
                "# Generated by scripts/vendor_scenarios.py. Format: docs/scenario-format.md.",
                f'name = "{name}_sine_{case}"',
                f'description = "{desc}, q_d = q0 + A sin(w t + phi), {case}, RAFSMC defaults, 10 kHz, RK4 1e-4 s"',
                "",
                "[robot]",
                f'urdf = "../../robots/vendor/{name}/{name}.urdf"',
                f'drives = "../../robots/vendor/{name}/{name}.drives.toml"',
                "",
                "[reference]",
                'kind = "consistent"',
                'trajectory = { kind = "signals", joints = [',
                signals,
                "] }",
                "",
                "[initial]",
                f"offset = [{init}]",
                "",
            ]
            if case == "disturbed":
                body += [
                    "# The Panda's disturbance classes scaled to this robot's torques (7.5 % / 0.09 % of RMS tau_d,i).",
                    "[disturbances]",
                    "link_uncertainty = [",
                    link_u,
                    "]",
                    "motor_disturbance = [",
                    motor,
                    "]",
                    "",
                ]
            if case == "perturbed":
                body += ["[plant.perturbation]", "stiffness_scale = 1.2", "link_mass_scale = 0.8", "damping_scale = 1.15", ""]
            body += [
                "[controller]",
                'kind = "rafsmc"',
                "",
                "[timing]",
                "duration = 10.0",
                "control_rate = 10000.0",
                "plant_step = 1e-4",
                "",
                "[output]",
                "decimate = 10",
                "transient = 2.0",
                "",
            ]
            (sc_dir / f"{name}_sine_{case}.toml").write_text("\n".join(body))
        print(f"{name}: n = {n}, RMS tau_d = {np.array2string(rms, precision=3)}")


if __name__ == "__main__":
    main()
