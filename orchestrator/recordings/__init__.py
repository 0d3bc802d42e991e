"""Recorded drives: reading and repairing CSV logs, the [recording] table, the IMU replay at
the seat and its comparison with the model, the master hooks, and a synthetic drive."""
