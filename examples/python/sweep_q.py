"""Sweeps the weight q on the position errors on the lemniscate at N = 5 in a process pool, as
`anpc sweep` sweeps a setting: the networks are trained once, in this process, and each worker
tracks with them (scenarios and models pickle as their files do).

    PYTHONPATH=build/python python3 examples/python/sweep_q.py [OUT_DIR]

Prints the MSE of each q and writes OUT_DIR/sweep_q.png (default: out/python); headless.
"""

import concurrent.futures
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import anpc  # noqa: E402

Q_VALUES = [1.0, 10.0, 100.0, 1000.0]  # [1/m^2]


def mse_of(scenario, q, model, feedforward_model):
    r = anpc.track(scenario, horizon=5, q=q, model=model, feedforward_model=feedforward_model)
    return r.metrics["mse"]


def sweep(executor, scenario, model, feedforward_model):
    runs = [executor.submit(mse_of, scenario, q, model, feedforward_model) for q in Q_VALUES]
    return [run.result() for run in runs]


def plot(mse, path):
    """The MSE of each pose component against q, on log scales."""
    figure, axes = plt.subplots(figsize=(6, 4))
    for key, unit in (("x", "m^2"), ("y", "m^2"), ("theta", "rad^2")):
        axes.loglog(Q_VALUES, [m[key] for m in mse], "o-", label=f"MSE {key} [{unit}]")
    axes.set(xlabel="q [1/m^2]", title="lemniscate, N = 5")
    axes.legend()
    figure.savefig(path, dpi=100, bbox_inches="tight")


def main():
    out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
    out.mkdir(parents=True, exist_ok=True)
    scenario = anpc.Scenario.from_yaml("lemniscate")
    trained = anpc.track(scenario, horizon=5)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        mse = sweep(pool, scenario, trained.identifier, trained.feedforward)
    print(f"{'q [1/m^2]':>10} {'MSE x':>10} {'MSE y':>10} {'MSE theta':>10}")
    for q, m in zip(Q_VALUES, mse):
        print(f"{q:10g} {m['x']:10.5f} {m['y']:10.5f} {m['theta']:10.5f}")
    plot(mse, out / "sweep_q.png")
    print(f"wrote {out / 'sweep_q.png'}")


if __name__ == "__main__":
    main()
