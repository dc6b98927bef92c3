#!/usr/bin/env python3
"""Measures each deviation from the paper's setting alone (docs/paper-reproduction.md).

Starting from a shipped paper-exact scenario, each variant switches ONE thing back to what fjm
did before (or does by default) and runs it with the release binary:

  coordinates   C, ‖C‖, h, sig() on fjm's [q, θm, q̇, θ̇m] instead of the paper's (55)
  df_sign       Δf subtracted from α̈ where (56) adds it
  fault_alpha   the fault also entering α̈ (motor side only), which (56) leaves alone
  terms_fjm     sign(q) and ‖x̂‖ on [q, θm, q̇, θ̇m] instead of sign(α) and ‖x̂‖ on (55)
  perturbation  the Table-2 row perturbing two parameters (mass with Jarm; both dampings), or
                the other damping (B_eq) alone
  no_freeze     (saturated run only) the adaptation not frozen while the input saturates

Usage: python3 scripts/paper_deviations.py [--fjm target/release/fjm] [--out DIR]
Prints one markdown table.
"""
import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PAPER = REPO / "scenarios" / "paper"


def variants(stem, text):
    """(label, text) of the shipped scenario and each one-switch variant."""
    out = [("as shipped (paper-exact)", text)]
    if 'coordinates = "paper"' in text:
        out.append(("coordinates = \"fjm\"", text.replace('coordinates = "paper"', 'coordinates = "fjm"')))
    head, rest = text.split("[disturbances]", 1)
    block, tail = rest.split("\n\n", 1)
    neg = re.sub(r"(amplitude|c) = -(0\.00\d+)", r"\1 = \2", block)
    out.append(("Δf subtracted from α̈", head + "[disturbances]" + neg + "\n\n" + tail))
    out.append(("fault also in α̈", re.sub(r"link_disturbance = \[.*\]\n", "", text)))
    out.append(("sign(q), ‖x̂‖ in fjm order", text.replace("sign_of_deflection", "sign_of_link_angle").replace("paper_error_norm", "error_norm")))
    if "link_mass_only_scale" in text:
        out.append(("mass row also scales Jarm", text.replace("link_mass_only_scale", "link_mass_scale")))
    if "link_damping_scale" in text:
        out.append(("damping row scales B_eq and B_arm", text.replace("link_damping_scale", "damping_scale")))
        out.append(("damping row scales B_eq instead", text.replace("link_damping_scale", "motor_damping_scale")))
    if "freeze_when_saturated = true" in text:
        out.append(("no freezing while saturated", text.replace("freeze_when_saturated = true", "freeze_when_saturated = false")))
    for label, t in out[1:]:
        assert t != text, (stem, label)
    return out


def run(fjm, text, workdir, tag):
    text = text.replace('"../../robots/', f'"{REPO}/robots/')
    path = workdir / f"{tag}.toml"
    path.write_text(text)
    out = workdir / tag
    p = subprocess.run([fjm, "run", str(path), "--out", str(out), "--quiet", "--no-plots", "--no-report"], capture_output=True, text=True)
    summary = out / "summary.json"
    if not summary.exists():
        return None, p.stderr.strip().splitlines()[-1:] or ["?"]
    return json.loads(summary.read_text()), None


def g(d, *keys):
    for k in keys:
        if not isinstance(d, dict):
            return None
        d = d.get(k)
    return d


def fmt(x, spec):
    return format(x, spec) if isinstance(x, (int, float)) else "–"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fjm", default=str(REPO / "target" / "release" / "fjm"))
    ap.add_argument("--scenarios", nargs="*", default=["rotflex_table2_stiffness", "rotflex_table2_mass", "rotflex_table2_damping", "rotflex_tracking_saturated"])
    args = ap.parse_args()
    print("| scenario | variant | rotor RMS | deflection RMS | (t ≥ 2 s) | U RMS | U peak | reaching [s] | in band after | α̂ final |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for stem in args.scenarios:
            text = (PAPER / f"{stem}.toml").read_text()
            for k, (label, t) in enumerate(variants(stem, text)):
                s, err = run(args.fjm, t, work, f"{stem}-{k}")
                if s is None:
                    print(f"| `{stem}` | {label} | failed: {err[0]} |")
                    continue
                m = s.get("metrics") or {}
                status = "" if s.get("status") == "ok" else f" ({s.get('status')})"
                print(
                    f"| `{stem}` | {label}{status} | {fmt(g(m, 'motor_error', 'rms'), '.4f')} | {fmt(g(m, 'deflection_error', 'rms'), '.4f')} "
                    f"| {fmt(g(m, 'motor_error', 'rms_after_transient'), '.4f')} / {fmt(g(m, 'deflection_error', 'rms_after_transient'), '.4f')} "
                    f"| {fmt(m.get('input_rms'), '.3f')} | {fmt(m.get('input_peak'), '.1f')} | {fmt(g(m, 'sliding', 'reaching_time'), '.3f')} "
                    f"| {fmt(g(m, 'sliding', 'sliding_fraction'), '.3f')} | {fmt(g(m, 'estimates', 'alpha_hat', 'final'), '.3g')} |"
                )
                sys.stdout.flush()


if __name__ == "__main__":
    main()
