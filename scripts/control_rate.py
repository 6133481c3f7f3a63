#!/usr/bin/python3
"""The control-rate table and figure of docs/control.md ("Any control rate"): the paper's two
cases through `anpc track --ts TS` with the defaults at each sample time, and the step's cost
from `anpc_bench --benchmark_filter=BM_ControllerStepAtRate` (the median of 5 repetitions).
Prints one markdown row per sample time and draws docs/img/control_rate.png.

  scripts/control_rate.py [--anpc build/anpc] [--bench build/anpc_bench] [--figure PATH]
                          [--ts 0.5,0.2,0.1,0.05,0.02,0.01] [--no-bench]
"""
import argparse
import json
import os
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def track(anpc, scenario, ts, workdir):
    """RMS after the transient per axis [mm], reversals, peak speed over the reference's, the
    track's step median [us] and its warnings."""
    out = os.path.join(workdir, f"{scenario}-{ts}")
    proc = subprocess.run([anpc, "track", "--scenario", scenario, "--ts", str(ts), "--out", out,
                           "--no-plots"], capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{scenario} at Ts {ts}: exit {proc.returncode}: {proc.stderr.strip()}")
    m = json.load(open(os.path.join(out, "metrics.json")))
    rms = m["rms_after_transient"]
    return {
        "x_mm": 1e3 * rms["x"], "y_mm": 1e3 * rms["y"],
        "reversals": m["velocity_reversals_whole_run"],
        "peak_ratio": m["peak_speed_mps"] / m["reference_peak_speed_mps"],
        "horizon": m["controller"]["horizon"],
        "step": m["controller"]["prediction_step_s"],
        "warnings": m["warnings"],
    }


def bench(anpc_bench):
    """Median step [us] per sample time [ms], BM_ControllerStepAtRate."""
    proc = subprocess.run([anpc_bench, "--benchmark_filter=BM_ControllerStepAtRate",
                           "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true",
                           "--benchmark_format=json"], capture_output=True, text=True, check=True)
    out = {}
    for b in json.loads(proc.stdout)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            ms = int(b["run_name"].split("/")[1])
            out[ms] = b["cpu_time"] / 1e3 if b["time_unit"] == "ns" else b["cpu_time"]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--anpc", default="build/anpc")
    ap.add_argument("--bench", default="build/anpc_bench")
    ap.add_argument("--figure", default="docs/img/control_rate.png")
    ap.add_argument("--ts", default="0.5,0.2,0.1,0.05,0.02,0.01")
    ap.add_argument("--no-bench", action="store_true")
    a = ap.parse_args()
    rates = [float(t) for t in a.ts.split(",")]
    with tempfile.TemporaryDirectory() as workdir:
        rows = {(s, ts): track(a.anpc, s, ts, workdir)
                for s in ("lemniscate", "square") for ts in rates}
    steps = {} if a.no_bench else bench(a.bench)
    print("| Ts [s] | prediction step [s], N | lemniscate x / y [mm] | square x / y [mm] "
          "| reversals | peak speed / reference's | step [us] | step / Ts |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for ts in rates:
        lem, sq = rows[("lemniscate", ts)], rows[("square", ts)]
        us = steps.get(round(ts * 1e3))
        step = f"{us:.1f}" if us else "-"
        share = f"{100 * us * 1e-6 / ts:.2f} %" if us else "-"
        print(f"| {ts:g} | {lem['step']:g}, {lem['horizon']} | {lem['x_mm']:.2f} / "
              f"{lem['y_mm']:.2f} | {sq['x_mm']:.2f} / {sq['y_mm']:.2f} | "
              f"{lem['reversals'] + sq['reversals']} | {max(lem['peak_ratio'], sq['peak_ratio']):.2f}"
              f" | {step} | {share} |")
        for w in lem["warnings"] + sq["warnings"]:
            print(f"warning at Ts {ts:g}: {w}")

    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.4))
    for scenario, marker in (("lemniscate", "o"), ("square", "s")):
        for axis, style in (("x", "-"), ("y", "--")):
            left.plot(rates, [rows[(scenario, ts)][f"{axis}_mm"] for ts in rates], style,
                      marker=marker, label=f"{scenario}, {axis}")
    left.set_xscale("log")
    left.set_xlabel("sample time Ts [s]")
    left.set_ylabel("RMS after 10 s [mm]")
    left.set_ylim(bottom=0)
    left.legend(fontsize=8)
    left.grid(True, which="both", alpha=0.3)
    if steps:
        ts_ms = sorted(steps)
        right.plot([t / 1e3 for t in ts_ms], [steps[t] for t in ts_ms], "o-",
                   label="BM_ControllerStepAtRate (median)")
        right.plot([t / 1e3 for t in ts_ms], [10.0 * t for t in ts_ms], ":",
                   label="1 % of Ts")
        right.set_xscale("log")
        right.set_yscale("log")
        right.set_xlabel("sample time Ts [s]")
        right.set_ylabel("step [us]")
        right.legend(fontsize=8)
        right.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.figure, dpi=110)


if __name__ == "__main__":
    main()
