"""The flight-plan library shared by the vehicle simulator and the ground station.

Plain Python, numpy and the geodesy libraries (pymap3d, GeographicLib) only: no numba, no
filterpy, no sockets. Imports run one way: ``vehicle_sim`` -> ``flightplan`` <- ``gcs``; this
package imports neither of them (``tests/test_import_isolation.py``).

Modules: ``geodesy`` (WGS84 <-> local NED, bearing/distance), ``trajectory`` (the trajectory
generator of Puls & Hein, IROS 2010, section VI.C), ``speed_change`` and ``transition`` (ramped
speed changes and blended transitions between trajectories), ``mission`` (mission items, their
MAV_CMD/MAV_FRAME vocabulary, validation, navigator settings and the leg builder both sides
fly).
"""
