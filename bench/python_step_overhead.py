"""What calling Controller.step from Python adds to the C++ step (docs/python.md).

    PYTHONPATH=build/python python3 bench/python_step_overhead.py

The inputs are those of bench/baselines_bench.cpp's run_steps: the lemniscate at t = 6 s, the
pose off by (0.02 m, -0.03 m, 0.1 rad). For each controller, the same object steps `count`
times in C++ (Controller._time_steps, no Python in between) and `count` times through step();
each figure is the best of `repeats` rounds, interleaved so that both see the same load.
"""

import timeit

import numpy as np

import anpc


def measure(controller, reference, count, repeats):
    window = reference.window(12, 0.5, controller.horizon + 1)
    measured = np.asarray(reference.pose(6.0)) + np.array([0.02, -0.03, 0.1])
    controller.reset(measured)
    cpp, python = [], []
    for _ in range(repeats):
        cpp.append(controller._time_steps(measured, window, 6.0, count))
        python.append(timeit.timeit(lambda: controller.step(measured, window, t_s=6.0),
                                    number=count) / count)
    return min(cpp) * 1e6, min(python) * 1e6


def main():
    scenario = anpc.Scenario.from_yaml("lemniscate")
    reference = anpc.Trajectory.of(scenario)
    cases = [("kanayama", anpc.Controller(scenario, "kanayama"), 200000),
             ("anpc N = 5", anpc.PredictiveController(scenario, horizon=5), 20000)]
    print(f"{'controller':<12} {'C++ step':>10} {'Python step':>12} {'added':>8}")
    for name, controller, count in cases:
        cpp_us, python_us = measure(controller, reference, count, repeats=5)
        print(f"{name:<12} {cpp_us:8.3f} us {python_us:9.3f} us {python_us - cpp_us:5.3f} us")


if __name__ == "__main__":
    main()
