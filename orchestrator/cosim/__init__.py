"""The co-simulation: the master loop, FMU instances, the wiring between roles, the port
checker, the controller and driver links, and the C-host runner.
"""
