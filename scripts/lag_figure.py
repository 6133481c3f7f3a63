#!/usr/bin/env python3
"""docs/img/torque_history_lag.png: the identifier's 5-step validation error (what `anpc
identify` prints) on the paper's lemniscate robot with a motor lag of time constant T, with one
torque back and with the torque history chosen from the data, seed 1, 1000 samples
(docs/identification.md, "The torque history"). Prints the table it draws.

    PYTHONPATH=build/python python3 scripts/lag_figure.py [OUT.png]
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import anpc  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
LAGS_S = [0.0, 0.01, 0.02, 0.05, 0.1, 0.2]


def scenario(lag_s):
    d = anpc.Scenario.from_yaml(str(ROOT / "configs" / "lemniscate.yaml")).to_dict()
    d["plant"]["actuator_time_constant_s"] = lag_s
    return anpc.Scenario.from_dict(d)


def five_step_mm(lag_s, torque_history):
    r = anpc.identify(scenario(lag_s), seed=1, torque_history=torque_history)
    return 1e3 * r.metrics["check"]["rms_position_error_m"], r.identifier.torque_history


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "img" / "torque_history_lag.png"
    one, chosen, histories = [], [], []
    print("| T [s] | H chosen | 5 steps ahead, H = 1 [mm] | 5 steps ahead, H chosen [mm] |")
    for lag in LAGS_S:
        e1, _ = five_step_mm(lag, 1)
        e, h = five_step_mm(lag, 0)
        one.append(e1)
        chosen.append(e)
        histories.append(h)
        print(f"| {lag:g} | {h} | {e1:.2f} | {e:.2f} |")
    fig, ax = plt.subplots(figsize=(7, 3.6))
    x = range(len(LAGS_S))  # evenly spaced: the lags span a factor of 20
    ax.plot(x, one, "o-", label="one torque back")
    ax.plot(x, chosen, "s-", label="torque history from the data")
    for i, (e, h) in enumerate(zip(chosen, histories)):
        ax.annotate(f"H = {h}", (i, e), textcoords="offset points", xytext=(-12, -14), fontsize=8)
    ax.set_yscale("log")
    ax.set_ylim(0.1, 60)
    ax.set_xticks(list(x), [f"{lag:g}" for lag in LAGS_S])
    ax.set_xlabel("motor time constant T [s] (Ts = 0.5 s)")
    ax.set_ylabel("5-step validation error [mm]")
    ax.set_title("The identifier on a lagging robot, seed 1")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
