"""anpc: adaptive neural predictive control of a differential-drive robot (Al-Araji et al. 2011).

The compiled part is anpc._anpc; this package adds keyword options on top of it. Units: metres,
radians, seconds, newton metres; poses are (x, y, theta), torques (tau_R, tau_L). docs/python.md
shows the API by example and how its numbers tie to the command-line tool's.
"""

from . import _anpc
from ._anpc import (  # noqa: F401
    Controller,
    FeedforwardModel,
    IdentifierModel,
    InputError,
    Plant,
    Scenario,
    Sensor,
    Status,
    TrackResult,
    Trajectory,
    __version__,
    identification_data,
)

__all__ = [
    "Controller",
    "FeedforwardModel",
    "IdentifierModel",
    "InputError",
    "Plant",
    "PredictiveController",
    "Scenario",
    "Sensor",
    "Status",
    "TrackResult",
    "Trajectory",
    "identification_data",
    "track",
]


def track(scenario="lemniscate", horizon=None, controller=None, seed=None, *, model=None,
          feedforward_model=None, **options):
    """One closed-loop run, as `anpc track` does it; returns a TrackResult.

    scenario: a Scenario, a built-in name ('lemniscate', 'square') or a scenario file's path.
    horizon: the prediction horizon N [samples], 1 to 50.
    controller: 'anpc' (default), 'kanayama' or 'linear-mpc'.
    seed: the seed of the identification data and the sensor [integer >= 0].
    model, feedforward_model: an IdentifierModel / FeedforwardModel to run with instead of
        training one (a previous result's .identifier and .feedforward, or IdentifierModel.load
        of a file): `anpc track`'s --model and --feedforward-model.
    options: any other key of the scenario's controller: section (docs/scenarios.md), e.g.
        q=100.0 (weight on the position errors [1/m^2]), r=0.1 (on the torques [1/(N m)^2]).

    .metrics is the dict `anpc track` writes as metrics.json, .trajectory the columns of its
    trajectory.csv as numpy arrays. A bad key or value raises ValueError naming it.
    """
    return _anpc.track(scenario, horizon, controller, seed, model=model,
                       feedforward_model=feedforward_model, options=options)


class PredictiveController(Controller):
    """The adaptive neural predictive controller of a scenario, for a loop of one's own.

    PredictiveController(scenario, horizon=None, model=None, feedforward_model=None, **options):
    the arguments of anpc.track; step(measurement, reference_window, t_s=..., last_applied=...)
    -> (torques [N m], Status).
    """

    def __init__(self, scenario, horizon=None, *, model=None, feedforward_model=None, **options):
        super().__init__(scenario, "anpc", horizon, model=model,
                         feedforward_model=feedforward_model, options=options)
