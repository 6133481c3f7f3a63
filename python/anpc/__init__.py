"""anpc: adaptive neural predictive control of a differential-drive robot (Al-Araji et al. 2011).

The compiled part is anpc._anpc; this package adds keyword options on top of it, and hands a
study's runs to an executor. Units: metres,
radians, seconds, newton metres; poses are (x, y, theta), torques (tau_R, tau_L). docs/python.md
shows the API by example and how its numbers tie to the command-line tool's.
"""

import os
import warnings

from . import _anpc
from ._anpc import (  # noqa: F401
    CompareResult,
    Controller,
    FeedforwardModel,
    IdentifierModel,
    IdentifyResult,
    InputError,
    Plant,
    PlantSettings,
    ReproduceResult,
    Scenario,
    Sensor,
    SimulateResult,
    Status,
    StudyResult,
    SweepResult,
    TrackResult,
    Trajectory,
    __version__,
    compare,
    identification_data,
    metric_columns,
    metrics,
    reproduce,
)

__all__ = [
    "CompareResult",
    "Controller",
    "Estimator",
    "FeedforwardModel",
    "IdentifierModel",
    "IdentifyResult",
    "InputError",
    "Plant",
    "PlantSettings",
    "PredictiveController",
    "ReproduceResult",
    "Scenario",
    "Sensor",
    "SimulateResult",
    "Status",
    "StudyResult",
    "SweepResult",
    "TrackResult",
    "Trajectory",
    "compare",
    "identification_data",
    "identify",
    "metric_columns",
    "metrics",
    "reproduce",
    "simulate",
    "study",
    "sweep",
    "track",
]


class _Values:
    """A read-only view of a mapping of a scenario's values as attributes (nested mappings as
    views too); the mapping itself is .to_dict()."""

    __slots__ = ("_values", "_path")

    def __init__(self, values, path):
        object.__setattr__(self, "_values", values)
        object.__setattr__(self, "_path", path)

    def __getattr__(self, name):
        return _value_at(self._values, name, self._path)

    def __setattr__(self, name, value):
        raise AttributeError(f"{self._path}: the values are read-only; change a copy of "
                             "to_dict() and build with Scenario.from_dict")

    def __dir__(self):
        return list(self._values)

    def __repr__(self):
        return f"<{self._path}: {self._values!r}>"

    def to_dict(self):
        return dict(self._values)


def _value_at(values, name, path):
    if name.startswith("__") or name not in values:
        raise AttributeError(f"{path} has no value '{name}'; it has: {', '.join(values)}")
    value = values[name]
    return _Values(value, f"{path}.{name}") if isinstance(value, dict) else value


def _scenario_value(self, name):
    """A scenario's value as an attribute: scenario.sample_time_s, scenario.plant.mass_kg,
    scenario.controller.q (to_dict()'s keys)."""
    return _value_at(self.to_dict(), name, "scenario")


Scenario.__getattr__ = _scenario_value


def track(scenario="lemniscate", horizon=None, controller=None, seed=None, *, model=None,
          feedforward_model=None, plant=None, **options):
    """One closed-loop run, as `anpc track` does it; returns a TrackResult.

    scenario: a Scenario, a built-in name ('lemniscate', 'square') or a scenario file's path.
    horizon: the prediction horizon N [prediction steps], 0 to 50 (0: horizon_s, 2.5 s by
        default); None: the scenario's.
    controller: 'anpc' (default), 'kanayama' or 'linear-mpc'.
    seed: the seed of the identification data and the sensor [integer >= 0].
    model, feedforward_model: an IdentifierModel / FeedforwardModel to run with instead of
        training one (a previous result's .identifier and .feedforward, or IdentifierModel.load
        of a file): `anpc track`'s --model and --feedforward-model.
    plant: a plant of one's own in place of the scenario's (docs/python.md, "A plant of your
        own"): an object with reset(pose), apply(torques, duration_s) and state(), or a callable
        that makes one from an anpc.PlantSettings. The networks are trained on it, and the
        scenario's torque limits and sensor apply to it.
    options: any other key of the scenario's controller: section (docs/scenarios.md), e.g.
        q=100.0 (weight on the position errors [1/m^2]), r=0.1 (on the torques [1/(N m)^2]).

    .metrics is the dict `anpc track` writes as metrics.json, .trajectory the columns of its
    trajectory.csv as numpy arrays. A bad key or value raises ValueError naming it. What the
    tool warns of at the start (a horizon shorter than the robot's settling time, a reference
    faster than the speed limits) is in .metrics['warnings'] and raised as a UserWarning.
    """
    result = _anpc.track(scenario, horizon, controller, seed, model=model,
                         feedforward_model=feedforward_model, options=options, plant=plant)
    _warn(result.metrics, stacklevel=3)
    return result


def simulate(scenario="lemniscate", seed=None, *, torques=None, duration_s=None, plant=None):
    """Runs the scenario's robot open loop, as `anpc simulate` does; returns a SimulateResult
    (the GIL released while it runs).

    scenario: a Scenario, a built-in name or a scenario file's path: the robot, its initial pose,
        Ts, the PRBS and the run's length.
    seed: the PRBS's seed [integer >= 0] (default: the scenario's).
    torques: None for the scenario's PRBS (`--prbs`); else the torques held from each time on,
        an (n, 3) array of t [s], tau_r, tau_l [N m] or the path of a CSV file with those columns
        (`--torques FILE`).
    duration_s: the run's length [s] (default: the scenario's, or the torques' last time).
    plant: a plant of one's own in place of the scenario's, as anpc.track's.

    .trajectory is simulation.csv's columns as float64 arrays.
    """
    return _anpc._simulate(scenario, seed, torques, duration_s, plant)


def identify(scenario="lemniscate", seed=None, *, form="increment", optimizer="lm",
             coordinates="arc", samples=1000, validation_samples=1000, disturbance=None,
             log=None, plant=None, torque_history=0):
    """Learns the posture identifier from PRBS excitation data, or from a robot's log, as `anpc
    identify` does it; returns an IdentifyResult (the GIL released while it trains).

    scenario: a Scenario, a built-in name or a scenario file's path: the robot, Ts, seed and
        sensor (its disturbance is not used unless `disturbance` says so).
    seed: the seed of the training data and the weights [integer >= 0] (the validation set uses
        another seed).
    form: 'increment' (default) or 'paper'; coordinates: 'arc' (default) or 'robot_frame' (the
        increment form's); optimizer: 'lm' (Levenberg-Marquardt), 'adam' or 'gd' (the paper's).
    samples, validation_samples: the sets' lengths [samples], 10 to 1000000.
    disturbance: None or 'none' (default), or 'paper'.
    log: a CSV log's path (t,tau_r,tau_l,x,y,theta, optional wheel_speed_r,wheel_speed_l; a
        trajectory.csv of `anpc track` reads as one), as `anpc identify --log`: its first three
        quarters train, the last validates; samples and validation_samples are not used.
    plant: a plant of one's own to excite and learn, as anpc.track's.
    torque_history: the previous torques in the increment form's input, 1 to 4, or 0 (default)
        to choose them from the data (docs/identification.md: 2 for a motor lag).

    .metrics is `anpc identify`'s metrics.json as a dict, .identifier its model.json as an
    IdentifierModel, .identification its identification.csv's columns per set.
    """
    result = _anpc._identify(scenario, seed, form, optimizer, coordinates, samples,
                             validation_samples, disturbance,
                             None if log is None else os.fspath(log), plant, torque_history)
    _warn(result.metrics, stacklevel=3)
    return result


def _warn(metrics, stacklevel):
    """metrics["warnings"] (what the tool prints as warnings) as UserWarnings."""
    for line in metrics.get("warnings", []):
        warnings.warn(line, UserWarning, stacklevel=stacklevel)


_compiled_train = IdentifierModel.train


def _train_identifier(*args, **kwargs):
    result = _compiled_train(*args, **kwargs)
    _warn(result.metrics, stacklevel=3)
    return result


_train_identifier.__doc__ = _compiled_train.__doc__
IdentifierModel.train = staticmethod(_train_identifier)


def sweep(scenario="lemniscate", q=(0.01, 1.0, 100.0), r=(0.001, 0.1, 10.0), horizon=None,
          seeds=None, **options):
    """The predictive controller over a grid of Q, R, N and seeds (fig. 10), as `anpc sweep`
    runs it (the runs on the machine's threads, the GIL released); returns a SweepResult.

    scenario: a Scenario, a built-in name or a scenario file's path.
    q: weights on the position errors [1/m^2]; r: weights on the feedback torques [1/(N m)^2].
    horizon: prediction horizons N [samples] (default: the scenario's); seeds: seeds (default:
        the scenario's). Each a number or a list.
    options: other keys of the scenario's controller: section (docs/scenarios.md), as `anpc
        sweep`'s controller flags, e.g. predictor='nominal'.

    .rows and .columns are sweep.csv's (seeds outermost, then N, Q, R).
    """
    def as_list(v):
        return [] if v is None else list(v) if isinstance(v, (list, tuple, range)) else [v]

    return _anpc._sweep(scenario, [float(v) for v in as_list(q)], [float(v) for v in as_list(r)],
                        as_list(horizon), as_list(seeds), options)


def _seeds_text(seeds):
    if seeds is None:
        return ""
    if isinstance(seeds, str):
        return seeds
    if isinstance(seeds, int):
        return str(seeds)
    return ",".join(str(int(s)) for s in seeds)


def _study_shard(suite, seeds, index, count, plant=None):
    # Module level, so that an executor's workers find it by name.
    return _anpc._study_shard(suite, seeds, index, count, plant)


def study(suite="robustness", seeds=None, executor=None, *, plant=None):
    """Every (variation, controller, seed) of a suite file (docs/study.md), as `anpc study` runs
    it; returns a StudyResult with study.csv's rows and summary.csv's.

    suite: the suite file's path.
    seeds: instead of the suite's: a list of integers or the text of `--seeds` ('1-5', '1,4,9').
    executor: None (default) runs the study here, one run after the other; a
        concurrent.futures.Executor (a ProcessPoolExecutor, a Dask client's get_executor(), ...)
        gets one task per (variation, seed) group, the shards of `anpc study --shard K/N` with
        every controller, and their rows are summarised here by the same code as a serial run.
    plant: a factory of a plant of one's own (docs/python.md, "A plant of your own"), called
        with each run's anpc.PlantSettings (the variation's parameters, disturbance, limits and
        events): every variation drives what it makes. With an executor it goes to the workers,
        so it must pickle there (a module-level function or class).
    """
    suite, seeds = os.fspath(suite), _seeds_text(seeds)
    if executor is None:
        rows = _anpc._study_shard(suite, seeds, 0, 1, plant)
    else:
        count = _anpc._study_groups(suite, seeds)
        futures = [executor.submit(_study_shard, os.path.abspath(suite), seeds, k, count, plant)
                   for k in range(count)]
        rows = [row for f in futures for row in f.result()]
    return _anpc._study_result(suite, seeds, rows)


class PredictiveController(Controller):
    """The adaptive neural predictive controller of a scenario, for a loop of one's own.

    PredictiveController(scenario, horizon=None, model=None, feedforward_model=None, plant=None,
    **options): the arguments of anpc.track; step(measurement, reference_window, t_s=..., last_applied=...)
    -> (torques [N m], Status).
    """

    def __init__(self, scenario, horizon=None, *, model=None, feedforward_model=None, plant=None,
                 **options):
        super().__init__(scenario, "anpc", horizon, model=model,
                         feedforward_model=feedforward_model, options=options, plant=plant)


class Estimator(_anpc.Estimator):
    """The scenario's state estimator on the predictor of its anpc controller, for a loop of
    one's own: what the controller makes of the measurements before it optimises.

    Estimator(scenario, predictor=None, model=None, **options): predictor 'neural' (through
    `model`, an IdentifierModel, else the one anpc.track trains) or 'nominal'; options as
    anpc.track's. update(measurement, last_applied, wheel_speeds=None) -> Status feeds one
    sample; .pose, .state and .covariance read the estimate.
    """

    def __init__(self, scenario, predictor=None, *, model=None, **options):
        super().__init__(scenario, predictor, model=model, options=options)
