#!/usr/bin/env python3
"""Prints one table row per run directory (summary.json written by `fjm run`).

Usage: python3 scripts/summarize_runs.py OUT_DIR [OUT_DIR ...]
"""
import json
import sys
from pathlib import Path


def fmt(x, spec=".3e"):
    return format(x, spec) if isinstance(x, (int, float)) else "-"


def main(dirs):
    cols = ["scenario", "status", "link RMS", "link RMS t≥T", "rotor RMS", "deflection RMS", "U RMS", "U peak", "chattering", "α̂ end", "β̂ end", "reach [s]", "in band after", "stays from [s]"]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for d in dirs:
        p = Path(d) / "summary.json"
        if not p.exists():
            continue
        s = json.loads(p.read_text())
        m = s.get("metrics") or {}
        e = m.get("estimates") or {}
        a = (e.get("alpha_hat") or {}).get("final")
        b = (e.get("beta_hat") or {}).get("final")
        sl = m.get("sliding") or {}
        r, frac, stay = sl.get("reaching_time"), sl.get("sliding_fraction"), sl.get("staying_time")
        le = m.get("link_error") or {}
        row = [s.get("name", Path(d).name), s.get("status", "?"), fmt(le.get("rms")), fmt(le.get("rms_after_transient")),
               fmt((m.get("motor_error") or {}).get("rms")), fmt((m.get("deflection_error") or {}).get("rms")),
               fmt(m.get("input_rms"), ".3f"), fmt(m.get("input_peak"), ".2f"), fmt(m.get("chattering_index"), ".3g"), fmt(a), fmt(b), fmt(r, ".3f"), fmt(frac, ".3f"), fmt(stay, ".3f")]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
