#!/usr/bin/env python3
"""The MuJoCo results table of docs/mujoco.md from a study of configs/suites/mujoco.yaml.

    anpc study --suite configs/suites/mujoco.yaml --out out/mujoco
    python3 scripts/mujoco_table.py out/mujoco/study.csv

Each cell is the median over the seeds of the position RMS after the transient |(e_x, e_y)| in
mm, a lost run counting as infinite (as the study's summary ranks it); "anpc x / y" are the
medians per axis; the last column is anpc's median over the best of anpc-nominal, kanayama and
linear-mpc.
"""

import csv
import math
import statistics
import sys

CONTROLLERS = ["anpc", "anpc-offline", "anpc-nominal", "kanayama", "linear-mpc"]
BASELINES = ["anpc-nominal", "kanayama", "linear-mpc"]


def cell(runs):
    """The median of the runs' position RMS, with how many were lost."""
    values = [math.inf if r["status"] == "lost" else float(r["position_rms_after_m"]) for r in runs]
    lost = sum(r["status"] == "lost" for r in runs)
    median = statistics.median(values)
    return median, lost, len(runs)


def text(median, lost, count):
    if math.isinf(median):
        return f"lost ({lost}/{count})"
    return f"{1e3 * median:.2f}" + (f" ({lost} lost)" if lost else "")


def main(path):
    rows = list(csv.DictReader(open(path, newline="")))
    variations = list(dict.fromkeys(r["scenario"] for r in rows))
    print("| robot, case | anpc x / y | " + " | ".join(CONTROLLERS) + " | anpc / best baseline |")
    print("| --- " * (len(CONTROLLERS) + 3) + "|")
    for v in variations:
        robot, case = v.rsplit("-", 1)
        cells = {c: cell([r for r in rows if r["scenario"] == v and r["controller"] == c])
                 for c in CONTROLLERS}
        anpc = [r for r in rows if r["scenario"] == v and r["controller"] == "anpc"]
        x = statistics.median(float(r["rms_after_x"]) for r in anpc)
        y = statistics.median(float(r["rms_after_y"]) for r in anpc)
        best = min(cells[c][0] for c in BASELINES)
        ratio = cells["anpc"][0] / best
        print(f"| {robot}, {case} | {1e3 * x:.2f} / {1e3 * y:.2f} | "
              + " | ".join(text(*cells[c]) for c in CONTROLLERS)
              + (f" | {ratio:.2f} |" if math.isfinite(ratio) else " | – |"))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
