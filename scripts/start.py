#!/usr/bin/env python3
"""The start table of docs/control.md ("A start a robot can take"): the paper's four cases and
every scenario of configs/start/, through `anpc track` with the default controller; prints one
markdown row per (scenario, N) with the velocity reversals over the whole run, the peak speed
against the reference's, the MSE against the paper's where it has one, the position RMS after
the transient and how the run ended (the exit code, and when lost, where and why).

  scripts/start.py [--anpc build/anpc] [--horizons 1,5] [--seed 1] [-- extra track args]
"""
import argparse
import concurrent.futures
import glob
import os
import tempfile

from robustness import track

# The paper's MSE (x, y, theta) by case (its table; apps/tool/paper_figures.hpp).
PAPER = {("lemniscate", 1): (0.0021, 0.0028, 0.0577), ("lemniscate", 5): (0.0012, 0.0017, 0.0387),
         ("square", 1): (0.0013, 0.0020, 0.0367), ("square", 5): (0.0007, 0.0018, 0.027)}


def run(anpc, scenario, horizon, seed, extra, workdir):
    out = os.path.join(workdir, f"{os.path.basename(scenario)}-{horizon}")
    return track(anpc, out,
                 ["--scenario", scenario, "-N", str(horizon), "--seed", str(seed)] + extra)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--anpc", default="build/anpc")
    ap.add_argument("--horizons", default="1,5")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--scenarios", default="configs/start/*.yaml")
    ap.add_argument("extra", nargs="*")
    a = ap.parse_args()
    scenarios = ["lemniscate", "square"] + sorted(glob.glob(a.scenarios))
    horizons = [int(n) for n in a.horizons.split(",")]
    work = tempfile.mkdtemp(prefix="anpc-start-")
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        jobs = {(s, n): pool.submit(run, a.anpc, s, n, a.seed, a.extra, work)
                for s in scenarios for n in horizons}
    print("| scenario | N | reversals, whole run | peak speed [m/s] (x reference's) | "
          "MSE x, y, θ (/ paper's) | RMS x, y after transient [mm] | end |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for s in scenarios:
        for n in horizons:
            m = jobs[(s, n)].result()
            name = os.path.basename(s).removesuffix(".yaml")
            if "error" in m:
                print(f"| {name} | {n} | error: {m['error'][:80]} | | | | |")
                continue
            mse = [m["mse"][k] for k in ("x", "y", "theta")]
            text = ", ".join(f"{v:.5f}" for v in mse)
            paper = PAPER.get((name, n))
            if paper:
                text += " (" + ", ".join(f"{v / p:.2f}" for v, p in zip(mse, paper)) + ")"
            rms = m["rms_after_transient"]
            rms_text = ("–" if rms["x"] is None else
                        f"{1e3 * rms['x']:.2f}, {1e3 * rms['y']:.2f}")
            ratio = m["peak_speed_mps"] / m["reference_peak_speed_mps"]
            end = "tracked" if m["exit_code"] == 0 else (
                f"exit {m['exit_code']}: {m['tracking_lost']}" if m["tracking_lost"]
                else f"exit {m['exit_code']}")
            print(f"| {name} | {n} | {m['velocity_reversals_whole_run']} | "
                  f"{m['peak_speed_mps']:.3f} ({ratio:.2f}x) | {text} | {rms_text} | {end} |")


if __name__ == "__main__":
    main()
