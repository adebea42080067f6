"""The MAVLink face of the vehicle: link, commands, param and mission protocols, streams."""
