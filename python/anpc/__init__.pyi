# Type stubs of the package (python/anpc/__init__.py); the compiled part is _anpc.pyi.
from typing import Any, Optional, Union

from ._anpc import (Controller, FeedforwardModel, IdentifierModel, InputError, Plant, Scenario,
                    Sensor, Status, TrackResult, Trajectory, __version__,
                    identification_data)

def track(scenario: Union[Scenario, str] = "lemniscate", horizon: Optional[int] = None,
          controller: Optional[str] = None, seed: Optional[int] = None, *,
          model: Optional[IdentifierModel] = None,
          feedforward_model: Optional[FeedforwardModel] = None, **options: Any) -> TrackResult: ...

class PredictiveController(Controller):
    def __init__(self, scenario: Union[Scenario, str], horizon: Optional[int] = None, *,
                 model: Optional[IdentifierModel] = None,
                 feedforward_model: Optional[FeedforwardModel] = None, **options: Any) -> None: ...
