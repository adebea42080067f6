"""The one flight workflow of both faces (``gcs`` and ``gcs tui``): the plan checked against the
vehicle's ranges (``ranges``), placed at its home and started where it stands (``placement``,
``prepare``), moved to and from it (``transfer``), flown as a mission or an offboard setpoint
stream (``flight``, ``offboard``) once the vehicle is armable (``ready``), and what an
interrupted flight leaves the vehicle in (``cancel``)."""
