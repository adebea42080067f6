"""Simulated payloads answering MAVLink commands: camera, gimbal."""
