"""Mission items and the leg builder; being split by concern."""

from .planner import *  # noqa: F403
from .planner import __all__  # noqa: F401
from .planner import _latlon_given, _Planner, _roi_kind, _Step  # noqa: F401
