"""Flying a plan: a mission flight or an offboard setpoint stream (``flight``) and the
offboard setpoint streamer (``offboard``)."""
