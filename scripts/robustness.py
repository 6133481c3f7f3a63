#!/usr/bin/env python3
"""The robustness table of docs/robustness.md: every scenario of configs/robustness/ (and the
paper's two cases), for each controller and seed, through `anpc track`; prints one markdown row
per (scenario, controller) with the position RMS after the transient (mean and worst over the
seeds), the velocity reversals after the transient and whether every run tracked to its end (a lost run
exits 3).

  scripts/robustness.py [--anpc build/anpc] [--seeds 1-5] [--jobs 2] [--filter TEXT]
                        [--controllers anpc,anpc-nominal,kanayama,linear-mpc] [-- extra track args]
"""
import argparse
import concurrent.futures
import glob
import json
import os
import subprocess
import sys
import tempfile

CONTROLLERS = {
    "anpc": ["--controller", "anpc", "--predictor", "neural"],
    "anpc-nominal": ["--controller", "anpc", "--predictor", "nominal"],
    "kanayama": ["--controller", "kanayama"],
    "linear-mpc": ["--controller", "linear-mpc"],
}


def seeds_of(text):
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


def track(anpc, out, args):
    """`anpc track ARGS --out OUT --no-plots`: its metrics.json with the exit code and the stderr
    lines, or {"error": ...} when it wrote none."""
    proc = subprocess.run([anpc, "track"] + args + ["--out", out, "--no-plots"],
                          capture_output=True, text=True)
    metrics_file = os.path.join(out, "metrics.json")
    if not os.path.exists(metrics_file):
        return {"error": proc.stderr.strip() or f"exit {proc.returncode}"}
    m = json.load(open(metrics_file))
    m["exit_code"] = proc.returncode
    m["warnings"] = [line for line in proc.stderr.splitlines() if line.strip()]
    return m


def run(anpc, scenario, controller, seed, extra, workdir):
    out = os.path.join(workdir, f"{os.path.basename(scenario)}-{controller}-{seed}")
    return track(anpc, out,
                 ["--scenario", scenario, "--seed", str(seed)] + CONTROLLERS[controller] + extra)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--anpc", default="build/anpc")
    ap.add_argument("--seeds", default="1-5")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--filter", default="")
    ap.add_argument("--controllers", default=",".join(CONTROLLERS))
    ap.add_argument("--scenarios", default="configs/robustness/*.yaml")
    ap.add_argument("extra", nargs="*")
    a = ap.parse_args()
    scenarios = ["lemniscate", "square"] + sorted(glob.glob(a.scenarios))
    scenarios = [s for s in scenarios if a.filter in s]
    controllers = a.controllers.split(",")
    seeds = seeds_of(a.seeds)
    work = tempfile.mkdtemp(prefix="anpc-robustness-")
    jobs = {}
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for s in scenarios:
            for c in controllers:
                for seed in seeds:
                    jobs[(s, c, seed)] = pool.submit(run, a.anpc, s, c, seed, a.extra, work)
    print("| scenario | controller | RMS x, y [mm] mean (worst) | reversals after transient "
          "(worst) | max |e| after transient [mm] | bounded |")
    print("| --- | --- | --- | --- | --- | --- |")
    for s in scenarios:
        for c in controllers:
            runs = [jobs[(s, c, seed)].result() for seed in seeds]
            bad = [r for r in runs if "error" in r]
            if bad:
                print(f"| {os.path.basename(s)} | {c} | error: {bad[0]['error'][:80]} | | | |")
                continue
            # A run lost before the transient has no figure after it (null): the figures are
            # over the runs that have one, and the last column says which were lost.
            def figures(key, axis=None):
                values = [r[key] if axis is None else r[key][axis] for r in runs]
                return [1e3 * v for v in values if v is not None]
            rx, ry = figures("rms_after_transient", "x"), figures("rms_after_transient", "y")
            rev = [r["velocity_reversals_after_transient"] for r in runs]
            at = figures("max_position_error_at_samples_after_transient")
            mx = max(at) if at else float("nan")
            lost = [r for r in runs if r.get("tracking_lost_at_s") is not None]
            bounded = ("yes" if all(r["exit_code"] == 0 for r in runs) and not lost
                       else f"LOST in {len(lost)} of {len(runs)}")
            if not rx:
                print(f"| {os.path.basename(s).removesuffix('.yaml')} | {c} | – | – | – | "
                      f"{bounded} |")
                continue
            name = os.path.basename(s).removesuffix(".yaml")
            print(f"| {name} | {c} | {sum(rx)/len(rx):.2f}, {sum(ry)/len(ry):.2f} "
                  f"({max(rx):.2f}, {max(ry):.2f}) | {sum(rev)/len(rev):.1f} ({max(rev)}) | "
                  f"{mx:.1f} | {bounded} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
