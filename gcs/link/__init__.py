"""The ground station's MAVLink link: one reader per connection dispatching to per-sysid state
snapshots, subscribers and the requests awaiting replies; a blocking face (``VehicleLink``) and
an asyncio face (``AsyncVehicleLink``) over the same implementation. ``ftp`` reads the
vehicle's files over MAVLink FTP, ``metadata`` its own param metadata; ``quality`` counts the
frames received and lost per sysid, the retries and the signing state."""

from .aio import AsyncVehicleLink
from .cancel import CancelToken
from .constants import DEFAULT_URL, MISSION_RESULT_NAMES, MODE_NAMES, PX4_MODES, RESULT_NAMES, M
from .errors import Cancelled, CommandError, FtpError, LinkError, MissionError, ParamError
from .state import VehicleState
from .subscription import Subscription
from .vehicle import VehicleLink

__all__ = ["AsyncVehicleLink", "CancelToken", "Cancelled", "CommandError", "DEFAULT_URL",
           "FtpError", "LinkError", "M", "MISSION_RESULT_NAMES", "MODE_NAMES", "MissionError",
           "PX4_MODES", "ParamError", "RESULT_NAMES", "Subscription", "VehicleLink", "VehicleState"]
