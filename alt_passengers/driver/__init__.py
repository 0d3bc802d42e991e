"""Anticipating passenger (a driver tilting the head into the turn, after Wada et al. 2012):
core and FMU adapter."""

from .core import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    STATE_NAMES,
    DriverModel,
    DriverParams,
    derivatives,
    initial_state,
    model_for,
    outputs,
    step,
)

__all__ = [
    "INPUT_NAMES", "OUTPUT_NAMES", "OUTPUT_UNITS", "STATE_NAMES", "DriverModel",
    "DriverParams", "derivatives", "initial_state", "model_for", "outputs", "step",
]
