"""The flight-plan library shared by the vehicle simulator and the ground station.

Plain Python, numpy and the geodesy libraries (pymap3d, GeographicLib) only: no numba, no
filterpy, no sockets. Imports run one way: ``vehicle_sim`` -> ``flightplan`` <- ``gcs``; this
package imports neither of them (``tests/test_import_isolation.py``).

One concern per module:

* ``trajectory`` (package; the trajectory generator of Puls & Hein, IROS 2010, section VI.C):
  ``ramps`` (Fig. 5), ``profile`` (speed profiles), ``state`` (the desired state S_d),
  ``segments`` (lines, holds), ``arcs`` (arcs, circles, geocentric circles), ``corners``
  (fly-through corners), ``builder`` (``Trajectory``, ``TrajectoryBuilder``);
* ``speed_change`` and ``transition``: ramped speed changes and blended transitions between
  trajectories in flight;
* ``mission`` (package): ``items`` (mission items and their MAV_CMD / MAV_FRAME vocabulary),
  ``validation``, ``planner`` (the leg builder both sides fly), ``preview`` (``legs_preview``);
* ``settings`` (``NavigatorSettings``), ``nav_params`` (the navigation params), ``checks``
  (value checks);
* ``geodesy`` (WGS84 <-> local NED, bearing/distance), ``angles`` (wrap, quaternion/Euler),
  ``fence`` (fence and rally items), ``px4`` (PX4 custom modes), ``wire`` (the wire codecs
  both sides share), ``physics`` (gravity);
* ``ftp`` (the MAVLink FTP payload codec and its CRC32) and ``component_metadata`` (the
  COMPONENT_METADATA message and the general / parameter metadata files).
"""

import os

#: MAVLink 2 on every link: pymavlink's ``mavutil`` picks its wire protocol from this variable
#: when it is first imported. Set here, once: ``gcs`` and ``vehicle_sim`` import this package
#: first (their ``__init__``), so no module of theirs loads ``mavutil`` before it is set.
os.environ["MAVLINK20"] = "1"
