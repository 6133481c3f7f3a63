"""Tracks the paper's lemniscate at N = 5, as `anpc track --scenario configs/lemniscate.yaml
--horizon 5` does, and plots the desired and actual paths and the pose errors with matplotlib.

    PYTHONPATH=build/python python3 examples/python/track_lemniscate.py [OUT_DIR]

Writes OUT_DIR/lemniscate.png (default: out/python). Runs headless (the Agg backend).
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import anpc  # noqa: E402


def main():
    out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
    out.mkdir(parents=True, exist_ok=True)
    result = anpc.track("lemniscate", horizon=5)
    mse = result.metrics["mse"]
    print(f"MSE x {mse['x']:.5f} m^2, y {mse['y']:.5f} m^2, theta {mse['theta']:.5f} rad^2 "
          f"over {result.metrics['samples']} samples")

    run = result.trajectory
    figure, (path, errors) = plt.subplots(1, 2, figsize=(11, 4.5))
    path.plot(run["x_r"], run["y_r"], "k--", label="desired")
    path.plot(run["x"], run["y"], "b-", label="actual")
    path.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="lemniscate, N = 5")
    path.legend()
    errors.plot(run["t"], 1e3 * run["e_x"], label="e_x [mm]")
    errors.plot(run["t"], 1e3 * run["e_y"], label="e_y [mm]")
    errors.plot(run["t"], 1e3 * run["e_theta"], label="e_theta [mrad]")
    errors.set(xlabel="t [s]", title="pose errors")
    errors.legend()
    figure.tight_layout()
    figure.savefig(out / "lemniscate.png", dpi=100)
    print(f"wrote {out / 'lemniscate.png'}")


if __name__ == "__main__":
    main()
