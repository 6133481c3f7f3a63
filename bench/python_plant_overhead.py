"""What a plant written in Python costs a run beyond its own code (docs/python.md, "What a call
costs").

    PYTHONPATH=build/python python3 bench/python_plant_overhead.py

For each plant, the run's side of the protocol (anpc._anpc._time_plant: the adapter C++ drives
a run through, apply() and state() on every sample, the GIL taken for each and released between)
is timed against a Python loop that calls the same apply() and state() directly. What the first
adds to the second is the protocol's cost. Each figure is the best of `repeats` rounds,
interleaved so that both see the same load.
"""

import timeit

import numpy as np

import anpc


class PoseOnly:
    """The least plant: state() is its pose."""

    def __init__(self):
        self.pose = (0.0, 0.0, 0.0)

    def reset(self, pose):
        pass

    def apply(self, torques, duration_s):
        pass

    def state(self):
        return self.pose


class Everything(PoseOnly):
    """state() a dict with every key a plant can give, 10 substep poses."""

    substeps = 10

    def __init__(self):
        super().__init__()
        self.full = {"pose": np.zeros(3), "velocity": np.zeros(2), "wheel_speeds": np.zeros(2),
                     "wheel_angles": np.zeros(2), "substep_poses": np.zeros((10, 3)),
                     "slip_mps": 0.0}

    def state(self):
        return self.full


def measure(plant, count, repeats):
    torques = np.array([0.01, 0.02])

    def python_loop():
        plant.apply(torques, 0.5)
        plant.state()

    run, python = [], []
    for _ in range(repeats):
        run.append(anpc._anpc._time_plant(plant, "lemniscate", count))
        python.append(timeit.timeit(python_loop, number=count) / count)
    return min(run) * 1e6, min(python) * 1e6


def main():
    print(f"{'plant':<12} {'in a run':>10} {'in Python':>10} {'added':>8}")
    for plant in (PoseOnly(), Everything()):
        run_us, python_us = measure(plant, count=100000, repeats=5)
        print(f"{type(plant).__name__:<12} {run_us:7.3f} us {python_us:7.3f} us "
              f"{run_us - python_us:5.3f} us")


if __name__ == "__main__":
    main()
