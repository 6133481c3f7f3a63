#!/usr/bin/env python3
"""docs/img/payload_x3_error.png: the position error against time around the payload change of
the default suite's payload-x3 variation (the mass triples at 15 s), for anpc, anpc-offline and
linear MPC, seed 1, and each run's RMS over 10-15 s and 25-50 s (docs/study.md).

    PYTHONPATH=build/python python3 scripts/payload_figure.py [OUT.png]
"""

import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import anpc  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
CHANGE_S = 15.0


def scenario():
    d = anpc.Scenario.from_yaml(str(ROOT / "configs" / "lemniscate.yaml")).to_dict()
    d["events"] = [{"time_s": CHANGE_S, "mass_kg": 3 * d["plant"]["mass_kg"]}]
    return anpc.Scenario.from_dict(d)


def rms_mm(t, e, start, end):
    inside = (t >= start) & (t < end)
    return 1e3 * math.sqrt(np.mean(e[inside] ** 2))


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "img" / "payload_x3_error.png"
    s = scenario()
    runs = {"anpc": {}, "anpc-offline": {"adapt": False}, "linear-mpc": {"controller": "linear-mpc"}}
    fig, ax = plt.subplots(figsize=(8, 3.6))
    top = 0.0  # the largest error drawn, from 5 s on [mm]
    for name, options in runs.items():
        t = anpc.track(s, seed=1, **options).trajectory
        e = np.hypot(t["e_x"], t["e_y"])
        before, after = rms_mm(t["t"], e, 10.0, CHANGE_S), rms_mm(t["t"], e, 25.0, 50.0)
        print(f"{name:<13} RMS 10-15 s {before:6.2f} mm, 25-50 s {after:6.2f} mm "
              f"({after / before:.2f}x)")
        ax.plot(t["t"], 1e3 * e, label=f"{name} (RMS 25-50 s: {after:.1f} mm)")
        top = max(top, 1e3 * e[t["t"] >= 5.0].max())
    ax.set_xlim(5, 50)
    ax.set_ylim(0, 1.15 * top)
    ax.axvline(CHANGE_S, color="grey", linestyle="--", linewidth=1)
    ax.text(CHANGE_S + 0.3, 1.05 * top, "mass x3", color="grey")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|(e_x, e_y)| [mm]")
    ax.set_title("payload-x3, seed 1: the position error around the change")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
