"""Shared pieces of the reference controller FMUs: the controller port and the actuator model."""
