"""After a flight: read a telemetry log (``flightlog``), compute the flight's figures and
verdict (``metrics``) and write the report's plots and summary (``report``)."""
