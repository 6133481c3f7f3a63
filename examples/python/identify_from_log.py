"""Trains the posture identifier on a CSV log of one's own robot: columns t, tau_r, tau_l, x, y,
theta, one row per sample, the torques held from that row's time to the next (the last row's
are not used). Without a log, it writes one from the recipe's PRBS runs
(anpc.identification_data) and trains on that; the first three quarters of the log train, the
rest validates.

    PYTHONPATH=build/python python3 examples/python/identify_from_log.py [OUT_DIR] [LOG.csv]

Writes OUT_DIR/identifier.json (default: out/python), which `anpc track --model` reads.
"""

import pathlib
import sys

import numpy as np

import anpc


def write_example_log(path):
    run = anpc.identification_data("lemniscate")["training"]
    ts = run["sample_time_s"]
    n = run["torques"].shape[0]
    torques = np.vstack([run["torques"], np.zeros((1, 2))])
    table = np.column_stack([ts * np.arange(n + 1), torques, run["poses"]])
    np.savetxt(path, table, delimiter=",", header="t,tau_r,tau_l,x,y,theta", comments="")


def main():
    out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
    out.mkdir(parents=True, exist_ok=True)
    log = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else out / "prbs_log.csv"
    if len(sys.argv) <= 2:
        write_example_log(log)
    table = np.loadtxt(log, delimiter=",", skiprows=1)
    ts = float(np.median(np.diff(table[:, 0])))
    split = 3 * len(table) // 4
    train, valid = table[: split + 1], table[split:]
    model = anpc.IdentifierModel.train(train[:-1, 1:3], train[:, 3:6], ts, valid[:-1, 1:3],
                                       valid[:, 3:6]).identifier
    series_parallel, _ = model.predict(valid[:-1, 1:3], valid[:, 3:6], ts)
    error = series_parallel[:, :2] - valid[1:, 3:5]
    print(f"trained on {split} samples of {log} (Ts = {ts:g} s); one sample ahead on the other "
          f"{len(valid) - 1}: position error {1e3 * np.sqrt(np.mean(error ** 2)):.3f} mm RMS")
    model.save(str(out / "identifier.json"))
    print(f"wrote {out / 'identifier.json'}")


if __name__ == "__main__":
    main()
