# Type stubs of the package (python/anpc/__init__.py); the compiled part is _anpc.pyi.
import concurrent.futures
import os
from typing import Any, Optional, Sequence, Union

import numpy as np

from ._anpc import Estimator as _Estimator
from ._anpc import (CompareResult, Controller, FeedforwardModel, IdentifierModel,
                    IdentifyResult, InputError, Plant, PlantLike, PlantSettings, ReproduceResult,
                    Scenario, Sensor, SimulateResult, Status, StudyResult, SweepResult,
                    TrackResult, Trajectory, __version__, compare, identification_data,
                    metric_columns, metrics, reproduce)

Numbers = Union[float, Sequence[float]]

def track(scenario: Union[Scenario, str] = "lemniscate", horizon: Optional[int] = None,
          controller: Optional[str] = None, seed: Optional[int] = None, *,
          model: Optional[IdentifierModel] = None,
          feedforward_model: Optional[FeedforwardModel] = None,
          plant: Optional[PlantLike] = None, **options: Any) -> TrackResult: ...

def simulate(scenario: Union[Scenario, str] = "lemniscate", seed: Optional[int] = None, *,
             torques: Union[None, str, os.PathLike, np.ndarray] = None,
             duration_s: Optional[float] = None,
             plant: Optional[PlantLike] = None) -> SimulateResult: ...

def identify(scenario: Union[Scenario, str] = "lemniscate", seed: Optional[int] = None, *,
             form: str = "increment", optimizer: str = "lm", coordinates: str = "arc",
             samples: int = 1000, validation_samples: int = 1000,
             disturbance: Optional[str] = None,
             log: Union[None, str, os.PathLike[str]] = None,
             plant: Optional[PlantLike] = None, torque_history: int = 0) -> IdentifyResult: ...

def sweep(scenario: Union[Scenario, str] = "lemniscate", q: Numbers = ...,
          r: Numbers = ..., horizon: Union[None, int, Sequence[int]] = None,
          seeds: Union[None, int, Sequence[int]] = None, **options: Any) -> SweepResult: ...

def study(suite: Union[str, os.PathLike] = "configs/suites/robustness.yaml",
          seeds: Union[None, str, int, Sequence[int]] = None,
          executor: Optional[concurrent.futures.Executor] = None, *,
          plant: Optional[PlantLike] = None) -> StudyResult: ...

class PredictiveController(Controller):
    def __init__(self, scenario: Union[Scenario, str], horizon: Optional[int] = None, *,
                 model: Optional[IdentifierModel] = None,
                 feedforward_model: Optional[FeedforwardModel] = None,
                 plant: Optional[PlantLike] = None, **options: Any) -> None: ...

class Estimator(_Estimator):
    def __init__(self, scenario: Union[Scenario, str], predictor: Optional[str] = None, *,
                 model: Optional[IdentifierModel] = None, **options: Any) -> None: ...
