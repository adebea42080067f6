"""The trajectory generator (Puls & Hein, IROS 2010, section VI.C); being split by concern."""

from .builder import *  # noqa: F403
from .builder import __all__  # noqa: F401
from .builder import _check_finite, _check_nonneg, _check_vec, _times  # noqa: F401
